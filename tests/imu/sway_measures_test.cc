// Sway measures (Prieto et al. 1996) against closed forms, published F
// table values, and an independent implementation written here (brute-force
// pairwise range, direct-DFT Welch spectrum), on synthetic signals and on
// the BDS force-plate COP recordings (Santos & Duarte 2016, CC BY 4.0; the
// test is skipped when the shared files are absent).
#include <algorithm>
#include <cmath>
#include <numbers>
#include <complex>
#include <filesystem>
#include <fstream>
#include <random>
#include <sstream>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "core/common/eigen_decompositions.h"
#include "core/imu/sway_measures.h"

namespace balance::imu {
namespace {

// ---------------------------------------------------------------- reference

struct Reference {
  double mean_distance[3], rms[3], range[3], path[3], velocity[3], mpf[3], medf[3];
  double area;
};

// Welch by direct DFT; Hann w[k] = sin^2(pi k / L).
std::vector<double> DirectWelch(const std::vector<double>& x, int L, double dt) {
  std::vector<double> psd(L / 2 + 1, 0.0);
  double wsum = 0.0;
  for (int k = 0; k < L; ++k) wsum += std::pow(std::sin(std::numbers::pi * k / L), 4);
  int segments = 0;
  for (std::size_t s = 0; s + L <= x.size(); s += L / 2) {
    double mean = 0.0;
    for (int k = 0; k < L; ++k) mean += x[s + k] / L;
    for (int f = 0; f <= L / 2; ++f) {
      std::complex<double> acc = 0.0;
      for (int k = 0; k < L; ++k) {
        const double w = std::pow(std::sin(std::numbers::pi * k / L), 2);
        acc += (x[s + k] - mean) * w * std::polar(1.0, -2.0 * std::numbers::pi * f * k / L);
      }
      psd[f] += std::norm(acc) * ((f == 0 || 2 * f == L) ? 1.0 : 2.0);
    }
    ++segments;
  }
  for (double& p : psd) p *= dt / (wsum * segments);
  return psd;
}

void Frequencies(const std::vector<double>& x, int L, double dt, double lo, double hi, double* mpf,
                 double* medf) {
  const std::vector<double> psd = DirectWelch(x, L, dt);
  const double df = 1.0 / (L * dt);
  std::vector<int> bins;
  for (int f = 0; f <= L / 2; ++f) {
    if (f * df >= lo && f * df <= hi) bins.push_back(f);
  }
  double total = 0.0, moment = 0.0;
  for (int f : bins) total += psd[f], moment += f * df * psd[f];
  *mpf = moment / total;
  // Piecewise-linear cumulative power, each bin spread over [f - df/2, f + df/2].
  double below = 0.0;
  for (int f : bins) {
    if (below + psd[f] >= total / 2) {
      *medf = (f - 0.5) * df + df * (total / 2 - below) / psd[f];
      return;
    }
    below += psd[f];
  }
}

Reference Compute(const Eigen::MatrixXd& raw, double dt, int L, double lo = 0.15, double hi = 5.0) {
  const int n = static_cast<int>(raw.rows());
  std::vector<double> ap(n), ml(n), rd(n);
  double map = 0, mml = 0;
  for (int k = 0; k < n; ++k) map += raw(k, 0) / n, mml += raw(k, 1) / n;
  for (int k = 0; k < n; ++k) {
    ap[k] = raw(k, 0) - map;
    ml[k] = raw(k, 1) - mml;
    rd[k] = std::sqrt(ap[k] * ap[k] + ml[k] * ml[k]);
  }
  Reference r{};
  const std::vector<double>* series[3] = {&ap, &ml, &rd};
  for (int a = 0; a < 2; ++a) {
    const std::vector<double>& v = *series[a];
    double sum_abs = 0, sum_sq = 0, path = 0;
    for (int k = 0; k < n; ++k) sum_abs += std::abs(v[k]), sum_sq += v[k] * v[k];
    for (int k = 1; k < n; ++k) path += std::abs(v[k] - v[k - 1]);
    r.mean_distance[a] = sum_abs / n;
    r.rms[a] = std::sqrt(sum_sq / n);
    r.range[a] = *std::max_element(v.begin(), v.end()) - *std::min_element(v.begin(), v.end());
    r.path[a] = path;
  }
  double sum = 0, sum_sq = 0, path = 0, best = 0;
  for (int k = 0; k < n; ++k) sum += rd[k], sum_sq += rd[k] * rd[k];
  for (int k = 1; k < n; ++k) path += std::hypot(ap[k] - ap[k - 1], ml[k] - ml[k - 1]);
  for (int i = 0; i < n; ++i) {
    for (int j = i + 1; j < n; ++j) {
      best = std::max(best, std::pow(ap[i] - ap[j], 2) + std::pow(ml[i] - ml[j], 2));
    }
  }
  r.mean_distance[2] = sum / n;
  r.rms[2] = std::sqrt(sum_sq / n);
  r.range[2] = std::sqrt(best);
  r.path[2] = path;
  for (int a = 0; a < 3; ++a) {
    r.velocity[a] = r.path[a] / ((n - 1) * dt);
    Frequencies(*series[a], L, dt, lo, hi, &r.mpf[a], &r.medf[a]);
  }
  double saa = 0, smm = 0, sam = 0;
  for (int k = 0; k < n; ++k) saa += ap[k] * ap[k] / n, smm += ml[k] * ml[k] / n, sam += ap[k] * ml[k] / n;
  const double nu = n - 2.0;
  const double f = nu / 2.0 * (std::pow(0.05, -2.0 / nu) - 1.0);
  r.area = 2 * std::numbers::pi * f * std::sqrt(saa * smm - sam * sam);
  return r;
}

void ExpectMatches(const SwayMeasures& m, const Reference& r, double tol) {
  const AxisSwayMeasures* axes[3] = {&m.ap, &m.ml, &m.resultant};
  for (int a = 0; a < 3; ++a) {
    auto near = [&](double got, double want, const char* what) {
      EXPECT_NEAR(got, want, tol * std::max(1.0, std::abs(want))) << what << " axis " << a;
    };
    near(axes[a]->mean_distance, r.mean_distance[a], "mean distance");
    near(axes[a]->rms_distance, r.rms[a], "rms");
    near(axes[a]->range, r.range[a], "range");
    near(axes[a]->path_length, r.path[a], "path");
    near(axes[a]->mean_velocity, r.velocity[a], "velocity");
    near(axes[a]->mean_power_frequency, r.mpf[a], "mpf");
    near(axes[a]->median_power_frequency, r.medf[a], "median frequency");
  }
  EXPECT_NEAR(m.confidence_ellipse_area, r.area, tol * std::max(1.0, r.area));
}

// ---------------------------------------------------------------- closed forms

TEST(SwayMeasures, SinusoidClosedForms) {
  // AP = A sin(2 pi t), 100 samples per period, 10 periods (N = 1000).
  const double A = 0.7, dt = 0.01;
  const int n = 1000;
  Eigen::MatrixXd x = Eigen::MatrixXd::Zero(n, 2);
  for (int k = 0; k < n; ++k) x(k, 0) = A * std::sin(2 * std::numbers::pi * k * dt);
  SwayMeasureOptions o;
  o.psd_segment_samples = 500;  // 1 Hz on a bin (df = 0.2 Hz)
  const SwayMeasures m = ComputeSwayMeasures(x, dt, o);
  EXPECT_NEAR(m.ap.rms_distance, A / std::sqrt(2.0), 1e-12);
  // mean |sin| over 100 samples/period = (2/100) sum_{k<50} sin(k pi/50) = cot(pi/100)/50.
  EXPECT_NEAR(m.ap.mean_distance, A / (50.0 * std::tan(std::numbers::pi / 100.0)), 1e-12);
  EXPECT_NEAR(m.ap.range, 2 * A, 1e-12);  // peaks at samples 25, 75
  // 4A per period over 10 periods, minus the missing last step 999 -> 1000.
  EXPECT_NEAR(m.ap.path_length, 40 * A - A * std::sin(2 * std::numbers::pi * dt), 1e-12);
  EXPECT_NEAR(m.ap.mean_velocity, m.ap.path_length / (999 * dt), 1e-12);
  EXPECT_NEAR(m.resultant.range, 2 * A, 1e-12);
  EXPECT_NEAR(m.resultant.path_length, m.ap.path_length, 1e-12);
  EXPECT_NEAR(m.confidence_ellipse_area, 0.0, 1e-12);  // a line has no area
  // Hann spreads the line over bins 4, 5, 6 in power ratios 1 : 4 : 1, so
  // both frequencies are exactly 1 Hz.
  EXPECT_NEAR(m.ap.mean_power_frequency, 1.0, 1e-9);
  EXPECT_NEAR(m.ap.median_power_frequency, 1.0, 1e-9);
  EXPECT_EQ(m.ml.mean_power_frequency, 0.0);  // no power: defined as 0
}

TEST(SwayMeasures, CircleClosedForms) {
  const double A = 1.3, dt = 0.01;
  const int n = 1000;
  Eigen::MatrixXd x(n, 2);
  for (int k = 0; k < n; ++k) {
    x(k, 0) = A * std::cos(2 * std::numbers::pi * k * dt);
    x(k, 1) = A * std::sin(2 * std::numbers::pi * k * dt);
  }
  const SwayMeasures m = ComputeSwayMeasures(x, dt);
  EXPECT_NEAR(m.resultant.mean_distance, A, 1e-12);
  EXPECT_NEAR(m.resultant.rms_distance, A, 1e-12);
  EXPECT_NEAR(m.resultant.range, 2 * A, 1e-12);  // opposite points are sampled
  EXPECT_NEAR(m.resultant.path_length, 999 * 2 * A * std::sin(std::numbers::pi * dt), 1e-10);  // chords
  // s_AP^2 = s_ML^2 = A^2 / 2, no covariance: area = 2 pi F A^2 / 2.
  EXPECT_NEAR(m.confidence_ellipse_area, std::numbers::pi * FQuantileTwoDof(0.95, n - 2.0) * A * A, 1e-10);
}

TEST(SwayMeasures, FQuantileMatchesPublishedTables) {
  // F_{.05}(2, nu) from standard tables (e.g. NIST/SEMATECH e-Handbook,
  // 1.3.6.7.3): 4.103 (nu = 10), 3.316 (30), 3.072 (120); chi^2_2(.95)/2 =
  // -ln 0.05 = 2.9957 as nu -> infinity (Prieto's "3.00" for n > 120).
  EXPECT_NEAR(FQuantileTwoDof(0.95, 10), 4.103, 1e-3);
  EXPECT_NEAR(FQuantileTwoDof(0.95, 30), 3.316, 1e-3);
  EXPECT_NEAR(FQuantileTwoDof(0.95, 120), 3.072, 1e-3);
  EXPECT_NEAR(FQuantileTwoDof(0.95, 1e9), -std::log(0.05), 1e-6);
}

TEST(SwayMeasures, GaussianEllipseAreaAndCoverage) {
  // Sigma = [[4, 1.2], [1.2, 1]]: area = 2 pi F sqrt(det Sigma). With
  // n = 200000 the sample determinant's relative SE is ~sqrt(2/n) ~ 0.3 %,
  // so 1.5 % is 5 SE; the ellipse must hold 95 % of the points (binomial SE
  // sqrt(.95 .05 / n) = 0.05 %; 0.3 % tolerance).
  const int n = 200000;
  std::mt19937_64 rng(11);
  std::normal_distribution<double> normal;
  Eigen::Matrix2d sigma;
  sigma << 4, 1.2, 1.2, 1;
  const Eigen::Matrix2d L = sigma.llt().matrixL();
  Eigen::MatrixXd x(n, 2);
  for (int k = 0; k < n; ++k) x.row(k) = (L * Eigen::Vector2d(normal(rng), normal(rng))).transpose();
  const SwayMeasures m = ComputeSwayMeasures(x, 0.01);
  const double truth = 2 * std::numbers::pi * FQuantileTwoDof(0.95, n - 2.0) * std::sqrt(sigma.determinant());
  EXPECT_NEAR(m.confidence_ellipse_area, truth, 0.015 * truth);
  const Eigen::RowVector2d mean = x.colwise().mean();
  const Eigen::MatrixXd c = x.rowwise() - mean;
  const Eigen::Matrix2d s = c.transpose() * c / n;
  const Eigen::Matrix2d s_inv = s.inverse();
  int inside = 0;
  for (int k = 0; k < n; ++k) {
    const Eigen::Vector2d d = c.row(k).transpose();
    inside += d.dot(s_inv * d) <= 2.0 * m.f_quantile ? 1 : 0;
  }
  EXPECT_NEAR(static_cast<double>(inside) / n, 0.95, 0.003);
  // Gaussian |AP|: E|X| = sigma sqrt(2/pi); RMS = sigma (SE ~ 0.2 %).
  EXPECT_NEAR(m.ap.mean_distance, 2.0 * std::sqrt(2.0 / std::numbers::pi), 0.01 * 2.0);
  EXPECT_NEAR(m.ap.rms_distance, 2.0, 0.01 * 2.0);
}

// ---------------------------------------------------------------- independent implementation

TEST(SwayMeasures, MatchesIndependentImplementationOnRandomSway) {
  // Two AR(2) oscillators (~0.3 and ~0.8 Hz) with a drift, 15 s at 100 Hz.
  std::mt19937_64 rng(4);
  std::normal_distribution<double> normal;
  const int n = 1500;
  Eigen::MatrixXd x(n, 2);
  double a1 = 0, a2 = 0, b1 = 0, b2 = 0;
  for (int k = 0; k < n; ++k) {
    const double a = 1.97 * a1 - 0.975 * a2 + normal(rng);
    const double b = 1.9 * b1 - 0.95 * b2 + normal(rng);
    a2 = a1, a1 = a, b2 = b1, b1 = b;
    x(k, 0) = a + 0.01 * k;
    x(k, 1) = b - 3.0;
  }
  SwayMeasureOptions o;
  o.psd_segment_samples = 512;
  // Same definitions, different arithmetic order: 1e-9 relative.
  ExpectMatches(ComputeSwayMeasures(x, 0.01, o), Compute(x, 0.01, 512), 1e-9);
  o.psd_segment_samples = 300;  // not a power of two
  o.band_low_hz = 0.0;
  o.band_high_hz = 50.0;
  ExpectMatches(ComputeSwayMeasures(x, 0.01, o), Compute(x, 0.01, 300, 0.0, 50.0), 1e-9);
}

// The resultant range (the path's diameter; the hull is built from the
// points left by the octagon throw-away) against every pair of points, on
// clouds whose hulls differ: Gaussian, uniform in a square (many points
// near its edges), on a circle (every point a hull vertex), a segment
// (collinear, a degenerate octagon), a few distinct points repeated, and
// a cloud with one far outlier. Exact up to the rounding of one distance.
TEST(SwayMeasures, ResultantRangeIsThePairwiseMaximumOnAnyCloud) {
  std::mt19937_64 rng(2024);
  std::normal_distribution<double> gauss(0.0, 1.0);
  std::uniform_real_distribution<double> unit(-1.0, 1.0);
  const int n = 1500;
  for (int shape = 0; shape < 6; ++shape) {
    for (int rep = 0; rep < 4; ++rep) {
      Eigen::MatrixXd x(n, 2);
      for (int k = 0; k < n; ++k) {
        const double angle = 2.0 * std::numbers::pi * unit(rng);
        switch (shape) {
          case 0: x.row(k) << gauss(rng), 0.3 * gauss(rng); break;
          case 1: x.row(k) << unit(rng), unit(rng); break;
          case 2: x.row(k) << std::cos(angle), std::sin(angle); break;
          case 3: { const double t = unit(rng); x.row(k) << 2.0 * t, -0.5 * t; } break;
          case 4: x.row(k) << static_cast<double>(k % 3), static_cast<double>((k / 3) % 2); break;
          default: x.row(k) << 0.01 * gauss(rng), 0.01 * gauss(rng); break;
        }
      }
      if (shape == 5) x.row(n / 2) << 3.0, -2.0;  // one far outlier
      const SwayMeasures m = ComputeSwayMeasures(x, 0.01, SwayMeasureOptions{});
      const Eigen::MatrixXd c = x.rowwise() - x.colwise().mean();  // detrend = kMean
      double best = 0.0;
      for (int i = 0; i < n; ++i) {
        for (int j = i + 1; j < n; ++j) best = std::max(best, (c.row(i) - c.row(j)).squaredNorm());
      }
      EXPECT_NEAR(m.resultant.range, std::sqrt(best), 1e-14 * std::sqrt(best))
          << "shape " << shape << " rep " << rep;
    }
  }
}

TEST(SwayMeasures, LinearDetrendRemovesARamp) {
  // A ramp plus a unit sinusoid over T = 10 periods: after the linear
  // detrend the sinusoid is left minus its own least-squares line, whose
  // slope is cov(t, sin w t) / var(t) = (-1/w) / (T^2/12), so the RMS is
  // sqrt(1/2 - 12 / (w T)^2) (continuous time; sampling changes it < 1e-5).
  const int n = 1000;
  Eigen::MatrixXd x(n, 2);
  for (int k = 0; k < n; ++k) {
    x(k, 0) = 5.0 + 0.02 * k + std::sin(2 * std::numbers::pi * k * 0.01);
    x(k, 1) = -0.01 * k;
  }
  SwayMeasureOptions o;
  o.detrend = SwayDetrend::kLinear;
  const SwayMeasures m = ComputeSwayMeasures(x, 0.01, o);
  const double wT = 2 * std::numbers::pi * 10.0;
  EXPECT_NEAR(m.ap.rms_distance, std::sqrt(0.5 - 12.0 / (wT * wT)), 1e-4);
  EXPECT_NEAR(m.ml.rms_distance, 0.0, 1e-10);
}

// ---------------------------------------------------------------- real COP

std::filesystem::path BdsDir() { return std::filesystem::path(BALANCE_ID_SHARED_DATA) / "bds_santos2016"; }

// COPx (AP) and COPy (ML) in cm: columns 8 and 9 of the tab-separated file.
Eigen::MatrixXd ReadCop(const std::filesystem::path& file) {
  std::ifstream in(file);
  std::string line;
  std::getline(in, line);
  std::vector<double> v;
  while (std::getline(in, line)) {
    std::istringstream row(line);
    double c[9];
    int k = 0;
    while (k < 9 && row >> c[k]) ++k;
    if (k == 9) v.push_back(c[7]), v.push_back(c[8]);
  }
  Eigen::MatrixXd cop(v.size() / 2, 2);
  for (Eigen::Index t = 0; t < cop.rows(); ++t) cop(t, 0) = v[2 * t], cop(t, 1) = v[2 * t + 1];
  return cop;
}

TEST(SwayMeasures, BdsCopMatchesIndependentImplementation) {
  const std::filesystem::path dir = BdsDir();
  if (!std::filesystem::exists(dir / "BDS00073.txt")) GTEST_SKIP() << "no BDS data in " << dir;
  // Subject 7 eyes open firm (against the independent implementation, ~2 s
  // of brute-force range and direct DFT), and eyes closed on foam.
  for (const char* name : {"BDS00073.txt", "BDS00076.txt"}) {
    const Eigen::MatrixXd cop = ReadCop(dir / name);
    ASSERT_EQ(cop.rows(), 6000) << name;
    const SwayMeasures m = ComputeSwayMeasures(cop, 0.01);
    ASSERT_EQ(m.psd_segment_samples, 2048);
    if (std::string(name) == "BDS00073.txt") ExpectMatches(m, Compute(cop, 0.01, 2048), 1e-9);
    // The data set's README lists SD(COP_AP) 0.37-0.86 cm on firm ground and
    // 1.17-1.47 cm on foam (the 1/N RMS about the mean is that SD).
    if (std::string(name) == "BDS00073.txt") {
      EXPECT_GE(m.ap.rms_distance, 0.37);
      EXPECT_LE(m.ap.rms_distance, 0.86);
    } else {
      EXPECT_GE(m.ap.rms_distance, 1.17);
      EXPECT_LE(m.ap.rms_distance, 1.47);
    }
  }
}

}  // namespace
}  // namespace balance::imu
