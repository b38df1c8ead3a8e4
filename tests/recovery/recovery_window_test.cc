#include "core/recovery/recovery_window.h"

#include <cmath>

#include <gtest/gtest.h>

#include "core/common/check.h"
#include "synthetic_recovery.h"

namespace balance::recovery {
namespace {

using testing::kDegree;
using testing::MakeSyntheticRecovery;
using testing::SyntheticTrial;

std::string Message(const std::function<void()>& f) {
  try {
    f();
  } catch (const InvalidInput& e) {
    return e.what();
  }
  return "";
}

// t1 is where theta' = 0 at the peak; on the noise-free trace that is the
// sample of maximum |theta| (checked against a direct argmax), and the
// calibration removes a constant lean to within noise / sqrt(samples).
TEST(RecoveryWindowTest, DetectsPeakAndCalibratesLean) {
  SyntheticTrial trial;
  trial.posture_offset_rad = 1.5 * kDegree;
  const RecoveryRecording r = MakeSyntheticRecovery(trial);
  const RecoveryWindow w = DetectRecoveryWindow(r);
  Eigen::Index peak = 0;
  (r.theta_rad.array() - trial.posture_offset_rad).abs().maxCoeff(&peak);
  // Noise 0.02 deg can move the argmax by a sample or two near the flat peak.
  EXPECT_NEAR(w.t1_s, r.time_s(peak), 3.0 / 120.0);
  EXPECT_TRUE(w.t1_detected);
  EXPECT_TRUE(w.t2_detected);
  EXPECT_GT(w.t2_s, w.t1_s);
  EXPECT_DOUBLE_EQ(w.t3_s, r.time_s(r.time_s.size() - 1));
  EXPECT_GE(w.t3_s - w.t2_s, 1.0);
  // Calibration window of >= 120 samples: mean noise SD <= 0.02/sqrt(120) deg;
  // the decaying tail adds < 0.01 deg (band of 5% of 3.87 deg, shrinking).
  EXPECT_NEAR(w.posture_offset_rad, trial.posture_offset_rad, 0.03 * kDegree);
  EXPECT_NEAR(w.fit_end_s - w.t1_s, 10.0, 1e-9);
  EXPECT_NEAR(w.sample_period_s, 1.0 / 120.0, 1e-12);
}

TEST(RecoveryWindowTest, GivenInstantsAreUsed) {
  const RecoveryRecording r = MakeSyntheticRecovery(SyntheticTrial{});
  RecoveryWindowOptions o;
  o.max_excursion_time_s = 0.9;
  o.calibration_start_s = 10.0;
  o.calibration_end_s = 12.0;
  o.fit_duration_s = 5.0;
  const RecoveryWindow w = DetectRecoveryWindow(r, o);
  EXPECT_NEAR(w.t1_s, 0.9, 0.5 / 120.0);
  EXPECT_NEAR(w.t2_s, 10.0, 0.5 / 120.0);
  EXPECT_NEAR(w.t3_s, 12.0, 0.5 / 120.0);
  EXPECT_FALSE(w.t1_detected);
  EXPECT_FALSE(w.t2_detected);
  EXPECT_NEAR(r.time_s(w.fit_end_index), 5.9, 0.5 / 120.0);
}

// A given t1 (a push end or a release trigger) starts the window at the
// first sample at or after it, up to 1e-3 of a sample of time-stamp
// rounding, and the model starts at the given instant itself.
TEST(RecoveryWindowTest, GivenStartPicksTheFirstSampleAtOrAfterIt) {
  const RecoveryRecording r = MakeSyntheticRecovery(SyntheticTrial{});  // t = -1 + k / 120
  const double dt = 1.0 / 120.0;
  const double on_sample = r.time_s(156);  // 0.3 s
  struct Case {
    double given;
    Eigen::Index first;
    double model_start;
  };
  const Case cases[] = {
      {on_sample, 156, on_sample},                      // on a sample
      {on_sample + 1e-7, 156, on_sample},               // float32-clock rounding: same sample
      {on_sample - 1e-7, 156, on_sample - 1e-7},        // just before it
      {on_sample + 0.3 * dt, 157, on_sample + 0.3 * dt}, // between samples: the next one
      {on_sample - 0.3 * dt, 156, on_sample - 0.3 * dt},
  };
  for (const Case& c : cases) {
    RecoveryWindowOptions o;
    o.max_excursion_time_s = c.given;
    const RecoveryWindow w = DetectRecoveryWindow(r, o);
    EXPECT_EQ(w.fit_begin_index, c.first) << c.given;
    EXPECT_DOUBLE_EQ(w.t1_s, r.time_s(c.first)) << c.given;
    EXPECT_DOUBLE_EQ(w.model_start_s, c.model_start) << c.given;
    EXPECT_FALSE(w.t1_detected);
  }
}

TEST(RecoveryWindowTest, InvalidRecordingsNameTheField) {
  const RecoveryRecording good = MakeSyntheticRecovery(SyntheticTrial{});
  RecoveryRecording nan = good;
  nan.theta_rad(100) = NAN;
  EXPECT_NE(Message([&] { DetectRecoveryWindow(nan); }).find("recording.theta_rad"),
            std::string::npos);
  RecoveryRecording nonmonotone = good;
  std::swap(nonmonotone.time_s(10), nonmonotone.time_s(11));
  EXPECT_NE(Message([&] { DetectRecoveryWindow(nonmonotone); }).find("strictly increasing"),
            std::string::npos);
  RecoveryRecording jitter = good;
  jitter.time_s(50) += 0.3 / 120.0;
  EXPECT_NE(Message([&] { DetectRecoveryWindow(jitter); }).find("uniformly"),
            std::string::npos);
  RecoveryRecording ragged = good;
  ragged.theta_rad.conservativeResize(good.theta_rad.size() - 1);
  EXPECT_NE(Message([&] { DetectRecoveryWindow(ragged); }).find("recording.theta_rad"),
            std::string::npos);
  RecoveryRecording tiny;
  tiny.time_s = Eigen::VectorXd::LinSpaced(2, 0.0, 1.0);
  tiny.theta_rad = Eigen::VectorXd::Zero(2);
  EXPECT_NE(Message([&] { DetectRecoveryWindow(tiny); }).find("too few samples"),
            std::string::npos);
  RecoveryWindowOptions beyond;
  beyond.fit_duration_s = 30.0;
  EXPECT_NE(Message([&] { DetectRecoveryWindow(good, beyond); }).find("fit_duration_s"),
            std::string::npos);
  RecoveryWindowOptions outside;
  outside.max_excursion_time_s = 100.0;
  EXPECT_NE(Message([&] { DetectRecoveryWindow(good, outside); }).find("max_excursion_time_s"),
            std::string::npos);
  RecoveryWindowOptions short_calibration;
  short_calibration.calibration_start_s = 13.5;
  short_calibration.fit_duration_s = 5.0;
  EXPECT_NE(Message([&] { DetectRecoveryWindow(good, short_calibration); })
                .find("min_calibration_duration_s"),
            std::string::npos);
}

}  // namespace
}  // namespace balance::recovery
