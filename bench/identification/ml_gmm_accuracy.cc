// Accuracy table of docs/identification.md: CR(10), two-step GMM and ML on
// the hardest cells of Lee, Zhang & Hogan 2021's Figs. 4-5 (nonlinear DIP,
// 5 x 9000 samples, sigma_eta = 0.01), mean +- SD of e_A and e_K (eqs.
// 19-20) over seeds, with the floor: OLS on the noise-free states of the
// same seed (the simulator draws v even when sigma_v = 0, so sigma_v = 0
// with the same seed gives the same states). Prints Markdown.
//   ./ml_gmm_accuracy [seeds=5 [cell]]   (cell: 0-3, one row of the table)
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <vector>

#include "core/control/controller_gain.h"
#include "core/control/dip_simulator.h"
#include "core/control/lee_paper_case.h"
#include "core/identification/estimators.h"
#include "core/identification/gmm_estimator.h"
#include "core/identification/ml_estimator.h"

namespace {

using namespace balance;

struct Stat {
  std::vector<double> a, k;
  double ms = 0;
  void Add(double ea, double ek) { a.push_back(100 * ea); k.push_back(100 * ek); }
  static void MeanSd(const std::vector<double>& v, double* m, double* s) {
    *m = 0;
    for (double x : v) *m += x / v.size();
    *s = 0;
    for (double x : v) *s += (x - *m) * (x - *m) / std::max<double>(1, v.size() - 1);
    *s = std::sqrt(*s);
  }
  void Print() const {
    double ma, sa, mk, sk;
    MeanSd(a, &ma, &sa);
    MeanSd(k, &mk, &sk);
    std::printf(" %.1f ± %.1f / %.1f ± %.1f |", ma, sa, mk, sk);
  }
};

}  // namespace

int main(int argc, char** argv) {
  const int seeds = argc > 1 ? std::atoi(argv[1]) : 5;
  struct Cell { int c; double se, sv; };
  const Cell cells[] = {{1, 0.01, 0.005}, {2, 0.01, 0.005}, {2, 0.01, 0.004}, {1, 0.02, 0.003}};
  std::printf("| cell (case, σ_e, σ_v) | CR(10) e_A / e_K %% | GMM | ML | floor: OLS on states | ML E-steps (mean) | ms per estimate CR / GMM / ML |\n");
  std::printf("|---|---|---|---|---|---|---|\n");
  using clock = std::chrono::steady_clock;
  auto ms_since = [](clock::time_point t0) {
    return std::chrono::duration<double, std::milli>(clock::now() - t0).count();
  };
  const int only = argc > 2 ? std::atoi(argv[2]) : -1;
  for (int index = 0; index < 4; ++index) {
    if (only >= 0 && index != only) continue;
    const Cell& cell = cells[index];
    const control::LeePaperCase c = control::MakeLeePaperCase(cell.c);
    Stat cr, gmm, ml, floor;
    double steps = 0;
    for (int seed = 1; seed <= seeds; ++seed) {
      control::DipSimulationOptions o;
      o.sensory_noise_sd = cell.se;
      o.measurement_noise_sd = cell.sv;
      o.seed = static_cast<std::uint64_t>(seed);
      identification::TrialSet data;
      data.trials = control::SimulateDip(c.parameters, c.lqr.K, o);
      data.sample_period = c.dt;
      o.measurement_noise_sd = 0.0;
      identification::TrialSet states = data;
      states.trials = control::SimulateDip(c.parameters, c.lqr.K, o);
      auto add = [&](Stat& s, const Eigen::MatrixXd& a) {
        const auto g = control::EstimateContinuousGainFromDiscrete(c.continuous, a, c.dt);
        s.Add(control::RelativeSpectralError(c.A_cl_continuous, g.A_cl),
              control::RelativeSpectralError(c.lqr.K, g.K));
      };
      identification::EstimatorOptions eo;
      eo.compute_standard_errors = false;
      auto t0 = clock::now();
      add(cr, identification::EstimateCr(data, eo).A);
      cr.ms += ms_since(t0) / seeds;
      identification::GmmOptions go;
      go.compute_standard_errors = false;
      t0 = clock::now();
      add(gmm, identification::EstimateGmm(data, go).A);
      gmm.ms += ms_since(t0) / seeds;
      identification::MlOptions mo;
      mo.compute_standard_errors = false;
      t0 = clock::now();
      const identification::MlEstimate e = identification::EstimateMl(data, mo);
      ml.ms += ms_since(t0) / seeds;
      add(ml, e.A);
      steps += static_cast<double>(e.summary.iterations) / seeds;
      add(floor, identification::EstimateOls(states, eo).A);
    }
    std::printf("| %d, %.2f, %.3f |", cell.c, cell.se, cell.sv);
    cr.Print();
    gmm.Print();
    ml.Print();
    floor.Print();
    std::printf(" %.0f | %.1f / %.1f / %.0f |\n", steps, cr.ms, gmm.ms, ml.ms);
    std::fflush(stdout);
  }
  return 0;
}
