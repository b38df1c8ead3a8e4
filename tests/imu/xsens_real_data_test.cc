// Real lower-back (L5) Xsens MTw recordings of Voisard et al. (IPOL 2023):
// the standing seconds before a walk. AGPL-3.0: read in place from the
// shared data folder, never copied; skipped when absent. The standing
// segment is samples 0 .. TrialBoundaries[0] of the trial's JSON, minus the
// last second (anticipatory adjustments before gait initiation).
#include <cmath>
#include <filesystem>
#include <fstream>
#include <regex>
#include <sstream>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "core/imu/sway_measures.h"
#include "core/imu/sway_states.h"
#include "core/common/angles.h"

namespace balance::imu {
namespace {


std::filesystem::path Dir() {
  return std::filesystem::path(BALANCE_ID_SHARED_DATA) / "imu_xsens_l5_standing";
}

// First entry of "TrialBoundaries": [a, b] in the JSON; -1 if not found.
int GaitStart(const std::filesystem::path& json) {
  std::ifstream in(json);
  std::stringstream text;
  text << in.rdbuf();
  std::smatch match;
  const std::string s = text.str();
  if (!std::regex_search(s, match, std::regex(R"("TrialBoundaries"\s*:\s*\[\s*(\d+))"))) return -1;
  return std::stoi(match[1]);
}

// Rows 0 .. rows-1 of PacketCounter, Acc (m/s^2), Gyr (rad/s), Mag.
ImuSensorRecording ReadLowerBack(const std::filesystem::path& file, int rows) {
  std::ifstream in(file);
  std::string line;
  std::getline(in, line);  // "Acquisition frequency: 100 Hz"
  std::getline(in, line);  // header
  ImuSensorRecording s;
  s.placement = SensorPlacement::kLowerBack;
  s.axes = {SensorAxis::kPlusX, SensorAxis::kMinusZ};  // X up, Z out of the back
  s.acceleration_unit = AccelerationUnit::kMetersPerSecondSquared;
  s.angular_rate_unit = AngularRateUnit::kRadiansPerSecond;
  s.acceleration.resize(rows, 3);
  s.angular_rate.resize(rows, 3);
  s.magnetic_field.resize(rows, 3);
  s.timestamps.resize(rows);
  int r = 0;
  while (r < rows && std::getline(in, line)) {
    std::istringstream row(line);
    double v[10];
    int k = 0;
    while (k < 10 && row >> v[k]) ++k;
    if (k < 10) continue;
    s.timestamps(r) = 0.01 * v[0];  // PacketCounter at 100 Hz
    s.acceleration.row(r) << v[1], v[2], v[3];
    s.angular_rate.row(r) << v[4], v[5], v[6];
    s.magnetic_field.row(r) << v[7], v[8], v[9];
    ++r;
  }
  s.acceleration.conservativeResize(r, 3);
  s.angular_rate.conservativeResize(r, 3);
  s.magnetic_field.conservativeResize(r, 3);
  s.timestamps.conservativeResize(r);
  return s;
}

double Sd(const Eigen::VectorXd& x) { return std::sqrt((x.array() - x.mean()).square().mean()); }

TEST(XsensStanding, StandingSegmentsGiveSmallSway) {
  const char* trials[] = {"8-5", "12-1", "12-2", "5-3"};
  if (!std::filesystem::exists(Dir() / "8-5_lb.txt")) GTEST_SKIP() << "no Xsens data in " << Dir();
  for (const char* trial : trials) {
    const int gait = GaitStart(Dir() / (std::string(trial) + ".json"));
    ASSERT_GT(gait, 300) << trial;
    ImuRecording rec;
    rec.sample_period = 0.01;
    rec.trials.push_back(ImuTrial{{ReadLowerBack(Dir() / (std::string(trial) + "_lb.txt"), gait - 100)}});
    ASSERT_EQ(rec.trials[0].sensors[0].acceleration.rows(), gait - 100) << trial;
    SwayStatesResult r;
    ASSERT_NO_THROW(r = DeriveSwayStates(rec)) << trial;  // whole standing segment is still
    const SensorCalibration& cal = r.trials[0].calibration[0];
    const Eigen::MatrixXd& x = r.trials[0].states;
    // Quiet standing: whole-body sway SD is a few tenths of a degree; the
    // brief's acceptance is "well under 1 deg" -> 0.5 deg.
    EXPECT_LT(Sd(x.col(0)), 0.5 * kDegree) << trial;
    EXPECT_LT(Sd(x.col(1)), 0.5 * kDegree) << trial;
    // The removed tilt is the angle between sensor X (nominal up) and the
    // mean specific force: acos(mean a_X / |mean a|). (The data set's README
    // quotes 10-22 deg; trial 8-5 is in fact ~6.6 deg: mean Acc_Z ~0.9 m/s^2.)
    const Eigen::Vector3d mean_acc = rec.trials[0].sensors[0].acceleration.colwise().mean();
    EXPECT_NEAR(cal.mounting_tilt_rad, std::acos(mean_acc(0) / mean_acc.norm()), 1e-9) << trial;
    EXPECT_GT(cal.mounting_tilt_rad, 5.0 * kDegree) << trial;
    EXPECT_LT(cal.mounting_tilt_rad, 24.0 * kDegree) << trial;
    // Only the magnetometer warning: no saturation, the window is still.
    ASSERT_EQ(r.warnings.size(), 1u) << trial;
    EXPECT_EQ(r.warnings[0].code, ImuWarningCode::kMagnetometerIgnored);
    // Sway measures of the tilt in degrees run on the same output.
    const SwayMeasures m = ComputeSwayMeasures(x.leftCols(2) / kDegree, 0.01);
    EXPECT_NEAR(m.ap.rms_distance, Sd(x.col(0)) / kDegree, 1e-9);
    std::printf("%s: %d samples, tilt %.1f deg, bias |%.4f| rad/s, sway SD AP %.3f ML %.3f deg, "
                "still |a| SD %.3f m/s^2, gyro RMS %.3f rad/s, ellipse %.3f deg^2\n",
                trial, static_cast<int>(x.rows()), cal.mounting_tilt_rad / kDegree, cal.gyro_bias.norm(),
                Sd(x.col(0)) / kDegree, Sd(x.col(1)) / kDegree, cal.still_acceleration_magnitude_sd,
                cal.still_angular_rate_rms, m.confidence_ellipse_area);
  }
}

}  // namespace
}  // namespace balance::imu
