// Body tilt angle from sagittal-plane marker positions (Zelei et al. 2021, eqs. 9-10).
#pragma once

#include <Eigen/Core>

namespace balance::recovery {

/// Marker columns of the position matrices, in the order of Zelei et al. 2021
/// ("Data collection"): i = 0..4 for ankle, knee, hip, shoulder and head.
enum MarkerColumn : int {
  kAnkle = 0,
  kKnee = 1,
  kHip = 2,
  kShoulder = 3,
  kHead = 4,
  kMarkerCount = 5,
};

/// Absolute tilt angles of eq. (9),
/// \f$\theta_i = \arctan\frac{x_i - x_0}{z_i - z_0}\f$ for i = 1..4
/// (ankle-knee, ankle-hip, ankle-shoulder, ankle-head), in radians.
///
/// @param x  N x 5 anterior-posterior marker coordinates [any length unit].
/// @param z  N x 5 vertical marker coordinates, same unit; each marker must be
///           above the ankle (z_i > z_0), the only case where eq. (9) is the
///           tilt from vertical.
/// @return   N x 4 matrix, column i-1 holds theta_i.
Eigen::MatrixXd ComputeSegmentTiltAngles(
    const Eigen::Ref<const Eigen::MatrixXd>& x,
    const Eigen::Ref<const Eigen::MatrixXd>& z);

/// Single-pendulum tilt of eq. (10),
/// \f$\theta = (\theta_2 + \theta_3 + \theta_4)/3\f$ (ankle-hip,
/// ankle-shoulder, ankle-head), in radians. Same inputs as above.
Eigen::VectorXd ComputeTiltAngle(const Eigen::Ref<const Eigen::MatrixXd>& x,
                                 const Eigen::Ref<const Eigen::MatrixXd>& z);

}  // namespace balance::recovery
