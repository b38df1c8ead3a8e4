// DeriveSwayStates shares the trials between ImuOptions::threads threads:
// the result must be the serial one to the last bit (every trial writes its
// own slot), warnings in trial order, and with several bad trials the error
// of the first, as the serial loop reports it.
#include <limits>
#include <stdexcept>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "core/common/check.h"
#include "core/common/parallel_for.h"
#include "core/control/dip_simulator.h"
#include "core/control/lee_paper_case.h"
#include "core/imu/sway_states.h"
#include "core/imu/synthetic_imu.h"

namespace balance::imu {
namespace {

// Case 1 of Lee et al. 2021, 5 trials x 2000 samples, seen by a shank and a
// trunk IMU with noise, bias, a 15 deg mount and lever arms, so every stage
// (saturation scan, still window, residual bias, lever-arm compensation,
// zero-phase fusion) runs.
ImuRecording TwoSensorRecording() {
  const control::LeePaperCase paper = control::MakeLeePaperCase(1, 0.01);
  control::DipSimulationOptions o;
  o.num_samples = 2000;
  o.measurement_noise_sd = 0.0;
  o.initial_condition = control::InitialCondition::kStationary;
  const std::vector<Eigen::MatrixXd> truth = control::SimulateDip(paper.parameters, paper.lqr.K, o);
  ImuRecording rec;
  rec.sample_period = o.dt;
  rec.hip_height_m = paper.parameters.l1;
  for (size_t i = 0; i < truth.size(); ++i) {
    ImuTrial trial;
    for (int segment = 0; segment < 2; ++segment) {
      SyntheticSensorSpec s;
      s.placement = segment == 0 ? SensorPlacement::kShank : SensorPlacement::kTrunk;
      s.segment = segment;
      s.height_on_segment = 0.3;
      s.mounting_pitch_rad = 15.0 * 3.14159265358979323846 / 180.0;
      s.acceleration_noise_sd = 0.02;
      s.angular_rate_noise_sd = 0.005;
      s.angular_rate_bias = Eigen::Vector3d::Constant(0.01);
      s.seed = 10 * i + segment + 1;
      trial.sensors.push_back(SynthesizeImu(truth[i], o.dt, PendulumKind::kDouble, s));
      trial.sensors.back().height_above_joint_m = 0.3;
    }
    rec.trials.push_back(std::move(trial));
  }
  return rec;
}

ImuOptions WithThreads(int threads) {
  ImuOptions o;
  o.still.fail_if_not_still = false;  // the simulated body sways: warnings
  o.threads = threads;
  return o;
}

TEST(ImuParallelTrials, EveryThreadCountGivesTheSerialResultBitForBit) {
  const ImuRecording rec = TwoSensorRecording();
  const SwayStatesResult serial = DeriveSwayStates(rec, WithThreads(1));
  ASSERT_EQ(serial.trials.size(), 5u);
  ASSERT_FALSE(serial.warnings.empty());  // not-still windows, one per sensor
  for (int threads : {2, 3, 8}) {
    SCOPED_TRACE(threads);
    const SwayStatesResult r = DeriveSwayStates(rec, WithThreads(threads));
    ASSERT_EQ(r.trials.size(), serial.trials.size());
    for (size_t i = 0; i < r.trials.size(); ++i) {
      EXPECT_EQ(r.trials[i].states, serial.trials[i].states) << "trial " << i;
      EXPECT_EQ(r.trials[i].timestamps, serial.trials[i].timestamps);
      ASSERT_EQ(r.trials[i].segment_tilt.size(), 2u);
      ASSERT_EQ(r.trials[i].calibration.size(), 2u);
      for (size_t j = 0; j < 2; ++j) {
        EXPECT_EQ(r.trials[i].segment_tilt[j], serial.trials[i].segment_tilt[j]);
        EXPECT_EQ(r.trials[i].calibration[j].sensor_to_segment,
                  serial.trials[i].calibration[j].sensor_to_segment);
        EXPECT_EQ(r.trials[i].calibration[j].gyro_bias, serial.trials[i].calibration[j].gyro_bias);
      }
    }
    ASSERT_EQ(r.warnings.size(), serial.warnings.size());
    for (size_t k = 0; k < r.warnings.size(); ++k) {
      EXPECT_EQ(r.warnings[k].trial, serial.warnings[k].trial);
      EXPECT_EQ(r.warnings[k].sensor, serial.warnings[k].sensor);
      EXPECT_EQ(r.warnings[k].message, serial.warnings[k].message);
    }
    EXPECT_EQ(r.summary.BriefReport(), serial.summary.BriefReport());
  }
}

TEST(ImuParallelTrials, TheFirstBadTrialIsTheOneReported) {
  ImuRecording rec = TwoSensorRecording();
  rec.trials[3].sensors[0].acceleration_unit = AccelerationUnit::kUnspecified;
  rec.trials[1].sensors[1].angular_rate(7, 2) = std::numeric_limits<double>::quiet_NaN();
  for (int threads : {1, 2, 5}) {
    SCOPED_TRACE(threads);
    try {
      DeriveSwayStates(rec, WithThreads(threads));
      ADD_FAILURE() << "no InvalidInput";
    } catch (const InvalidInput& e) {
      EXPECT_EQ(e.argument(), "trials[1].sensors[1].angular_rate");
      EXPECT_NE(e.rule().find("row 7"), std::string::npos) << e.rule();
    }
  }
}

TEST(ImuParallelTrials, ThreadsOutsideOneToSixtyFourAreRejected) {
  for (int threads : {0, -1, 65}) {
    std::string error;
    EXPECT_FALSE(WithThreads(threads).IsValid(&error)) << threads;
    EXPECT_NE(error.find("threads"), std::string::npos) << error;
  }
}

TEST(ParallelFor, RunsEveryIndexOnceAndRethrowsTheLowestFailure) {
  std::vector<int> hits(100, 0);
  ParallelFor(100, 4, [&](int i) { hits[static_cast<size_t>(i)] += 1; });
  for (int h : hits) EXPECT_EQ(h, 1);
  for (int threads : {1, 2, 4}) {
    try {
      ParallelFor(50, threads, [](int i) {
        if (i == 17 || i == 31) throw std::runtime_error(std::to_string(i));
      });
      ADD_FAILURE() << "nothing thrown";
    } catch (const std::runtime_error& e) {
      EXPECT_STREQ(e.what(), "17") << threads;
    }
  }
}

}  // namespace
}  // namespace balance::imu
