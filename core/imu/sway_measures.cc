#include "core/imu/sway_measures.h"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <complex>
#include <vector>

#include <Eigen/Dense>
#include <unsupported/Eigen/FFT>

#include "core/common/check.h"

namespace balance::imu {
namespace {

constexpr const char* kComputeSwayMeasures = "ComputeSwayMeasures";

Eigen::VectorXd Detrend(const Eigen::VectorXd& x, SwayDetrend mode) {
  const Eigen::Index n = x.size();
  if (mode == SwayDetrend::kNone) return x;
  if (mode == SwayDetrend::kMean) return x.array() - x.mean();
  const Eigen::VectorXd t = Eigen::VectorXd::LinSpaced(n, 0.0, static_cast<double>(n - 1));
  const double tm = t.mean(), xm = x.mean();
  const double slope = ((t.array() - tm) * (x.array() - xm)).sum() / (t.array() - tm).square().sum();
  return x.array() - xm - slope * (t.array() - tm);
}

double PathLength1d(const Eigen::VectorXd& x) {
  double sum = 0.0;
  for (Eigen::Index k = 1; k < x.size(); ++k) sum += std::fabs(x(k) - x(k - 1));
  return sum;
}

double Cross(const Eigen::Vector2d& o, const Eigen::Vector2d& a, const Eigen::Vector2d& b) {
  return (a.x() - o.x()) * (b.y() - o.y()) - (a.y() - o.y()) * (b.x() - o.x());
}

// The points that can be vertices of the convex hull: Akl & Toussaint's
// (1978) throw-away step. The extremes in the eight directions 0, 45, ...,
// 315 degrees span a convex octagon (in that counter-clockwise order);
// a point strictly inside it is inside the hull and cannot be a vertex.
// A sway path is a dense cloud, so this keeps a few percent of the samples
// for the O(n log n) hull. Points on the octagon's boundary are kept.
std::vector<Eigen::Vector2d> HullCandidates(const Eigen::VectorXd& ap, const Eigen::VectorXd& ml) {
  const Eigen::Index n = ap.size();
  // Directions (cos, sin) up to a positive factor, counter-clockwise.
  constexpr double kDirections[8][2] = {{1, 0}, {1, 1}, {0, 1}, {-1, 1},
                                        {-1, 0}, {-1, -1}, {0, -1}, {1, -1}};
  Eigen::Index extreme[8] = {0, 0, 0, 0, 0, 0, 0, 0};
  double best[8];
  for (int d = 0; d < 8; ++d) best[d] = kDirections[d][0] * ap(0) + kDirections[d][1] * ml(0);
  for (Eigen::Index k = 1; k < n; ++k) {
    for (int d = 0; d < 8; ++d) {
      const double v = kDirections[d][0] * ap(k) + kDirections[d][1] * ml(k);
      if (v > best[d]) {
        best[d] = v;
        extreme[d] = k;
      }
    }
  }
  std::vector<Eigen::Vector2d> octagon;
  for (int d = 0; d < 8; ++d) {
    const Eigen::Vector2d p(ap(extreme[d]), ml(extreme[d]));
    if (octagon.empty() || p != octagon.back()) octagon.push_back(p);
  }
  while (octagon.size() > 1 && octagon.back() == octagon.front()) octagon.pop_back();
  std::vector<Eigen::Vector2d> kept;
  const std::size_t edges = octagon.size();
  if (edges < 3) {  // a degenerate octagon has no inside
    for (Eigen::Index k = 0; k < n; ++k) kept.emplace_back(ap(k), ml(k));
    return kept;
  }
  octagon.push_back(octagon.front());  // edge e runs from vertex e to e + 1
  for (Eigen::Index k = 0; k < n; ++k) {
    const Eigen::Vector2d p(ap(k), ml(k));
    bool inside = true;
    for (std::size_t e = 0; inside && e < edges; ++e) {
      inside = Cross(octagon[e], octagon[e + 1], p) > 0.0;
    }
    if (!inside) kept.push_back(p);
  }
  return kept;
}

// Largest distance between two points: the diameter of the convex hull
// (Andrew's monotone chain on the hull candidates), checked pairwise over
// the hull's vertices, which are few for a sway path.
double Diameter(const Eigen::VectorXd& ap, const Eigen::VectorXd& ml) {
  std::vector<Eigen::Vector2d> p = HullCandidates(ap, ml);
  std::sort(p.begin(), p.end(), [](const Eigen::Vector2d& a, const Eigen::Vector2d& b) {
    return a.x() < b.x() || (a.x() == b.x() && a.y() < b.y());
  });
  if (p.size() < 3) return p.size() == 2 ? (p[1] - p[0]).norm() : 0.0;
  std::vector<Eigen::Vector2d> hull(2 * p.size());
  std::size_t h = 0;
  for (std::size_t i = 0; i < p.size(); ++i) {
    while (h >= 2 && Cross(hull[h - 2], hull[h - 1], p[i]) <= 0.0) --h;
    hull[h++] = p[i];
  }
  for (std::size_t i = p.size() - 1, lower = h + 1; i-- > 0;) {
    while (h >= lower && Cross(hull[h - 2], hull[h - 1], p[i]) <= 0.0) --h;
    hull[h++] = p[i];
  }
  hull.resize(h > 1 ? h - 1 : h);
  double best = 0.0;
  for (std::size_t i = 0; i < hull.size(); ++i) {
    for (std::size_t j = i + 1; j < hull.size(); ++j) {
      best = std::max(best, (hull[i] - hull[j]).squaredNorm());
    }
  }
  return std::sqrt(best);
}

// The periodic Hann window and FFT plan of one segment length, built once
// for the three spectra of a trial (a plan's twiddles do not depend on the
// data, so sharing it changes no bit of the result).
struct WelchPlan {
  explicit WelchPlan(int segment_samples) : window(segment_samples) {
    const int L = segment_samples;
    for (int k = 0; k < L; ++k) window(k) = 0.5 - 0.5 * std::cos(2.0 * std::numbers::pi * k / L);
    window_power = window.squaredNorm();
    fft.SetFlag(Eigen::FFT<double>::HalfSpectrum);
  }
  Eigen::VectorXd window;
  double window_power = 0.0;
  Eigen::FFT<double> fft;  // with HalfSpectrum: bins 0 .. L/2 only, as the PSD needs
};

Eigen::VectorXd WelchPsdWith(WelchPlan* plan, const Eigen::Ref<const Eigen::VectorXd>& x,
                             double sample_period) {
  const Eigen::VectorXd& window = plan->window;
  const int L = static_cast<int>(window.size());
  const Eigen::Index n = x.size();
  const int hop = std::max(1, L / 2);
  Eigen::VectorXd psd = Eigen::VectorXd::Zero(L / 2 + 1);
  std::vector<double> buffer(L);
  std::vector<std::complex<double>> spectrum;
  int segments = 0;
  for (Eigen::Index start = 0; start + L <= n; start += hop) {
    const double mean = x.segment(start, L).mean();
    for (int k = 0; k < L; ++k) buffer[k] = (x(start + k) - mean) * window(k);
    plan->fft.fwd(spectrum, buffer);
    for (int k = 0; k <= L / 2; ++k) psd(k) += std::norm(spectrum[k]);
    ++segments;
  }
  psd *= sample_period / (plan->window_power * std::max(segments, 1));
  for (int k = 1; k < (L + 1) / 2; ++k) psd(k) *= 2.0;  // one-sided: not DC or Nyquist
  return psd;
}

void FrequencyMeasures(const Eigen::VectorXd& x, WelchPlan* plan, double dt,
                       const SwayMeasureOptions& o, AxisSwayMeasures* out) {
  const int segment = static_cast<int>(plan->window.size());
  const Eigen::VectorXd psd = WelchPsdWith(plan, x, dt);
  const double df = 1.0 / (segment * dt);
  double power = 0.0, moment = 0.0;
  std::vector<std::pair<double, double>> bins;  // (f, P) in the band
  for (Eigen::Index k = 0; k < psd.size(); ++k) {
    const double f = static_cast<double>(k) * df;
    if (f < o.band_low_hz || f > o.band_high_hz) continue;
    bins.emplace_back(f, psd(k));
    power += psd(k);
    moment += f * psd(k);
  }
  out->mean_power_frequency = 0.0;
  out->median_power_frequency = 0.0;
  if (!(power > 0.0)) return;
  out->mean_power_frequency = moment / power;
  double cumulative = 0.0;
  for (const auto& [f, p] : bins) {
    if (cumulative + p >= 0.5 * power) {
      out->median_power_frequency = f - 0.5 * df + df * (0.5 * power - cumulative) / p;
      return;
    }
    cumulative += p;
  }
  out->median_power_frequency = bins.back().first;
}

}  // namespace

bool SwayMeasureOptions::IsValid(std::string* error) const {
  auto fail = [error](const char* m) {
    if (error != nullptr) *error = m;
    return false;
  };
  if (detrend != SwayDetrend::kMean && detrend != SwayDetrend::kLinear && detrend != SwayDetrend::kNone) {
    return fail("detrend must be a known SwayDetrend");
  }
  if (!std::isfinite(confidence) || !(confidence > 0.0) || !(confidence < 1.0)) {
    return fail("confidence must be in (0, 1)");
  }
  if (psd_segment_samples != 0 && psd_segment_samples < 4) {
    return fail("psd_segment_samples must be 0 (automatic) or >= 4");
  }
  if (!std::isfinite(band_low_hz) || band_low_hz < 0.0 || !std::isfinite(band_high_hz) ||
      !(band_high_hz > band_low_hz)) {
    return fail("band must satisfy 0 <= band_low_hz < band_high_hz");
  }
  return true;
}

double FQuantileTwoDof(double confidence, double nu) {
  // F(2, nu) has CDF 1 - (1 + 2x/nu)^(-nu/2); solve for x.
  return 0.5 * nu * (std::pow(1.0 - confidence, -2.0 / nu) - 1.0);
}

Eigen::VectorXd WelchPsd(const Eigen::Ref<const Eigen::VectorXd>& x, int segment_samples,
                         double sample_period) {
  WelchPlan plan(segment_samples);
  return WelchPsdWith(&plan, x, sample_period);
}

SwayMeasures ComputeSwayMeasures(const Eigen::Ref<const Eigen::MatrixXd>& samples,
                                 double sample_period, const SwayMeasureOptions& options) {
  std::string error;
  Require(options.IsValid(&error), kComputeSwayMeasures, Argument("options"), error);
  Require(std::isfinite(sample_period) && sample_period > 0.0 && sample_period <= 1.0, kComputeSwayMeasures,
          Argument("sample_period"), "must be in (0, 1] s");
  Require(samples.cols() == 2, kComputeSwayMeasures, Argument("samples"), "must have 2 columns (AP, ML)");
  const Eigen::Index n = samples.rows();
  Require(n >= 4, kComputeSwayMeasures, Argument("samples"), "has ", n, " rows; at least 4 are needed");
  const bool finite = samples.allFinite();  // one pass; the row only on failure
  for (Eigen::Index r = 0; !finite && r < n; ++r) {
    Require(samples.row(r).allFinite(), kComputeSwayMeasures, Argument("samples"), "row ", r,
            " is not finite (NaN or Inf)");
  }
  int segment = options.psd_segment_samples;
  if (segment == 0) {
    segment = 4;
    while (2 * segment <= std::min<Eigen::Index>(n, 2048)) segment *= 2;
  }
  Require(segment <= n, kComputeSwayMeasures, Argument("options.psd_segment_samples"), "is ", segment,
          "; samples has only ", n, " rows");

  const Eigen::VectorXd ap = Detrend(samples.col(0), options.detrend);
  const Eigen::VectorXd ml = Detrend(samples.col(1), options.detrend);
  const Eigen::VectorXd rd = (ap.array().square() + ml.array().square()).sqrt();
  const double N = static_cast<double>(n);
  SwayMeasures m;
  m.num_samples = static_cast<int>(n);
  m.duration_s = (N - 1.0) * sample_period;
  m.psd_segment_samples = segment;

  m.ap.mean_distance = ap.cwiseAbs().mean();
  m.ml.mean_distance = ml.cwiseAbs().mean();
  m.resultant.mean_distance = rd.mean();
  m.ap.rms_distance = std::sqrt(ap.squaredNorm() / N);
  m.ml.rms_distance = std::sqrt(ml.squaredNorm() / N);
  m.resultant.rms_distance = std::sqrt(rd.squaredNorm() / N);
  m.ap.range = ap.maxCoeff() - ap.minCoeff();
  m.ml.range = ml.maxCoeff() - ml.minCoeff();
  m.resultant.range = Diameter(ap, ml);
  m.ap.path_length = PathLength1d(ap);
  m.ml.path_length = PathLength1d(ml);
  double path = 0.0;
  for (Eigen::Index k = 1; k < n; ++k) {
    const double dx = ap(k) - ap(k - 1), dy = ml(k) - ml(k - 1);
    const double squared = dx * dx + dy * dy;
    // hypot's care against overflow and underflow costs ~4x a square root;
    // it is needed only where the squares leave the normal range.
    path += squared < 1e300 && squared > 1e-300 ? std::sqrt(squared) : std::hypot(dx, dy);
  }
  m.resultant.path_length = path;
  for (AxisSwayMeasures* axis : {&m.ap, &m.ml, &m.resultant}) {
    axis->mean_velocity = axis->path_length / m.duration_s;
  }

  // Moments about the mean even when detrend = kNone would leave one.
  const double s_ap = (ap.array() - ap.mean()).square().sum() / N;
  const double s_ml = (ml.array() - ml.mean()).square().sum() / N;
  const double s_apml = ((ap.array() - ap.mean()) * (ml.array() - ml.mean())).sum() / N;
  m.f_quantile = FQuantileTwoDof(options.confidence, N - 2.0);
  m.confidence_ellipse_area =
      2.0 * std::numbers::pi * m.f_quantile * std::sqrt(std::max(0.0, s_ap * s_ml - s_apml * s_apml));

  WelchPlan plan(segment);
  FrequencyMeasures(ap, &plan, sample_period, options, &m.ap);
  FrequencyMeasures(ml, &plan, sample_period, options, &m.ml);
  FrequencyMeasures(rd, &plan, sample_period, options, &m.resultant);
  return m;
}

}  // namespace balance::imu
