// AnalyzeDelayStability -> core/delay (Zelei et al. 2021): rightmost roots
// (eq. 6-7), D-subdivision boundary, node-spiral separation line, fastest
// decay point (p*, d*, gamma*), closest point (p^, d^) in the dimensionless
// plane, worst-case gamma_1 under +-r gain errors (eq. 8), gamma_1 grid and
// an SVG chart (core/plot). Normalize checks proto shapes, limits, enum values and
// fills defaults; the plant (a > 0, tau > 0, a tau^2 < 2), gains and
// sensitivity fraction are the core's checks, mapped by DelayArguments().
#include <algorithm>
#include <cmath>

#include "balance/v1/delay.pb.h"
#include "server/service/method.h"
#include "server/service/delay_adapter.h"
#include "server/service/qualified_call.h"
#include "server/service/validation.h"

#include "core/delay/decay_rate_grid.h"
#include "core/delay/fastest_decay.h"
#include "core/delay/plant.h"
#include "core/delay/rightmost_roots.h"
#include "core/delay/sensitivity.h"
#include "core/delay/separation_line.h"
#include "core/delay/stability_boundary.h"
#include "core/plot/stability_chart.h"

namespace balance::server {

using balance::v1::AnalyzeDelayStabilityRequest;
using balance::v1::AnalyzeDelayStabilityResponse;

namespace {

constexpr uint32_t kDefaultRoots = 3;
constexpr uint32_t kMaxRoots = 20;
constexpr int kMaxPoints = 10000;

Status Normalize(AnalyzeDelayStabilityRequest* r, const ServiceLimits& limits) {
  Violations v;
  if (r->roots_per_point() == 0) r->set_roots_per_point(kDefaultRoots);
  // Checked here although RootOptions checks it too: the core sees it only
  // when points are given, and it is part of the cache key either way.
  if (r->roots_per_point() > kMaxRoots) v.Add("roots_per_point", "must be <= 20");
  if (r->points_size() > kMaxPoints) v.Add("points", "at most 10000 points");
  if (r->sensitivity_fraction() == 0) r->set_sensitivity_fraction(0.1);
  // Unspecified = the paper's Fig. 4 reading (normalized so both spellings
  // share one cache key).
  if (r->sensitivity_mode() == balance::v1::SENSITIVITY_MODE_UNSPECIFIED) {
    r->set_sensitivity_mode(balance::v1::SENSITIVITY_MODE_SEPARATION_LINE_D);
  }
  if (!balance::v1::SensitivityMode_IsValid(r->sensitivity_mode())) {
    v.Add("sensitivity_mode", "unknown enum value");
  }
  if (r->has_grid()) {
    const auto& g = r->grid();
    if (g.p_count() < 2 || g.p_count() > 4000) v.Add("grid.p_count", "must be in [2, 4000]");
    if (g.d_count() < 2 || g.d_count() > 4000) v.Add("grid.d_count", "must be in [2, 4000]");
    if (!(std::isfinite(g.p_min_per_s2()) && std::isfinite(g.p_max_per_s2()) &&
          g.p_min_per_s2() < g.p_max_per_s2())) {
      v.Add("grid.p_max_per_s2", "p range must be finite with p_min < p_max");
    }
    if (!(std::isfinite(g.d_min_per_s()) && std::isfinite(g.d_max_per_s()) &&
          g.d_min_per_s() < g.d_max_per_s())) {
      v.Add("grid.d_max_per_s", "d range must be finite with d_min < d_max");
    }
    if (uint64_t{g.p_count()} * g.d_count() > limits.max_grid_points) {
      v.Add("grid", "p_count * d_count must be <= " + std::to_string(limits.max_grid_points));
    }
  }
  return v.ToStatus();
}

namespace dl = balance::delay;

void ToProto(const dl::Polyline& line, balance::v1::Polyline* out) {
  for (const dl::ChartPoint& pt : line) {
    out->add_x(pt.p);
    out->add_y(pt.d);
  }
}

balance::v1::SeparationBranch Branch(dl::SeparationBranch b) {
  return b == dl::SeparationBranch::kUpper ? balance::v1::SEPARATION_BRANCH_UPPER
                                           : balance::v1::SEPARATION_BRANCH_LOWER;
}

Status Compute(const AnalyzeDelayStabilityRequest& r, AnalyzeDelayStabilityResponse* out,
               const CallContext& ctx) {
  dl::DelayedPdPlant plant;
  plant.a = r.a_per_s2();
  plant.tau = r.tau_s();
  dl::RootOptions ro;
  ro.num_roots = static_cast<int>(r.roots_per_point());
  for (const auto& pt : r.points()) {
    if (ctx.IsCancelled()) return Status(Code::kCancelled, "cancelled");
    // The gains p, d of point i are qualified as its request fields.
    const std::string point = Index("points", out->point_roots_size());
    const dl::RightmostRoots roots = QualifiedCall(
        [&point](const std::string& a) {
          if (a == "p") return Path(point, "p_per_s2");
          if (a == "d") return Path(point, "d_per_s");
          return a;
        },
        [&] { return dl::ComputeRightmostRoots(plant, pt.p_per_s2(), pt.d_per_s(), ro); });
    auto* pr = out->add_point_roots();
    *pr->mutable_point() = pt;
    for (const auto& z : roots.roots) {
      auto* c = pr->add_roots();
      c->set_real(z.real());
      c->set_imag(z.imag());
    }
    pr->set_gamma1_per_s(roots.gamma1);
    if (!roots.certified) {
      out->mutable_metadata()->add_warnings(
          "points: a rightmost root could not be certified by the argument principle");
    }
  }
  const dl::StabilityBoundary boundary = dl::ComputeStabilityBoundary(plant);
  ToProto(boundary.static_segment, out->add_stability_boundary());
  ToProto(boundary.hopf_curve, out->add_stability_boundary());
  const dl::SeparationLine line = dl::ComputeSeparationLine(plant);
  ToProto(line.LowerPolyline(), out->mutable_separation_lower());
  ToProto(line.UpperPolyline(), out->mutable_separation_upper());

  // Worst-case gamma_1 around (p, d): by default along the node-spiral line
  // with d within +-f (Zelei et al. 2021, Fig. 4c; reproduces the paper's numbers,
  // docs/delay.md); SENSITIVITY_MODE_BOX: the p, d box of eq. (8).
  dl::SensitivityOptions so;
  so.relative_perturbation = r.sensitivity_fraction();
  const bool box = r.sensitivity_mode() == balance::v1::SENSITIVITY_MODE_BOX;
  const auto worst = [&](double p, double d) {
    return box ? dl::WorstCaseDecayRate(plant, p, d, so).gamma_worst
               : dl::WorstCaseAlongSeparationLine(plant, p, d, dl::GainAxis::kD,
                                                  r.sensitivity_fraction())
                     .gamma_worst;
  };
  const dl::FastestDecayPoint fastest = dl::ComputeFastestDecayPoint(plant);
  auto* f = out->mutable_fastest();
  f->mutable_point()->set_p_per_s2(fastest.p);
  f->mutable_point()->set_d_per_s(fastest.d);
  f->set_gamma_per_s(fastest.gamma);
  f->set_worst_gamma_per_s(worst(fastest.p, fastest.d));
  if (r.has_measured()) {
    const dl::ClosestSeparationPoint c = dl::FindClosestSeparationPoint(
        plant, r.measured().p_per_s2(), r.measured().d_per_s());
    auto* cp = out->mutable_closest();
    cp->mutable_point()->set_p_per_s2(c.p);
    cp->mutable_point()->set_d_per_s(c.d);
    cp->set_distance_dimensionless(c.distance_dimensionless);
    cp->set_branch(Branch(c.branch));
    cp->set_gamma_per_s(c.gamma);
    cp->set_worst_gamma_per_s(worst(c.p, c.d));
    cp->set_h3_upper(c.h3_upper);
  }
  if (r.has_grid()) {
    if (ctx.IsCancelled()) return Status(Code::kCancelled, "cancelled");
    const auto& g = r.grid();
    const Eigen::VectorXd p = Eigen::VectorXd::LinSpaced(g.p_count(), g.p_min_per_s2(), g.p_max_per_s2());
    const Eigen::VectorXd d = Eigen::VectorXd::LinSpaced(g.d_count(), g.d_min_per_s(), g.d_max_per_s());
    dl::DecayRateGridOptions go;
    go.should_stop = [&ctx] { return ctx.IsCancelled(); };  // polled per row
    const dl::DecayRateGrid grid = dl::ComputeDecayRateGrid(plant, p, d, go);
    if (grid.stopped) return Status(Code::kCancelled, "cancelled");
    FromEigen(grid.gamma1, out->mutable_gamma1_grid());
    if (grid.uncertified > 0) {
      out->mutable_metadata()->add_warnings(
          "grid: " + std::to_string(grid.uncertified) + " points not certified");
    }
  }
  if (r.include_svg()) out->set_svg(RenderStabilityChartSvg(r, *out));
  return Status::Ok();
}

// Every core/delay function names the plant ("plant.a", "plant.tau"; a
// tau^2 >= 2 names "plant", the delay being what makes it unstabilizable);
// the per-point gains are qualified in Compute.
ArgumentMap DelayArguments() {
  return ArgumentMap{
      {"plant.a", "a_per_s2"},
      {"plant.tau", "tau_s"},
      {"plant", "tau_s"},
      {"points", "points"},
      {"options.num_roots", "roots_per_point"},
      {"p_bar", "measured.p_per_s2"},
      {"d_bar", "measured.d_per_s"},
      {"relative_perturbation", "sensitivity_fraction"},
      {"options.relative_perturbation", "sensitivity_fraction"},
      {"p_values", "grid"},
      {"d_values", "grid"},
  };
}

}  // namespace

std::string RenderStabilityChartSvg(const AnalyzeDelayStabilityRequest& request,
                                    const AnalyzeDelayStabilityResponse& r) {
  const auto curve = [](const balance::v1::Polyline& line) {
    return plot::GainCurve{{line.x().begin(), line.x().end()}, {line.y().begin(), line.y().end()}};
  };
  const auto point = [](const balance::v1::GainPoint& g) { return plot::GainPoint{g.p_per_s2(), g.d_per_s()}; };
  plot::StabilityChartData chart;
  chart.a_per_s2 = request.a_per_s2();
  chart.tau_s = request.tau_s();
  if (r.stability_boundary_size() == 2) {
    chart.static_segment = curve(r.stability_boundary(0));
    chart.hopf_curve = curve(r.stability_boundary(1));
  }
  chart.separation_lower = curve(r.separation_lower());
  chart.separation_upper = curve(r.separation_upper());
  if (request.has_grid() && r.gamma1_grid().rows() > 0) {
    const auto& g = request.grid();
    const Eigen::VectorXd p = Eigen::VectorXd::LinSpaced(g.p_count(), g.p_min_per_s2(), g.p_max_per_s2());
    const Eigen::VectorXd d = Eigen::VectorXd::LinSpaced(g.d_count(), g.d_min_per_s(), g.d_max_per_s());
    // gamma1_grid rows are d values, columns p values: the chart's layout.
    chart.gamma1 = plot::Gamma1Grid{{p.data(), p.data() + p.size()},
                                    {d.data(), d.data() + d.size()},
                                    {r.gamma1_grid().data().begin(), r.gamma1_grid().data().end()}};
    // Contours at gamma*/3 and 2 gamma*/3, as in Fig. 3 of Zelei et al. 2021.
    const Eigen::Map<const Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>> gamma1(
        r.gamma1_grid().data().data(), d.size(), p.size());
    for (double f : {1.0 / 3.0, 2.0 / 3.0}) {
      plot::Gamma1Contour contour{f * r.fastest().gamma_per_s(), {}};
      for (const dl::Polyline& line : dl::ExtractContourLines(p, d, gamma1, contour.level)) {
        plot::GainCurve c;
        for (const dl::ChartPoint& q : line) c.p.push_back(q.p), c.d.push_back(q.d);
        contour.lines.push_back(c);
      }
      chart.contours.push_back(contour);
    }
  }
  if (r.has_fastest()) chart.fastest = point(r.fastest().point());
  if (r.has_closest()) chart.closest = point(r.closest().point());
  if (request.has_measured()) chart.measured = point(request.measured());
  for (const auto& pt : request.points()) chart.points.push_back(point(pt));
  chart.points_legend = "requested points (numbered in order)";
  return plot::RenderStabilityChart(chart);
}

MethodSpec AnalyzeDelayStabilityMethod() {
  MethodSpec m = MakeMethod<AnalyzeDelayStabilityRequest, AnalyzeDelayStabilityResponse>(
      "AnalyzeDelayStability", "core/delay",
      "a_per_s2", &Normalize, &Compute);
  m.arguments = DelayArguments();
  return m;
}

}  // namespace balance::server
