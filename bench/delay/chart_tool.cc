// Reproduction tool for the delayed-PD stability analysis (Zelei et al.
// 2021): prints (p*, d*, gamma*), the closest separation point and the
// Fig. 4 sensitivity numbers, and writes a Fig. 3-style SVG chart.
//
// usage: bench_delay_chart [a tau [p_bar d_bar [out.svg]]]
//   default: subject 9 of the paper (a from Table 3 with h = 0.55 l, tau
//   such that gamma* = -2.98 as printed in the Results) and the overall mean
//   gains of Table 1 (p_bar = 5.37, d_bar = 3.55).
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>

#include "core/delay/delayed_pd.h"
#include "core/plot/stability_chart.h"

using namespace balance::delay;

int main(int argc, char** argv) {
  double a, tau;
  if (argc >= 3) {
    a = std::atof(argv[1]);
    tau = std::atof(argv[2]);
  } else {
    const double l = 1.92, h = 0.55 * l, g = 9.81;  // subject 9, Table 3
    a = 0.09 * g * h / (0.05 * l * l + h * h);      // eq. (4), k_t = 0.91 mgh
    const double gs = -2.98, qa = gs * gs - a, qb = 4 * gs;
    tau = (-qb - std::sqrt(qb * qb - 8 * qa)) / (2 * qa);
  }
  const double p_bar = argc >= 5 ? std::atof(argv[3]) : 5.37;
  const double d_bar = argc >= 5 ? std::atof(argv[4]) : 3.55;
  const char* out_path = argc >= 6 ? argv[5] : "stability_chart.svg";
  const DelayedPdPlant plant{a, tau};
  std::string error;
  if (!plant.IsValid(&error) || !plant.IsStabilizable()) {
    std::fprintf(stderr, "invalid plant: %s\n", error.c_str());
    return 2;
  }
  const FastestDecayPoint star = ComputeFastestDecayPoint(plant);
  std::printf("a = %.6f 1/s^2, tau = %.6f s\n", a, tau);
  std::printf("fastest decay: p* = %.6f, d* = %.6f, gamma* = %.6f\n", star.p,
              star.d, star.gamma);
  const RightmostRoots at_star = ComputeRightmostRoots(plant, star.p, star.d);
  std::printf("root finder at (p*, d*): %s\n", at_star.BriefReport().c_str());
  const ClosestSeparationPoint hat = FindClosestSeparationPoint(plant, p_bar, d_bar);
  std::printf("closest to (%.3f, %.3f): p^ = %.6f, d^ = %.6f, gamma = %.6f, "
              "distance~ = %.6f, branch %s, H3 criterion %s\n",
              p_bar, d_bar, hat.p, hat.d, hat.gamma, hat.distance_dimensionless,
              ToString(hat.branch), hat.h3_upper ? "yes" : "no");
  // Fig. 4: +-10 % at (p*, d*) and at the upper-branch point with
  // gamma_1 = -2.59 (the paper's (p^, d^) of subject 9).
  const SeparationLinePoint fig4_hat =
      SeparationPointAt(plant, SeparationBranch::kUpper, std::max(-2.59, star.gamma));
  for (GainAxis axis : {GainAxis::kD, GainAxis::kP, GainAxis::kBoth}) {
    const auto s1 = WorstCaseAlongSeparationLine(plant, star.p, star.d, axis);
    const auto s2 = WorstCaseAlongSeparationLine(plant, fig4_hat.p, fig4_hat.d, axis);
    std::printf("along line, window on %-4s: (p*,d*) %.4f -> %.4f | upper %.4f -> %.4f\n",
                ToString(axis), star.gamma, s1.gamma_worst, fig4_hat.gamma, s2.gamma_worst);
  }
  for (PerturbationSet set : {PerturbationSet::kBox, PerturbationSet::kSeparate}) {
    SensitivityOptions o;
    o.set = set;
    const auto s1 = WorstCaseDecayRate(plant, star.p, star.d, o);
    const auto s2 = WorstCaseDecayRate(plant, fig4_hat.p, fig4_hat.d, o);
    std::printf("gain box %-8s: (p*,d*) %.4f -> %.4f | upper %.4f -> %.4f\n",
                ToString(set), s1.gamma_nominal, s1.gamma_worst, s2.gamma_nominal,
                s2.gamma_worst);
  }
  // Chart (Fig. 3 layout): boundary, gamma_1 shading, gamma* / 3 and
  // 2 gamma* / 3 contours, separation line, markers.
  const StabilityBoundary boundary = ComputeStabilityBoundary(plant, 400);
  double p_max = 0, d_max = 0;
  for (const ChartPoint& q : boundary.hopf_curve) {
    p_max = std::max(p_max, q.p);
    d_max = std::max(d_max, q.d);
  }
  p_max *= 1.1;
  d_max *= 1.1;
  const int n = 200;
  const Eigen::VectorXd ps = Eigen::VectorXd::LinSpaced(n, 0.0, p_max);
  const Eigen::VectorXd ds = Eigen::VectorXd::LinSpaced(n, 0.0, d_max);
  const auto t0 = std::chrono::steady_clock::now();
  const DecayRateGrid grid = ComputeDecayRateGrid(plant, ps, ds);
  const auto t1 = std::chrono::steady_clock::now();
  std::printf("gamma1 grid %dx%d: %.1f ms, %d cold starts, %d uncertified\n", n, n,
              std::chrono::duration<double, std::milli>(t1 - t0).count(),
              grid.cold_starts, grid.uncertified);
  const auto curve = [](const Polyline& line) {
    balance::plot::GainCurve c;
    for (const ChartPoint& q : line) c.p.push_back(q.p), c.d.push_back(q.d);
    return c;
  };
  balance::plot::StabilityChartData chart;
  chart.a_per_s2 = a;
  chart.tau_s = tau;
  chart.static_segment = curve(boundary.static_segment);
  chart.hopf_curve = curve(boundary.hopf_curve);
  const SeparationLine line = ComputeSeparationLine(plant, 200);
  chart.separation_lower = curve(line.LowerPolyline());
  chart.separation_upper = curve(line.UpperPolyline());
  balance::plot::Gamma1Grid shading{{ps.data(), ps.data() + n}, {ds.data(), ds.data() + n}, {}};
  for (int j = 0; j < n; ++j)
    for (int i = 0; i < n; ++i) shading.gamma1.push_back(grid.gamma1(j, i));  // rows = d
  chart.gamma1 = shading;
  for (double f : {1.0 / 3.0, 2.0 / 3.0}) {
    balance::plot::Gamma1Contour contour{f * star.gamma, {}};
    for (const Polyline& c : ExtractContourLines(ps, ds, grid.gamma1, f * star.gamma))
      contour.lines.push_back(curve(c));
    chart.contours.push_back(contour);
  }
  chart.fastest = balance::plot::GainPoint{star.p, star.d};
  chart.closest = balance::plot::GainPoint{hat.p, hat.d};
  chart.measured = balance::plot::GainPoint{p_bar, d_bar};
  std::ofstream(out_path) << balance::plot::RenderStabilityChart(chart);
  std::printf("wrote %s\n", out_path);
  return 0;
}
