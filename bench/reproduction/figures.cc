#include "bench/reproduction/figures.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <map>

namespace balance::reproduction {
namespace {

const char* kPalette[] = {"#1f77b4", "#d62728", "#2ca02c", "#9467bd", "#ff7f0e", "#8c564b"};

std::string Pretty(double v) {
  char buffer[32];
  std::snprintf(buffer, sizeof(buffer), "%g", v);
  return buffer;
}

std::string F(double v) { return CsvTable::Format(v); }

// The zero-error reference: a dashed grey line over the series' x extent.
plot::Series ZeroLine(const std::vector<plot::Series>& series) {
  plot::Series zero;
  zero.color = "#888888";
  zero.dashed = true;
  zero.width = 1.0;
  double lo = INFINITY, hi = -INFINITY;
  for (const plot::Series& s : series) {
    for (double x : s.x) lo = std::min(lo, x), hi = std::max(hi, x);
  }
  if (lo <= hi) zero.x = {lo, hi}, zero.y = {0.0, 0.0};
  return zero;
}

}  // namespace

CsvTable Figure1Csv(const std::vector<ScalarCellResult>& results) {
  CsvTable t({"sigma_r", "a", "method", "m", "n_trials", "iterations", "mean_error",
              "sd_error"});
  for (const ScalarCellResult& r : results) {
    t.AddRow({F(r.sigma_r), F(r.a), r.method, std::to_string(r.m), std::to_string(r.n_trials),
              std::to_string(r.iterations), F(r.mean_error), F(r.sd_error)});
  }
  return t;
}

Figure Figure1Svg(const std::vector<ScalarCellResult>& results) {
  Figure fig;
  fig.title = "Fig. 1 reproduction: mean +/- SD of a_hat - a (n_T = 5, N = 3000)";
  fig.columns = 2;
  // One panel per sigma_r, one series per method, in first-seen order.
  std::vector<double> sigmas;
  std::vector<std::string> methods;
  for (const ScalarCellResult& r : results) {
    if (std::find(sigmas.begin(), sigmas.end(), r.sigma_r) == sigmas.end()) {
      sigmas.push_back(r.sigma_r);
    }
    if (std::find(methods.begin(), methods.end(), r.method) == methods.end()) {
      methods.push_back(r.method);
    }
  }
  for (double s : sigmas) {
    plot::Chart p;
    p.title = "sigma_r = " + Pretty(s);
    p.x_label = "a";
    p.y_label = "a_hat - a";
    p.y_range = plot::AxisRange{-1.0, 1.0};  // CR(1) blows up near a = 0; keep the other curves readable
    for (size_t j = 0; j < methods.size(); ++j) {
      plot::Series series;
      series.label = methods[j];
      series.color = kPalette[j % 6];
      for (const ScalarCellResult& r : results) {
        if (r.sigma_r != s || r.method != methods[j]) continue;
        // Offset the methods slightly along a so error bars do not overlap.
        series.x.push_back(r.a + 0.015 * (static_cast<double>(j) - 1.0));
        series.y.push_back(r.mean_error);
        series.y_error.push_back(r.sd_error);
      }
      p.series.push_back(std::move(series));
    }
    p.series.push_back(ZeroLine(p.series));
    fig.line_panels.push_back(std::move(p));
  }
  return fig;
}

CsvTable Figure2Csv(const HyperparameterResult& results) {
  CsvTable t({"panel", "a", "m", "n_trials", "iterations", "mean_abs_error", "sd_abs_error"});
  for (const ScalarCellResult& r : results.m_sweep) {
    t.AddRow({"A_m_sweep", F(r.a), std::to_string(r.m), std::to_string(r.n_trials),
              std::to_string(r.iterations), F(r.mean_abs_error), F(r.sd_abs_error)});
  }
  for (const ScalarCellResult& r : results.n_trials_sweep) {
    t.AddRow({"B_nT_sweep", F(r.a), std::to_string(r.m), std::to_string(r.n_trials),
              std::to_string(r.iterations), F(r.mean_abs_error), F(r.sd_abs_error)});
  }
  return t;
}

namespace {

// Two panels (mean and SD of |a_hat - a|) for one sweep, one series per key.
void SweepPanels(const std::vector<ScalarCellResult>& rows, bool key_is_m,
                 const std::string& name, Figure* fig) {
  std::map<int, plot::Series> mean, sd;
  for (const ScalarCellResult& r : rows) {
    const int key = key_is_m ? r.m : r.n_trials;
    for (auto* target : {&mean, &sd}) {
      plot::Series& s = (*target)[key];
      s.label = (key_is_m ? "m = " : "n_T = ") + std::to_string(key);
      s.x.push_back(r.a);
    }
    mean[key].y.push_back(r.mean_abs_error);
    sd[key].y.push_back(r.sd_abs_error);
  }
  plot::Chart pm, ps;
  pm.title = name + ": mean |a_hat - a|";
  ps.title = name + ": SD of |a_hat - a|";
  for (plot::Chart* p : {&pm, &ps}) {
    p->x_label = "a";
    // CR(1) at a = 0 reaches |error| ~ 10 (eq. 18 divides by a); clip so the
    // plateau in m and the gain in n_T stay visible. The CSV has all values.
    p->y_range = plot::AxisRange{0.0, 0.25};
  }
  pm.y_label = "mean |error|";
  ps.y_label = "SD |error|";
  size_t j = 0;
  for (auto& [key, s] : mean) {
    s.color = kPalette[j % 6];
    sd[key].color = kPalette[j % 6];
    pm.series.push_back(s);
    ps.series.push_back(sd[key]);
    ++j;
  }
  fig->line_panels.push_back(pm);
  fig->line_panels.push_back(ps);
}

}  // namespace

Figure Figure2Svg(const HyperparameterResult& results) {
  Figure fig;
  fig.title = "Fig. 2 reproduction: CR(m) absolute error, sigma_w = sigma_v = 1";
  fig.columns = 2;
  SweepPanels(results.m_sweep, true, "A (n_T = 5)", &fig);
  SweepPanels(results.n_trials_sweep, false, "B (m = 5)", &fig);
  return fig;
}

CsvTable DipCsv(const std::vector<DipCellResult>& cells) {
  CsvTable t({"sigma_e", "sigma_v", "iterations", "ols_e_a_mean_pct", "ols_e_a_sd_pct",
              "ols_e_k_mean_pct", "ols_e_k_sd_pct", "cr_e_a_mean_pct", "cr_e_a_sd_pct",
              "cr_e_k_mean_pct", "cr_e_k_sd_pct"});
  for (const DipCellResult& c : cells) {
    t.AddRow({F(c.sigma_e), F(c.sigma_v), std::to_string(c.iterations), F(100 * c.ols_e_a_mean),
              F(100 * c.ols_e_a_sd), F(100 * c.ols_e_k_mean), F(100 * c.ols_e_k_sd),
              F(100 * c.cr_e_a_mean), F(100 * c.cr_e_a_sd), F(100 * c.cr_e_k_mean),
              F(100 * c.cr_e_k_sd)});
  }
  return t;
}

Figure DipSvg(const std::string& title, const DipGridConfig& config,
              const std::vector<DipCellResult>& cells) {
  Figure fig;
  fig.title = title;
  fig.columns = 2;
  fig.panel_height = 240;
  auto panel = [&](const std::string& name, double DipCellResult::*field) {
    plot::Heatmap h;
    h.title = name;
    h.row_axis_label = "sigma_e";
    h.col_axis_label = "sigma_v";
    for (double s : config.sigma_e) h.row_labels.push_back(Pretty(s));
    for (double s : config.sigma_v) h.col_labels.push_back(Pretty(s));
    h.values.assign(config.sigma_e.size(), std::vector<double>(config.sigma_v.size(), NAN));
    for (const DipCellResult& c : cells) {
      for (size_t i = 0; i < config.sigma_e.size(); ++i) {
        for (size_t j = 0; j < config.sigma_v.size(); ++j) {
          if (c.sigma_e == config.sigma_e[i] && c.sigma_v == config.sigma_v[j]) {
            h.values[i][j] = 100.0 * (c.*field);
          }
        }
      }
    }
    h.value_min = 0.0;
    return h;
  };
  fig.heatmap_panels.push_back(panel("OLS mean e_A (%)", &DipCellResult::ols_e_a_mean));
  fig.heatmap_panels.push_back(panel("OLS mean e_K (%)", &DipCellResult::ols_e_k_mean));
  fig.heatmap_panels.push_back(panel("CR mean e_A (%)", &DipCellResult::cr_e_a_mean));
  fig.heatmap_panels.push_back(panel("CR mean e_K (%)", &DipCellResult::cr_e_k_mean));
  return fig;
}

}  // namespace balance::reproduction
