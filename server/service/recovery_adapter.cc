// FitDelayedPd -> core/recovery (Zelei et al. 2021 eq. 11: tau sweep with
// closed-form (p, d), optional Ceres refinement; subject summary with the
// t-tests of Tables 1-2) + core/delay ((p*, d*), (p^, d^)). Normalize
// checks proto shapes, limits, enum values and the window start against the
// recording length; finiteness, the marker geometry of eq. (9), the body
// and the window are the core's checks, mapped by RecoveryArguments().
#include <cmath>

#include "balance/v1/delay.pb.h"
#include "core/common/check.h"
#include "server/service/method.h"
#include "server/service/qualified_call.h"
#include "server/service/validation.h"

#include "core/recovery/pendulum_model.h"
#include "core/recovery/recovery_fit.h"
#include "core/recovery/subject_summary.h"
#include "core/recovery/tilt_angle.h"

namespace balance::server {
namespace {

using balance::v1::FitDelayedPdRequest;
using balance::v1::FitDelayedPdResponse;

constexpr int kMarkers = 5;  // ankle, knee, hip, shoulder, head (eq. 9)

// Shape of the marker arrays (finiteness and the "above the ankle" rule of
// eq. (9) are ComputeTiltAngle's).
void CheckMarkers(const balance::v1::SagittalMarkers& m, const std::string& field,
                  Violations* v) {
  if (m.x_size() != m.z_size()) {
    v->Add(Path(field, "z"), "must have as many values as x");
    return;
  }
  if (m.x_size() % kMarkers != 0) {
    v->Add(Path(field, "x"), "must hold 5 values (ankle, knee, hip, shoulder, head) per sample");
    return;
  }
  if (m.x_size() / kMarkers < 16) v->Add(Path(field, "x"), "needs at least 16 samples");
}

// A given window start (t1_s or release_time_s) must leave the delay range
// of history before it and the fit window after it, so that the error names
// the start rather than the samples.
void CheckWindowStart(const FitDelayedPdRequest& r, const balance::v1::RecoveryTrial& t,
                      const std::string& field, Violations* v) {
  constexpr double kDelayRangeS = 0.4;  // tau sweep [0, 0.4] s (Zelei et al. 2021, Methods)
  const bool release = t.release_time_s() > 0;
  const double start = release ? t.release_time_s() : t.t1_s();
  const double period = r.sample_period_s();
  if (!(start > 0) || !(period > 0) || !std::isfinite(period)) return;
  const std::string name = Path(field, release ? "release_time_s" : "t1_s");
  const int samples = t.has_markers() ? t.markers().x_size() / kMarkers : t.tilt_rad_size();
  const double duration = period * (samples - 1);
  const double window = r.fit_window_s();  // defaulted by Normalize before this
  if (start < kDelayRangeS) {
    v->Add(name, "needs at least 0.4 s of recording before it (the delayed history of the "
                 "tau range [0, 0.4] s)");
  } else if (start + window > duration + 0.5 * period) {
    v->Add(name, "plus fit_window_s must not pass the end of the recording");
  }
}

Status Normalize(FitDelayedPdRequest* r, const ServiceLimits& limits) {
  Violations v;
  if (r->fit_window_s() == 0) r->set_fit_window_s(10.0);  // t_p of the paper
  if (r->trials_size() == 0) v.Add("trials", "must hold at least one trial");
  if (static_cast<uint32_t>(r->trials_size()) > limits.max_trials) {
    v.Add("trials", "must hold at most " + std::to_string(limits.max_trials) + " trials");
  }
  uint64_t total = 0;
  for (int i = 0; i < r->trials_size() && v.empty(); ++i) {
    const auto& t = r->trials(i);
    const std::string field = Index("trials", i);
    if (t.has_markers()) {
      if (t.tilt_rad_size() != 0) {
        v.Add(Path(field, "markers"), "give either tilt_rad or markers, not both");
      }
      total += static_cast<uint64_t>(t.markers().x_size()) + t.markers().z_size();
      CheckMarkers(t.markers(), Path(field, "markers"), &v);
    } else {
      total += t.tilt_rad_size();
      if (t.tilt_rad_size() < 16) v.Add(Path(field, "tilt_rad"), "needs at least 16 samples");
    }
    if (!balance::v1::PushDirection_IsValid(t.direction())) {
      v.Add(Path(field, "direction"), "unknown enum value");
    }
    CheckNonNegative(t.t1_s(), Path(field, "t1_s"), &v);
    CheckNonNegative(t.release_time_s(), Path(field, "release_time_s"), &v);
    CheckWindowStart(*r, t, field, &v);
    if (t.t1_s() > 0 && t.release_time_s() > 0) {
      v.Add(Path(field, "release_time_s"), "give either t1_s or release_time_s, not both");
    }
    if (t.release_time_s() > 0 && r->joint_refinement()) {
      v.Add(Path(field, "release_time_s"),
            "the force-release model is fitted by output error: joint_refinement must be false");
    }
  }
  if (total > limits.max_total_values) v.Add("trials", "too many samples in total");
  // The time axis is built here from sample_period_s, so the core sees
  // only its consequences (recording.time_s).
  CheckPositive(r->sample_period_s(), "sample_period_s", &v);
  CheckNonNegative(r->a_per_s2(), "a_per_s2", &v);  // 0 = from the body
  if (r->a_per_s2() != 0 && r->has_body()) {
    r->clear_body();  // a given directly: the body does not matter (same key)
  }
  return v.ToStatus();
}

namespace rc = balance::recovery;

void Stats(const rc::DirectionalStats& s, balance::v1::Statistics* out) {
  out->set_mean(s.both.mean);
  out->set_sd(s.both.sd);
  out->set_median(s.both.median);
  out->set_iqr(s.both.iqr);
}

Status Compute(const FitDelayedPdRequest& r, FitDelayedPdResponse* out,
               const CallContext& ctx) {
  double a = r.a_per_s2();
  if (a == 0) {
    rc::SubjectBody body;
    body.mass_kg = r.body().mass_kg();
    body.height_m = r.body().height_m();
    if (r.body().com_height_m() != 0) body.com_height_m = r.body().com_height_m();  // 0 = default
    a = rc::ComputeInvertedPendulum(body).a;  // eq. (4); names body.*
  }
  out->set_a_per_s2(a);
  rc::RecoveryFitOptions options;
  options.window.fit_duration_s = r.fit_window_s();
  options.refine_continuously = r.joint_refinement();
  std::vector<rc::TrialEstimate> estimates;
  for (int i = 0; i < r.trials_size(); ++i) {
    if (ctx.IsCancelled()) return Status(Code::kCancelled, "cancelled");
    const auto& t = r.trials(i);
    const std::string trial = Index("trials", i);
    const std::string field = Path(trial, t.has_markers() ? "markers" : "tilt_rad");
    rc::RecoveryRecording rec;
    if (t.has_markers()) {
      using RowMajor = Eigen::Matrix<double, Eigen::Dynamic, kMarkers, Eigen::RowMajor>;
      const Eigen::Index n = t.markers().x_size() / kMarkers;
      // x, z of trial i: "trials[i].markers.x" / ".z".
      rec.theta_rad = QualifiedCall(Prefixed(Path(trial, "markers")), [&] {
        return rc::ComputeTiltAngle(Eigen::Map<const RowMajor>(t.markers().x().data(), n, kMarkers),
                                    Eigen::Map<const RowMajor>(t.markers().z().data(), n, kMarkers));
      });
    } else {
      rec.theta_rad = Eigen::Map<const Eigen::VectorXd>(t.tilt_rad().data(), t.tilt_rad_size());
    }
    const Eigen::Index samples = rec.theta_rad.size();
    rec.time_s = Eigen::VectorXd::LinSpaced(samples, 0.0, r.sample_period_s() * (samples - 1));
    rc::RecoveryFitOptions o = options;
    if (t.t1_s() > 0) o.window.max_excursion_time_s = t.t1_s();
    if (t.release_time_s() > 0) {
      o.window.max_excursion_time_s = t.release_time_s();
      o.start_model = rc::FitStartModel::kForceRelease;
    }
    // FitRecovery's arguments are per trial: the recording is trial i's
    // tilt (or markers), the window start its t1_s / release_time_s, and
    // the delay range needs history before that start.
    const std::string start =
        Path(trial, t.release_time_s() > 0 ? "release_time_s" : t.t1_s() > 0 ? "t1_s" : "");
    const bool given_start = t.release_time_s() > 0 || t.t1_s() > 0;
    // Anything else the fit names but a and the options (the recording,
    // the prepared signals and windows derived from it) is trial i's data.
    const auto per_trial = [&](const std::string& arg) -> std::string {
      if (arg == "options.max_excursion_time_s" || arg == "options.window.max_excursion_time_s") {
        return start;
      }
      if (arg == "options.tau_max_s") return given_start ? start : field;
      if (arg == "a" || arg.rfind("options", 0) == 0) return arg;
      return field;
    };
    const rc::RecoveryFit fit =
        QualifiedCall(per_trial, [&] { return rc::FitRecovery(rec, a, o); });
    auto* f = out->add_fits();
    f->set_p_per_s2(fit.p);
    f->set_d_per_s(fit.d);
    f->set_tau_s(fit.tau_s);
    f->set_residual(fit.residual);
    f->set_r_squared(fit.r_squared);
    f->set_outside_stable_region(fit.outside_stable_region);
    f->set_held_reference_rad(fit.held_reference_rad);
    if (fit.outside_stable_region) {
      out->mutable_metadata()->add_warnings(field + ": fitted (p, d) is outside the stable region");
    }
    // The output-error residual of a right model is the tilt noise (RMS
    // within ~10 %, docs/recovery.md); far above it the model or the given
    // window start (e.g. a late release trigger) does not fit. The floor
    // keeps noise-free data quiet.
    if (fit.refinement_method == rc::RecoveryRefinement::kOutputError &&
        fit.output_error.rms_rad > std::max(2.0 * fit.noise_sd_rad, 1e-5)) {
      out->mutable_metadata()->add_warnings(
          field + ": the model leaves a residual of " + std::to_string(fit.output_error.rms_rad) +
          " rad RMS, over twice the noise SD estimated from the settled tail (" +
          std::to_string(fit.noise_sd_rad) + " rad): check the window start and the recording");
    }
    rc::TrialEstimate e;
    e.direction = t.direction() == balance::v1::PUSH_DIRECTION_AP
                      ? rc::PerturbationDirection::kAnteroPosterior
                      : rc::PerturbationDirection::kPosteroAnterior;
    e.tau_s = fit.tau_s;
    e.p = fit.p;
    e.d = fit.d;
    estimates.push_back(e);
  }
  if (estimates.size() < 2) {
    out->mutable_metadata()->add_warnings("summary: needs at least 2 trials");
    return Status::Ok();
  }
  rc::SubjectSummary s;
  try {
    s = rc::SummarizeSubject(a, estimates);
  } catch (const balance::InvalidInput& e) {
    out->mutable_metadata()->add_warnings(std::string("summary: ") + e.what());
    return Status::Ok();
  }
  auto* sum = out->mutable_summary();
  Stats(s.tau_s, sum->mutable_tau_s());
  Stats(s.p, sum->mutable_p_per_s2());
  Stats(s.d, sum->mutable_d_per_s());
  sum->mutable_fastest()->mutable_point()->set_p_per_s2(s.fastest.p);
  sum->mutable_fastest()->mutable_point()->set_d_per_s(s.fastest.d);
  sum->mutable_fastest()->set_gamma_per_s(s.fastest.gamma);
  auto* c = sum->mutable_closest();
  c->mutable_point()->set_p_per_s2(s.closest.p);
  c->mutable_point()->set_d_per_s(s.closest.d);
  c->set_distance_dimensionless(s.closest.distance_dimensionless);
  c->set_branch(s.closest.branch == balance::delay::SeparationBranch::kUpper
                    ? balance::v1::SEPARATION_BRANCH_UPPER
                    : balance::v1::SEPARATION_BRANCH_LOWER);
  c->set_gamma_per_s(s.closest.gamma);
  // Hypothesis H3 of Zelei et al. 2021 is p^ > p* and d^ > d* (ClosestSeparationPoint::h3_upper);
  // the branch by root structure is reported beside it because the two
  // differ near the top end of the upper branch.
  c->set_h3_upper(s.closest.h3_upper);
  sum->set_h1_p_value_p(s.h1_p.p_value);
  sum->set_h1_p_value_d(s.h1_d.p_value);
  sum->set_h2_p_value_p(s.h2_p.p_value);
  sum->set_h2_p_value_d(s.h2_d.p_value);
  if (s.pa_vs_ap_tau) sum->set_pa_ap_p_value_tau(s.pa_vs_ap_tau->p_value);
  if (s.pa_vs_ap_p) sum->set_pa_ap_p_value_p(s.pa_vs_ap_p->p_value);
  if (s.pa_vs_ap_d) sum->set_pa_ap_p_value_d(s.pa_vs_ap_d->p_value);
  return Status::Ok();
}

// ComputeInvertedPendulum names body.*; FitRecovery's per-trial arguments
// are qualified in Compute as "trials[i].<field>"; its window options
// (DetectRecoveryWindow's "options.fit_duration_s") are the request's.
ArgumentMap RecoveryArguments() {
  return ArgumentMap{
      {"trials", "trials"},
      {"body", "body"},
      {"a", "a_per_s2"},
      {"options.fit_duration_s", "fit_window_s"},
      {"options.window.fit_duration_s", "fit_window_s"},
  };
}

}  // namespace

MethodSpec FitDelayedPdMethod() {
  MethodSpec m = MakeMethod<FitDelayedPdRequest, FitDelayedPdResponse>(
      "FitDelayedPd", "core/recovery + core/delay",
      "trials", &Normalize, &Compute);
  m.arguments = RecoveryArguments();
  return m;
}

}  // namespace balance::server
