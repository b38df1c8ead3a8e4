// Prints the numbers quoted in docs/control.md: Table 1 vs the de Leva
// scaling, the linearised pendulum, the LQR gains of cases 1 and 2 with
// their Riccati residuals (raw and Newton-refined), and closed-loop poles.
#include <cstdio>
#include <iostream>

#include "core/common/eigen_decompositions.h"
#include "core/control/dip_model.h"
#include "core/control/discretization.h"
#include "core/control/lqr.h"

using namespace balance::control;

namespace {

void PrintParameters(const char* name, const DipParameters& p) {
  std::printf("%-22s m1=%.3f l1=%.4f c1=%.4f j1=%.4f m2=%.3f l2=%.4f c2=%.4f j2=%.4f\n", name,
              p.m1, p.l1, p.c1, p.j1, p.m2, p.l2, p.c2, p.j2);
}

}  // namespace

int main() {
  const Eigen::IOFormat fmt(Eigen::FullPrecision, 0, ", ", "\n", "  [", "]");
  PrintParameters("Table 1", DipParameters::Table1());
  PrintParameters("de Leva 70 kg 1.73 m", DipParameters::FromBodyMassAndHeight(70.0, 1.73));
  PrintParameters("de Leva 73 kg 1.73 m", DipParameters::FromBodyMassAndHeight(73.0, 1.73));
  const LinearModel lin = LinearizeDipUpright(DipParameters::Table1());
  std::cout << "A_c =\n" << lin.A.format(fmt) << "\nB_c =\n" << lin.B.format(fmt) << "\n";
  std::cout << "open-loop eigenvalues: "
            << Eigen::EigenSolver<Eigen::MatrixXd>(lin.A).eigenvalues().transpose() << "\n";
  for (int c : {1, 2}) {
    const LqrWeights w = LeePaperLqrWeights(c);
    LqrOptions raw;
    raw.care_initial_solver = CareInitialSolver::kHamiltonianEigenvectors;
    raw.max_refinement_iterations = 0;
    raw.max_accepted_residual = 1.0;
    const LqrSolution r = SolveContinuousLqr(lin.A, lin.B, w.Q, w.R, raw);
    const LqrSolution s = SolveContinuousLqr(lin.A, lin.B, w.Q, w.R);
    std::printf("\ncase %d: raw Hamiltonian residual %.3e, refined %.3e after %d Newton steps, "
                "||K_raw - K||/||K|| = %.3e\n",
                c, r.relative_residual, s.relative_residual, s.refinement_iterations,
                (r.K - s.K).norm() / s.K.norm());
    std::cout << "K =\n" << s.K.format(fmt) << "\nclosed-loop eigenvalues (continuous): "
              << s.closed_loop_eigenvalues.transpose() << "\n";
    const LinearModel d = ContinuousToDiscrete(lin, 0.01, DiscretizationMethod::kSemiImplicitEuler);
    const Eigen::MatrixXd A_cl_d = d.A - d.B * s.K;
    std::cout << "A_cl,d (semi-implicit Euler, dt = 0.01) eigenvalue moduli: "
              << Eigen::EigenSolver<Eigen::MatrixXd>(A_cl_d).eigenvalues().cwiseAbs().transpose()
              << "\n";
  }
  return 0;
}
