// Back from strategy space to joint torques (Kuo 1995, eqs. 11-13): the
// ankle, knee and hip torques of a three-link model x_m' = A_m x_m + B_m u_m
// that realize the strategy accelerations b u_r with the knee held straight.
#pragma once

#include <Eigen/Core>

#include "core/strategy/strategy_space.h"

namespace balance::strategy {

using Matrix6 = Eigen::Matrix<double, 6, 6>;
using Matrix63 = Eigen::Matrix<double, 6, 3>;
using Matrix26 = Eigen::Matrix<double, 2, 6>;
using Matrix36 = Eigen::Matrix<double, 3, 6>;
using Vector6 = Eigen::Matrix<double, 6, 1>;

/// Linearized three-link model of eq. (11), x_m = [theta_ank, theta_kne,
/// theta_hip, theta_ank', theta_kne', theta_hip'], u_m = [T_ank, T_kne,
/// T_hip]. Only the lower halves A_m2, B_m2 enter eq. (13).
struct ThreeLinkModel {
  Matrix6 A_m;
  Matrix63 B_m;
};

/// K_r^(3) of Sec. III-A: K_r with zero columns for the knee angle and rate.
Matrix26 ExpandGainsWithKnee(const Matrix24& K_r);

/// Full-state torque feedback u_m = -G x_m combining eqs. (9), (12), (13):
/// \f$ u_m = B_{m2}^{-1}(-b K_r^{(3)} x_m - A_{m2} x_m) \f$, so
/// \f$ G = B_{m2}^{-1}(b K_r^{(3)} + A_{m2}) \f$. Throws InvalidInput when
/// the model is not finite, not of the form of eq. (11) (upper halves [0 I]
/// and 0) or B_m2 is singular.
Matrix36 JointTorqueFeedback(const ThreeLinkModel& model,
                             const StrategySpace& space, const Matrix24& K_r);

/// Eq. (13) for one reduced state x_r (knee angle and rate zero):
/// the torques [T_ank, T_kne, T_hip].
Eigen::Vector3d JointTorques(const ThreeLinkModel& model,
                             const StrategySpace& space, const Matrix24& K_r,
                             const Eigen::Vector4d& x_r);

/// Eq. (13) along a trajectory: rows of states are x_r samples (e.g.
/// Response::states); returns one torque row per sample.
Eigen::MatrixXd JointTorqueTrajectory(const ThreeLinkModel& model,
                                      const StrategySpace& space,
                                      const Matrix24& K_r,
                                      const Eigen::Ref<const Eigen::MatrixXd>& states);

/// x_m = [theta_ank, 0, theta_hip, theta_ank', 0, theta_hip'] from x_r.
Vector6 ExpandStateWithKnee(const Eigen::Vector4d& x_r);

}  // namespace balance::strategy
