// Synthetic end to end: the LQR-stabilised DIP of Lee, Zhang & Hogan 2021
// (case 1, sigma_e = sigma_eta = 0.01, 5 trials x 9000 samples at 0.01 s)
// is simulated by core/control, two IMUs (shank, trunk) are synthesised with
// noise, gyro bias and a 15 deg mounting tilt, DeriveSwayStates turns them
// back into [q1, q2, q1dot, q2dot], and both the states and the CR(10)
// controller gain (eq. 13) are compared with the truth.
#include <algorithm>
#include <cmath>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "core/control/controller_gain.h"
#include "core/control/dip_simulator.h"
#include "core/control/lee_paper_case.h"
#include "core/control/normal_rng.h"
#include "core/identification/estimators.h"
#include "core/imu/sway_states.h"
#include "core/imu/synthetic_imu.h"
#include "core/common/angles.h"

namespace balance::imu {
namespace {


struct Scenario {
  control::LeePaperCase paper = control::MakeLeePaperCase(1, 0.01);
  std::vector<Eigen::MatrixXd> truth;  // noise-free states x[t]
  SwayStatesResult derived;
  ImuRecording recording;
  SyntheticSensorSpec shank, trunk;
};

SyntheticSensorSpec Spec(SensorPlacement placement, int segment, double height, std::uint64_t seed) {
  SyntheticSensorSpec s;
  s.placement = placement;
  s.segment = segment;
  s.height_on_segment = height;
  s.anterior_offset = segment == 0 ? 0.05 : -0.12;  // front of the shin, on the back
  s.mounting_pitch_rad = 15.0 * kDegree;
  s.acceleration_noise_sd = 0.02;
  s.angular_rate_noise_sd = 0.005;
  s.angular_rate_bias = Eigen::Vector3d::Constant(0.01);
  s.seed = seed;
  return s;
}

const Scenario& GetScenario() {
  static const Scenario scenario = [] {
    Scenario s;
    control::DipSimulationOptions o;  // dt 0.01, 9000 samples, 5 trials
    o.sensory_noise_sd = 0.01;
    o.motor_noise_sd = 0.01;
    o.measurement_noise_sd = 0.0;  // the truth itself
    o.initial_condition = control::InitialCondition::kStationary;
    o.seed = 7;
    s.truth = control::SimulateDip(s.paper.parameters, s.paper.lqr.K, o);
    ImuRecording rec;
    rec.sample_period = o.dt;
    rec.hip_height_m = s.paper.parameters.l1;
    for (std::size_t i = 0; i < s.truth.size(); ++i) {
      s.shank = Spec(SensorPlacement::kShank, 0, 0.30, 100 + i);
      s.trunk = Spec(SensorPlacement::kTrunk, 1, 0.30, 200 + i);
      ImuTrial trial;
      trial.sensors.push_back(SynthesizeImu(s.truth[i], o.dt, PendulumKind::kDouble, s.shank));
      trial.sensors.push_back(SynthesizeImu(s.truth[i], o.dt, PendulumKind::kDouble, s.trunk));
      trial.sensors[0].height_above_joint_m = s.shank.height_on_segment;
      trial.sensors[1].height_above_joint_m = s.trunk.height_on_segment;
      rec.trials.push_back(std::move(trial));
    }
    ImuOptions options;  // whole-trial still window
    options.still.fail_if_not_still = false;  // see StillWindowFlagsTheSimulatedBody
    s.derived = DeriveSwayStates(rec, options);
    s.recording = std::move(rec);
    return s;
  }();
  return scenario;
}

// Columns with their trial means removed: the mounting tilt and the mean
// posture are indistinguishable to gravity, so the derived angles are
// relative to the trial's mean posture (the whole-trial still window).
Eigen::MatrixXd Centered(const Eigen::MatrixXd& x) { return x.rowwise() - x.colwise().mean(); }

double Rms(const Eigen::VectorXd& e) { return std::sqrt(e.squaredNorm() / e.size()); }

double GainError(const control::LeePaperCase& paper, const identification::TrialSet& set) {
  identification::EstimatorOptions eo;  // CR(10), means removed
  eo.compute_standard_errors = false;
  const identification::Estimate est = identification::EstimateCr(set, eo);
  const control::ContinuousGainEstimate gain =
      control::EstimateContinuousGainFromDiscrete(paper.continuous, est.A, set.sample_period);
  return control::RelativeSpectralError(paper.lqr.K, gain.K);  // e_K, eq. (20)
}

TEST(DipEndToEnd, RecoversJointAnglesWithinTwoTenthsOfADegree) {
  const Scenario& s = GetScenario();
  ASSERT_EQ(s.derived.model, SwayModel::kDoubleInvertedPendulum);
  ASSERT_EQ(s.derived.trials.size(), s.truth.size());
  for (std::size_t i = 0; i < s.truth.size(); ++i) {
    const Eigen::MatrixXd err = Centered(s.derived.trials[i].states) - Centered(s.truth[i]);
    // The brief's acceptance: 0.2 deg RMS per joint angle (Lee et al. 2021
    // note IMU errors of 0.2-0.3 deg against ~0.1 deg of quiet sway).
    EXPECT_LT(Rms(err.col(0)), 0.2 * kDegree) << "trial " << i << " q1";
    EXPECT_LT(Rms(err.col(1)), 0.2 * kDegree) << "trial " << i << " q2";
    std::printf("trial %zu: q1 err %.4f deg (sway SD %.4f), q2 err %.4f deg (SD %.4f), "
                "rate err %.5f %.5f rad/s\n",
                i, Rms(err.col(0)) / kDegree, Rms(Centered(s.truth[i]).col(0)) / kDegree,
                Rms(err.col(1)) / kDegree, Rms(Centered(s.truth[i]).col(1)) / kDegree, Rms(err.col(2)),
                Rms(err.col(3)));
  }
}

TEST(DipEndToEnd, CalibrationFindsMountingTiltAndGyroBias) {
  const Scenario& s = GetScenario();
  for (std::size_t i = 0; i < s.truth.size(); ++i) {
    const SwayTrialStates& trial = s.derived.trials[i];
    ASSERT_EQ(trial.calibration.size(), 2u);
    // A segment at mean tilt phi under a 15 deg pitch mount shows gravity
    // Ry(-(15 deg + phi)) z in nominal coordinates (docs/imu.md), so the
    // removed tilt is 15 deg + the trial's mean absolute segment angle
    // (q1, q1 + q2). The tangential accelerations average out over 90 s
    // ((w_end - w_0) h / T ~ 1e-4 m/s^2, 0.01 deg), but the centripetal
    // one of a sensor a distance d in front of / behind the segment axis,
    // -w^2 d along the anterior axis, does not: it turns the mean gravity
    // direction by up to mean(w^2) |d| / g (0.04 deg for the trunk sensor).
    const double phi1 = s.truth[i].col(0).mean();
    const double phi2 = phi1 + s.truth[i].col(1).mean();
    const double w1 = s.truth[i].col(2).squaredNorm() / s.truth[i].rows();
    const double w2 = (s.truth[i].col(2) + s.truth[i].col(3)).squaredNorm() / s.truth[i].rows();
    const double g = 9.81;
    EXPECT_NEAR(trial.calibration[0].mounting_tilt_rad, 15.0 * kDegree + phi1,
                0.01 * kDegree + w1 * std::abs(s.shank.anterior_offset) / g);
    EXPECT_NEAR(trial.calibration[1].mounting_tilt_rad, 15.0 * kDegree + phi2,
                0.01 * kDegree + w2 * std::abs(s.trunk.anterior_offset) / g);
    for (const SensorCalibration& cal : trial.calibration) {
      // Bias 0.01 rad/s per axis. Errors: gyro noise 0.005 / sqrt(9000) =
      // 5e-5 rad/s per axis, and the drift-corrected (slope) part for the
      // two horizontal axes; 3e-4 rad/s is 6 noise SDs and below the
      // 5e-4 rad/s that a plain window mean would be off by (the trunk
      // turns by ~0.04 rad over 90 s).
      for (int c = 0; c < 3; ++c) EXPECT_NEAR(cal.gyro_bias(c), 0.01, 3e-4) << "axis " << c;
    }
  }
}

TEST(DipEndToEnd, StillWindowFlagsTheSimulatedBody) {
  // The simulated DIP is driven by white torque noise (sigma_e on every
  // state, through K), so its sensors' |a| fluctuate far more than in human
  // quiet standing (trunk SD ~1.5 m/s^2 against the 0.2 m/s^2 threshold).
  // Each sensor must be flagged exactly when the SD of |a| computed here
  // (1/N, whole trial) or the gyro RMS about its mean exceeds the threshold.
  const Scenario& s = GetScenario();
  const StillWindowOptions thresholds;
  std::size_t expected = 0;
  for (std::size_t i = 0; i < s.recording.trials.size(); ++i) {
    for (int j = 0; j < 2; ++j) {
      const ImuSensorRecording& r = s.recording.trials[i].sensors[j];
      const Eigen::VectorXd mag = r.acceleration.rowwise().norm();
      const double sd = std::sqrt((mag.array() - mag.mean()).square().mean());
      const Eigen::MatrixXd w = r.angular_rate.rowwise() - r.angular_rate.colwise().mean();
      const double rms = std::sqrt(w.squaredNorm() / w.rows());
      const SensorCalibration& cal = s.derived.trials[i].calibration[j];
      EXPECT_NEAR(cal.still_acceleration_magnitude_sd, sd, 1e-9 * sd);
      EXPECT_NEAR(cal.still_angular_rate_rms, rms, 1e-9 * rms);
      const bool flagged = sd > thresholds.max_acceleration_magnitude_sd ||
                           rms > thresholds.max_angular_rate_rms;
      bool warned = false;
      for (const ImuWarning& warning : s.derived.warnings) {
        warned |= warning.code == ImuWarningCode::kStillWindowNotStill &&
                  warning.trial == static_cast<int>(i) && warning.sensor == j;
      }
      EXPECT_EQ(warned, flagged) << "trial " << i << " sensor " << j;
      expected += flagged ? 1 : 0;
    }
  }
  EXPECT_EQ(s.derived.warnings.size(), expected);
  EXPECT_GT(expected, 0u);
}

TEST(DipEndToEnd, SummaryCountsWhatTheTrialsHold) {
  const Scenario& s = GetScenario();
  const SwayStatesSummary& m = s.derived.summary;
  EXPECT_EQ(m.model, SwayModel::kDoubleInvertedPendulum);
  EXPECT_EQ(m.num_trials, 5);
  EXPECT_EQ(m.num_sensors, 2);
  EXPECT_EQ(m.total_samples, 5L * 9000L);
  EXPECT_EQ(m.num_warnings, static_cast<int>(s.derived.warnings.size()));
  double tilt = 0.0, bias = 0.0;
  for (const SwayTrialStates& t : s.derived.trials) {
    EXPECT_EQ(t.states.rows(), 9000);
    EXPECT_NEAR(t.timestamps(8999), 89.99, 1e-9);  // k * sample_period
    for (const SensorCalibration& c : t.calibration) {
      tilt = std::max(tilt, c.mounting_tilt_rad);
      bias = std::max(bias, c.gyro_bias.norm());
    }
  }
  EXPECT_EQ(m.max_mounting_tilt_rad, tilt);
  EXPECT_EQ(m.max_gyro_bias_norm, bias);
  EXPECT_EQ(s.derived.state_names, (std::vector<std::string>{"q1", "q2", "q1_rate", "q2_rate"}));
  EXPECT_NE(m.BriefReport().find("DOUBLE_INVERTED_PENDULUM: 5 trial(s)"), std::string::npos);
}

TEST(DipEndToEnd, Cr10GainErrorOnDerivedStatesComparableToDirectNoise) {
  const Scenario& s = GetScenario();
  identification::TrialSet derived, direct;
  derived.sample_period = direct.sample_period = 0.01;
  // The baseline adds white noise of the same per-channel RMS as the IMU
  // pipeline's error, directly to the true states.
  Eigen::Vector4d sq = Eigen::Vector4d::Zero();
  long count = 0;
  for (std::size_t i = 0; i < s.truth.size(); ++i) {
    const Eigen::MatrixXd err = Centered(s.derived.trials[i].states) - Centered(s.truth[i]);
    sq += err.colwise().squaredNorm().transpose();
    count += err.rows();
    derived.trials.push_back(s.derived.trials[i].states);
  }
  const Eigen::Vector4d sd = (sq / static_cast<double>(count)).cwiseSqrt();
  control::NormalRng rng(99);
  for (const Eigen::MatrixXd& x : s.truth) {
    Eigen::MatrixXd z = x;
    for (Eigen::Index t = 0; t < z.rows(); ++t) {
      for (int c = 0; c < 4; ++c) z(t, c) += sd(c) * rng.Next();
    }
    direct.trials.push_back(z);
  }
  const double e_derived = GainError(s.paper, derived);
  const double e_direct = GainError(s.paper, direct);
  std::printf("e_K CR(10): derived states %.4f, true states + white noise %.4f (noise SD %g %g %g %g)\n",
              e_derived, e_direct, sd(0), sd(1), sd(2), sd(3));
  EXPECT_LT(e_derived, 1.5 * e_direct);
}

}  // namespace
}  // namespace balance::imu
