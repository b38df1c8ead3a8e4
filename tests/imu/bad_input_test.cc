// Rejected inputs name the argument and the first bad row, never a sample
// value; saturation and a non-still window are warnings where documented.
#include <cmath>
#include <limits>
#include <string>

#include <gtest/gtest.h>

#include "core/common/check.h"
#include "core/imu/sway_measures.h"
#include "core/imu/sway_states.h"
#include "core/imu/synthetic_imu.h"

namespace balance::imu {
namespace {

ImuSensorRecording Sensor(SensorPlacement placement, int n = 500, std::uint64_t seed = 1) {
  SyntheticSensorSpec spec;
  spec.placement = placement;
  spec.acceleration_noise_sd = 0.02;
  spec.angular_rate_noise_sd = 0.005;
  spec.seed = seed;
  return SynthesizeImu(Eigen::MatrixXd::Zero(n, 2), 0.01, PendulumKind::kSingle, spec);
}

ImuRecording Recording(int sensors = 2) {
  ImuRecording rec;
  rec.sample_period = 0.01;
  ImuTrial trial;
  trial.sensors.push_back(Sensor(SensorPlacement::kShank, 500, 1));
  if (sensors == 2) trial.sensors.push_back(Sensor(SensorPlacement::kTrunk, 500, 2));
  if (sensors == 1) trial.sensors[0] = Sensor(SensorPlacement::kLowerBack);
  rec.trials.push_back(trial);
  return rec;
}

// The InvalidInput thrown by DeriveSwayStates (fails the test if none).
InvalidInput Thrown(const ImuRecording& rec, const ImuOptions& options = {}) {
  try {
    DeriveSwayStates(rec, options);
  } catch (const InvalidInput& e) {
    return e;
  }
  ADD_FAILURE() << "no InvalidInput";
  return InvalidInput("none");
}

TEST(ImuBadInput, UnspecifiedUnitsAreNeverGuessed) {
  ImuRecording rec = Recording();
  rec.trials[0].sensors[1].acceleration_unit = AccelerationUnit::kUnspecified;
  EXPECT_EQ(Thrown(rec).argument(), "trials[0].sensors[1].acceleration_unit");
  rec = Recording();
  rec.trials[0].sensors[0].angular_rate_unit = static_cast<AngularRateUnit>(17);
  EXPECT_EQ(Thrown(rec).argument(), "trials[0].sensors[0].angular_rate_unit");
  rec = Recording();
  rec.trials[0].sensors[0].axes.up = SensorAxis::kUnspecified;
  EXPECT_EQ(Thrown(rec).argument(), "trials[0].sensors[0].axes.up");
}

TEST(ImuBadInput, NonMonotonicAndGappyTimestampsNameTheRow) {
  ImuRecording rec = Recording();
  Eigen::VectorXd t = Eigen::VectorXd::LinSpaced(500, 0.0, 4.99);
  t(37) = t(36);  // not increasing at row 37
  rec.trials[0].sensors[1].timestamps = t;
  InvalidInput e = Thrown(rec);
  EXPECT_EQ(e.argument(), "trials[0].sensors[1].timestamps");
  EXPECT_NE(e.rule().find("row 37"), std::string::npos) << e.rule();

  t = Eigen::VectorXd::LinSpaced(500, 0.0, 4.99);
  t.tail(500 - 120).array() += 0.006;  // step of 1.6 periods into row 120
  rec.trials[0].sensors[1].timestamps = t;
  e = Thrown(rec);
  EXPECT_EQ(e.argument(), "trials[0].sensors[1].timestamps");
  EXPECT_NE(e.rule().find("row 120"), std::string::npos) << e.rule();
  EXPECT_NE(e.rule().find("gap"), std::string::npos) << e.rule();

  t = Eigen::VectorXd::LinSpaced(500, 0.0, 4.99);
  t.tail(500 - 120).array() += 0.004;  // 1.4 periods: accepted
  rec.trials[0].sensors[1].timestamps = t;
  EXPECT_NO_THROW(DeriveSwayStates(rec));
}

TEST(ImuBadInput, NanAndInfNameTheRowButNotTheValue) {
  ImuRecording rec = Recording();
  rec.trials[0].sensors[0].acceleration(222, 1) = std::numeric_limits<double>::quiet_NaN();
  InvalidInput e = Thrown(rec);
  EXPECT_EQ(e.argument(), "trials[0].sensors[0].acceleration");
  EXPECT_NE(e.rule().find("row 222"), std::string::npos);
  EXPECT_EQ(std::string(e.what()).find("nan"), std::string::npos);
  rec = Recording();
  rec.trials[0].sensors[1].angular_rate(9, 2) = std::numeric_limits<double>::infinity();
  e = Thrown(rec);
  EXPECT_EQ(e.argument(), "trials[0].sensors[1].angular_rate");
  EXPECT_NE(e.rule().find("row 9"), std::string::npos);
}

TEST(ImuBadInput, TooFewSamplesAndMismatchedShapes) {
  ImuRecording rec = Recording(1);
  rec.trials[0].sensors[0] = Sensor(SensorPlacement::kLowerBack, 1);
  EXPECT_EQ(Thrown(rec).argument(), "trials[0].sensors[0].acceleration");
  rec = Recording();
  rec.trials[0].sensors[1] = Sensor(SensorPlacement::kTrunk, 400);
  EXPECT_EQ(Thrown(rec).argument(), "trials[0].sensors[1].acceleration");  // not synchronous
  rec = Recording();
  rec.trials[0].sensors[0].angular_rate.conservativeResize(500, 2);
  EXPECT_EQ(Thrown(rec).argument(), "trials[0].sensors[0].angular_rate");
  rec = Recording();
  rec.sample_period = 0.0;
  EXPECT_EQ(Thrown(rec).argument(), "sample_period");
  rec.trials.clear();
  rec.sample_period = 0.01;
  EXPECT_EQ(Thrown(rec).argument(), "trials");
}

TEST(ImuBadInput, SensorLayouts) {
  ImuRecording rec = Recording();
  rec.trials[0].sensors[1].placement = SensorPlacement::kThigh;  // two lower-body sensors
  EXPECT_EQ(Thrown(rec).argument(), "trials[0].sensors");
  rec = Recording();
  rec.trials[0].sensors.pop_back();  // a shank alone: no upper-body sensor
  EXPECT_EQ(Thrown(rec).argument(), "trials[0].sensors");
  rec = Recording();
  rec.trials[0].sensors[0].placement = SensorPlacement::kUnspecified;
  EXPECT_EQ(Thrown(rec).argument(), "trials[0].sensors[0].placement");
  rec = Recording();
  rec.trials.push_back(Recording(1).trials[0]);  // trial 1 has another layout
  EXPECT_EQ(Thrown(rec).argument(), "trials[1].sensors");
}

TEST(ImuBadInput, StillWindowThatIsNotStill) {
  // Large sway (0.1 rad at 1 Hz: rates ~0.6 rad/s) in the whole trial.
  Eigen::MatrixXd x = Eigen::MatrixXd::Zero(500, 2);
  for (int k = 0; k < 500; ++k) {
    x(k, 0) = 0.1 * std::sin(2 * M_PI * k * 0.01);
    x(k, 1) = 0.1 * 2 * M_PI * std::cos(2 * M_PI * k * 0.01);
  }
  SyntheticSensorSpec spec;
  ImuRecording rec;
  rec.trials.push_back(ImuTrial{{SynthesizeImu(x, 0.01, PendulumKind::kSingle, spec)}});
  InvalidInput e = Thrown(rec);
  EXPECT_EQ(e.argument(), "trials[0].sensors[0]");
  EXPECT_NE(e.rule().find("max_angular_rate_rms"), std::string::npos) << e.rule();
  ImuOptions lenient;
  lenient.still.fail_if_not_still = false;
  const SwayStatesResult r = DeriveSwayStates(rec, lenient);
  ASSERT_EQ(r.warnings.size(), 1u);
  EXPECT_EQ(r.warnings[0].code, ImuWarningCode::kStillWindowNotStill);
  // Given window beyond the trial.
  ImuOptions given;
  given.still.mode = StillWindowMode::kGiven;
  given.still.start_s = 4.0;
  given.still.duration_s = 2.0;
  EXPECT_EQ(Thrown(Recording(), given).argument(), "options.still");
}

TEST(ImuBadInput, SaturatedSamplesWarnOrFail) {
  ImuRecording rec = Recording();
  // A knock clipped at +-16 g on rows 100-102 and the gyro at 2000 deg/s on row 300.
  for (int r = 100; r <= 102; ++r) rec.trials[0].sensors[1].acceleration(r, 0) = 16.0 * 9.80665;
  rec.trials[0].sensors[1].angular_rate(300, 2) = -2000.0 * M_PI / 180.0;
  ImuOptions options;
  options.still.fail_if_not_still = false;  // the knock also disturbs the window
  const SwayStatesResult r = DeriveSwayStates(rec, options);
  int saturation = 0;
  for (const ImuWarning& w : r.warnings) {
    if (w.code != ImuWarningCode::kSaturation) continue;
    ++saturation;
    EXPECT_EQ(w.sensor, 1);
  }
  EXPECT_EQ(saturation, 2);  // one per stream
  EXPECT_EQ(r.trials[0].calibration[1].saturated_samples, 4);
  EXPECT_EQ(r.trials[0].calibration[0].saturated_samples, 0);
  options.saturation.fail_on_saturation = true;
  const InvalidInput e = Thrown(rec, options);
  EXPECT_EQ(e.argument(), "trials[0].sensors[1].acceleration");
  EXPECT_NE(e.rule().find("first at row 100"), std::string::npos) << e.rule();
}

TEST(ImuBadInput, InvalidOptions) {
  ImuOptions o;
  o.fusion.time_constant_s = 0.0;
  EXPECT_EQ(Thrown(Recording(), o).argument(), "options");
  std::string error;
  EXPECT_FALSE(o.IsValid(&error));
  EXPECT_NE(error.find("time_constant_s"), std::string::npos);
  o = ImuOptions{};
  o.still.max_angular_rate_rms = -1.0;
  EXPECT_FALSE(o.IsValid(&error));
  o = ImuOptions{};
  o.saturation.relative_tolerance = 1.0;
  EXPECT_FALSE(o.IsValid(&error));
  EXPECT_TRUE(ImuOptions{}.IsValid(&error));
}

TEST(ImuBadInput, MagnetometerIsAcceptedAndIgnored) {
  ImuRecording rec = Recording();
  const SwayStatesResult plain = DeriveSwayStates(rec);
  rec.trials[0].sensors[1].magnetic_field = Eigen::MatrixXd::Constant(500, 3, 0.4);
  const SwayStatesResult with = DeriveSwayStates(rec);
  EXPECT_EQ(plain.trials[0].states, with.trials[0].states);
  ASSERT_EQ(with.warnings.size(), 1u);
  EXPECT_EQ(with.warnings[0].code, ImuWarningCode::kMagnetometerIgnored);
  rec.trials[0].sensors[1].magnetic_field = Eigen::MatrixXd::Constant(10, 3, 0.4);
  EXPECT_EQ(Thrown(rec).argument(), "trials[0].sensors[1].magnetic_field");
}

TEST(SwayMeasuresBadInput, ShapesValuesAndOptions) {
  auto argument = [](const Eigen::MatrixXd& x, double dt, const SwayMeasureOptions& o) {
    try {
      ComputeSwayMeasures(x, dt, o);
    } catch (const InvalidInput& e) {
      return e.argument();
    }
    return std::string("none");
  };
  const SwayMeasureOptions o;
  EXPECT_EQ(argument(Eigen::MatrixXd::Zero(100, 3), 0.01, o), "samples");
  EXPECT_EQ(argument(Eigen::MatrixXd::Zero(3, 2), 0.01, o), "samples");
  Eigen::MatrixXd x = Eigen::MatrixXd::Random(100, 2);
  x(50, 0) = std::numeric_limits<double>::quiet_NaN();
  EXPECT_EQ(argument(x, 0.01, o), "samples");
  EXPECT_EQ(argument(Eigen::MatrixXd::Random(100, 2), -1.0, o), "sample_period");
  SwayMeasureOptions bad;
  bad.band_high_hz = 0.1;
  EXPECT_EQ(argument(Eigen::MatrixXd::Random(100, 2), 0.01, bad), "options");
  bad = SwayMeasureOptions{};
  bad.psd_segment_samples = 256;
  EXPECT_EQ(argument(Eigen::MatrixXd::Random(100, 2), 0.01, bad), "options.psd_segment_samples");
}

}  // namespace
}  // namespace balance::imu
