#include "core/recovery/subject_summary.h"

#include <cmath>
#include <iomanip>
#include <sstream>

#include "core/common/check.h"
#include "core/delay/rightmost_roots.h"

namespace balance::recovery {

namespace {

Eigen::VectorXd Select(const std::vector<TrialEstimate>& trials,
                       double TrialEstimate::*field,
                       std::optional<PerturbationDirection> direction) {
  std::vector<double> values;
  for (const TrialEstimate& t : trials) {
    if (!direction || t.direction == *direction) values.push_back(t.*field);
  }
  return Eigen::Map<const Eigen::VectorXd>(values.data(),
                                           static_cast<Eigen::Index>(values.size()));
}

DirectionalStats DescribeField(const std::vector<TrialEstimate>& trials,
                               double TrialEstimate::*field,
                               QuantileMethod method) {
  DirectionalStats s;
  s.both = Describe(Select(trials, field, std::nullopt), method);
  const Eigen::VectorXd pa =
      Select(trials, field, PerturbationDirection::kPosteroAnterior);
  const Eigen::VectorXd ap =
      Select(trials, field, PerturbationDirection::kAnteroPosterior);
  if (pa.size() >= 2) s.pa = Describe(pa, method);
  if (ap.size() >= 2) s.ap = Describe(ap, method);
  return s;
}

std::optional<TTestResult> PaVsAp(const std::vector<TrialEstimate>& trials,
                                  double TrialEstimate::*field, double alpha) {
  const Eigen::VectorXd pa =
      Select(trials, field, PerturbationDirection::kPosteroAnterior);
  const Eigen::VectorXd ap =
      Select(trials, field, PerturbationDirection::kAnteroPosterior);
  if (pa.size() < 2 || ap.size() < 2) return std::nullopt;
  return WelchTTest(pa, ap, alpha);
}

}  // namespace

const char* ToString(PerturbationDirection direction) {
  switch (direction) {
    case PerturbationDirection::kPosteroAnterior:
      return "PA";
    case PerturbationDirection::kAnteroPosterior:
      return "AP";
  }
  return "unknown";
}

bool SubjectSummaryOptions::IsValid(std::string* error) const {
  if (!std::isfinite(significance_level) || significance_level <= 0.0 ||
      significance_level >= 1.0) {
    if (error != nullptr) *error = "significance_level must be in (0, 1)";
    return false;
  }
  return true;
}

SubjectSummary SummarizeSubject(double a, const std::vector<TrialEstimate>& trials,
                                const SubjectSummaryOptions& options) {
  constexpr const char* kFn = "SummarizeSubject";
  RequireValid(options, kFn);
  Require(std::isfinite(a) && a > 0.0, kFn, Argument("a"),
          "must be finite and > 0 (eq. 4)");
  Require(trials.size() >= 2, kFn, Argument("trials"),
          "must hold at least 2 fitted trials");
  for (std::size_t i = 0; i < trials.size(); ++i) {
    const TrialEstimate& t = trials[i];
    Require(std::isfinite(t.tau_s) && t.tau_s >= 0.0, kFn,
            Argument("trials", i).Member("tau_s"), "must be finite and >= 0");
    Require(std::isfinite(t.p), kFn, Argument("trials", i).Member("p"),
            "must be finite");
    Require(std::isfinite(t.d), kFn, Argument("trials", i).Member("d"),
            "must be finite");
  }
  const double alpha = options.significance_level;
  SubjectSummary s;
  s.tau_s = DescribeField(trials, &TrialEstimate::tau_s, options.quantile_method);
  s.p = DescribeField(trials, &TrialEstimate::p, options.quantile_method);
  s.d = DescribeField(trials, &TrialEstimate::d, options.quantile_method);
  s.mean_p = s.p.both.mean;
  s.mean_d = s.d.both.mean;

  // Chart landmarks at the mean delay of all trials (Zelei et al. 2021, Fig. 3).
  s.plant_at_mean_delay = delay::DelayedPdPlant{a, s.tau_s.both.mean};
  std::string error;
  Require(s.plant_at_mean_delay.IsValid(&error), kFn, Argument("trials"),
          "give an invalid plant at the mean delay: ", error);
  Require(s.plant_at_mean_delay.IsStabilizable(), kFn, Argument("trials"),
          "the mean delay gives a tau^2 >= 2; no (p, d) stabilizes the plant");
  s.gamma1_at_mean =
      delay::ComputeRightmostRoots(s.plant_at_mean_delay, s.mean_p, s.mean_d).gamma1;
  s.mean_stable = s.gamma1_at_mean < 0.0;
  s.fastest = delay::ComputeFastestDecayPoint(s.plant_at_mean_delay);
  s.closest = delay::FindClosestSeparationPoint(s.plant_at_mean_delay, s.mean_p,
                                                s.mean_d);

  // Table 2: one-sample t-tests of the trial gains against the landmarks.
  const Eigen::VectorXd p_all = Select(trials, &TrialEstimate::p, std::nullopt);
  const Eigen::VectorXd d_all = Select(trials, &TrialEstimate::d, std::nullopt);
  s.h1_p = OneSampleTTest(p_all, s.closest.p, alpha);
  s.h1_d = OneSampleTTest(d_all, s.closest.d, alpha);
  s.h2_p = OneSampleTTest(p_all, s.fastest.p, alpha);
  s.h2_d = OneSampleTTest(d_all, s.fastest.d, alpha);
  s.h3_upper_branch = s.closest.branch == delay::SeparationBranch::kUpper;

  s.pa_vs_ap_tau = PaVsAp(trials, &TrialEstimate::tau_s, alpha);
  s.pa_vs_ap_p = PaVsAp(trials, &TrialEstimate::p, alpha);
  s.pa_vs_ap_d = PaVsAp(trials, &TrialEstimate::d, alpha);
  return s;
}

std::string SubjectSummary::FullReport() const {
  std::ostringstream out;
  out << std::fixed;
  auto cell = [&out](const std::optional<DescriptiveStats>& s,
                     double DescriptiveStats::*f, double scale, int digits) {
    out << std::setw(9);
    if (s) {
      out << std::setprecision(digits) << (*s).*f * scale;
    } else {
      out << "-";
    }
  };
  auto row = [&](const char* name, const DirectionalStats& s, double scale,
                 int digits) {
    out << std::setw(14) << std::left << name << std::right;
    for (double DescriptiveStats::*f :
         {&DescriptiveStats::mean, &DescriptiveStats::sd,
          &DescriptiveStats::median, &DescriptiveStats::iqr}) {
      cell(s.pa, f, scale, digits);
      cell(s.ap, f, scale, digits);
      cell(std::optional<DescriptiveStats>(s.both), f, scale, digits);
    }
    out << "\n";
  };
  out << "Table 1 (Mean | SD | Med. | IQR; each PA AP both)\n";
  row("tau (ms)", tau_s, 1000.0, 0);
  row("p (1/s^2)", p, 1.0, 2);
  row("d (1/s)", d, 1.0, 2);
  out << std::setprecision(4) << "mean tau " << plant_at_mean_delay.tau
      << " s: (p*, d*) = (" << fastest.p << ", " << fastest.d
      << "), gamma* = " << fastest.gamma << "; (p_hat, d_hat) = (" << closest.p
      << ", " << closest.d << ") on the " << delay::ToString(closest.branch)
      << " branch; gamma1(p_bar, d_bar) = " << gamma1_at_mean << "\n";
  auto test = [&out](const char* name, const TTestResult& t) {
    out << "  " << name << ": h=" << (t.reject ? 1 : 0) << " v_p="
        << std::setprecision(3) << t.p_value << "\n";
  };
  out << "Table 2\n";
  test("H1 p_bar vs p_hat", h1_p);
  test("H1 d_bar vs d_hat", h1_d);
  test("H2 p_bar vs p*", h2_p);
  test("H2 d_bar vs d*", h2_d);
  out << "  H3 upper branch: " << (h3_upper_branch ? "yes" : "no") << "\n";
  if (pa_vs_ap_p) test("PA vs AP p (Welch)", *pa_vs_ap_p);
  if (pa_vs_ap_d) test("PA vs AP d (Welch)", *pa_vs_ap_d);
  if (pa_vs_ap_tau) test("PA vs AP tau (Welch)", *pa_vs_ap_tau);
  return out.str();
}

}  // namespace balance::recovery
