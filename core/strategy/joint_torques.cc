#include "core/strategy/joint_torques.h"

#include "core/common/check.h"
#include "core/common/eigen_decompositions.h"

namespace balance::strategy {

Matrix26 ExpandGainsWithKnee(const Matrix24& K_r) {
  Require(AllFinite(K_r), "ExpandGainsWithKnee", Argument("K_r"),
          "must be finite");
  Matrix26 k = Matrix26::Zero();  // K_r^(3), Sec. III-A
  k.col(0) = K_r.col(0);
  k.col(2) = K_r.col(1);
  k.col(3) = K_r.col(2);
  k.col(5) = K_r.col(3);
  return k;
}

Vector6 ExpandStateWithKnee(const Eigen::Vector4d& x_r) {
  Vector6 x;
  x << x_r(0), 0.0, x_r(1), x_r(2), 0.0, x_r(3);
  return x;
}

Matrix36 JointTorqueFeedback(const ThreeLinkModel& model,
                             const StrategySpace& space, const Matrix24& K_r) {
  const char* fn = "JointTorqueFeedback";
  Require(AllFinite(model.A_m), fn, Argument("model.A_m"), "must be finite");
  Require(AllFinite(model.B_m), fn, Argument("model.B_m"), "must be finite");
  Require(AllFinite(K_r), fn, Argument("K_r"), "must be finite");
  Require(AllFinite(space.basis), fn, Argument("space.basis"),
          "must be finite");
  // eq. (11): x_m = [angles; rates], so the upper half of A_m is [0 I] and
  // the torques act on the accelerations only (upper half of B_m zero).
  Require(model.A_m.topLeftCorner<3, 3>().isZero(1e-12) &&
              model.A_m.topRightCorner<3, 3>().isIdentity(1e-12),
          fn, Argument("model.A_m"),
          "upper half must be [0 I]: x_m = [angles; rates] (eq. 11)");
  Require(model.B_m.topRows<3>().isZero(1e-12), fn, Argument("model.B_m"),
          "upper half must be zero: torques act on the accelerations (eq. 11)");
  const Eigen::Matrix3d B_m2 = model.B_m.bottomRows<3>();
  const Eigen::Vector3d sv = Eigen::JacobiSVD<Eigen::Matrix3d>(B_m2).singularValues();
  Require(sv(2) > 1e-12 * sv(0), fn, Argument("model.B_m"),
          "lower half (B_m2) must be invertible");
  const Eigen::FullPivLU<Eigen::Matrix3d> lu(B_m2);
  const Matrix36 A_m2 = model.A_m.bottomRows<3>();
  // eq. (12): theta_d''(3) = b u_r = -b K_r^(3) x_m; eq. (13).
  return lu.solve(space.basis * ExpandGainsWithKnee(K_r) + A_m2);
}

Eigen::Vector3d JointTorques(const ThreeLinkModel& model,
                             const StrategySpace& space, const Matrix24& K_r,
                             const Eigen::Vector4d& x_r) {
  Require(AllFinite(x_r), "JointTorques", Argument("x_r"), "must be finite");
  return -JointTorqueFeedback(model, space, K_r) * ExpandStateWithKnee(x_r);
}

Eigen::MatrixXd JointTorqueTrajectory(const ThreeLinkModel& model,
                                      const StrategySpace& space,
                                      const Matrix24& K_r,
                                      const Eigen::Ref<const Eigen::MatrixXd>& states) {
  const char* fn = "JointTorqueTrajectory";
  Require(states.cols() == 4, fn, Argument("states"),
          "must have 4 columns (x_r)");
  Require(AllFinite(states), fn, Argument("states"), "must be finite");
  const Matrix36 G = JointTorqueFeedback(model, space, K_r);
  Eigen::MatrixXd torques(states.rows(), 3);
  for (Eigen::Index k = 0; k < states.rows(); ++k) {
    const Eigen::Vector4d x_r = states.row(k).transpose();
    torques.row(k) = (-G * ExpandStateWithKnee(x_r)).transpose();
  }
  return torques;
}

}  // namespace balance::strategy
