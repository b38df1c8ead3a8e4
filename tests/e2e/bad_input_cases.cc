#include "tests/e2e/bad_input_cases.h"

#include <cmath>
#include <limits>

#include "balance/v1/assess.pb.h"
#include "balance/v1/balance.pb.h"
#include "balance/v1/control.pb.h"
#include "balance/v1/delay.pb.h"
#include "balance/v1/strategy.pb.h"
#include "server/transport/json_codec.h"
#include "tests/e2e/strategy_requests.h"
#include "tests/e2e/test_server.h"

namespace balance::e2e {
namespace {

namespace v1 = balance::v1;
using server::Code;
constexpr Code kInvalid = Code::kInvalidArgument;
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
constexpr double kInf = std::numeric_limits<double>::infinity();
constexpr double kDenormal = std::numeric_limits<double>::denorm_min();

// One case: `base()` changed by `mutate`.
template <class Req>
MessageCase Make(std::string name, std::string method, Req (*base)(),
                 std::function<void(Req*)> mutate, Code code, std::string field,
                 std::string rule) {
  return MessageCase{std::move(name), std::move(method),
                     [base, mutate] {
                       auto r = std::make_unique<Req>(base());
                       mutate(r.get());
                       return std::unique_ptr<google::protobuf::Message>(std::move(r));
                     },
                     code, std::move(field), std::move(rule)};
}

v1::Matrix Mat(int rows, int cols, std::vector<double> data) {
  v1::Matrix m;
  m.set_rows(rows);
  m.set_cols(cols);
  for (double x : data) m.add_data(x);
  return m;
}

v1::IdentifySystemRequest Identify() {
  v1::IdentifySystemRequest r;
  *r.mutable_recording() = SimulateAr1(0.5 * Eigen::Matrix2d::Identity(), 3, 200, 11);
  return r;
}

// Every sample of every trial set to x.
void FillData(v1::Recording* rec, double x) {
  for (auto& t : *rec->mutable_trials()) {
    for (double& v : *t.mutable_data()) v = x;
  }
}

v1::DesignLqrRequest Lqr() {  // double integrator, Q = I, R = 1
  v1::DesignLqrRequest r;
  *r.mutable_state_matrix() = Mat(2, 2, {0, 1, 0, 0});
  *r.mutable_input_matrix() = Mat(2, 1, {0, 1});
  *r.mutable_state_weight() = Mat(2, 2, {1, 0, 0, 1});
  *r.mutable_input_weight() = Mat(1, 1, {1});
  return r;
}

v1::SimulateTrialsRequest Simulate() {
  v1::SimulateTrialsRequest r;
  r.mutable_scalar()->set_a(0.5);
  r.mutable_scalar()->set_process_noise_sd(1.0);
  r.set_trial_count(2);
  r.set_samples_per_trial(100);
  r.set_sample_period_s(0.01);
  return r;
}

v1::FitDelayedPdRequest DampedReleaseRecovery() {  // a damped sway released at t = 0.5 s
  v1::FitDelayedPdRequest r;
  r.set_sample_period_s(1.0 / 120.0);
  r.set_a_per_s2(0.75);
  auto* t = r.add_trials();
  for (int i = 0; i < 1200; ++i) {
    const double s = i / 120.0;
    t->add_tilt_rad(s < 0.5 ? 0.0 : 0.02 * std::exp(-(s - 0.5)) * std::sin(3.0 * (s - 0.5)));
  }
  return r;
}

void FillTilt(v1::FitDelayedPdRequest* r, double x) {
  for (double& v : *r->mutable_trials(0)->mutable_tilt_rad()) v = x;
}

v1::AnalyzeDelayStabilityRequest Delay() {
  v1::AnalyzeDelayStabilityRequest r;
  r.set_a_per_s2(1.0);
  r.set_tau_s(0.2);
  return r;
}

void SetGrid(v1::AnalyzeDelayStabilityRequest* r, uint32_t p_count, uint32_t d_count,
             double p_min = 0.5, double p_max = 5.0) {
  auto* g = r->mutable_grid();
  g->set_p_min_per_s2(p_min);
  g->set_p_max_per_s2(p_max);
  g->set_p_count(p_count);
  g->set_d_min_per_s(0.1);
  g->set_d_max_per_s(3.0);
  g->set_d_count(d_count);
}

v1::AnalyzeStrategiesRequest Strategies() { return KuoFigure78Request(0.99, 1.0, 2.0); }

v1::FitStrategyObjectivesRequest StrategyFit() {
  v1::FitStrategyObjectivesRequest r;
  auto* rec = r.mutable_recording();
  rec->set_channel_count(2);
  rec->set_sample_period_s(0.01);
  auto* data = rec->add_trials()->mutable_data();
  for (int k = 0; k < 50; ++k) {
    data->Add(0.05 * std::exp(-0.1 * k));
    data->Add(-0.02 * std::exp(-0.1 * k));
  }
  return r;
}

v1::AssessBalanceRequest Assess() {  // centre-of-pressure sway in cm
  v1::AssessBalanceRequest r;
  auto* cop = r.mutable_cop();
  cop->set_sample_period_s(0.01);
  cop->set_unit("cm");
  auto* t = cop->add_trials();
  for (int i = 0; i < 1000; ++i) {
    t->add_ap(std::sin(0.01 * i) + 0.1 * std::sin(0.37 * i));
    t->add_ml(0.5 * std::cos(0.013 * i));
  }
  return r;
}

v1::LookupResultRequest Lookup() {
  v1::LookupResultRequest r;
  r.set_method("IdentifySystem");
  r.set_cache_key(std::string(32, 'a'));
  return r;
}

// Right-to-left override, a zero-width joiner, a private-use code point,
// an emoji and a combining mark: valid UTF-8 that means nothing here.
const std::string kUnicodeGarbage = "\u202e\u200d\U000F0000\U0001F600e\u0301";

}  // namespace

v1::IdentifySystemRequest StillServingRequest() {
  auto r = Identify();
  r.mutable_options()->set_bypass_cache(true);
  return r;
}

std::vector<MessageCase> MessageCases() {
  using I = v1::IdentifySystemRequest;
  using L = v1::DesignLqrRequest;
  using S = v1::SimulateTrialsRequest;
  using F = v1::FitDelayedPdRequest;
  using D = v1::AnalyzeDelayStabilityRequest;
  using K = v1::AnalyzeStrategiesRequest;
  using O = v1::FitStrategyObjectivesRequest;
  using A = v1::AssessBalanceRequest;
  const std::string id = "IdentifySystem", lqr = "DesignLqr", sim = "SimulateTrials",
                    fit = "FitDelayedPd", delay = "AnalyzeDelayStability",
                    kuo = "AnalyzeStrategies", kfit = "FitStrategyObjectives",
                    assess = "AssessBalance";
  return {
      // IdentifySystem
      Make<I>("1-sample trials", id, Identify, [](I* r) {
        for (auto& t : *r->mutable_recording()->mutable_trials()) t.mutable_data()->Truncate(2);
      }, kInvalid, "recording.trials[0].data", "at least"),
      Make<I>("10^6 channels", id, Identify, [](I* r) {
        r->mutable_recording()->set_channel_count(1000000);
        r->mutable_recording()->mutable_trials()->DeleteSubrange(1, 2);
        r->mutable_recording()->mutable_trials(0)->mutable_data()->Resize(1000000, 0.5);
      }, kInvalid, "recording.channel_count", "must be <= 64"),
      Make<I>("channel_count 2^32-1", id, Identify, [](I* r) {
        r->mutable_recording()->set_channel_count(4294967295u);
      }, kInvalid, "recording.channel_count", "must be <= 64"),
      Make<I>("m = N", id, Identify, [](I* r) { r->set_max_lag(200); },
              kInvalid, "recording.trials[0].data", "at least"),
      Make<I>("m = 10^9", id, Identify, [](I* r) { r->set_max_lag(1000000000); },
              kInvalid, "max_lag", "must be <="),
      Make<I>("zero dt", id, Identify, [](I* r) { r->mutable_recording()->set_sample_period_s(0); },
              kInvalid, "recording.sample_period_s", "finite and > 0"),
      Make<I>("negative zero dt", id, Identify,
              [](I* r) { r->mutable_recording()->set_sample_period_s(-0.0); },
              kInvalid, "recording.sample_period_s", "finite and > 0"),
      Make<I>("NaN dt", id, Identify,
              [](I* r) { r->mutable_recording()->set_sample_period_s(kNaN); },
              kInvalid, "recording.sample_period_s", "finite and > 0"),
      Make<I>("infinite dt", id, Identify,
              [](I* r) { r->mutable_recording()->set_sample_period_s(kInf); },
              kInvalid, "recording.sample_period_s", "finite and > 0"),
      Make<I>("exploding data", id, Identify, [](I* r) {
        double x = 1.0;
        for (double& v : *r->mutable_recording()->mutable_trials(0)->mutable_data()) {
          v = x;
          x = std::min(x * 10.0, 1e300);
        }
      }, Code::kFailedPrecondition, "recording.trials", "overflowed; rescale the data"),
      Make<I>("H with NaN", id, Identify, [](I* r) {
        *r->mutable_measurement_matrix() = Mat(2, 2, {1, 0, kNaN, 1});
      }, kInvalid, "measurement_matrix.data", "finite"),
      Make<I>("H zero", id, Identify, [](I* r) {
        *r->mutable_measurement_matrix() = Mat(2, 2, {0, 0, 0, 0});
      }, kInvalid, "measurement_matrix", "invertible"),
      Make<I>("H diagonal condition 1e13", id, Identify, [](I* r) {
        *r->mutable_measurement_matrix() = Mat(2, 2, {1, 0, 0, 1e-13});
      }, kInvalid, "measurement_matrix", "sigma_min / sigma_max > 1e-12"),
      Make<I>("H 65536 x 65536 without data", id, Identify, [](I* r) {
        *r->mutable_measurement_matrix() = Mat(65536, 65536, {});
      }, kInvalid, "measurement_matrix", "<= 4096"),
      Make<I>("unicode channel names, one too many", id, Identify, [](I* r) {
        for (int i = 0; i < 3; ++i) r->mutable_recording()->add_channel_names(kUnicodeGarbage);
      }, kInvalid, "recording.channel_names", "channel_count names"),
      Make<I>("10001 trials", id, Identify, [](I* r) {
        auto* rec = r->mutable_recording();
        rec->clear_trials();
        for (int i = 0; i < 10001; ++i) {
          auto* t = rec->add_trials();
          for (int k = 0; k < 4; ++k) t->add_data(k);
        }
      }, kInvalid, "recording.trials", "at most 10000"),
      Make<I>("constant data", id, Identify, [](I* r) { FillData(r->mutable_recording(), 0.25); },
              kInvalid, "recording.trials", "zero at every lag"),
      Make<I>("denormal data", id, Identify,
              [](I* r) { FillData(r->mutable_recording(), kDenormal); },
              kInvalid, "recording.trials", "zero at every lag"),
      Make<I>("jackknife of one trial", id, Identify, [](I* r) {
        r->mutable_recording()->mutable_trials()->DeleteSubrange(1, 2);
        r->set_jackknife(true);
      }, kInvalid, "jackknife", "at least 2 trials"),

      // DesignLqr
      Make<L>("non-square A", lqr, Lqr, [](L* r) {
        *r->mutable_state_matrix() = Mat(2, 3, {0, 1, 0, 0, 0, 1});
      }, kInvalid, "state_matrix", "square"),
      Make<L>("A 65 x 65", lqr, Lqr, [](L* r) {
        *r->mutable_state_matrix() = Mat(65, 65, std::vector<double>(65 * 65, 0.0));
      }, kInvalid, "state_matrix", "at most 64 x 64"),
      Make<L>("A with Inf", lqr, Lqr, [](L* r) { r->mutable_state_matrix()->set_data(1, kInf); },
              kInvalid, "state_matrix.data", "finite"),
      Make<L>("negative R", lqr, Lqr, [](L* r) { r->mutable_input_weight()->set_data(0, -1); },
              kInvalid, "input_weight", "positive definite"),
      Make<L>("indefinite Q", lqr, Lqr, [](L* r) { r->mutable_state_weight()->set_data(0, -1); },
              kInvalid, "state_weight", "positive semi-definite"),
      Make<L>("discrete, negative dt", lqr, Lqr, [](L* r) {
        r->set_time_domain(v1::TIME_DOMAIN_DISCRETE);
        r->set_sample_period_s(-0.01);
      }, kInvalid, "sample_period_s", "only applies to the double pendulum"),
      Make<L>("absurd A 1e300", lqr, Lqr, [](L* r) {
        *r->mutable_state_matrix() = Mat(2, 2, {1e300, 1e300, -1e300, 1e300});
      }, kInvalid, "input_matrix", "stabilizable"),
      Make<L>("unknown time domain", lqr, Lqr,
              [](L* r) { r->set_time_domain(static_cast<v1::TimeDomain>(77)); },
              kInvalid, "time_domain", "unknown enum value"),

      // SimulateTrials
      Make<S>("1-sample trials", sim, Simulate, [](S* r) { r->set_samples_per_trial(1); },
              kInvalid, "samples_per_trial", "must be >= 2"),
      Make<S>("no trials", sim, Simulate, [](S* r) { r->set_trial_count(0); },
              kInvalid, "trial_count", "must be in [1, 1e5]"),
      Make<S>("4e9 x 4e9 samples", sim, Simulate, [](S* r) {
        r->set_trial_count(4000000000u);
        r->set_samples_per_trial(4000000000u);
      }, kInvalid, "samples_per_trial", "trial_count * samples_per_trial"),
      Make<S>("pendulum 2^31 x 2^31 samples (x 4 channels wraps to 0)", sim, Simulate, [](S* r) {
        r->mutable_pendulum();  // clears scalar
        r->set_trial_count(1u << 31);
        r->set_samples_per_trial(1u << 31);
      }, kInvalid, "samples_per_trial", "trial_count * samples_per_trial"),
      Make<S>("NaN noise", sim, Simulate,
              [](S* r) { r->mutable_scalar()->set_process_noise_sd(kNaN); },
              kInvalid, "scalar.process_noise_sd", "finite and > 0"),
      Make<S>("negative dt", sim, Simulate, [](S* r) { r->set_sample_period_s(-1); },
              kInvalid, "sample_period_s", "finite and > 0"),
      Make<S>("no model", sim, Simulate, [](S* r) { r->clear_scalar(); },
              kInvalid, "model", "one of scalar or pendulum"),

      // FitDelayedPd
      Make<F>("no trials", fit, DampedReleaseRecovery, [](F* r) { r->clear_trials(); },
              kInvalid, "trials", "at least one trial"),
      Make<F>("1-sample trial", fit, DampedReleaseRecovery,
              [](F* r) { r->mutable_trials(0)->mutable_tilt_rad()->Truncate(1); },
              kInvalid, "trials[0].tilt_rad", "at least 16 samples"),
      Make<F>("zero dt", fit, DampedReleaseRecovery, [](F* r) { r->set_sample_period_s(0); },
              kInvalid, "sample_period_s", "finite and > 0"),
      Make<F>("negative dt", fit, DampedReleaseRecovery, [](F* r) { r->set_sample_period_s(-0.01); },
              kInvalid, "sample_period_s", "finite and > 0"),
      Make<F>("markers x and z differ", fit, DampedReleaseRecovery, [](F* r) {
        auto* t = r->mutable_trials(0);
        t->clear_tilt_rad();
        for (int i = 0; i < 5 * 100; ++i) t->mutable_markers()->add_x(0.01 * i);
        for (int i = 0; i < 5 * 99; ++i) t->mutable_markers()->add_z(0.01 * i);
      }, kInvalid, "trials[0].markers.z", "as many values as x"),
      Make<F>("tilt and markers", fit, DampedReleaseRecovery, [](F* r) {
        for (int i = 0; i < 5 * 100; ++i) {
          r->mutable_trials(0)->mutable_markers()->add_x(0.01 * i);
          r->mutable_trials(0)->mutable_markers()->add_z(0.01 * i);
        }
      }, kInvalid, "trials[0].markers", "not both"),
      Make<F>("NaN a", fit, DampedReleaseRecovery, [](F* r) { r->set_a_per_s2(kNaN); },
              kInvalid, "a_per_s2", "finite"),
      Make<F>("absurd a 1e300", fit, DampedReleaseRecovery, [](F* r) { r->set_a_per_s2(1e300); },
              kInvalid, "trials[0].tilt_rad", "ends before the fit window"),
      Make<F>("absurd window 1e300 s", fit, DampedReleaseRecovery, [](F* r) { r->set_fit_window_s(1e300); },
              kInvalid, "trials[0].tilt_rad", "ends before the fit window"),
      Make<F>("constant tilt", fit, DampedReleaseRecovery, [](F* r) { FillTilt(r, 0.01); },
              kInvalid, "trials[0].tilt_rad", ""),
      Make<F>("exploding tilt", fit, DampedReleaseRecovery, [](F* r) {
        double x = 1e-3;
        for (double& v : *r->mutable_trials(0)->mutable_tilt_rad()) v = (x = std::min(x * 2, 1e300));
      }, kInvalid, "trials[0].tilt_rad", ""),
      Make<F>("unknown direction", fit, DampedReleaseRecovery,
              [](F* r) { r->mutable_trials(0)->set_direction(static_cast<v1::PushDirection>(9)); },
              kInvalid, "trials[0].direction", "unknown enum value"),

      // AnalyzeDelayStability
      Make<D>("absurd tau 1e300", delay, Delay, [](D* r) { r->set_tau_s(1e300); },
              kInvalid, "tau_s", "a * tau^2 must be <"),
      Make<D>("denormal tau", delay, Delay, [](D* r) { r->set_tau_s(kDenormal); },
              kInvalid, "tau_s", ""),
      Make<D>("NaN tau", delay, Delay, [](D* r) { r->set_tau_s(kNaN); },
              kInvalid, "tau_s", "finite"),
      Make<D>("negative tau", delay, Delay, [](D* r) { r->set_tau_s(-0.2); },
              kInvalid, "tau_s", "> 0"),
      Make<D>("NaN a", delay, Delay, [](D* r) { r->set_a_per_s2(kNaN); },
              kInvalid, "a_per_s2", "finite"),
      Make<D>("21 roots per point", delay, Delay, [](D* r) { r->set_roots_per_point(21); },
              kInvalid, "roots_per_point", "must be <= 20"),
      Make<D>("10001 points", delay, Delay, [](D* r) {
        for (int i = 0; i < 10001; ++i) r->add_points()->set_p_per_s2(1.0);
      }, kInvalid, "points", "at most 10000"),
      Make<D>("absurd gain 1e300", delay, Delay, [](D* r) {
        auto* p = r->add_points();
        p->set_p_per_s2(1e300);
        p->set_d_per_s(1e300);
      }, kInvalid, "points[0].p_per_s2", ""),
      Make<D>("grid of one column", delay, Delay, [](D* r) { SetGrid(r, 1, 10); },
              kInvalid, "grid.p_count", "must be in [2, 4000]"),
      Make<D>("grid 4001 rows", delay, Delay, [](D* r) { SetGrid(r, 10, 4001); },
              kInvalid, "grid.d_count", "must be in [2, 4000]"),
      Make<D>("grid reversed", delay, Delay, [](D* r) { SetGrid(r, 10, 10, 5.0, 0.5); },
              kInvalid, "grid.p_max_per_s2", "p_min < p_max"),
      Make<D>("grid infinite", delay, Delay, [](D* r) { SetGrid(r, 10, 10, 0.5, kInf); },
              kInvalid, "grid.p_max_per_s2", "finite"),
      Make<D>("grid 4000 x 4000", delay, Delay, [](D* r) { SetGrid(r, 4000, 4000); },
              kInvalid, "grid", "p_count * d_count must be <= 250000"),
      Make<D>("unknown sensitivity mode", delay, Delay,
              [](D* r) { r->set_sensitivity_mode(static_cast<v1::SensitivityMode>(42)); },
              kInvalid, "sensitivity_mode", "unknown enum value"),

      // AnalyzeStrategies
      Make<K>("negative mu", kuo, Strategies, [](K* r) { r->set_mu(-0.1); },
              kInvalid, "mu", "0 <= mu < 1"),
      Make<K>("absurd sigma 1e300", kuo, Strategies, [](K* r) { r->set_sigma(1e300); },
              kInvalid, "sigma", "(0, 1e6]"),
      Make<K>("NaN mu", kuo, Strategies, [](K* r) { r->set_mu(kNaN); },
              kInvalid, "mu", "0 <= mu < 1"),
      Make<K>("duration 601 s", kuo, Strategies, [](K* r) { r->set_duration_s(601); },
              kInvalid, "duration_s", "must be <= 600 s"),
      Make<K>("10^-9 s sample period", kuo, Strategies, [](K* r) { r->set_sample_period_s(1e-9); },
              kInvalid, "sample_period_s", "<= 1e6 samples"),
      Make<K>("three initial angles", kuo, Strategies, [](K* r) { r->add_initial_angles_rad(0.1); },
              kInvalid, "initial_angles_rad", "[ankle, hip]"),

      // FitStrategyObjectives
      Make<O>("no recording", kfit, StrategyFit, [](O* r) { r->clear_recording(); },
              kInvalid, "recording", "is required"),
      Make<O>("unicode channel names", kfit, StrategyFit, [](O* r) {
        r->mutable_recording()->add_channel_names(kUnicodeGarbage);
        r->mutable_recording()->add_channel_names("theta_hip");
      }, kInvalid, "recording.channel_names", "theta_ank"),

      // AssessBalance
      Make<A>("no source", assess, Assess, [](A* r) { r->clear_cop(); },
              kInvalid, "source", "exactly one of"),
      Make<A>("no unit", assess, Assess, [](A* r) { r->mutable_cop()->clear_unit(); },
              kInvalid, "cop.unit", "is required"),
      Make<A>("unicode unit", assess, Assess,
              [](A* r) { r->mutable_cop()->set_unit(kUnicodeGarbage); },
              kInvalid, "cop.unit", "must be \"m\", \"cm\" or \"mm\""),
      Make<A>("ml shorter than ap", assess, Assess,
              [](A* r) { r->mutable_cop()->mutable_trials(0)->mutable_ml()->Truncate(999); },
              kInvalid, "cop.trials[0].ml", "as many samples as ap"),
      Make<A>("three IMU sensors", assess, Assess, [](A* r) {
        auto* imu = r->mutable_imu();
        imu->set_sample_period_s(0.01);
        auto* t = imu->add_trials();
        for (int i = 0; i < 3; ++i) t->add_sensors();
      }, kInvalid, "imu.trials[0].sensors", "one or two sensors"),

      // LookupResult
      Make<v1::LookupResultRequest>("unicode method name", "LookupResult", Lookup,
          [](v1::LookupResultRequest* r) { r->set_method(kUnicodeGarbage); },
          kInvalid, "method", "must name a method"),
      Make<v1::LookupResultRequest>("unicode cache key", "LookupResult", Lookup,
          [](v1::LookupResultRequest* r) { r->set_cache_key(kUnicodeGarbage); },
          kInvalid, "cache_key", "32 lower-case hex digits"),
  };
}

std::vector<RestCase> RestCases() {
  const std::string valid = server::EncodeJson(Identify());
  const std::string binary = Identify().SerializeAsString();
  const std::string id = "/v1:identifySystem";
  const std::string json = "application/json", proto = "application/x-protobuf";
  const std::string bad = "INVALID_ARGUMENT";
  std::string deep_objects;
  for (int i = 0; i < 100000; ++i) deep_objects += "{\"recording\":";
  const std::string deep_in_data =
      "{\"recording\":{\"trials\":[{\"data\":" + std::string(100000, '[') + "1";
  return {
      {"truncated inside a number", id, json, valid.substr(0, valid.find("\"data\":[") + 12), 400,
       bad, "body", ""},
      {"truncated inside a string escape", id, json, "{\"recording\":{\"channelNames\":[\"\\u12",
       400, bad, "body", ""},
      {"truncated binary protobuf", id, proto, binary.substr(0, binary.size() / 2), 400, bad,
       "body", "valid binary protobuf"},
      {"10^5 nested objects", id, json, deep_objects, 400, bad, "body", ""},
      {"10^5 nested arrays at the top", id, json, std::string(100000, '['), 400, bad, "body", ""},
      {"10^5 nested arrays in data", id, json, deep_in_data, 400, bad, "", ""},
      {"empty JSON body", id, json, "", 400, bad, "body", ""},
      {"trailing garbage", id, json, valid + "garbage", 400, bad, "body", ""},
      {"two objects", id, json, valid + valid, 400, bad, "body", ""},
      {"number overflows a double", id, json,
       "{\"recording\":{\"channelCount\":1,\"samplePeriodS\":1e400}}", 400, bad,
       "recording.sample_period_s", "beyond the range of a double"},
      {"number overflows a double in an array", id, json,
       "{\"recording\":{\"channelCount\":1,\"samplePeriodS\":0.01,\"trials\":[{\"data\":[1,-1e999]}]}}",
       400, bad, "recording.trials[0].data", "beyond the range of a double"},
      {"negative channel count", id, json, "{\"recording\":{\"channelCount\":-1}}", 400, bad,
       "recording.channel_count", ""},
      {"fractional channel count", id, json, "{\"recording\":{\"channelCount\":2.5}}", 400, bad,
       "recording.channel_count", ""},
      {"channel count 2^64", id, json, "{\"recording\":{\"channelCount\":18446744073709551616}}",
       400, bad, "recording.channel_count", "integer in range"},
      {"boolean for a number", id, json, "{\"maxLag\":true}", 400, bad, "max_lag", ""},
      {"field given twice", id, json, "{\"maxLag\":3,\"max_lag\":null}", 400, bad, "max_lag",
       "more than once"},
      {"invalid UTF-8 in a string", id, json,
       "{\"recording\":{\"channelNames\":[\"\xc3\x28\xff\"]}}", 400, bad, "", ""},
      {"lone surrogate escape", "/v1:lookupResult", json,
       "{\"method\":\"\\ud800\",\"cacheKey\":\"x\"}", 400, bad, "", ""},
      {"NUL bytes in JSON", id, json, std::string("{\"recording\0\":{}}", 17), 400, bad, "", ""},
      {"no Content-Type", id, "", valid, 415, bad, "Content-Type", "unsupported media type"},
      {"text/plain", id, "text/plain", valid, 415, bad, "Content-Type", "unsupported media type"},
      {"CSV to a method without CSV", id, "text/csv", "1,2\n3,4\n", 415, bad, "Content-Type",
       "unsupported media type"},
      {"CSV of unicode garbage", "/v1:assessBalance", "text/csv",
       kUnicodeGarbage + "," + kUnicodeGarbage + "\n\xff\xfe,1\n", 400, bad, "", ""},
      {"JSON to the NDJSON stream as form data", "/v1:scoreCohort",
       "application/x-www-form-urlencoded", "a=b", 415, bad, "Content-Type", ""},
  };
}

std::vector<GrpcBytesCase> GrpcBytesCases() {
  const std::string binary = Identify().SerializeAsString();
  std::string bad_utf8 = Identify().SerializeAsString();
  {  // field 1 (recording) with a channel_names entry of invalid UTF-8
    v1::IdentifySystemRequest r = Identify();
    r.mutable_recording()->add_channel_names("x");
    r.mutable_recording()->add_channel_names("y");
    bad_utf8 = r.SerializeAsString();
    const size_t at = bad_utf8.find("\x01x");
    if (at != std::string::npos) bad_utf8[at + 1] = '\xff';
  }
  return {
      {"garbage bytes", "IdentifySystem", std::string("\xff\xff\xff\xff", 4), Code::kInvalidArgument,
       "request", "must be a valid binary protobuf"},
      {"truncated message", "IdentifySystem", binary.substr(0, binary.size() / 2),
       Code::kInvalidArgument, "request", "must be a valid binary protobuf"},
      {"invalid UTF-8 in a string field", "IdentifySystem", bad_utf8, Code::kInvalidArgument,
       "request", "must be a valid binary protobuf"},
      {"unknown method", "NoSuchMethod", binary, Code::kUnimplemented, "", ""},
  };
}

std::vector<NdjsonCase> NdjsonCases() {
  v1::CohortRequest item;
  *item.mutable_identify_system() = Identify();
  const std::string good = server::EncodeJson(item);
  std::string deep;
  for (int i = 0; i < 100000; ++i) deep += "{\"identifySystem\":";
  return {
      {"a line that is not JSON", good + "\nnot json\n" + good + "\n", 1, Code::kInvalidArgument,
       "lines[1]", "must be a valid"},
      {"a line nested 10^5 deep", deep + "\n", 0, Code::kInvalidArgument, "lines[0]",
       "must be a valid"},
      {"an item without a request", "{\"correlationId\":\"" + kUnicodeGarbage + "\"}\n", 0,
       Code::kInvalidArgument, "request", "exactly one of"},
      {"a truncated last line", good + "\n" + good.substr(0, good.size() / 3), 1,
       Code::kInvalidArgument, "lines[1]", "must be a valid"},
  };
}

std::vector<RawHttpCase> RawHttpCases() {
  const std::string post = "POST /v1:identifySystem HTTP/1.1\r\nHost: x\r\n"
                           "Content-Type: application/json\r\n";
  return {
      {"huge declared Content-Length", post + "Content-Length: 1000000000000000\r\n\r\n{}", false,
       413, "RESOURCE_EXHAUSTED"},
      {"Content-Length not a number", post + "Content-Length: abc\r\n\r\n{}", false, 400,
       "INVALID_ARGUMENT"},
      {"negative Content-Length", post + "Content-Length: -5\r\n\r\n{}", false, 400,
       "INVALID_ARGUMENT"},
      {"chunked body to a unary method", post + "Transfer-Encoding: chunked\r\n\r\n2\r\n{}\r\n0\r\n\r\n",
       false, 411, "INVALID_ARGUMENT"},
      {"bad chunk size", post + "Transfer-Encoding: chunked\r\n\r\nzz\r\n{}\r\n0\r\n\r\n", false,
       411, "INVALID_ARGUMENT"},
      {"two Content-Length headers", post + "Content-Length: 2\r\nContent-Length: 40\r\n\r\n{}",
       false, 400, "INVALID_ARGUMENT"},
      {"Content-Length and chunked", post + "Content-Length: 2\r\nTransfer-Encoding: chunked\r\n\r\n{}",
       false, 400, "INVALID_ARGUMENT"},
      {"Content-Length beyond 2^64", post + "Content-Length: 99999999999999999999999\r\n\r\n{}",
       false, 413, "RESOURCE_EXHAUSTED"},
      {"garbage request line", "GARBAGE\r\n\r\n", false, 400, "INVALID_ARGUMENT"},
      {"64 KiB header line", post + "X-Junk: " + std::string(65536, 'a') + "\r\n\r\n", false, 400,
       "INVALID_ARGUMENT"},
      {"hang up after headers", post + "Content-Length: 100000\r\n\r\n", true, 0, ""},
      {"hang up mid-body", post + "Content-Length: 100000\r\n\r\n{\"recording\":{\"chan", true, 0,
       ""},
  };
}

}  // namespace balance::e2e
