// balance-id assess on two body-worn sensors (shank + trunk) of a simulated
// double inverted pendulum (the server's SimulateTrials, LQR case 1 of Lee,
// Zhang & Hogan 2021), the IMU samples synthesized by core/imu: the table
// shows the gains K̂ ± jackknife SE (eq. 13), compared with the true LQR
// gain from the server's DesignLqr.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <fstream>
#include <regex>

#include <nlohmann/json.hpp>

#include "core/imu/synthetic_imu.h"
#include "tests/clients/process_util.h"
#include "tests/clients/reader_test_util.h"

namespace balance::clients {
namespace {

using testing::ColumnByIstream;
using testing::RunResult;
using testing::RunToEnd;
using testing::ServerProcess;
using testing::TempDir;

const std::string kBin = BALANCE_ID_BIN;

RunResult Cli(const TempDir& dir, std::vector<std::string> args) {
  args.insert(args.begin(), kBin);
  return RunToEnd(args, dir.Path(""));
}

TEST(AssessDipTest, TwoSensorGainsWithJackknifeErrors) {
  TempDir work;
  ServerProcess server(work.Path(""));
  ASSERT_TRUE(server.up());
  const int kTrials = 4;
  // Motor noise 5 N·m per sample: ankle sway of ~0.25 deg SD, hip ~1.2 deg.
  const std::string request =
      work.File("simulate.json", R"({"pendulum":{"lqrCase":"LQR_CASE_1","motorNoiseSd":5}})");
  const RunResult sim = Cli(work, {"--grpc", server.grpc(), "simulate", "--request", request, "--trials",
                                   std::to_string(kTrials), "--samples", "12000", "--seed", "5", "--out-dir",
                                   work.Path("dip")});
  ASSERT_EQ(sim.code, 0) << sim.err;

  // Shank sensor 0.4 m above the ankle, trunk sensor 0.3 m above the hip
  // (link 1 = 0.857 m, Table 1), noise-free, Xsens-like mounting.
  imu::SyntheticSensorSpec shank, trunk;
  shank.placement = imu::SensorPlacement::kShank;
  shank.segment = 0;
  shank.height_on_segment = 0.4;
  trunk.placement = imu::SensorPlacement::kTrunk;
  trunk.segment = 1;
  trunk.height_on_segment = 0.3;
  std::vector<std::string> files;
  for (int k = 1; k <= kTrials; ++k) {
    const std::string states_csv = work.Path("dip/trial" + std::to_string(k) + ".csv");
    std::vector<std::vector<double>> cols;
    for (int c = 1; c <= 4; ++c) cols.push_back(ColumnByIstream(states_csv, 1, c, ','));
    Eigen::MatrixXd states(cols[0].size(), 4);
    for (int c = 0; c < 4; ++c) {
      for (size_t t = 0; t < cols[c].size(); ++t) states(static_cast<Eigen::Index>(t), c) = cols[c][t];
    }
    const imu::ImuSensorRecording a = imu::SynthesizeImu(states, 0.01, imu::PendulumKind::kDouble, shank);
    const imu::ImuSensorRecording b = imu::SynthesizeImu(states, 0.01, imu::PendulumKind::kDouble, trunk);
    std::ofstream out(work.Path("imu" + std::to_string(k) + ".csv"));
    out << "t[s],sax[m/s^2],say[m/s^2],saz[m/s^2],sgx[rad/s],sgy[rad/s],sgz[rad/s],"
           "tax[m/s^2],tay[m/s^2],taz[m/s^2],tgx[rad/s],tgy[rad/s],tgz[rad/s]\n";
    out.precision(17);
    for (Eigen::Index t = 0; t < states.rows(); ++t) {
      out << t * 0.01;
      for (const imu::ImuSensorRecording* s : {&a, &b}) {
        for (int c = 0; c < 3; ++c) out << "," << s->acceleration(t, c);
        for (int c = 0; c < 3; ++c) out << "," << s->angular_rate(t, c);
      }
      out << "\n";
    }
    files.push_back(work.Path("imu" + std::to_string(k) + ".csv"));
  }
  std::vector<std::string> args = {"--grpc", server.grpc(), "--json", "assess", "--acc", "sax,say,saz", "--gyr",
                                   "sgx,sgy,sgz", "--placement", "shank", "--height-above-joint", "0.4",
                                   "--acc2", "tax,tay,taz", "--gyr2", "tgx,tgy,tgz", "--placement2", "trunk",
                                   "--height-above-joint2", "0.3", "--hip-height-m", "0.857"};
  args.insert(args.end(), files.begin(), files.end());
  const RunResult j = Cli(work, args);
  ASSERT_EQ(j.code, 0) << j.err;
  const nlohmann::json r = nlohmann::json::parse(j.out);
  EXPECT_EQ(r.at("model"), "double_inverted_pendulum");
  const nlohmann::json& k = r.at("identification").at("controllerGain").at("data");
  const nlohmann::json& se = r.at("identification").at("controllerGainStandardError").at("data");
  ASSERT_EQ(k.size(), 8u);
  ASSERT_EQ(se.size(), 8u);

  const RunResult lqr = Cli(work, {"--grpc", server.grpc(), "--json", "lqr", "--case", "1"});
  ASSERT_EQ(lqr.code, 0) << lqr.err;
  const nlohmann::json truth = nlohmann::json::parse(lqr.out).at("gain").at("data");
  // Each K̂ entry within 6 jackknife SEs of the true gain: with 4 trials
  // the jackknife t statistic has about 3 degrees of freedom, whose
  // two-sided 99 % point is 5.84; the IMU-derived states (complementary
  // filter) add a small bias the SE does not cover. The SEs must also be
  // informative: below half the gain for the large ankle-q1 and hip-q1 terms.
  for (int i = 0; i < 8; ++i) {
    const double est = k[i].get<double>(), sd = se[i].get<double>(), ref = truth[i].get<double>();
    EXPECT_GT(sd, 0.0) << i;
    EXPECT_LT(std::fabs(est - ref), 6.0 * sd) << "K[" << i << "] true " << ref << " est " << est << " se " << sd;
  }
  EXPECT_LT(se[0].get<double>(), 0.5 * std::fabs(truth[0].get<double>()));
  EXPECT_LT(se[4].get<double>(), 0.5 * std::fabs(truth[4].get<double>()));

  // The table prints K̂ ± SE.
  args.erase(args.begin() + 2);
  const RunResult t = Cli(work, args);
  ASSERT_EQ(t.code, 0) << t.err;
  EXPECT_NE(t.out.find("Gains K (eq. 13) ± jackknife SE"), std::string::npos) << t.out;
  // The ankle-q1 entry as printed: the value to the SE's second digit.
  const double se0 = se[0].get<double>();
  const int decimals = std::max(0, 1 - static_cast<int>(std::floor(std::log10(se0))));
  char cell[64];
  std::snprintf(cell, sizeof cell, "%.*f \u00b1 %.*f", decimals, k[0].get<double>(), decimals, se0);
  EXPECT_NE(t.out.find(cell), std::string::npos) << cell << "\n" << t.out;

  // The report shows the same gains; the sagittal double pendulum has q1
  // and q2 traces and no stabilogram: one chart per trial.
  std::vector<std::string> report = {"--grpc", server.grpc(), "report", "--subject", "SIM-DIP", "--out",
                                     work.Path("dip.html")};
  report.insert(report.end(), args.begin() + 3, args.end());
  const RunResult h = Cli(work, report);
  ASSERT_EQ(h.code, 0) << h.err;
  const std::string html = testing::Slurp(work.Path("dip.html"));
  EXPECT_NE(html.find("Controller gains"), std::string::npos);
  EXPECT_NE(html.find(cell), std::string::npos) << cell;
  EXPECT_NE(html.find("q2 (hip)"), std::string::npos);
  size_t svgs = 0;
  for (size_t at = html.find("<svg"); at != std::string::npos; at = html.find("<svg", at + 1)) ++svgs;
  EXPECT_EQ(svgs, static_cast<size_t>(kTrials));
}

}  // namespace
}  // namespace balance::clients
