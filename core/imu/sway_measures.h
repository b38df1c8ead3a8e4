// Classical time- and frequency-domain sway measures of Prieto, Myklebust,
// Hoffmann, Lovett & Myklebust 1996 (IEEE TBME 43(9):956-966), for any
// two-axis sway signal: IMU tilt (angles) or force-plate COP (lengths).
// Units follow the input (rad, deg, cm, ...); frequencies are in Hz.
//
// After detrending (mean removal by default), with AP[n], ML[n], n = 1..N,
// RD[n] = sqrt(AP[n]^2 + ML[n]^2) and T = (N - 1) dt:
//   mean distance   MDIST = mean RD             (per axis: mean |AP|)
//   RMS distance    RDIST = sqrt(mean RD^2)     (per axis: sqrt(mean AP^2))
//   range           max distance between any two samples of the path
//                   (per axis: max AP - min AP)
//   path length     TOTEX = sum sqrt(dAP^2 + dML^2)  (per axis: sum |dAP|)
//   mean velocity   MVELO = TOTEX / T
//   95 % ellipse    AREA-CE = 2 pi F_{.05[2, N-2]} sqrt(s_AP^2 s_ML^2 - s_APML^2),
//                   s the 1/N (co)variances (s_AP = RDIST_AP), F the
//                   upper-5 % point of F(2, N - 2) in closed form:
//                   F = (nu / 2) ((1 - p)^(-2/nu) - 1), nu = N - 2, p = 0.95
//   mean power frequency  MFREQ = sum f P(f) / sum P(f)     over the band
//   median power frequency: the f below which half the band power lies
//                   (each bin's power spread evenly over its width)
// PSD: Welch's method, Hann window, segments of psd_segment_samples with
// 50 % overlap, each segment's mean removed (one-sided, density scaling;
// the scale cancels in both frequencies). Frequency measures of the
// resultant use the RD series (its mean removed per segment), as Prieto.
#pragma once

#include <string>

#include <Eigen/Core>

namespace balance::imu {

enum class SwayDetrend {
  kMean = 0,  ///< subtract each axis's mean (Prieto et al. 1996)
  kLinear,    ///< subtract each axis's least-squares line (slow drift)
  kNone,      ///< the input is already referenced
};

struct SwayMeasureOptions {
  SwayDetrend detrend = SwayDetrend::kMean;
  double confidence = 0.95;  ///< of the prediction ellipse
  /// Welch segment length; 0 = the largest power of two <= min(N, 2048)
  /// (20.48 s at 100 Hz: resolution ~0.05 Hz, enough below 1 Hz).
  int psd_segment_samples = 0;
  /// Band of the frequency measures (Hz): Prieto et al. use 0.15-5 Hz.
  double band_low_hz = 0.15;
  double band_high_hz = 5.0;

  bool IsValid(std::string* error) const;
};

/// One axis (AP, ML) or the resultant distance.
struct AxisSwayMeasures {
  double mean_distance = 0.0;
  double rms_distance = 0.0;
  double range = 0.0;
  double path_length = 0.0;
  double mean_velocity = 0.0;           ///< units / s
  /// Hz; 0 when the band holds no power (e.g. a constant signal).
  double mean_power_frequency = 0.0;
  double median_power_frequency = 0.0;
};

struct SwayMeasures {
  AxisSwayMeasures ap, ml, resultant;
  double confidence_ellipse_area = 0.0;  ///< units^2
  double f_quantile = 0.0;               ///< F_{1-confidence}[2, N-2] used above
  int num_samples = 0;
  double duration_s = 0.0;               ///< (N - 1) dt
  int psd_segment_samples = 0;           ///< Welch segment actually used
};

/// samples: N x 2, column 0 AP, column 1 ML. Requires N >= 4 (the F(2, N-2)
/// quantile and a Welch segment), finite samples, sample_period in (0, 1].
/// @throws InvalidInput naming "samples", "sample_period" or "options".
SwayMeasures ComputeSwayMeasures(const Eigen::Ref<const Eigen::MatrixXd>& samples,
                                 double sample_period, const SwayMeasureOptions& options = {});

/// Upper (1 - confidence) point of F(2, nu): the closed form above.
double FQuantileTwoDof(double confidence, double nu);

/// Welch PSD of x (Hann, 50 % overlap, per-segment mean removed), bins
/// k = 0..L/2 at k / (L dt); one-sided density. Exposed for tests.
Eigen::VectorXd WelchPsd(const Eigen::Ref<const Eigen::VectorXd>& x, int segment_samples,
                         double sample_period);

}  // namespace balance::imu
