#include "clients/report/assess_table.h"
#include "clients/io/text_format.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <ostream>
#include <vector>

namespace balance::clients {
namespace {


// Left-aligned first column, right-aligned numbers, widths from the content.
void PrintRows(const std::vector<std::vector<std::string>>& rows, std::ostream& out) {
  std::vector<size_t> width;
  for (const auto& row : rows) {
    if (width.size() < row.size()) width.resize(row.size(), 0);
    for (size_t c = 0; c < row.size(); ++c) width[c] = std::max(width[c], row[c].size());
  }
  for (const auto& row : rows) {
    std::string line;
    for (size_t c = 0; c < row.size(); ++c) {
      const std::string pad(width[c] - row[c].size(), ' ');
      line += c == 0 ? row[c] + pad : "  " + pad + row[c];
    }
    while (!line.empty() && line.back() == ' ') line.pop_back();
    out << line << "\n";
  }
}

std::vector<std::string> AxisRow(const std::string& trial, const std::string& axis, const v1::AxisSway& a) {
  return {trial,
          axis,
          FormatNumber(a.mean_distance()),
          FormatNumber(a.rms_distance()),
          FormatNumber(a.range()),
          FormatNumber(a.path_length()),
          FormatNumber(a.mean_velocity()),
          FormatNumber(a.mean_power_frequency_hz(), 3),
          FormatNumber(a.median_power_frequency_hz(), 3)};
}

const char* EstimatorName(v1::Estimator e) {
  switch (e) {
    case v1::ESTIMATOR_ML: return "maximum likelihood (EM)";
    case v1::ESTIMATOR_GMM: return "two-step GMM";
    default: return "CR(m) (Lee, Zhang & Hogan 2021, eq. 9)";
  }
}

}  // namespace

std::string FormatNumber(double value, int digits) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.*g", digits, value);
  return buf;
}

std::string FormatWithError(double value, double standard_error) {
  if (!(standard_error > 0) || !std::isfinite(standard_error)) return FormatNumber(value) + " \u00b1 " + FormatNumber(standard_error, 2);
  const int decimals = std::max(0, 1 - static_cast<int>(std::floor(std::log10(standard_error))));
  char buf[96];
  std::snprintf(buf, sizeof buf, "%.*f \u00b1 %.*f", decimals, value, decimals, standard_error);
  return buf;
}

std::string FormatComplex(double real, double imag, int digits) {
  if (imag == 0.0) return FormatNumber(real, digits);
  return FormatNumber(real, digits) + (imag < 0 ? " - " : " + ") + FormatNumber(std::fabs(imag), digits) + "i";
}

void PrintAssessTable(const v1::AssessBalanceResponse& r, std::ostream& out) {
  out << "model   " << r.model() << "\n";
  if (r.state_names_size() > 0) {
    out << "states ";
    for (const std::string& n : r.state_names()) out << " " << n;
    out << "\n";
  }
  if (r.sway_size() > 0) {
    const v1::SwayMeasures& first = r.sway(0);
    out << "\nSway measures (Prieto et al. 1996), " << first.unit() << ", per trial\n";
    const std::string u = first.unit();
    std::vector<std::vector<std::string>> rows = {{"trial", "axis", "mean_dist", "rms_dist", "range", "path",
                                                   "mean_vel", "mean_freq", "median_freq"},
                                                  {"", "", u, u, u, u, u + "/s", "Hz", "Hz"}};
    for (int t = 0; t < r.sway_size(); ++t) {
      const v1::SwayMeasures& s = r.sway(t);
      const std::string trial = std::to_string(t + 1);
      rows.push_back(AxisRow(trial, "AP", s.ap()));
      rows.push_back(AxisRow("", "ML", s.ml()));
      rows.push_back(AxisRow("", "resultant", s.resultant()));
    }
    PrintRows(rows, out);
    std::vector<std::vector<std::string>> rows2 = {{"trial", "samples", "duration_s", "ellipse95_" + u + "^2"}};
    for (int t = 0; t < r.sway_size(); ++t) {
      const v1::SwayMeasures& s = r.sway(t);
      rows2.push_back({std::to_string(t + 1), std::to_string(s.sample_count()), FormatNumber(s.duration_s()),
                       FormatNumber(s.confidence_ellipse_area())});
    }
    out << "\n";
    PrintRows(rows2, out);
  }
  if (r.has_identification()) {
    const v1::IdentifySystemResponse& id = r.identification();
    const v1::IdentificationDiagnostics& d = id.diagnostics();
    out << "\nClosed loop, " << EstimatorName(r.estimator()) << ": lag " << d.lag_used() << ", "
        << d.sample_count() << " samples\n";
    if (r.estimator() == v1::ESTIMATOR_ML) {
      const v1::IterativeEstimateSummary& it = id.iterative();
      out << "EM: " << it.iterations() << " steps, " << (it.converged() ? "converged" : "NOT converged")
          << ", log-likelihood " << FormatNumber(it.log_likelihood(), 8) << "\nsensor noise SD";
      for (int i = 0; i < it.measurement_noise_sd_size(); ++i) {
        out << " " << (i < r.state_names_size() ? r.state_names(i) + " " : "")
            << FormatNumber(it.measurement_noise_sd(i), 3);
      }
      out << "\n";
    } else if (r.estimator() == v1::ESTIMATOR_GMM) {
      out << "Hansen's J " << FormatNumber(id.iterative().j_statistic()) << "\n";
    }
    std::vector<std::vector<std::string>> rows = {{"eigenvalue", "per sample", "modulus"}};
    for (int i = 0; i < d.eigenvalues_size(); ++i) {
      const v1::Complex& e = d.eigenvalues(i);
      rows.push_back({"lambda" + std::to_string(i + 1), FormatComplex(e.real(), e.imag()),
                      FormatNumber(std::hypot(e.real(), e.imag()), 6)});
    }
    PrintRows(rows, out);
    out << "spectral radius " << FormatNumber(d.spectral_radius(), 6)
        << (d.spectral_radius() < 1.0 ? " (stable)" : " (not stable)") << ", condition number "
        << FormatNumber(d.condition_number()) << "\n";
    const v1::Matrix& k = id.controller_gain();
    if (k.rows() > 0 && k.cols() > 0) {
      const v1::Matrix& se = id.controller_gain_standard_error();
      const bool has_se = se.rows() == k.rows() && se.cols() == k.cols();
      out << "\nGains K (eq. 13)" << (has_se ? " ± jackknife SE" : "") << ", N·m/rad and N·m·s/rad\n";
      std::vector<std::vector<std::string>> g = {{"", "q1", "q2", "q1_rate", "q2_rate"}};
      for (uint32_t i = 0; i < k.rows(); ++i) {
        std::vector<std::string> row = {i == 0 ? "ankle" : i == 1 ? "hip" : "u" + std::to_string(i + 1)};
        for (uint32_t j = 0; j < k.cols(); ++j) {
          const std::string cell = has_se ? FormatWithError(k.data(i * k.cols() + j), se.data(i * k.cols() + j))
                                          : FormatNumber(k.data(i * k.cols() + j));
          row.push_back(cell);
        }
        g.push_back(row);
      }
      PrintRows(g, out);
    }
  }
  if (r.calibration_size() > 0) {
    out << "\nCalibration (still window)\n";
    std::vector<std::vector<std::string>> rows = {
        {"trial", "sensor", "mounting_tilt_deg", "gyro_bias_deg/s (x, y, z)", "still_start", "still_samples",
         "saturated"}};
    for (const v1::SensorCalibration& c : r.calibration()) {
      std::string bias;
      for (int i = 0; i < c.gyro_bias_rad_per_s_size(); ++i) {
        bias += (i ? ", " : "") + FormatNumber(c.gyro_bias_rad_per_s(i) * kDegreesPerRadian, 3);
      }
      rows.push_back({std::to_string(c.trial() + 1), std::to_string(c.sensor() + 1),
                      FormatNumber(c.mounting_tilt_deg()), bias, std::to_string(c.still_start_sample()),
                      std::to_string(c.still_sample_count()), std::to_string(c.saturated_samples())});
    }
    PrintRows(rows, out);
  }
  out << "\nWarnings";
  if (r.metadata().warnings_size() == 0) out << ": none";
  out << "\n";
  for (const std::string& w : r.metadata().warnings()) out << "  " << w << "\n";
}

}  // namespace balance::clients
