// balance-id assess and balance-id imu on the real data beside the
// repository (BDS force-plate COP, Santos & Duarte 2016; Xsens lower-back
// IMU, Voisard et al. 2023, read in place) against the real server on
// loopback, with sway numbers and the mounting tilt recomputed here from
// the files by a second parser.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <numeric>

#include <nlohmann/json.hpp>

#include "tests/clients/process_util.h"
#include "tests/clients/shared_server_test.h"
#include "tests/clients/reader_test_util.h"

namespace balance::clients {
namespace {

using testing::ColumnByIstream;
using testing::RunResult;
using testing::RunToEnd;
using testing::ServerProcess;
using testing::SharedServerTest;
using testing::TempDir;

const std::string kBin = BALANCE_ID_BIN;
const std::string kData = BID_SHARED_DATA;
const std::string kBds = kData + "/bds_santos2016/BDS00073.txt";
const std::string kXsens = kData + "/imu_xsens_l5_standing/8-5_lb.txt";
const std::string kXsensMeta = kData + "/imu_xsens_l5_standing/8-5.json";
constexpr double kPi = 3.14159265358979323846;

RunResult Cli(const TempDir& dir, std::vector<std::string> args) {
  args.insert(args.begin(), kBin);
  return RunToEnd(args, dir.Path(""));
}

// The standing segment of the Xsens trial: samples 0 .. TrialBoundaries[0]
// minus the last second (100 samples at 100 Hz) of anticipatory
// adjustments before gait initiation (the data set's README).
size_t XsensStandingEnd() {
  std::ifstream in(kXsensMeta);
  const nlohmann::json meta = nlohmann::json::parse(in);
  return meta.at("TrialBoundaries").at(0).get<size_t>() - 100;
}

class AssessTest : public SharedServerTest {};

TEST_F(AssessTest, BdsCopSwayMatchesAnIndependentComputation) {
  if (!std::filesystem::exists(kBds)) GTEST_SKIP() << "BDS data absent: " << kBds;
  TempDir work;
  const RunResult r = Cli(work, {"--grpc", server_->grpc(), "--json", "assess", kBds});
  ASSERT_EQ(r.code, 0) << r.err;
  const nlohmann::json j = nlohmann::json::parse(r.out);
  EXPECT_EQ(j.at("model"), "cop");
  ASSERT_EQ(j.at("sway").size(), 1u);
  const nlohmann::json& s = j.at("sway")[0];
  EXPECT_EQ(s.at("unit"), "cm");

  // Second parse of the file: COPx (AP) is column 7, COPy (ML) column 8, in cm.
  std::vector<double> ap = ColumnByIstream(kBds, 1, 7, '\t'), ml = ColumnByIstream(kBds, 1, 8, '\t');
  ASSERT_EQ(ap.size(), 6000u);
  const double n = static_cast<double>(ap.size());
  const double ap_mean = std::accumulate(ap.begin(), ap.end(), 0.0) / n;
  const double ml_mean = std::accumulate(ml.begin(), ml.end(), 0.0) / n;
  double ap_ss = 0, path = 0;
  for (size_t i = 0; i < ap.size(); ++i) {
    ap_ss += (ap[i] - ap_mean) * (ap[i] - ap_mean);
    if (i > 0) path += std::hypot(ap[i] - ap[i - 1], ml[i] - ml[i - 1]);
  }
  const double rms_ap = std::sqrt(ap_ss / n);              // Prieto's RDIST_AP
  const double mean_velocity = path / ((n - 1) * 0.01);    // MVELO, 100 Hz
  // The values differ only by rounding: cm -> m in the reader and back to
  // cm in the request (two products, ~1e-16 relative each) plus the order
  // of summation over 6000 samples, far below 1e-9 relative.
  EXPECT_NEAR(s.at("ap").at("rmsDistance").get<double>(), rms_ap, 1e-9 * rms_ap);
  EXPECT_NEAR(s.at("resultant").at("meanVelocity").get<double>(), mean_velocity, 1e-9 * mean_velocity);
  EXPECT_EQ(s.at("sampleCount").get<int>(), 6000);
  // The README's sanity range for SD(COP_AP) on firm ground: 0.37-0.86 cm.
  EXPECT_GT(rms_ap, 0.37);
  EXPECT_LT(rms_ap, 0.86);
  EXPECT_TRUE(j.at("identification").contains("diagnostics"));

  // The readable table shows the same number (4 significant digits).
  const RunResult t = Cli(work, {"--grpc", server_->grpc(), "assess", kBds});
  ASSERT_EQ(t.code, 0) << t.err;
  char expected[32];
  std::snprintf(expected, sizeof expected, "%.4g", rms_ap);
  EXPECT_NE(t.out.find("Sway measures (Prieto et al. 1996), cm"), std::string::npos) << t.out;
  EXPECT_NE(t.out.find(expected), std::string::npos) << t.out;
  EXPECT_NE(t.out.find("spectral radius"), std::string::npos) << t.out;
}

TEST_F(AssessTest, XsensStandingSegmentOverGrpcAndRest) {
  if (!std::filesystem::exists(kXsens)) GTEST_SKIP() << "Xsens data absent: " << kXsens;
  TempDir work;
  const size_t end = XsensStandingEnd();
  const std::string range = "0:" + std::to_string(end);
  const RunResult g = Cli(work, {"--grpc", server_->grpc(), "--json", "assess", "--samples", range, kXsens});
  ASSERT_EQ(g.code, 0) << g.err;
  const RunResult r = Cli(work, {"--rest", server_->rest(), "--json", "assess", "--samples", range, kXsens});
  ASSERT_EQ(r.code, 0) << r.err;
  nlohmann::json jg = nlohmann::json::parse(g.out), jr = nlohmann::json::parse(r.out);
  EXPECT_EQ(jg.at("sway"), jr.at("sway"));  // same request, same numbers on both transports
  EXPECT_EQ(jg.at("model"), "single_inverted_pendulum");
  EXPECT_EQ(jg.at("sway")[0].at("sampleCount").get<size_t>(), end);
  EXPECT_EQ(jg.at("sway")[0].at("unit"), "deg");

  // Mounting tilt with the whole segment as the still window: the angle
  // between the nominal up axis (+X) and the mean specific force, computed
  // here from a second parse. Quiet standing moves the per-sample gravity
  // direction by < 1 deg, so averaging vectors or angles differs by far less
  // than the 0.2 deg allowed.
  double sum[3] = {0, 0, 0};
  for (int c = 0; c < 3; ++c) {
    const std::vector<double> col = ColumnByIstream(kXsens, 2, 1 + c, '\t');
    for (size_t i = 0; i < end; ++i) sum[c] += col[i];
  }
  const double tilt_deg = std::acos(sum[0] / std::sqrt(sum[0] * sum[0] + sum[1] * sum[1] + sum[2] * sum[2])) * 180 / kPi;
  ASSERT_EQ(jg.at("calibration").size(), 1u);
  EXPECT_NEAR(jg.at("calibration")[0].at("mountingTiltDeg").get<double>(), tilt_deg, 0.2);
  EXPECT_EQ(jg.at("calibration")[0].at("stillSampleCount").get<size_t>(), end);

  // The whole file fails at the lost packet; --samples reads only the segment.
  const RunResult whole = Cli(work, {"--grpc", server_->grpc(), "assess", kXsens});
  EXPECT_EQ(whole.code, 1);
  EXPECT_NE(whole.err.find("PacketCounter"), std::string::npos) << whole.err;

  // The local preview (core/imu in the client) finds the same calibration.
  const RunResult p = Cli(work, {"imu", "--samples", range, kXsens});
  ASSERT_EQ(p.code, 0) << p.err;
  char tilt[32];
  std::snprintf(tilt, sizeof tilt, "%.4g", jg.at("calibration")[0].at("mountingTiltDeg").get<double>());
  EXPECT_NE(p.out.find(tilt), std::string::npos) << p.out;
  EXPECT_NE(p.out.find("sway_sd_ap_deg"), std::string::npos) << p.out;
}

TEST(AssessInputTest, UnitsAreNeverGuessed) {
  TempDir work;
  std::string csv = "ax,ay,az,gx,gy,gz\n";
  for (int i = 0; i < 200; ++i) csv += "9.81,0.1,0.2,0.01,0.0,0.0\n";
  const std::string file = work.File("imu.csv", csv);
  // No server is contacted: the request cannot be built.
  const RunResult r = Cli(work, {"--grpc", "127.0.0.1:1", "assess", "--sample-period", "0.01", "--acc", "ax,ay,az",
                                 "--gyr", "gx,gy,gz", file});
  EXPECT_EQ(r.code, 1);
  EXPECT_NE(r.err.find("--acc-unit"), std::string::npos) << r.err;
  const RunResult bad = Cli(work, {"assess", "--samples", "5:2", file});
  EXPECT_EQ(bad.code, 1);
  EXPECT_NE(bad.err.find("--samples"), std::string::npos) << bad.err;
  // With both units given the local preview runs (no server needed).
  const RunResult ok = Cli(work, {"imu", "--sample-period", "0.01", "--acc", "ax,ay,az", "--acc-unit", "m/s^2",
                                  "--gyr", "gx,gy,gz", "--gyr-unit", "rad/s", file});
  ASSERT_EQ(ok.code, 0) << ok.err;
  // Constant samples: the mounting tilt is the angle of (9.81, 0.1, 0.2)
  // from +X, acos(9.81 / |a|) = 1.3059 deg, and the gyro bias x is
  // 0.01 rad/s = 0.573 deg/s (both exact up to printing).
  EXPECT_NE(ok.out.find("1.306"), std::string::npos) << ok.out;
  EXPECT_NE(ok.out.find("0.573"), std::string::npos) << ok.out;

  // Units in the header are converted: g and deg/s. The same constant
  // posture in g (9.81 / 9.80665 etc. would be a different angle only if
  // the three axes were scaled differently) gives the same tilt, and
  // 0.5 deg/s of gyro bias prints as 0.5.
  std::string csv_g = "ax[g],ay[g],az[g],gx[deg/s],gy[deg/s],gz[deg/s]\n";
  for (int i = 0; i < 200; ++i) csv_g += "1.0,0.0101937,0.0203874,0.5,0,0\n";
  const std::string file_g = work.File("imu_g.csv", csv_g);
  const RunResult g = Cli(work, {"imu", "--sample-period", "0.01", "--acc", "ax,ay,az", "--gyr", "gx,gy,gz", file_g});
  ASSERT_EQ(g.code, 0) << g.err;
  // atan2(|(0.0101937, 0.0203874)|, 1) = 1.3058 deg, as above.
  EXPECT_NE(g.out.find("1.306"), std::string::npos) << g.out;
  EXPECT_NE(g.out.find("  0.5, "), std::string::npos) << g.out;  // y, z: rounding of 0
  // A unit flag for a column whose header has one is an error, never a
  // silent override.
  const RunResult clash = Cli(work, {"imu", "--sample-period", "0.01", "--acc", "ax,ay,az", "--acc-unit", "m/s^2",
                                     "--gyr", "gx,gy,gz", file_g});
  EXPECT_EQ(clash.code, 1);
  EXPECT_NE(clash.err.find("drop the flag"), std::string::npos) << clash.err;
}

TEST(AssessInputTest, EstimatorFlagGoesIntoTheRequestOrIsRefused) {
  TempDir work;
  std::string csv = "ax,ay,az,gx,gy,gz\n";
  for (int i = 0; i < 200; ++i) csv += "9.81,0.1,0.2,0.01,0.0,0.0\n";
  const std::string file = work.File("imu.csv", csv);
  const std::vector<std::string> base = {"--grpc", "127.0.0.1:1", "assess", "--sample-period", "0.01",
                                         "--acc", "ax,ay,az", "--acc-unit", "m/s^2", "--gyr", "gx,gy,gz",
                                         "--gyr-unit", "rad/s", "--placement", "lower_back"};
  // The request is written before the (unreachable) server is called.
  for (const auto& [flag, expected] : std::vector<std::pair<std::string, std::string>>{
           {"ml", "ESTIMATOR_ML"}, {"gmm", "ESTIMATOR_GMM"}, {"cr", "ESTIMATOR_CR"}}) {
    std::vector<std::string> args = base;
    const std::string out = work.Path("request-" + flag + ".json");
    args.insert(args.end(), {"--estimator", flag, "--request-out", out, file});
    Cli(work, args);
    std::ifstream in(out);
    ASSERT_TRUE(in) << flag;
    EXPECT_EQ(nlohmann::json::parse(in).at("estimator"), expected) << flag;
  }
  std::vector<std::string> bad = base;
  bad.insert(bad.end(), {"--estimator", "kalman", file});
  const RunResult r = Cli(work, bad);
  EXPECT_NE(r.code, 0);
  EXPECT_NE(r.err.find("--estimator"), std::string::npos) << r.err;
}

}  // namespace
}  // namespace balance::clients
