#include "clients/report/html_report.h"

#include <algorithm>
#include <cmath>
#include <vector>

#include "clients/report/assess_table.h"
#include "core/plot/chart.h"
#include "clients/io/text_format.h"

namespace balance::clients {
namespace {

using plot::Escape;

struct Trace {
  std::vector<double> t, ap, ml;
};

// The sway of trial k from the returned states: IMU/states tilt in deg, COP
// in the recording's unit. Empty when the states were not returned.
Trace TraceOf(const v1::AssessBalanceResponse& r, int k, bool* has_ml) {
  Trace tr;
  const v1::Recording& s = r.states();
  *has_ml = r.model() != "double_inverted_pendulum";
  if (k >= s.trials_size() || s.channel_count() < 2) return tr;
  const double scale = r.model() == "cop" ? 1.0 : kDegreesPerRadian;
  const auto& data = s.trials(k).data();
  const size_t n = static_cast<size_t>(data.size()) / s.channel_count();
  double mean_ap = 0, mean_ml = 0;
  for (size_t i = 0; i < n; ++i) {
    mean_ap += data[static_cast<int>(i * s.channel_count())];
    mean_ml += data[static_cast<int>(i * s.channel_count() + 1)];
  }
  mean_ap /= static_cast<double>(n);
  mean_ml /= static_cast<double>(n);
  // Referenced to the trial mean, as the sway measures are (Prieto et al.).
  for (size_t i = 0; i < n; ++i) {
    tr.t.push_back(static_cast<double>(i) * s.sample_period_s());
    tr.ap.push_back((data[static_cast<int>(i * s.channel_count())] - mean_ap) * scale);
    tr.ml.push_back((data[static_cast<int>(i * s.channel_count() + 1)] - mean_ml) * scale);
  }
  return tr;
}

std::string Cell(const std::string& v, bool num = true) {
  return std::string(num ? "<td class=\"n\">" : "<td>") + Escape(v) + "</td>";
}

std::string MeasuresTable(const v1::AssessBalanceResponse& r) {
  if (r.sway_size() == 0) return "";
  const std::string u = Escape(r.sway(0).unit());
  std::string h = "<h2>Sway measures</h2>\n<p class=\"note\">Prieto et al. 1996, after removing each axis's mean; "
                  "frequencies over 0.15&ndash;5 Hz. Unit: " + u + ".</p>\n<table>\n";
  h += "<tr><th>trial</th><th>axis</th><th>mean distance<br>(" + u + ")</th><th>RMS distance<br>(" + u +
       ")</th><th>range<br>(" + u + ")</th><th>path length<br>(" + u + ")</th><th>mean velocity<br>(" + u +
       "/s)</th><th>mean freq.<br>(Hz)</th><th>median freq.<br>(Hz)</th></tr>\n";
  for (int t = 0; t < r.sway_size(); ++t) {
    const v1::SwayMeasures& s = r.sway(t);
    const std::pair<const char*, const v1::AxisSway*> axes[] = {{"AP", &s.ap()}, {"ML", &s.ml()}, {"resultant", &s.resultant()}};
    for (const auto& [name, a] : axes) {
      h += "<tr>" + Cell(name == std::string("AP") ? std::to_string(t + 1) : "", false) + Cell(name, false) +
           Cell(FormatNumber(a->mean_distance())) + Cell(FormatNumber(a->rms_distance())) +
           Cell(FormatNumber(a->range())) + Cell(FormatNumber(a->path_length())) +
           Cell(FormatNumber(a->mean_velocity())) + Cell(FormatNumber(a->mean_power_frequency_hz(), 3)) +
           Cell(FormatNumber(a->median_power_frequency_hz(), 3)) + "</tr>\n";
    }
  }
  h += "</table>\n<table>\n<tr><th>trial</th><th>samples</th><th>duration (s)</th><th>95 % confidence ellipse (" + u +
       "&sup2;)</th></tr>\n";
  for (int t = 0; t < r.sway_size(); ++t) {
    const v1::SwayMeasures& s = r.sway(t);
    h += "<tr>" + Cell(std::to_string(t + 1), false) + Cell(std::to_string(s.sample_count())) +
         Cell(FormatNumber(s.duration_s())) + Cell(FormatNumber(s.confidence_ellipse_area())) + "</tr>\n";
  }
  return h + "</table>\n";
}

std::string IdentificationSection(const v1::AssessBalanceResponse& r) {
  if (!r.has_identification()) return "";
  const v1::IdentifySystemResponse& id = r.identification();
  const v1::IdentificationDiagnostics& d = id.diagnostics();
  const double dt = r.states().sample_period_s();
  std::string h = "<h2>Closed-loop dynamics</h2>\n<p class=\"note\">CR(m) estimate of the closed-loop matrix "
                  "(Lee, Zhang &amp; Hogan 2021, eq. 9), lag m = " + std::to_string(d.lag_used()) + ", " +
                  std::to_string(d.sample_count()) + " samples. Eigenvalues are per sample; modulus below 1 is a "
                  "stable mode" + std::string(dt > 0 ? "; the time constant is &minus;&Delta;t / ln|&lambda;|" : "") +
                  ".</p>\n<table>\n<tr><th>eigenvalue</th><th>value (per sample)</th><th>modulus</th>" +
                  std::string(dt > 0 ? "<th>time constant (s)</th>" : "") + "</tr>\n";
  for (int i = 0; i < d.eigenvalues_size(); ++i) {
    const v1::Complex& e = d.eigenvalues(i);
    const double mod = std::hypot(e.real(), e.imag());
    h += "<tr>" + Cell("\u03bb" + std::to_string(i + 1), false) + Cell(FormatComplex(e.real(), e.imag())) +
         Cell(FormatNumber(mod, 6));
    if (dt > 0) h += Cell(mod > 0 && mod < 1 ? FormatNumber(-dt / std::log(mod), 3) : "\u2013");
    h += "</tr>\n";
  }
  h += "</table>\n<p>Spectral radius " + FormatNumber(d.spectral_radius(), 6) +
       (d.spectral_radius() < 1.0 ? " (stable)" : " (not stable)") + ", condition number " +
       FormatNumber(d.condition_number()) + ".</p>\n";
  const v1::Matrix& k = id.controller_gain();
  if (k.rows() > 0 && k.cols() > 0) {
    const v1::Matrix& se = id.controller_gain_standard_error();
    const bool has_se = se.rows() == k.rows() && se.cols() == k.cols();
    h += "<h3>Controller gains K&#770;</h3>\n<p class=\"note\">K&#770; = B<sup>+</sup>(A &minus; &Acirc;<sub>cl</sub>) "
         "(Lee, Zhang &amp; Hogan 2021, eq. 13) for the double inverted pendulum" +
         std::string(has_se ? ", &plusmn; jackknife standard error over the trials" : "") +
         "; N&middot;m/rad (angles) and N&middot;m&middot;s/rad (rates).</p>\n<table>\n<tr><th>torque</th>";
    const char* kStates[] = {"q1", "q2", "q1 rate", "q2 rate"};
    for (uint32_t j = 0; j < k.cols(); ++j) h += "<th>" + std::string(j < 4 ? kStates[j] : "state") + "</th>";
    h += "</tr>\n";
    for (uint32_t i = 0; i < k.rows(); ++i) {
      h += "<tr>" + Cell(i == 0 ? "ankle" : i == 1 ? "hip" : "u" + std::to_string(i + 1), false);
      for (uint32_t j = 0; j < k.cols(); ++j) {
        h += Cell(has_se ? FormatWithError(k.data(i * k.cols() + j), se.data(i * k.cols() + j))
                         : FormatNumber(k.data(i * k.cols() + j)));
      }
      h += "</tr>\n";
    }
    h += "</table>\n";
  }
  return h;
}

std::string CalibrationSection(const v1::AssessBalanceResponse& r) {
  if (r.calibration_size() == 0) return "";
  std::string h = "<h2>Sensor calibration</h2>\n<p class=\"note\">From the still window: the angle between the "
                  "sensor's nominal up axis and the measured vertical, and the gyroscope bias subtracted from "
                  "every sample.</p>\n<table>\n<tr><th>trial</th><th>sensor</th><th>mounting tilt (deg)</th>"
                  "<th>gyro bias x, y, z (deg/s)</th><th>still window (samples)</th><th>saturated samples</th></tr>\n";
  for (const v1::SensorCalibration& c : r.calibration()) {
    std::string bias;
    for (int i = 0; i < c.gyro_bias_rad_per_s_size(); ++i) {
      bias += (i ? ", " : "") + FormatNumber(c.gyro_bias_rad_per_s(i) * kDegreesPerRadian, 3);
    }
    h += "<tr>" + Cell(std::to_string(c.trial() + 1), false) + Cell(std::to_string(c.sensor() + 1), false) +
         Cell(FormatNumber(c.mounting_tilt_deg())) + Cell(bias) +
         Cell(std::to_string(c.still_start_sample()) + " + " + std::to_string(c.still_sample_count())) +
         Cell(std::to_string(c.saturated_samples())) + "</tr>\n";
  }
  return h + "</table>\n";
}

std::string ChartsSection(const v1::AssessBalanceResponse& r) {
  const int trials = r.states().trials_size();
  if (trials == 0) {
    return "<p class=\"note\">No sway traces: the response holds no states (assess with --return-states).</p>\n";
  }
  const bool cop = r.model() == "cop";
  const std::string unit = cop && r.sway_size() > 0 ? r.sway(0).unit() : "deg";
  // The double pendulum's q1, q2 are ankle and hip angles, not tilts.
  const std::string quantity = cop ? "COP" : r.model() == "double_inverted_pendulum" ? "joint angle" : "tilt";
  std::string h = "<h2>Sway</h2>\n";
  // All trials on one scale, so they compare at a glance.
  std::vector<Trace> all;
  std::vector<double> cover;
  bool has_ml = true;
  for (int k = 0; k < trials; ++k) {
    all.push_back(TraceOf(r, k, &has_ml));
    for (const std::vector<double>* v : {&all.back().ap, &all.back().ml}) {
      if (v->empty()) continue;
      cover.push_back(*std::min_element(v->begin(), v->end()));
      cover.push_back(*std::max_element(v->begin(), v->end()));
    }
  }
  for (int k = 0; k < trials; ++k) {
    const Trace& tr = all[k];
    plot::Chart traces;
    traces.title = "Trial " + std::to_string(k + 1) + ": " + quantity + " against time";
    traces.x_label = "time (s)";
    traces.y_label = quantity + " (" + unit + ")";
    traces.width = 640;
    traces.height = 300;
    traces.y_cover = cover;
    traces.series.push_back({has_ml ? "anterior-posterior (AP)" : "q1 (ankle)", tr.t, tr.ap});
    traces.series.push_back({has_ml ? "medio-lateral (ML)" : "q2 (hip)", tr.t, tr.ml});
    h += "<div class=\"fig\">" + plot::RenderChart(traces);
    if (has_ml) {
      plot::Chart stabilogram;
      stabilogram.title = "Stabilogram";
      stabilogram.x_label = "ML (" + unit + ")";
      stabilogram.y_label = "AP (" + unit + ")";
      stabilogram.width = 340;
      stabilogram.height = 300;
      stabilogram.equal_scale = true;
      stabilogram.x_cover = cover;
      stabilogram.y_cover = cover;
      stabilogram.series.push_back({"trial " + std::to_string(k + 1), tr.ml, tr.ap});
      h += plot::RenderChart(stabilogram);
    }
    h += "</div>\n";
  }
  return h;
}

std::string WarningsSection(const v1::AssessBalanceResponse& r) {
  std::string h = "<h2>Warnings</h2>\n";
  if (r.metadata().warnings_size() == 0) return h + "<p>None.</p>\n";
  h += "<ul class=\"warn\">\n";
  for (const std::string& w : r.metadata().warnings()) h += "<li>" + Escape(w) + "</li>\n";
  return h + "</ul>\n";
}

}  // namespace

std::string RenderHtmlReport(const v1::AssessBalanceResponse& r, const ReportInfo& info, const PushAnalysis* push) {
  std::string h =
      "<!DOCTYPE html>\n<html lang=\"en\">\n<head>\n<meta charset=\"utf-8\">\n<title>Balance assessment: " +
      Escape(info.subject) +
      "</title>\n<style>\n"
      "body{font-family:Helvetica,Arial,sans-serif;color:#222;max-width:1040px;margin:24px auto;padding:0 16px;"
      "line-height:1.35}\n"
      "h1{font-size:22px;margin-bottom:4px}h2{font-size:17px;margin-top:28px;border-bottom:1px solid #ccc}"
      "h3{font-size:15px}\n"
      "table{border-collapse:collapse;margin:8px 0 14px;font-size:13px}"
      "th,td{padding:3px 9px;border-bottom:1px solid #e2e2e2}th{background:#f4f4f4;text-align:center;"
      "font-weight:600}td.n{text-align:right;font-variant-numeric:tabular-nums}\n"
      ".note{color:#555;font-size:13px}.fig{display:flex;flex-wrap:wrap;gap:12px;align-items:flex-start}"
      ".warn li{color:#8a4b00}\n"
      "@media print{body{margin:0}}\n</style>\n</head>\n<body>\n";
  h += "<h1>Balance assessment: " + Escape(info.subject) + "</h1>\n<p class=\"note\">Model: " + Escape(r.model());
  if (!info.source.empty()) h += ". Recording: " + Escape(info.source);
  h += ". Server " + Escape(r.metadata().server_version()) + ", algorithms " +
       Escape(r.metadata().algorithm_version()) + ".</p>\n";
  h += ChartsSection(r) + MeasuresTable(r) + IdentificationSection(r) + CalibrationSection(r);
  if (push != nullptr) h += RenderPushSection(*push);
  h += WarningsSection(r);
  h += "</body>\n</html>\n";
  return h;
}

}  // namespace balance::clients
