#include "clients/report/push_analysis.h"

#include <algorithm>
#include <cmath>

#include "clients/report/assess_table.h"
#include "core/plot/svg_text.h"

namespace balance::clients {
namespace {

using plot::Escape;

// The chart's extent: the stable region, the fits and (p*, d*), from 0 with
// 8 % headroom, so the grid covers everything drawn.
void SetGrid(const v1::AnalyzeDelayStabilityResponse& outline, v1::AnalyzeDelayStabilityRequest* request) {
  double p_max = outline.fastest().point().p_per_s2(), d_max = outline.fastest().point().d_per_s();
  for (const v1::Polyline& line : outline.stability_boundary()) {
    for (double p : line.x()) p_max = std::max(p_max, p);
    for (double d : line.y()) d_max = std::max(d_max, d);
  }
  for (const v1::GainPoint& g : request->points()) {
    if (std::isfinite(g.p_per_s2())) p_max = std::max(p_max, g.p_per_s2());
    if (std::isfinite(g.d_per_s())) d_max = std::max(d_max, g.d_per_s());
  }
  v1::GainGrid* grid = request->mutable_grid();
  grid->set_p_min_per_s2(0);
  grid->set_p_max_per_s2(1.08 * p_max);
  grid->set_p_count(kChartGridP);
  grid->set_d_min_per_s(0);
  grid->set_d_max_per_s(1.08 * d_max);
  grid->set_d_count(kChartGridD);
}

std::string PushCell(const std::string& v, bool num = true) {
  return std::string(num ? "<td class=\"n\">" : "<td>") + Escape(v) + "</td>";
}

std::string Direction(v1::PushDirection d) {
  return d == v1::PUSH_DIRECTION_PA ? "PA" : d == v1::PUSH_DIRECTION_AP ? "AP" : "\u2013";
}

std::string MeanSd(const v1::Statistics& s) { return FormatNumber(s.mean()) + " \u00b1 " + FormatNumber(s.sd(), 2); }

}  // namespace

CallStatus AnalyzePush(BalanceClient& client, const v1::FitDelayedPdRequest& request, PushAnalysis* out,
                       std::string* failed_method) {
  *failed_method = "FitDelayedPd";
  for (const v1::RecoveryTrial& t : request.trials()) out->directions.push_back(t.direction());
  CallStatus status = client.Call("FitDelayedPd", request, &out->fit);
  if (!status.ok) return status;
  // The chart at the mean delay, as Fig. 3 of Zelei et al. draws a subject.
  const v1::SubjectSummary& s = out->fit.summary();
  v1::AnalyzeDelayStabilityRequest& r = out->stability_request;
  r.set_a_per_s2(out->fit.a_per_s2());
  r.set_tau_s(s.tau_s().mean());
  for (const v1::TrialFit& f : out->fit.fits()) {
    v1::GainPoint* g = r.add_points();
    g->set_p_per_s2(f.p_per_s2());
    g->set_d_per_s(f.d_per_s());
  }
  r.mutable_measured()->set_p_per_s2(s.p_per_s2().mean());
  r.mutable_measured()->set_d_per_s(s.d_per_s().mean());
  // First the outline (cheap), to size the gamma_1 grid; then the chart.
  *failed_method = "AnalyzeDelayStability";
  v1::AnalyzeDelayStabilityResponse outline;
  status = client.Call("AnalyzeDelayStability", r, &outline);
  if (!status.ok) return status;
  SetGrid(outline, &r);
  r.set_include_svg(true);
  return client.Call("AnalyzeDelayStability", r, &out->stability);
}

std::string RenderPushSection(const PushAnalysis& push) {
  const v1::FitDelayedPdResponse& fit = push.fit;
  const v1::SubjectSummary& s = fit.summary();
  const v1::AnalyzeDelayStabilityResponse& st = push.stability;
  std::string h =
      "<h2>Push recovery: delayed PD control</h2>\n<p class=\"note\">Fit of &theta;&Prime; &minus; a&theta; = "
      "&minus;p&theta;(t &minus; &tau;) &minus; d&theta;&prime;(t &minus; &tau;) to each recovery (Zelei, Milton, "
      "Stepan &amp; Insperger 2021, eqs. 3 and 11); a = " + FormatNumber(fit.a_per_s2()) +
      " 1/s&sup2;. The chart is drawn at the mean delay &tau; = " + FormatNumber(s.tau_s().mean()) +
      " s; its numbered points are the trials below.</p>\n<table>\n<tr><th>trial</th><th>file</th>"
      "<th>direction</th><th>&tau; (s)</th><th>p (1/s&sup2;)</th><th>d (1/s)</th><th>R&sup2;</th>"
      "<th>&gamma;&#8321; at the mean &tau; (1/s)</th><th>stable</th></tr>\n";
  for (int i = 0; i < fit.fits_size(); ++i) {
    const v1::TrialFit& f = fit.fits(i);
    const std::string file = i < static_cast<int>(push.sources.size()) ? push.sources[i] : "";
    const std::string gamma = i < st.point_roots_size() ? FormatNumber(st.point_roots(i).gamma1_per_s()) : "\u2013";
    h += "<tr>" + PushCell(std::to_string(i + 1), false) + PushCell(file, false) +
         PushCell(Direction(i < static_cast<int>(push.directions.size()) ? push.directions[i]
                                                                   : v1::PUSH_DIRECTION_UNSPECIFIED),
              false) +
         PushCell(FormatNumber(f.tau_s())) + PushCell(FormatNumber(f.p_per_s2())) + PushCell(FormatNumber(f.d_per_s())) +
         PushCell(FormatNumber(f.r_squared(), 4)) + PushCell(gamma) + PushCell(f.outside_stable_region() ? "no" : "yes", false) +
         "</tr>\n";
  }
  h += "</table>\n<table>\n<tr><th>quantity</th><th>value</th><th>note</th></tr>\n";
  h += "<tr>" + PushCell("mean delay \u03c4", false) + PushCell(MeanSd(s.tau_s())) + PushCell("mean \u00b1 SD (s)", false) + "</tr>\n";
  h += "<tr>" + PushCell("mean gains (p\u0304, d\u0304)", false) +
       PushCell(FormatNumber(s.p_per_s2().mean()) + ", " + FormatNumber(s.d_per_s().mean())) +
       PushCell("SD " + FormatNumber(s.p_per_s2().sd(), 2) + ", " + FormatNumber(s.d_per_s().sd(), 2), false) + "</tr>\n";
  h += "<tr>" + PushCell("fastest decay (p*, d*)", false) +
       PushCell(FormatNumber(st.fastest().point().p_per_s2()) + ", " + FormatNumber(st.fastest().point().d_per_s())) +
       PushCell("\u03b3* = " + FormatNumber(st.fastest().gamma_per_s()) + " 1/s (triple real root)", false) + "</tr>\n";
  h += "<tr>" + PushCell("closest on the node\u2013spiral line (p\u0302, d\u0302)", false) +
       PushCell(FormatNumber(st.closest().point().p_per_s2()) + ", " + FormatNumber(st.closest().point().d_per_s())) +
       PushCell("\u03b3\u2081 = " + FormatNumber(st.closest().gamma_per_s()) + " 1/s, " +
                (st.closest().branch() == v1::SEPARATION_BRANCH_UPPER ? "upper" : "lower") + " branch",
            false) +
       "</tr>\n";
  h += "<tr>" + PushCell("H1: mean vs (p\u0302, d\u0302)", false) +
       PushCell(FormatNumber(s.h1_p_value_p(), 3) + ", " + FormatNumber(s.h1_p_value_d(), 3)) +
       PushCell("two-sided p-values for p, d", false) + "</tr>\n";
  h += "<tr>" + PushCell("H2: mean vs (p*, d*)", false) +
       PushCell(FormatNumber(s.h2_p_value_p(), 3) + ", " + FormatNumber(s.h2_p_value_d(), 3)) +
       PushCell("two-sided p-values for p, d", false) + "</tr>\n</table>\n";
  h += "<div class=\"fig\">" + st.svg() + "</div>\n";
  for (const std::string& w : fit.metadata().warnings()) h += "<p class=\"note\">" + Escape(w) + "</p>\n";
  return h;
}

}  // namespace balance::clients
