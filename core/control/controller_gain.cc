#include "core/control/controller_gain.h"

#include "core/common/check.h"
#include "core/common/eigen_decompositions.h"

namespace balance::control {
namespace {

// Left pseudo-inverse solve B^+ Y via complete orthogonal decomposition,
// after checking full column rank (otherwise eq. 13 has no unique answer).
Eigen::MatrixXd PseudoInverseSolve(const char* function, const Eigen::MatrixXd& B,
                                   const Eigen::MatrixXd& Y) {
  const Eigen::JacobiSVD<Eigen::MatrixXd> svd(B);
  const auto& s = svd.singularValues();
  Require(s.size() == B.cols() && s(s.size() - 1) > 1e-12 * s(0), function,
          Argument("B"), "must have full column rank");
  return B.completeOrthogonalDecomposition().solve(Y);
}

void CheckGainInputs(const char* function, const Eigen::MatrixXd& A,
                     const Eigen::MatrixXd& B, const Eigen::MatrixXd& A_cl) {
  const auto n = A.rows();
  Require(n > 0 && A.cols() == n, function, Argument("A"),
          "must be square and non-empty");
  Require(B.rows() == n && B.cols() > 0 && B.cols() <= n, function,
          Argument("B"), "must be n_x x n_u with 0 < n_u <= n_x");
  Require(A_cl.rows() == n && A_cl.cols() == n, function, Argument("A_cl_hat"),
          "must have the size of A");
  Require(AllFinite(A), function, Argument("A"), "must be finite");
  Require(AllFinite(B), function, Argument("B"), "must be finite");
  Require(AllFinite(A_cl), function, Argument("A_cl_hat"), "must be finite");
}

}  // namespace

Eigen::MatrixXd ImposeKinematicRows(const Eigen::Ref<const Eigen::MatrixXd>& A_cl) {
  const auto n = A_cl.rows();
  Require(n > 0 && A_cl.cols() == n && n % 2 == 0, "ImposeKinematicRows",
          Argument("A_cl"), "must be square with an even, non-zero size");
  Eigen::MatrixXd out = A_cl;
  const auto h = n / 2;
  out.topRows(h).setZero();
  out.topRightCorner(h, h).setIdentity();
  return out;
}

Eigen::MatrixXd EstimateGainContinuous(const Eigen::Ref<const Eigen::MatrixXd>& A_c,
                                       const Eigen::Ref<const Eigen::MatrixXd>& B_c,
                                       const Eigen::Ref<const Eigen::MatrixXd>& A_cl_c_hat) {
  constexpr const char* kFn = "EstimateGainContinuous";
  CheckGainInputs(kFn, A_c, B_c, A_cl_c_hat);
  Require(A_c.rows() % 2 == 0, kFn, Argument("A"),
          "must have an even state size (positions then velocities)");
  return PseudoInverseSolve(kFn, B_c, A_c - ImposeKinematicRows(A_cl_c_hat));  // eq. (13)
}

Eigen::MatrixXd EstimateGainDiscrete(const Eigen::Ref<const Eigen::MatrixXd>& A_d,
                                     const Eigen::Ref<const Eigen::MatrixXd>& B_d,
                                     const Eigen::Ref<const Eigen::MatrixXd>& A_cl_d_hat) {
  constexpr const char* kFn = "EstimateGainDiscrete";
  CheckGainInputs(kFn, A_d, B_d, A_cl_d_hat);
  return PseudoInverseSolve(kFn, B_d, A_d - A_cl_d_hat);  // eq. (13)
}

ContinuousGainEstimate EstimateContinuousGainFromDiscrete(
    const LinearModel& open_loop_continuous,
    const Eigen::Ref<const Eigen::MatrixXd>& A_cl_d_hat, double dt,
    DiscretizationMethod method) {
  ContinuousGainEstimate out;
  out.A_cl = ImposeKinematicRows(DiscreteToContinuousA(A_cl_d_hat, dt, method));
  out.K = EstimateGainContinuous(open_loop_continuous.A, open_loop_continuous.B, out.A_cl);
  return out;
}

double RelativeSpectralError(const Eigen::Ref<const Eigen::MatrixXd>& truth,
                             const Eigen::Ref<const Eigen::MatrixXd>& estimate) {
  constexpr const char* kFn = "RelativeSpectralError";
  Require(truth.size() > 0, kFn, Argument("truth"), "must be non-empty");
  Require(truth.rows() == estimate.rows() && truth.cols() == estimate.cols(),
          kFn, Argument("estimate"), "must have the size of truth");
  Require(AllFinite(truth), kFn, Argument("truth"), "must be finite");
  Require(AllFinite(estimate), kFn, Argument("estimate"), "must be finite");
  const double denominator = Eigen::JacobiSVD<Eigen::MatrixXd>(truth).singularValues()(0);
  Require(denominator > 0.0, kFn, Argument("truth"), "must be non-zero");
  return Eigen::JacobiSVD<Eigen::MatrixXd>(truth - estimate).singularValues()(0) / denominator;
}

}  // namespace balance::control
