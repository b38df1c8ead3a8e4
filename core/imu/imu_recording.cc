#include "core/imu/imu_recording.h"

#include <cmath>

#include <Eigen/Geometry>

#include "core/common/check.h"

namespace balance::imu {

const char* ToString(AccelerationUnit unit) {
  switch (unit) {
    case AccelerationUnit::kUnspecified: return "UNSPECIFIED";
    case AccelerationUnit::kMetersPerSecondSquared: return "M_PER_S2";
    case AccelerationUnit::kStandardGravity: return "G";
  }
  return "UNKNOWN";
}

const char* ToString(AngularRateUnit unit) {
  switch (unit) {
    case AngularRateUnit::kUnspecified: return "UNSPECIFIED";
    case AngularRateUnit::kRadiansPerSecond: return "RAD_PER_S";
    case AngularRateUnit::kDegreesPerSecond: return "DEG_PER_S";
  }
  return "UNKNOWN";
}

const char* ToString(SensorPlacement placement) {
  switch (placement) {
    case SensorPlacement::kUnspecified: return "UNSPECIFIED";
    case SensorPlacement::kLowerBack: return "LOWER_BACK";
    case SensorPlacement::kPelvis: return "PELVIS";
    case SensorPlacement::kTrunk: return "TRUNK";
    case SensorPlacement::kShank: return "SHANK";
    case SensorPlacement::kThigh: return "THIGH";
  }
  return "UNKNOWN";
}

const char* ToString(SensorAxis axis) {
  switch (axis) {
    case SensorAxis::kUnspecified: return "UNSPECIFIED";
    case SensorAxis::kPlusX: return "+X";
    case SensorAxis::kMinusX: return "-X";
    case SensorAxis::kPlusY: return "+Y";
    case SensorAxis::kMinusY: return "-Y";
    case SensorAxis::kPlusZ: return "+Z";
    case SensorAxis::kMinusZ: return "-Z";
  }
  return "UNKNOWN";
}

bool IsUpperBodyPlacement(SensorPlacement placement) {
  return placement == SensorPlacement::kLowerBack || placement == SensorPlacement::kPelvis ||
         placement == SensorPlacement::kTrunk;
}

bool IsLowerBodyPlacement(SensorPlacement placement) {
  return placement == SensorPlacement::kShank || placement == SensorPlacement::kThigh;
}

Eigen::Vector3d AxisVector(SensorAxis axis) {
  switch (axis) {
    case SensorAxis::kPlusX: return Eigen::Vector3d::UnitX();
    case SensorAxis::kMinusX: return -Eigen::Vector3d::UnitX();
    case SensorAxis::kPlusY: return Eigen::Vector3d::UnitY();
    case SensorAxis::kMinusY: return -Eigen::Vector3d::UnitY();
    case SensorAxis::kPlusZ: return Eigen::Vector3d::UnitZ();
    case SensorAxis::kMinusZ: return -Eigen::Vector3d::UnitZ();
    case SensorAxis::kUnspecified: break;
  }
  return Eigen::Vector3d::Zero();
}

Eigen::Matrix3d NominalSensorToSegment(const SensorAxes& axes, const std::string& argument) {
  constexpr const char* kFn = "NominalSensorToSegment";
  const Eigen::Vector3d up = AxisVector(axes.up);
  const Eigen::Vector3d anterior = AxisVector(axes.anterior);
  Require(up.squaredNorm() == 1.0, kFn, Argument(argument + ".up"), "must be a known signed axis");
  Require(anterior.squaredNorm() == 1.0, kFn, Argument(argument + ".anterior"),
          "must be a known signed axis");
  Require(up.dot(anterior) == 0.0, kFn, Argument(argument + ".anterior"),
          "must be perpendicular to axes.up");
  // Rows are the segment axes (x anterior, y left = up x anterior, z up) in
  // sensor coordinates, so R v_sensor gives segment coordinates.
  Eigen::Matrix3d r;
  r.row(0) = anterior.transpose();
  r.row(1) = up.cross(anterior).transpose();
  r.row(2) = up.transpose();
  return r;
}

}  // namespace balance::imu
