#include "core/recovery/fixed_delay_fit.h"

#include <algorithm>
#include <cmath>
#include <utility>
#include <vector>

#include "core/common/check.h"
#include "core/common/eigen_decompositions.h"
#include "core/recovery/delayed_signal.h"

namespace balance::recovery {

namespace {

void CheckPreparedForFixedDelay(const PreparedRecovery& s, const char* fn) {
  const Eigen::Index n = s.theta.size();
  Require(std::isfinite(s.sample_period_s) && s.sample_period_s > 0.0, fn,
          Argument("prepared.sample_period_s"), "must be finite and > 0");
  Require(s.theta_dot.size() == n && s.theta_ddot.size() == n, fn,
          Argument("prepared"),
          "theta, theta_dot and theta_ddot must have equal sizes");
  Require(s.fit_begin >= 0 && s.fit_end < n && s.fit_end > s.fit_begin + 2, fn,
          Argument("prepared"),
          "fit_begin/fit_end must select at least 4 samples inside the "
          "signals");
}

// Trapezoid weights of the integral over the window samples.
Eigen::VectorXd TrapezoidWeights(Eigen::Index count, double h) {
  Eigen::VectorXd w = Eigen::VectorXd::Constant(count, h);
  w(0) = 0.5 * h;
  w(count - 1) = 0.5 * h;
  return w;
}

struct Regression {
  Eigen::VectorXd y;        // theta'' - a theta
  Eigen::VectorXd delayed;  // theta(t - tau)
  Eigen::VectorXd delayed_rate;  // theta'(t - tau)
  Eigen::VectorXd weights;
};

Regression BuildRegression(const PreparedRecovery& s, double a, double tau,
                           const char* fn) {
  CheckPreparedForFixedDelay(s, fn);
  Require(std::isfinite(tau) && tau >= 0.0, fn, Argument("tau_s"),
          "must be finite and >= 0");
  Require(std::isfinite(a), fn, Argument("a"), "must be finite");
  const Eigen::Index first = s.fit_begin;
  const Eigen::Index count = s.fit_end - s.fit_begin + 1;
  Require(FirstIndexWithDelayedData(tau, s.sample_period_s) <= first, fn,
          Argument("tau_s"),
          "reaches before the first sample: the recording needs at least tau_s "
          "of data before t1");
  Regression r;
  r.y = s.theta_ddot.segment(first, count) - a * s.theta.segment(first, count);
  // theta(t - tau) interpolated with slope theta'; theta'(t - tau) with
  // slope theta''.
  InterpolateDelayed(s.theta, s.theta_dot, s.sample_period_s, first, count, tau,
                     &r.delayed);
  InterpolateDelayed(s.theta_dot, s.theta_ddot, s.sample_period_s, first, count,
                     tau, &r.delayed_rate);
  r.weights = TrapezoidWeights(count, s.sample_period_s);
  return r;
}

}  // namespace

Eigen::VectorXd HeldReferenceIndicator(const PreparedRecovery& prepared, double tau_s) {
  const Eigen::Index count = prepared.fit_end - prepared.fit_begin + 1;
  Eigen::VectorXd indicator(count);
  for (Eigen::Index k = 0; k < count; ++k) {
    const double since_start =
        static_cast<double>(k) * prepared.sample_period_s + prepared.fit_start_offset_s;
    // Off from t0 + tau on (the output-error input ends at that node); the
    // margin keeps a sample exactly there off despite rounding.
    indicator(k) = since_start < tau_s - 1e-9 * prepared.sample_period_s ? 1.0 : 0.0;
  }
  return indicator;
}

PreparedRecovery PrepareRecovery(const RecoveryRecording& recording,
                                 const RecoveryWindow& window,
                                 const SavitzkyGolayOptions& differentiator) {
  constexpr const char* kFn = "PrepareRecovery";
  Require(recording.theta_rad.size() == recording.time_s.size(), kFn,
          Argument("recording.theta_rad"),
          "must have as many samples as recording.time_s");
  Require(window.fit_end_index < recording.theta_rad.size() &&
              window.fit_begin_index >= 0 &&
              window.fit_end_index > window.fit_begin_index + 2,
          kFn, Argument("window"),
          "does not match recording (fit indices out of range)");
  Require(std::isfinite(window.posture_offset_rad), kFn,
          Argument("window.posture_offset_rad"), "must be finite");
  const Eigen::VectorXd calibrated =
      recording.theta_rad.array() - window.posture_offset_rad;
  SmoothedDerivatives sg = SavitzkyGolayDifferentiate(
      calibrated, window.sample_period_s, differentiator);
  PreparedRecovery out;
  out.start_time_s = recording.time_s(0);
  out.sample_period_s = window.sample_period_s;
  out.theta_raw = calibrated;
  out.theta = std::move(sg.value);
  out.theta_dot = std::move(sg.first);
  out.theta_ddot = std::move(sg.second);
  out.fit_begin = window.fit_begin_index;
  out.fit_end = window.fit_end_index;
  out.fit_start_offset_s = std::max(window.t1_s - window.model_start_s, 0.0);
  out.differentiator_weights =
      SavitzkyGolayCentralWeights(differentiator, window.sample_period_s);
  const Eigen::Index w = out.differentiator_weights.cols();
  const Eigen::Index m = (w - 1) / 2;
  // Noise variance from the calibration window [t2, t3] (quiet standing: the
  // smoothing residual there is measurement noise, not signal), interior
  // samples only.
  const Eigen::Index n = calibrated.size();
  const Eigen::Index first = std::max<Eigen::Index>(
      m, static_cast<Eigen::Index>(std::llround(
             (window.t2_s - recording.time_s(0)) / window.sample_period_s)));
  const Eigen::Index last = std::min<Eigen::Index>(
      n - 1 - m, static_cast<Eigen::Index>(std::llround(
                     (window.t3_s - recording.time_s(0)) / window.sample_period_s)));
  if (last > first) {
    const Eigen::Index count = last - first + 1;
    const double centre = out.differentiator_weights(0, m);
    const double mean_square =
        (calibrated.segment(first, count) - out.theta.segment(first, count))
            .squaredNorm() /
        static_cast<double>(count);
    out.noise_variance = centre < 1.0 ? mean_square / (1.0 - centre) : 0.0;
  }
  return out;
}

double MaxDelayWithData(const PreparedRecovery& prepared) {
  return static_cast<double>(prepared.fit_begin) * prepared.sample_period_s;
}

double EvaluateResidualCost(const PreparedRecovery& prepared, double a,
                            double p, double d, double tau_s,
                            double residual_constant, double held_reference_term) {
  constexpr const char* kFn = "EvaluateResidualCost";
  Require(std::isfinite(p), kFn, Argument("p"), "must be finite");
  Require(std::isfinite(d), kFn, Argument("d"), "must be finite");
  Require(std::isfinite(residual_constant), kFn, Argument("residual_constant"),
          "must be finite");
  Require(std::isfinite(held_reference_term), kFn,
          Argument("held_reference_term"), "must be finite");
  const Regression r = BuildRegression(prepared, a, tau_s, kFn);
  Eigen::VectorXd residual =
      (r.y + p * r.delayed + d * r.delayed_rate).array() + residual_constant;
  if (held_reference_term != 0.0) {
    residual += held_reference_term * HeldReferenceIndicator(prepared, tau_s);
  }
  return r.weights.dot(residual.cwiseAbs2());
}

double EvaluateTotalCost(const PreparedRecovery& prepared, double a) {
  constexpr const char* kFn = "EvaluateTotalCost";
  const Regression r = BuildRegression(prepared, a, 0.0, kFn);
  return r.weights.dot(r.y.cwiseAbs2());
}

namespace {

// Expected white-noise parts per unit time of the regression products:
// E[x y], E[v y], E[x x], E[x v], E[v v], E[y y] with x = theta(t - tau),
// v = theta'(t - tau), y = theta'' - a theta, each a linear filter of the
// noise samples with the kernels built here.
struct NoiseMoments {
  double xy = 0, vy = 0, xx = 0, xv = 0, vv = 0, yy = 0;
};

NoiseMoments ComputeNoiseMoments(const PreparedRecovery& s, double a,
                                 double tau) {
  NoiseMoments out;
  const Eigen::MatrixXd& w = s.differentiator_weights;
  if (s.noise_variance <= 0.0 || w.rows() != 3 || w.cols() < 3) return out;
  const Eigen::Index width = w.cols();
  const Eigen::Index m = (width - 1) / 2;
  const DelayShift shift = ComputeDelayShift(tau, s.sample_period_s);
  const double h = s.sample_period_s;
  // Offsets from -(m + back) to m + 1, stored at index offset + left.
  const Eigen::Index left = m + shift.back;
  const Eigen::Index size = left + m + 2;
  Eigen::VectorXd ky = Eigen::VectorXd::Zero(size);
  Eigen::VectorXd kx = Eigen::VectorXd::Zero(size);
  Eigen::VectorXd kv = Eigen::VectorXd::Zero(size);
  ky.segment(left - m, width) = w.row(2).transpose() - a * w.row(0).transpose();
  const HermiteBasis b = EvaluateHermiteBasis(shift.fraction);
  const Eigen::Index start0 = left - m - shift.back;  // offset -m - back
  if (shift.fraction == 0.0) {
    kx.segment(start0, width) = w.row(0).transpose();
    kv.segment(start0, width) = w.row(1).transpose();
  } else {
    kx.segment(start0, width) += b.h00 * w.row(0).transpose() + b.h10 * h * w.row(1).transpose();
    kx.segment(start0 + 1, width) += b.h01 * w.row(0).transpose() + b.h11 * h * w.row(1).transpose();
    kv.segment(start0, width) += b.h00 * w.row(1).transpose() + b.h10 * h * w.row(2).transpose();
    kv.segment(start0 + 1, width) += b.h01 * w.row(1).transpose() + b.h11 * h * w.row(2).transpose();
  }
  const double s2 = s.noise_variance;
  out.xy = s2 * kx.dot(ky);
  out.vy = s2 * kv.dot(ky);
  out.xx = s2 * kx.dot(kx);
  out.xv = s2 * kx.dot(kv);
  out.vv = s2 * kv.dot(kv);
  out.yy = s2 * ky.dot(ky);
  return out;
}

}  // namespace

FixedDelayFit FitGainsAtFixedDelay(const PreparedRecovery& prepared, double a,
                                   double tau_s, bool compensate_noise,
                                   bool fit_offset, bool fit_held_reference) {
  constexpr const char* kFn = "FitGainsAtFixedDelay";
  const Regression r = BuildRegression(prepared, a, tau_s, kFn);
  // Normal equations of min |W^{1/2}(y + X beta)|^2 with X = [x, v, 1, I]:
  // A beta = -b. The constant column c absorbs a residual posture offset
  // delta (theta -> theta + delta adds (p - a) delta to the residual); I is
  // the held-reference indicator of the force-release model (its
  // coefficient e = -p x_r).
  std::vector<Eigen::VectorXd> columns = {r.delayed, r.delayed_rate};
  if (fit_offset) columns.push_back(Eigen::VectorXd::Ones(r.y.size()));
  // At tau shorter than the first sample the held input never acts on a
  // sample: the column is zero and e is not determined (left 0).
  bool held = false;
  if (fit_held_reference) {
    Eigen::VectorXd indicator = HeldReferenceIndicator(prepared, tau_s);
    held = indicator.any();
    if (held) columns.push_back(std::move(indicator));
  }
  const int k = static_cast<int>(columns.size());
  Eigen::MatrixXd normal(k, k);
  Eigen::VectorXd rhs(k);
  for (int i = 0; i < k; ++i) {
    const Eigen::VectorXd wi = r.weights.cwiseProduct(columns[i]);
    rhs(i) = wi.dot(r.y);
    for (int j = 0; j < k; ++j) normal(i, j) = wi.dot(columns[j]);
  }
  const double duration = r.weights.sum();
  NoiseMoments noise;
  if (compensate_noise) {
    // The constant and indicator columns carry no noise: only the (x, v)
    // block changes.
    noise = ComputeNoiseMoments(prepared, a, tau_s);
    normal(0, 0) -= duration * noise.xx;
    normal(0, 1) -= duration * noise.xv;
    normal(1, 0) -= duration * noise.xv;
    normal(1, 1) -= duration * noise.vv;
    rhs(0) -= duration * noise.xy;
    rhs(1) -= duration * noise.vy;
  }
  const Eigen::FullPivLU<Eigen::MatrixXd> lu(normal);
  const double scale = normal.cwiseAbs().maxCoeff();
  if (!std::isfinite(scale) || scale == 0.0 || lu.rank() < k ||
      std::abs(lu.determinant()) <= 1e-14 * std::pow(scale, k)) {
    throw NumericalFailure(
        "FitGainsAtFixedDelay: normal equations are singular (theta and "
        "theta' are collinear or zero in the fit window)");
  }
  const Eigen::VectorXd beta = -lu.solve(rhs);
  FixedDelayFit fit;
  fit.tau_s = tau_s;
  fit.p = beta(0);
  fit.d = beta(1);
  fit.residual_constant = fit_offset ? beta(2) : 0.0;
  fit.held_reference_term = held ? beta(k - 1) : 0.0;
  Eigen::VectorXd residual = r.y + fit.p * r.delayed + fit.d * r.delayed_rate;
  for (int i = 2; i < k; ++i) residual += beta(i) * columns[i];
  fit.residual = r.weights.dot(residual.cwiseAbs2());
  // E[R_noise] = T (E[yy] + 2 p E[xy] + 2 d E[vy] + p^2 E[xx] + 2 p d E[xv]
  // + d^2 E[vv]); zero without compensation.
  fit.compensated_residual =
      fit.residual -
      duration * (noise.yy + 2.0 * fit.p * noise.xy + 2.0 * fit.d * noise.vy +
                  fit.p * fit.p * noise.xx + 2.0 * fit.p * fit.d * noise.xv +
                  fit.d * fit.d * noise.vv);
  const double total = r.weights.dot(r.y.cwiseAbs2());
  fit.r_squared = total > 0.0 ? 1.0 - fit.residual / total : 0.0;
  return fit;
}

}  // namespace balance::recovery
