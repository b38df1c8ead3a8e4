// AssessBalance over the real server: a simulated double-inverted-pendulum
// sway recorded by two synthetic IMUs comes back as joint angles and gains
// (Lee, Zhang & Hogan 2021, case 1), real force-plate COP and lower-back IMU
// recordings go in as CSV uploads, and bad recordings get field errors on
// both transports.
#include <cmath>
#include <filesystem>
#include <fstream>
#include <numbers>
#include <sstream>

#include <google/protobuf/util/json_util.h>
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "core/control/controller_gain.h"
#include "core/control/dip_simulator.h"
#include "core/control/lee_paper_case.h"
#include "core/control/normal_rng.h"
#include "core/identification/estimators.h"
#include "core/imu/synthetic_imu.h"
#include "tests/e2e/both_transports_fixture.h"
#include "tests/e2e/matrix_message.h"
#include "core/common/angles.h"

namespace balance::e2e {
namespace {

using balance::v1::AssessBalanceRequest;
using balance::v1::AssessBalanceResponse;
constexpr char kAssessRoute[] = "/v1:assessBalance";

std::filesystem::path SharedData() { return BALANCE_ID_SHARED_DATA; }

void AddSensor(const imu::ImuSensorRecording& s, balance::v1::SensorPlacement placement,
               double height, balance::v1::ImuSensor* out) {
  out->set_placement(placement);
  out->set_height_above_joint_m(height);
  out->set_acceleration_unit(balance::v1::ACCELERATION_UNIT_METERS_PER_SECOND_SQUARED);
  out->set_angular_rate_unit(balance::v1::ANGULAR_RATE_UNIT_RADIANS_PER_SECOND);
  for (Eigen::Index t = 0; t < s.acceleration.rows(); ++t) {
    for (int k = 0; k < 3; ++k) out->add_acceleration(s.acceleration(t, k));
    for (int k = 0; k < 3; ++k) out->add_angular_rate(s.angular_rate(t, k));
  }
}

imu::SyntheticSensorSpec Spec(imu::SensorPlacement placement, int segment, std::uint64_t seed) {
  imu::SyntheticSensorSpec s;
  s.placement = placement;
  s.segment = segment;
  s.height_on_segment = 0.30;
  s.mounting_pitch_rad = 15.0 * kDegree;     // the acceptance's mounting tilt
  s.acceleration_noise_sd = 0.02;         // m/s^2
  s.angular_rate_noise_sd = 0.005;        // rad/s
  s.angular_rate_bias = Eigen::Vector3d::Constant(0.01);
  s.seed = seed;
  return s;
}

// Case 1 of Lee et al. 2021 (sigma_e = sigma_eta = 0.01), 5 trials x 9000
// samples, recorded by a shank and a trunk IMU.
struct DipRecording {
  control::LeePaperCase paper = control::MakeLeePaperCase(1, 0.01);
  std::vector<Eigen::MatrixXd> truth;
  AssessBalanceRequest request;
};

const DipRecording& Dip() {
  static const DipRecording d = [] {
    DipRecording r;
    control::DipSimulationOptions o;
    o.sensory_noise_sd = 0.01;
    o.motor_noise_sd = 0.01;
    o.measurement_noise_sd = 0.0;
    o.initial_condition = control::InitialCondition::kStationary;
    o.seed = 11;
    r.truth = control::SimulateDip(r.paper.parameters, r.paper.lqr.K, o);
    auto* rec = r.request.mutable_imu();
    rec->set_sample_period_s(o.dt);
    for (size_t i = 0; i < r.truth.size(); ++i) {
      auto* trial = rec->add_trials();
      AddSensor(imu::SynthesizeImu(r.truth[i], o.dt, imu::PendulumKind::kDouble,
                                   Spec(imu::SensorPlacement::kShank, 0, 300 + i)),
                balance::v1::SENSOR_PLACEMENT_SHANK, 0.30, trial->add_sensors());
      AddSensor(imu::SynthesizeImu(r.truth[i], o.dt, imu::PendulumKind::kDouble,
                                   Spec(imu::SensorPlacement::kTrunk, 1, 400 + i)),
                balance::v1::SENSOR_PLACEMENT_TRUNK, 0.30, trial->add_sensors());
    }
    // The simulated body sways far more than a person standing quietly
    // (trunk |a| SD ~1.5 m/s^2), so the whole-trial window is not "still";
    // it is still the right reference (the mean posture).
    rec->mutable_still_window()->set_allow_not_still(true);
    rec->set_hip_height_m(r.paper.parameters.l1);
    r.request.set_return_states(true);
    return r;
  }();
  return d;
}

Eigen::MatrixXd Centered(const Eigen::MatrixXd& x) { return x.rowwise() - x.colwise().mean(); }
double Rms(const Eigen::VectorXd& e) { return std::sqrt(e.squaredNorm() / e.size()); }

class AssessE2e : public BothTransportsTest {};

TEST_F(AssessE2e, TwoImusGiveJointAnglesAndGainsOfTheSimulatedPendulum) {
  const DipRecording& d = Dip();
  // gRPC and REST JSON give the same bytes (Both checks it).
  const AssessBalanceResponse out = Both(&Stub::AssessBalance, kAssessRoute, d.request);
  ASSERT_EQ(out.model(), "double_inverted_pendulum");
  ASSERT_EQ(out.states().trials_size(), static_cast<int>(d.truth.size()));
  ASSERT_EQ(out.sway_size(), static_cast<int>(d.truth.size()));

  // Joint angles within 0.2 deg RMS of the truth (about the trial mean: the
  // whole-trial still window takes the mean posture as the reference).
  Eigen::Vector4d squared = Eigen::Vector4d::Zero();
  long samples = 0;
  identification::TrialSet direct;
  direct.sample_period = 0.01;
  for (size_t i = 0; i < d.truth.size(); ++i) {
    const auto& data = out.states().trials(static_cast<int>(i)).data();
    const Eigen::MatrixXd derived =
        Eigen::Map<const Eigen::Matrix<double, Eigen::Dynamic, 4, Eigen::RowMajor>>(
            data.data(), data.size() / 4, 4);
    const Eigen::MatrixXd err = Centered(derived) - Centered(d.truth[i]);
    EXPECT_LT(Rms(err.col(0)), 0.2 * kDegree) << "trial " << i << " q1";
    EXPECT_LT(Rms(err.col(1)), 0.2 * kDegree) << "trial " << i << " q2";
    squared += err.colwise().squaredNorm().transpose();
    samples += err.rows();
  }
  // The baseline: CR(10) on the true states with white noise of the same
  // per-channel RMS added directly. The IMU path's gain error must stay
  // within 1.5x of it (its errors are not white: filtered, correlated).
  const Eigen::Vector4d sd = (squared / static_cast<double>(samples)).cwiseSqrt();
  control::NormalRng rng(5);
  for (const Eigen::MatrixXd& x : d.truth) {
    Eigen::MatrixXd z = x;
    for (Eigen::Index t = 0; t < z.rows(); ++t) {
      for (int c = 0; c < 4; ++c) z(t, c) += sd(c) * rng.Next();
    }
    direct.trials.push_back(std::move(z));
  }
  identification::EstimatorOptions eo;
  eo.compute_standard_errors = false;
  const Eigen::MatrixXd a_direct = identification::EstimateCr(direct, eo).A;
  const double e_direct = control::RelativeSpectralError(
      d.paper.lqr.K,
      control::EstimateContinuousGainFromDiscrete(d.paper.continuous, a_direct, 0.01).K);
  ASSERT_EQ(out.identification().controller_gain().rows(), 2u);
  const double e_imu = control::RelativeSpectralError(
      d.paper.lqr.K, ToEigen(out.identification().controller_gain()));
  std::printf("e_K CR(10): IMU-derived %.4f, true states + white noise %.4f\n", e_imu, e_direct);
  EXPECT_LT(e_imu, 1.5 * e_direct);
  // Jackknife errors come with 5 trials.
  EXPECT_EQ(out.identification().controller_gain_standard_error().data_size(), 8);
  // The still window found the 15 deg mounting tilt on every sensor.
  ASSERT_EQ(out.calibration_size(), 10);
  for (const auto& c : out.calibration()) EXPECT_NEAR(c.mounting_tilt_deg(), 15.0, 0.2);
}

TEST_F(AssessE2e, ReadyStatesGiveTheSameIdentificationAsIdentifySystem) {
  const DipRecording& d = Dip();
  AssessBalanceRequest r;
  auto* states = r.mutable_states();
  states->set_model(balance::v1::SwayStates::MODEL_DOUBLE_INVERTED_PENDULUM);
  auto* rec = states->mutable_recording();
  rec->set_channel_count(4);
  rec->set_sample_period_s(0.01);
  for (size_t i = 0; i < 2; ++i) {
    auto* data = rec->add_trials()->mutable_data();
    for (Eigen::Index t = 0; t < d.truth[i].rows(); ++t) {
      for (int c = 0; c < 4; ++c) data->Add(d.truth[i](t, c));
    }
  }
  const AssessBalanceResponse out = Both(&Stub::AssessBalance, kAssessRoute, r);
  balance::v1::IdentifySystemRequest id;
  *id.mutable_recording() = *rec;
  id.set_jackknife(true);
  id.mutable_plant();  // Table 1, semi-implicit Euler
  grpc::ClientContext ctx;
  balance::v1::IdentifySystemResponse expected;
  ASSERT_TRUE(stub_->IdentifySystem(&ctx, id, &expected).ok());
  EXPECT_EQ(out.identification().closed_loop().SerializeAsString(),
            expected.closed_loop().SerializeAsString());
  EXPECT_EQ(out.identification().controller_gain().SerializeAsString(),
            expected.controller_gain().SerializeAsString());
  // Sway of the trunk tilt q1 + q2, in degrees: the RMS about the mean.
  const Eigen::VectorXd trunk = (d.truth[0].col(0) + d.truth[0].col(1)) / kDegree;
  const double rms = Rms(trunk.array() - trunk.mean());
  EXPECT_NEAR(out.sway(0).ap().rms_distance(), rms, 1e-9 * rms);
  EXPECT_EQ(out.sway(0).unit(), "deg");
}

// The gain error of an assessment's identification against the LQR gain
// the recording was simulated with.
double GainError(const DipRecording& d, const AssessBalanceResponse& out) {
  return control::RelativeSpectralError(d.paper.lqr.K,
                                        ToEigen(out.identification().controller_gain()));
}

TEST_F(AssessE2e, MaximumLikelihoodOnTheImuStatesIsNoWorseThanCr10) {
  const DipRecording& d = Dip();
  AssessBalanceRequest cr = d.request;
  cr.set_return_states(false);
  AssessBalanceRequest ml = cr;
  ml.set_estimator(balance::v1::ESTIMATOR_ML);
  grpc::ClientContext ctx;
  AssessBalanceResponse cr_out;
  ASSERT_TRUE(stub_->AssessBalance(&ctx, cr, &cr_out).ok());
  EXPECT_EQ(cr_out.estimator(), balance::v1::ESTIMATOR_CR);  // the default
  EXPECT_FALSE(cr_out.identification().has_iterative());
  const AssessBalanceResponse ml_out = Both(&Stub::AssessBalance, kAssessRoute, ml);
  ASSERT_EQ(ml_out.estimator(), balance::v1::ESTIMATOR_ML);
  ASSERT_EQ(ml_out.identification().controller_gain().rows(), 2u);
  EXPECT_EQ(ml_out.identification().controller_gain_standard_error().data_size(), 8);

  // The estimator changes the identification only: the same states, so
  // the same sway measures and calibration bit for bit.
  ASSERT_EQ(ml_out.sway_size(), cr_out.sway_size());
  for (int i = 0; i < ml_out.sway_size(); ++i) {
    EXPECT_EQ(ml_out.sway(i).SerializeAsString(), cr_out.sway(i).SerializeAsString()) << i;
  }
  ASSERT_EQ(ml_out.calibration_size(), cr_out.calibration_size());
  EXPECT_EQ(ml_out.calibration(3).SerializeAsString(), cr_out.calibration(3).SerializeAsString());

  // The iterative summary: the EM steps (a warning when the step limit
  // came first; on this recording EM is still creeping at the 3000-step
  // limit, with the gains already settled) and one sensor-noise SD per
  // state. The derived angles are within 0.2 deg RMS of the truth (the
  // first test), so the white part ML attributes to the sensors is below
  // that (0.03 deg when this test was written).
  const balance::v1::IterativeEstimateSummary& it = ml_out.identification().iterative();
  EXPECT_GT(it.iterations(), 0u);
  EXPECT_LE(it.iterations(), 3000u);  // MlOptions::max_iterations
  if (!it.converged()) {
    bool warned = false;
    for (const std::string& w : ml_out.metadata().warnings()) {
      warned = warned || w.rfind("NOT_CONVERGED", 0) == 0;
    }
    EXPECT_TRUE(warned) << "EM stopped at the step limit without a NOT_CONVERGED warning";
  }
  ASSERT_EQ(it.measurement_noise_sd_size(), 4);
  for (int c = 0; c < 2; ++c) {
    EXPECT_GE(it.measurement_noise_sd(c), 0.0) << c;
    EXPECT_LT(it.measurement_noise_sd(c), 0.2 * kDegree) << c;
  }

  // ML fits the sensor noise that CR(10) only sidesteps through its lags,
  // so on the same states its gain error must not exceed CR(10)'s: no
  // margin. When this test was written e_K was 0.027 (ML) against 0.068
  // (CR(10)) here, and ML's advantage is the documented one (case 1,
  // docs/identification.md); an ML that lost it, or a wiring that fed ML
  // other states or options than CR, would fail.
  const double e_cr = GainError(d, cr_out), e_ml = GainError(d, ml_out);
  std::printf("e_K on the IMU states: CR(10) %.4f, ML %.4f (%u EM steps)\n", e_cr, e_ml,
              it.iterations());
  EXPECT_LE(e_ml, e_cr);
}

// Reads a whitespace-separated numeric table with one header line.
std::vector<std::vector<double>> ReadColumns(const std::filesystem::path& path, int skip_lines,
                                             std::vector<std::string>* header) {
  std::ifstream in(path);
  std::string line;
  for (int i = 0; i < skip_lines; ++i) std::getline(in, line);
  std::getline(in, line);
  std::istringstream h(line);
  for (std::string name; h >> name;) header->push_back(name);
  std::vector<std::vector<double>> cols(header->size());
  while (std::getline(in, line)) {
    std::istringstream row(line);
    for (auto& c : cols) {
      double x;
      if (row >> x) c.push_back(x);
    }
  }
  return cols;
}

std::string FileText(const std::filesystem::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

TEST_F(AssessE2e, ForcePlateCopUploadedAsCsvGivesTheClassicalSwayMeasures) {
  const auto file = SharedData() / "bds_santos2016" / "BDS00073.txt";
  if (!std::filesystem::exists(file)) GTEST_SKIP() << "no " << file;
  auto res = rest_->Post(
      std::string(kAssessRoute) + "?source=cop&ap=COPx[cm]&ml=COPy[cm]&unit=cm&sample_period_s=0.01",
      FileText(file), "text/tab-separated-values");
  ASSERT_TRUE(res);
  ASSERT_EQ(res->status, 200) << res->body.substr(0, 400);
  AssessBalanceResponse out;
  ASSERT_TRUE(google::protobuf::util::JsonStringToMessage(res->body, &out).ok());
  ASSERT_EQ(out.sway_size(), 1);
  // Independent values (Prieto et al. 1996, eqs. for RDIST, TOTEX, MVELO):
  // mean removed, RMS per axis, path length of the AP trace.
  std::vector<std::string> header;
  const auto cols = ReadColumns(file, 0, &header);
  const std::vector<double>& ap = cols[7];
  double mean = 0;
  for (double x : ap) mean += x;
  mean /= static_cast<double>(ap.size());
  double ss = 0, path = 0;
  for (size_t t = 0; t < ap.size(); ++t) {
    ss += (ap[t] - mean) * (ap[t] - mean);
    if (t > 0) path += std::fabs(ap[t] - ap[t - 1]);
  }
  const double rms = std::sqrt(ss / static_cast<double>(ap.size()));
  const auto& s = out.sway(0);
  EXPECT_EQ(s.unit(), "cm");
  EXPECT_EQ(s.sample_count(), ap.size());
  EXPECT_NEAR(s.ap().rms_distance(), rms, 1e-9 * rms);
  EXPECT_NEAR(s.ap().path_length(), path, 1e-9 * path);
  EXPECT_NEAR(s.ap().mean_velocity(), path / ((ap.size() - 1) * 0.01), 1e-9 * path);
  // Identification of the 2-channel COP ran (CR(10) on [ap, ml]).
  EXPECT_EQ(out.identification().closed_loop().rows(), 2u);
}

TEST_F(AssessE2e, XsensStandingSegmentsIngestWithSwayWellUnderOneDegree) {
  const auto dir = SharedData() / "imu_xsens_l5_standing";
  if (!std::filesystem::exists(dir)) GTEST_SKIP() << "no " << dir;
  for (const char* trial : {"8-5", "12-1", "12-2", "5-3"}) {
    SCOPED_TRACE(trial);
    const auto meta = nlohmann::json::parse(FileText(dir / (std::string(trial) + ".json")));
    const int gait_start = meta["TrialBoundaries"][0].get<int>();
    // The standing seconds before the walk, without the last second
    // (anticipatory adjustments): header lines plus that many rows.
    const std::string text = FileText(dir / (std::string(trial) + "_lb.txt"));
    size_t pos = 0;
    for (int line = 0; line < 2 + gait_start - 100; ++line) pos = text.find('\n', pos) + 1;
    const std::string standing = text.substr(0, pos);
    // The Xsens preamble ("Acquisition frequency: 100 Hz") gives the period.
    auto res = rest_->Post(std::string(kAssessRoute) +
                               "?acc=Acc_X,Acc_Y,Acc_Z&gyr=Gyr_X,Gyr_Y,Gyr_Z&acc_unit=m/s%5E2"
                               "&gyr_unit=rad/s&placement=lower_back",
                           standing, "text/tab-separated-values");
    ASSERT_TRUE(res);
    ASSERT_EQ(res->status, 200) << res->body.substr(0, 400);
    AssessBalanceResponse out;
    ASSERT_TRUE(google::protobuf::util::JsonStringToMessage(res->body, &out).ok());
    ASSERT_EQ(out.model(), "single_inverted_pendulum");
    ASSERT_EQ(out.sway_size(), 1);
    EXPECT_LT(out.sway(0).ap().rms_distance(), 1.0);
    EXPECT_LT(out.sway(0).ml().rms_distance(), 1.0);
    EXPECT_GT(out.sway(0).ap().rms_distance(), 0.0);
    ASSERT_EQ(out.calibration_size(), 1);
    // The README's 10-22 deg mounting tilt.
    EXPECT_GT(out.calibration(0).mounting_tilt_deg(), 5.0);
    EXPECT_LT(out.calibration(0).mounting_tilt_deg(), 30.0);
  }
}

AssessBalanceRequest SmallImu() {
  const DipRecording& d = Dip();
  AssessBalanceRequest r;
  auto* rec = r.mutable_imu();
  rec->set_sample_period_s(0.01);
  // The first 600 samples of one trial's trunk sensor: a one-sensor layout.
  const auto& trunk = d.request.imu().trials(0).sensors(1);
  auto* s = rec->add_trials()->add_sensors();
  *s = trunk;
  s->mutable_acceleration()->Truncate(600 * 3);
  s->mutable_angular_rate()->Truncate(600 * 3);
  return r;
}

TEST_F(AssessE2e, BadRecordingsNameTheFieldOnBothTransports) {
  {
    AssessBalanceRequest r = SmallImu();
    r.mutable_imu()->mutable_trials(0)->mutable_sensors(0)->clear_acceleration_unit();
    ExpectFieldError(&Stub::AssessBalance, kAssessRoute, r, "imu.trials[0].sensors[0].acceleration_unit");
  }
  {
    AssessBalanceRequest r = SmallImu();
    auto* s = r.mutable_imu()->mutable_trials(0)->mutable_sensors(0);
    for (int t = 0; t < 600; ++t) s->add_timestamps_s(t == 300 ? 0.0 : 0.01 * t);
    ExpectFieldError(&Stub::AssessBalance, kAssessRoute, r, "imu.trials[0].sensors[0].timestamps_s");
  }
  {
    AssessBalanceRequest r = SmallImu();
    r.mutable_imu()->mutable_trials(0)->mutable_sensors(0)->mutable_angular_rate()->RemoveLast();
    ExpectFieldError(&Stub::AssessBalance, kAssessRoute, r, "imu.trials[0].sensors[0].angular_rate");
  }
  {
    AssessBalanceRequest r = SmallImu();
    auto* s = r.mutable_imu()->mutable_trials(0)->mutable_sensors(0);
    s->mutable_acceleration()->Truncate(3);
    s->mutable_angular_rate()->Truncate(3);
    ExpectFieldError(&Stub::AssessBalance, kAssessRoute, r, "imu.trials[0].sensors[0].acceleration");
  }
  {
    AssessBalanceRequest r;
    ExpectFieldError(&Stub::AssessBalance, kAssessRoute, r, "source");
  }
  {
    AssessBalanceRequest r;
    r.mutable_cop()->set_sample_period_s(0.01);
    r.mutable_cop()->add_trials()->add_ap(1.0);
    ExpectFieldError(&Stub::AssessBalance, kAssessRoute, r, "cop.unit");
  }
}

TEST_F(AssessE2e, CsvUploadErrorsNameTheColumnAndLine) {
  const std::string csv =
      "time,ax,ay,az,gx,gy,gz\n0,9.8,0,0,0,0,0\n0.01,9.8,0,0,0,zz,0\n";
  const std::string base = std::string(kAssessRoute) + "?sample_period_s=0.01&placement=trunk";
  struct Probe {
    std::string query, field, text;
  };
  for (const Probe& p : std::vector<Probe>{
           {"&acc=ax,ay,az&gyr=gx,gy,gz&gyr_unit=rad/s", "acc_unit", "never guessed"},
           {"&acc=ax,ay,aq&gyr=gx,gy,gz&acc_unit=g&gyr_unit=rad/s", "acc", "'aq'"},
           {"&acc=ax,ay,az&gyr=gx,gy,gz&acc_unit=g&gyr_unit=rad/s", "body", "line 3, column 'gy'"},
       }) {
    SCOPED_TRACE(p.query);
    auto res = rest_->Post(base + p.query, csv, "text/csv");
    ASSERT_TRUE(res);
    EXPECT_EQ(res->status, 400);
    const auto v = RestFieldViolations(res->body);
    ASSERT_FALSE(v.empty()) << res->body;
    EXPECT_EQ(v[0].first, p.field);
    EXPECT_NE(v[0].second.find(p.text), std::string::npos) << v[0].second;
    EXPECT_EQ(res->body.find("zz"), std::string::npos) << "echoed a value";
  }
}

TEST_F(AssessE2e, GmmFillsHansensJAndAnUnofferedEstimatorNamesTheField) {
  AssessBalanceRequest r = Dip().request;
  r.set_estimator(balance::v1::ESTIMATOR_GMM);
  const AssessBalanceResponse out = Both(&Stub::AssessBalance, kAssessRoute, r);
  EXPECT_EQ(out.estimator(), balance::v1::ESTIMATOR_GMM);
  EXPECT_GT(out.identification().iterative().j_statistic(), 0.0);
  EXPECT_EQ(out.identification().closed_loop().rows(), 4u);
  for (balance::v1::Estimator e : {balance::v1::ESTIMATOR_MVAR, balance::v1::ESTIMATOR_OLS,
                                   static_cast<balance::v1::Estimator>(99)}) {
    SCOPED_TRACE(static_cast<int>(e));
    r.set_estimator(e);
    ExpectFieldError(&Stub::AssessBalance, kAssessRoute, r, "estimator");
  }
}

TEST_F(AssessE2e, CsvEstimatorParameterChoosesTheEstimatorOrNamesItself) {
  std::string csv = "ax,ay,az,gx,gy,gz\n";
  control::NormalRng rng(3);
  for (int t = 0; t < 600; ++t) {
    csv += std::to_string(0.01 * rng.Next()) + "," + std::to_string(0.01 * rng.Next()) + ",9.81," +
           std::to_string(0.001 * rng.Next()) + "," + std::to_string(0.001 * rng.Next()) + "," +
           std::to_string(0.001 * rng.Next()) + "\n";
  }
  const std::string base = std::string(kAssessRoute) +
                           "?sample_period_s=0.01&placement=trunk&acc=ax,ay,az&gyr=gx,gy,gz"
                           "&acc_unit=m/s2&gyr_unit=rad/s&up_axis=%2Bz&anterior_axis=%2Bx";
  auto res = rest_->Post(base + "&estimator=gmm", csv, "text/csv");
  ASSERT_TRUE(res);
  ASSERT_EQ(res->status, 200) << res->body.substr(0, 400);
  AssessBalanceResponse out;
  ASSERT_TRUE(google::protobuf::util::JsonStringToMessage(res->body, &out).ok());
  EXPECT_EQ(out.estimator(), balance::v1::ESTIMATOR_GMM);
  EXPECT_TRUE(out.identification().has_iterative());
  res = rest_->Post(base + "&estimator=kalman", csv, "text/csv");
  ASSERT_TRUE(res);
  EXPECT_EQ(res->status, 400);
  const auto v = RestFieldViolations(res->body);
  ASSERT_FALSE(v.empty()) << res->body;
  EXPECT_EQ(v[0].first, "estimator");
  EXPECT_NE(v[0].second.find("cr, ml, gmm"), std::string::npos) << v[0].second;
}

}  // namespace
}  // namespace balance::e2e
