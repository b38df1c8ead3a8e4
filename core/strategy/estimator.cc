#include "core/strategy/estimator.h"

#include <cmath>

#include <unsupported/Eigen/MatrixFunctions>

#include "core/common/check.h"
#include "core/common/eigen_decompositions.h"
#include "core/control/lqr.h"

namespace balance::strategy {

namespace {

void CheckNoise(const Eigen::Ref<const Eigen::MatrixXd>& A,
                const Eigen::Ref<const Eigen::MatrixXd>& C,
                const Eigen::Ref<const Eigen::MatrixXd>& W,
                const Eigen::Ref<const Eigen::MatrixXd>& V, const char* fn,
                const std::string& prefix) {
  const auto arg = [&](const char* name) { return Argument(prefix + name); };
  Require(A.rows() > 0 && A.rows() == A.cols(), fn, arg("A"),
          "must be square and non-empty");
  Require(C.rows() > 0 && C.cols() == A.rows(), fn, arg("C"),
          "must be p x n with p >= 1");
  Require(W.rows() == A.rows() && W.cols() == A.rows(), fn, arg("W"),
          "must be n x n");
  Require(V.rows() == C.rows() && V.cols() == C.rows(), fn, arg("V"),
          "must be p x p");
  Require(AllFinite(A), fn, arg("A"), "must be finite");
  Require(AllFinite(C), fn, arg("C"), "must be finite");
  Require(AllFinite(W), fn, arg("W"), "must be finite");
  Require(AllFinite(V), fn, arg("V"), "must be finite");
  Require((W - W.transpose()).norm() <= 1e-12 * std::max(1.0, W.norm()), fn,
          arg("W"), "must be symmetric");
  Require((V - V.transpose()).norm() <= 1e-12 * std::max(1.0, V.norm()), fn,
          arg("V"), "must be symmetric");
  const double w_min =
      Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd>(W, Eigen::EigenvaluesOnly).eigenvalues()(0);
  Require(w_min >= -1e-12 * std::max(1.0, W.norm()), fn, arg("W"),
          "must be positive semi-definite");
  Eigen::LLT<Eigen::MatrixXd> v_llt(V);
  Require(v_llt.info() == Eigen::Success, fn, arg("V"),
          "must be positive definite");
}

// The filter Riccati equation is the CARE (or DARE) of the dual problem
// (A', C', W, V), so a rejection by the LQR names the dual's arguments; this
// names the filter's instead: B' = C, Q = W, R = V.
template <typename Solve>
control::LqrSolution SolveDual(const char* fn, const std::string& prefix,
                               bool discrete, Solve solve) {
  try {
    return solve();
  } catch (const InvalidInput& e) {
    const std::string& a = e.argument();
    // CheckNoise ran first, so B and Q fail only the pair conditions.
    if (a == "B") {
      throw InvalidInput(fn, prefix + "C",
                         "must make (A, C) detectable (PBH rank test of the "
                         "dual Riccati equation failed)");
    }
    if (a == "Q") {
      throw InvalidInput(fn, prefix + "W",
                         std::string("must leave (A, W) no uncontrollable "
                                     "mode on the ") +
                             (discrete ? "unit circle" : "imaginary axis"));
    }
    const std::string dual = a == "R" ? "V" : a;
    throw InvalidInput(fn, dual.empty() ? "" : prefix + dual, e.rule());
  }
}

}  // namespace

KalmanFilterSolution SteadyStateKalmanFilter(const EstimatorModel& model) {
  const char* fn = "SteadyStateKalmanFilter";
  CheckNoise(model.A, model.C, model.W, model.V, fn, "model.");
  Require(model.B.rows() == model.A.rows(), fn, Argument("model.B"),
          "must have n rows");
  Require(model.D.rows() == model.C.rows() && model.D.cols() == model.B.cols(),
          fn, Argument("model.D"), "must be p x m (rows of C, columns of B)");
  Require(AllFinite(model.B), fn, Argument("model.B"), "must be finite");
  Require(AllFinite(model.D), fn, Argument("model.D"), "must be finite");
  // Duality: the filter Riccati equation is the CARE of (A', C', W, V).
  const Eigen::MatrixXd At = model.A.transpose();
  const Eigen::MatrixXd Ct = model.C.transpose();
  const control::LqrSolution dual = SolveDual(
      fn, "model.", /*discrete=*/false,
      [&] { return control::SolveContinuousLqr(At, Ct, model.W, model.V); });
  KalmanFilterSolution solution;
  solution.covariance = 0.5 * (dual.P + dual.P.transpose());
  solution.gain = dual.K.transpose();  // L = (V^-1 C P)' = P C' V^-1
  solution.relative_residual = dual.relative_residual;
  solution.estimator_A = model.A - solution.gain * model.C;
  solution.estimator_B.resize(model.A.rows(), model.B.cols() + model.C.rows());
  solution.estimator_B << model.B - solution.gain * model.D, solution.gain;
  return solution;
}

DiscreteKalmanFilterSolution SteadyStateDiscreteKalmanFilter(
    const Eigen::Ref<const Eigen::MatrixXd>& A,
    const Eigen::Ref<const Eigen::MatrixXd>& C,
    const Eigen::Ref<const Eigen::MatrixXd>& W,
    const Eigen::Ref<const Eigen::MatrixXd>& V) {
  const char* fn = "SteadyStateDiscreteKalmanFilter";
  CheckNoise(A, C, W, V, fn, "");
  const Eigen::MatrixXd At = A.transpose();
  const Eigen::MatrixXd Ct = C.transpose();
  const control::LqrSolution dual =  // DARE dual
      SolveDual(fn, "", /*discrete=*/true,
                [&] { return control::SolveDiscreteLqr(At, Ct, W, V); });
  DiscreteKalmanFilterSolution solution;
  const Eigen::MatrixXd P = 0.5 * (dual.P + dual.P.transpose());
  solution.predicted_covariance = P;
  solution.innovation_covariance = C * P * C.transpose() + V;
  const Eigen::LLT<Eigen::MatrixXd> s_llt(solution.innovation_covariance);
  solution.filter_gain = s_llt.solve(C * P).transpose();  // P C' S^-1
  solution.predictor_gain = A * solution.filter_gain;     // = K_dual'
  solution.filtered_covariance = P - solution.filter_gain * C * P;
  solution.filtered_covariance =
      0.5 * (solution.filtered_covariance + solution.filtered_covariance.transpose());
  solution.relative_residual = dual.relative_residual;
  return solution;
}

SampledNoiseModel SampleNoiseModel(const Eigen::Ref<const Eigen::MatrixXd>& A,
                                   const Eigen::Ref<const Eigen::MatrixXd>& W,
                                   const Eigen::Ref<const Eigen::MatrixXd>& V,
                                   double dt) {
  const char* fn = "SampleNoiseModel";
  Require(A.rows() > 0 && A.rows() == A.cols(), fn, Argument("A"),
          "must be square and non-empty");
  Require(W.rows() == A.rows() && W.cols() == A.rows(), fn, Argument("W"),
          "must be n x n");
  Require(V.rows() == V.cols(), fn, Argument("V"), "must be square");
  Require(AllFinite(A), fn, Argument("A"), "must be finite");
  Require(AllFinite(W), fn, Argument("W"), "must be finite");
  Require(AllFinite(V), fn, Argument("V"), "must be finite");
  Require(std::isfinite(dt) && dt > 0.0, fn, Argument("dt"),
          "must be finite and > 0");
  const Eigen::Index n = A.rows();
  // Van Loan (1978): expm([-A W; 0 A'] dt) = [. F12; 0 F22], A_d = F22',
  // W_d = A_d F12.
  Eigen::MatrixXd M = Eigen::MatrixXd::Zero(2 * n, 2 * n);
  M.topLeftCorner(n, n) = -A;
  M.topRightCorner(n, n) = W;
  M.bottomRightCorner(n, n) = A.transpose();
  const Eigen::MatrixXd F = (M * dt).exp();
  SampledNoiseModel sampled;
  sampled.A = F.bottomRightCorner(n, n).transpose();
  sampled.W = sampled.A * F.topRightCorner(n, n);
  sampled.W = 0.5 * (sampled.W + sampled.W.transpose());
  sampled.V = V / dt;
  return sampled;
}

SensorAugmentedSystem AugmentWithSensorDynamics(
    const Eigen::Ref<const Eigen::MatrixXd>& A_r,
    const Eigen::Ref<const Eigen::MatrixXd>& B_r,
    const Eigen::Ref<const Eigen::MatrixXd>& A_s,
    const Eigen::Ref<const Eigen::MatrixXd>& B_s,
    const Eigen::Ref<const Eigen::MatrixXd>& C_s,
    const Eigen::Ref<const Eigen::MatrixXd>& D_s) {
  const char* fn = "AugmentWithSensorDynamics";
  const Eigen::Index nr = A_r.rows(), ns = A_s.rows();
  Require(nr > 0 && A_r.cols() == nr, fn, Argument("A_r"),
          "must be square and non-empty");
  Require(B_r.rows() == nr, fn, Argument("B_r"), "must have the rows of A_r");
  Require(A_s.cols() == ns, fn, Argument("A_s"), "must be square");
  Require(B_s.rows() == ns && B_s.cols() == nr, fn, Argument("B_s"),
          "must be n_s x n_r (u_s = x_r)");
  Require(C_s.cols() == ns && C_s.rows() > 0, fn, Argument("C_s"),
          "must be p x n_s with p >= 1");
  Require(D_s.rows() == C_s.rows() && D_s.cols() == nr, fn, Argument("D_s"),
          "must be p x n_r");
  Require(AllFinite(A_r), fn, Argument("A_r"), "must be finite");
  Require(AllFinite(B_r), fn, Argument("B_r"), "must be finite");
  Require(AllFinite(A_s), fn, Argument("A_s"), "must be finite");
  Require(AllFinite(B_s), fn, Argument("B_s"), "must be finite");
  Require(AllFinite(C_s), fn, Argument("C_s"), "must be finite");
  Require(AllFinite(D_s), fn, Argument("D_s"), "must be finite");
  SensorAugmentedSystem sys;
  sys.A = Eigen::MatrixXd::Zero(nr + ns, nr + ns);  // eq. (A.2b)
  sys.A.topLeftCorner(nr, nr) = A_r;
  sys.A.bottomLeftCorner(ns, nr) = B_s;
  sys.A.bottomRightCorner(ns, ns) = A_s;
  sys.B = Eigen::MatrixXd::Zero(nr + ns, B_r.cols());
  sys.B.topRows(nr) = B_r;
  sys.C.resize(C_s.rows(), nr + ns);
  sys.C << D_s, C_s;
  sys.D = Eigen::MatrixXd::Zero(C_s.rows(), B_r.cols());
  return sys;
}

}  // namespace balance::strategy
