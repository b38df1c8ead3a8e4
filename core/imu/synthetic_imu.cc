#include "core/imu/synthetic_imu.h"

#include <cmath>
#include <numbers>

#include <Eigen/Geometry>

#include "core/common/check.h"
#include "core/control/normal_rng.h"

namespace balance::imu {
namespace {

constexpr const char* kSynthesizeImu = "SynthesizeImu";

// Absolute tilt of one segment over time: angles, rates, accelerations.
struct SegmentAngles {
  Eigen::VectorXd ap, ml, ap_rate, ml_rate, ap_acc, ml_acc;
};

// Forward difference (rate[t+1] - rate[t]) / dt; the last sample repeats.
Eigen::VectorXd ForwardDifference(const Eigen::VectorXd& rate, double dt) {
  const Eigen::Index n = rate.size();
  Eigen::VectorXd d = Eigen::VectorXd::Zero(n);
  for (Eigen::Index t = 0; t + 1 < n; ++t) d(t) = (rate(t + 1) - rate(t)) / dt;
  if (n >= 2) d(n - 1) = d(n - 2);
  return d;
}

SegmentAngles MakeSegment(const Eigen::VectorXd& ap, const Eigen::VectorXd& ml,
                          const Eigen::VectorXd& ap_rate, const Eigen::VectorXd& ml_rate, double dt) {
  SegmentAngles s{ap, ml, ap_rate, ml_rate, ForwardDifference(ap_rate, dt),
                  ForwardDifference(ml_rate, dt)};
  return s;
}

struct Kinematics {
  Eigen::Matrix3d R;      // segment to world
  Eigen::Vector3d omega;  // segment frame
  Eigen::Vector3d alpha;  // segment frame
};

Kinematics At(const SegmentAngles& s, Eigen::Index t) {
  const double a = s.ap(t), phi = s.ml(t);
  const double da = s.ap_rate(t), dphi = s.ml_rate(t);
  const double dda = s.ap_acc(t), ddphi = s.ml_acc(t);
  const double c = std::cos(phi), sn = std::sin(phi);
  Kinematics k;
  k.R = (Eigen::AngleAxisd(a, Eigen::Vector3d::UnitY()) *
         Eigen::AngleAxisd(-phi, Eigen::Vector3d::UnitX()))
            .toRotationMatrix();
  k.omega = Eigen::Vector3d(-dphi, c * da, sn * da);
  k.alpha = Eigen::Vector3d(-ddphi, c * dda - sn * dphi * da, sn * dda + c * dphi * da);
  return k;
}

// Acceleration (segment frame) of a point fixed at s relative to a joint at rest.
Eigen::Vector3d PointAcceleration(const Kinematics& k, const Eigen::Vector3d& s) {
  return k.alpha.cross(s) + k.omega.cross(k.omega.cross(s));
}

}  // namespace

Eigen::Matrix3d SyntheticSensorToSegment(const SyntheticSensorSpec& spec) {
  const Eigen::Matrix3d nominal = NominalSensorToSegment(spec.axes, "spec.axes");
  const Eigen::Matrix3d tilt = (Eigen::AngleAxisd(spec.mounting_pitch_rad, Eigen::Vector3d::UnitY()) *
                                Eigen::AngleAxisd(spec.mounting_roll_rad, Eigen::Vector3d::UnitX()))
                                   .toRotationMatrix();
  return tilt * nominal;
}

ImuSensorRecording SynthesizeImu(const Eigen::Ref<const Eigen::MatrixXd>& states,
                                 double sample_period, PendulumKind kind,
                                 const SyntheticSensorSpec& spec) {
  Require(std::isfinite(sample_period) && sample_period > 0.0 && sample_period <= 1.0, kSynthesizeImu,
          Argument("sample_period"), "must be in (0, 1] s");
  Require(kind == PendulumKind::kSingle || kind == PendulumKind::kDouble, kSynthesizeImu, Argument("kind"),
          "must be a known PendulumKind");
  const Eigen::Index n = states.rows();
  Require(n >= 1, kSynthesizeImu, Argument("states"), "must have at least one row");
  Require(AllFinite(states), kSynthesizeImu, Argument("states"), "must be finite");
  if (kind == PendulumKind::kSingle) {
    Require(states.cols() == 2 || states.cols() == 4, kSynthesizeImu, Argument("states"),
            "must have 2 or 4 columns for a single pendulum");
    Require(spec.segment == 0, kSynthesizeImu, Argument("spec.segment"), "must be 0 for a single pendulum");
  } else {
    Require(states.cols() == 4, kSynthesizeImu, Argument("states"), "must have 4 columns [q1 q2 q1dot q2dot]");
    Require(spec.segment == 0 || spec.segment == 1, kSynthesizeImu, Argument("spec.segment"),
            "must be 0 (link 1) or 1 (link 2)");
  }
  for (const auto& [value, name] :
       {std::pair{spec.height_on_segment, "spec.height_on_segment"},
        std::pair{spec.anterior_offset, "spec.anterior_offset"},
        std::pair{spec.mounting_pitch_rad, "spec.mounting_pitch_rad"},
        std::pair{spec.mounting_roll_rad, "spec.mounting_roll_rad"}}) {
    Require(std::isfinite(value), kSynthesizeImu, Argument(name), "must be finite");
  }
  Require(std::isfinite(spec.link1_length) && spec.link1_length > 0.0, kSynthesizeImu,
          Argument("spec.link1_length"), "must be > 0");
  Require(std::isfinite(spec.gravity) && spec.gravity > 0.0, kSynthesizeImu, Argument("spec.gravity"),
          "must be > 0");
  Require(std::isfinite(spec.acceleration_noise_sd) && spec.acceleration_noise_sd >= 0.0, kSynthesizeImu,
          Argument("spec.acceleration_noise_sd"), "must be finite and >= 0");
  Require(std::isfinite(spec.angular_rate_noise_sd) && spec.angular_rate_noise_sd >= 0.0, kSynthesizeImu,
          Argument("spec.angular_rate_noise_sd"), "must be finite and >= 0");
  Require(AllFinite(spec.acceleration_bias), kSynthesizeImu, Argument("spec.acceleration_bias"), "must be finite");
  Require(AllFinite(spec.angular_rate_bias), kSynthesizeImu, Argument("spec.angular_rate_bias"), "must be finite");
  Require(spec.acceleration_unit == AccelerationUnit::kMetersPerSecondSquared ||
              spec.acceleration_unit == AccelerationUnit::kStandardGravity,
          kSynthesizeImu, Argument("spec.acceleration_unit"), "must be M_PER_S2 or G");
  Require(spec.angular_rate_unit == AngularRateUnit::kRadiansPerSecond ||
              spec.angular_rate_unit == AngularRateUnit::kDegreesPerSecond,
          kSynthesizeImu, Argument("spec.angular_rate_unit"), "must be RAD_PER_S or DEG_PER_S");
  const Eigen::Matrix3d sensor_to_segment = SyntheticSensorToSegment(spec);
  const Eigen::Matrix3d segment_to_sensor = sensor_to_segment.transpose();

  const double dt = sample_period;
  const Eigen::VectorXd zero = Eigen::VectorXd::Zero(n);
  SegmentAngles link1, link2;
  if (kind == PendulumKind::kSingle) {
    if (states.cols() == 2) {
      link1 = MakeSegment(states.col(0), zero, states.col(1), zero, dt);
    } else {
      link1 = MakeSegment(states.col(0), states.col(1), states.col(2), states.col(3), dt);
    }
  } else {
    link1 = MakeSegment(states.col(0), zero, states.col(2), zero, dt);
    link2 = MakeSegment(states.col(0) + states.col(1), zero, states.col(2) + states.col(3), zero, dt);
  }

  const Eigen::Vector3d s(spec.anterior_offset, 0.0, spec.height_on_segment);
  const Eigen::Vector3d hip(0.0, 0.0, spec.link1_length);
  const Eigen::Vector3d up(0.0, 0.0, spec.gravity);
  control::NormalRng rng(spec.seed);
  const double acc_scale =
      spec.acceleration_unit == AccelerationUnit::kStandardGravity ? 1.0 / kStandardGravityMps2 : 1.0;
  const double rate_scale = spec.angular_rate_unit == AngularRateUnit::kDegreesPerSecond ? 180.0 / std::numbers::pi : 1.0;

  ImuSensorRecording out;
  out.placement = spec.placement;
  out.axes = spec.axes;
  out.acceleration_unit = spec.acceleration_unit;
  out.angular_rate_unit = spec.angular_rate_unit;
  out.acceleration.resize(n, 3);
  out.angular_rate.resize(n, 3);
  for (Eigen::Index t = 0; t < n; ++t) {
    const Kinematics k1 = At(link1, t);
    Eigen::Vector3d force, omega;
    if (spec.segment == 0) {
      force = PointAcceleration(k1, s) + k1.R.transpose() * up;
      omega = k1.omega;
    } else {
      const Kinematics k2 = At(link2, t);
      const Eigen::Vector3d hip_world = k1.R * PointAcceleration(k1, hip);
      force = k2.R.transpose() * hip_world + PointAcceleration(k2, s) + k2.R.transpose() * up;
      omega = k2.omega;
    }
    Eigen::Vector3d acc = segment_to_sensor * force + spec.acceleration_bias;
    Eigen::Vector3d gyro = segment_to_sensor * omega + spec.angular_rate_bias;
    for (int c = 0; c < 3; ++c) acc(c) += spec.acceleration_noise_sd * rng.Next();
    for (int c = 0; c < 3; ++c) gyro(c) += spec.angular_rate_noise_sd * rng.Next();
    out.acceleration.row(t) = acc_scale * acc.transpose();
    out.angular_rate.row(t) = rate_scale * gyro.transpose();
  }
  return out;
}

}  // namespace balance::imu
