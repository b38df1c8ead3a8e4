#include "core/recovery/delayed_signal.h"

#include <cmath>

#include "core/common/check.h"

namespace balance::recovery {

DelayShift ComputeDelayShift(double delay_s, double period_s) {
  constexpr const char* kFn = "ComputeDelayShift";
  Require(std::isfinite(delay_s) && delay_s >= 0.0, kFn, Argument("delay_s"),
          "must be finite and >= 0");
  Require(std::isfinite(period_s) && period_s > 0.0, kFn, Argument("period_s"),
          "must be finite and > 0");
  const double samples = delay_s / period_s;
  const double whole = std::round(samples);
  DelayShift shift;
  if (std::abs(samples - whole) < 1e-9) {
    shift.back = static_cast<Eigen::Index>(whole);
    shift.fraction = 0.0;
    return shift;
  }
  // t_k - s h = t_{k - ceil(s)} + (ceil(s) - s) h.
  const double up = std::ceil(samples);
  shift.back = static_cast<Eigen::Index>(up);
  shift.fraction = up - samples;
  return shift;
}

Eigen::Index FirstIndexWithDelayedData(double delay_s, double period_s) {
  return ComputeDelayShift(delay_s, period_s).back;
}

HermiteBasis EvaluateHermiteBasis(double f) {
  const double f2 = f * f;
  const double f3 = f2 * f;
  HermiteBasis b;
  b.h00 = 2.0 * f3 - 3.0 * f2 + 1.0;
  b.h10 = f3 - 2.0 * f2 + f;
  b.h01 = -2.0 * f3 + 3.0 * f2;
  b.h11 = f3 - f2;
  b.dh00 = 6.0 * f2 - 6.0 * f;
  b.dh10 = 3.0 * f2 - 4.0 * f + 1.0;
  b.dh01 = -6.0 * f2 + 6.0 * f;
  b.dh11 = 3.0 * f2 - 2.0 * f;
  return b;
}

void InterpolateDelayed(const Eigen::Ref<const Eigen::VectorXd>& values,
                        const Eigen::Ref<const Eigen::VectorXd>& slopes,
                        double period_s, Eigen::Index first, Eigen::Index count,
                        double delay_s, Eigen::VectorXd* out,
                        Eigen::VectorXd* out_time_derivative) {
  constexpr const char* kFn = "InterpolateDelayed";
  Require(out != nullptr, kFn, Argument("out"), "must not be null");
  Require(slopes.size() == values.size(), kFn, Argument("slopes"),
          "must have as many samples as values");
  Require(count >= 0 && first >= 0 && first + count <= values.size(), kFn,
          Argument("count"), "must keep [first, first + count) inside values");
  const DelayShift shift = ComputeDelayShift(delay_s, period_s);
  const Eigen::Index left = first - shift.back;
  Require(left >= 0, kFn, Argument("delay_s"),
          "reaches before the first sample for index first; the recording "
          "needs more samples before the fit window");
  const double h = period_s;
  out->resize(count);
  if (out_time_derivative != nullptr) out_time_derivative->resize(count);
  if (shift.fraction == 0.0) {
    out->noalias() = values.segment(left, count);
    if (out_time_derivative != nullptr) {
      out_time_derivative->noalias() = slopes.segment(left, count);
    }
    return;
  }
  Require(left + count < values.size(), kFn, Argument("values"),
          "needs one sample after the window for delayed interpolation");
  const HermiteBasis b = EvaluateHermiteBasis(shift.fraction);
  const auto y0 = values.segment(left, count);
  const auto y1 = values.segment(left + 1, count);
  const auto m0 = slopes.segment(left, count);
  const auto m1 = slopes.segment(left + 1, count);
  out->noalias() = b.h00 * y0 + (b.h10 * h) * m0 + b.h01 * y1 + (b.h11 * h) * m1;
  if (out_time_derivative != nullptr) {
    out_time_derivative->noalias() =
        (b.dh00 / h) * y0 + b.dh10 * m0 + (b.dh01 / h) * y1 + b.dh11 * m1;
  }
}

}  // namespace balance::recovery
