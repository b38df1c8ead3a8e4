#include "core/recovery/tilt_angle.h"

#include <cmath>

#include "core/common/check.h"

namespace balance::recovery {

namespace {

void CheckMarkers(const char* fn, const Eigen::Ref<const Eigen::MatrixXd>& x,
                  const Eigen::Ref<const Eigen::MatrixXd>& z) {
  Require(x.cols() == kMarkerCount, fn, Argument("x"),
          "must have 5 columns (ankle, knee, hip, shoulder, head)");
  Require(z.cols() == kMarkerCount, fn, Argument("z"),
          "must have 5 columns (ankle, knee, hip, shoulder, head)");
  Require(x.rows() >= 1, fn, Argument("x"),
          "must have at least one sample row");
  Require(z.rows() == x.rows(), fn, Argument("z"),
          "must have as many rows as x");
  Require(AllFinite(x), fn, Argument("x"), "must be finite (no NaN/Inf)");
  Require(AllFinite(z), fn, Argument("z"), "must be finite (no NaN/Inf)");
}

}  // namespace

Eigen::MatrixXd ComputeSegmentTiltAngles(
    const Eigen::Ref<const Eigen::MatrixXd>& x,
    const Eigen::Ref<const Eigen::MatrixXd>& z) {
  constexpr const char* kFn = "ComputeSegmentTiltAngles";
  CheckMarkers(kFn, x, z);
  Eigen::MatrixXd angles(x.rows(), kMarkerCount - 1);
  for (Eigen::Index k = 0; k < x.rows(); ++k) {
    for (int i = 1; i < kMarkerCount; ++i) {
      const double dz = z(k, i) - z(k, kAnkle);
      Require(dz > 0.0, kFn, Argument("z"),
              "every marker must be above the ankle marker (z_i > z_0)");
      // eq. (9); dz > 0 so atan of the ratio is the signed tilt from vertical.
      angles(k, i - 1) = std::atan((x(k, i) - x(k, kAnkle)) / dz);
    }
  }
  return angles;
}

Eigen::VectorXd ComputeTiltAngle(const Eigen::Ref<const Eigen::MatrixXd>& x,
                                 const Eigen::Ref<const Eigen::MatrixXd>& z) {
  const Eigen::MatrixXd angles = ComputeSegmentTiltAngles(x, z);
  // eq. (10): columns 1..3 are theta_2 (hip), theta_3 (shoulder), theta_4 (head).
  return (angles.col(1) + angles.col(2) + angles.col(3)) / 3.0;
}

}  // namespace balance::recovery
