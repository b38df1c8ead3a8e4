#include "clients/cohort/summary.h"

#include <google/protobuf/util/json_util.h>
#include <unistd.h>

#include <cstdio>
#include <nlohmann/json.hpp>

#include "balance/v1/balance.pb.h"
#include "clients/cohort/runner.h"
#include "clients/io/recording_reader.h"
#include "clients/io/text_format.h"

namespace balance::clients {
namespace {

std::string Csv(const std::string& s) {
  if (s.find_first_of(",\"\n") == std::string::npos) return s;
  std::string quoted = "\"";
  for (char c : s) quoted += c == '"' ? std::string("\"\"") : std::string(1, c);
  return quoted + "\"";
}

struct Row {
  std::string status = "missing", code, condition, cache;
  size_t trials = 0;
  v1::IdentifySystemResponse response;
};

void AppendMatrix(const v1::Matrix& m, uint32_t rows, uint32_t cols, std::string* line) {
  for (uint32_t k = 0; k < rows * cols; ++k) {
    *line += ",";
    if (m.rows() == rows && m.cols() == cols) *line += Exact(m.data(static_cast<int>(k)));
  }
}

}  // namespace

std::string FormatSummaryCsv(const std::string& out_dir, const std::vector<CohortSubject>& subjects) {
  std::vector<Row> rows(subjects.size());
  uint32_t n = 0, gain_rows = 0, gain_cols = 0;
  for (size_t i = 0; i < subjects.size(); ++i) {
    Row& row = rows[i];
    row.condition = subjects[i].condition;
    const std::string path = SubjectResultPath(out_dir, subjects[i].pseudonym);
    if (::access(path.c_str(), R_OK) != 0) continue;
    const auto record = nlohmann::json::parse(ReadWholeFile(path), nullptr, false);
    if (!record.is_object()) continue;
    row.status = record.value("status", std::string("missing"));
    row.trials = record.value("trials", size_t{0});
    if (row.status == "ok" && record.contains("response")) {
      google::protobuf::util::JsonParseOptions options;
      options.ignore_unknown_fields = true;
      if (!google::protobuf::util::JsonStringToMessage(record["response"].dump(), &row.response, options).ok()) {
        row.status = "unreadable";
        continue;
      }
      n = std::max(n, row.response.closed_loop().rows());
      if (row.response.has_controller_gain()) {
        gain_rows = std::max(gain_rows, row.response.controller_gain().rows());
        gain_cols = std::max(gain_cols, row.response.controller_gain().cols());
      }
      const auto cache = row.response.metadata().cache();
      row.cache = cache == v1::CACHE_STATUS_HIT ? "hit" : cache == v1::CACHE_STATUS_MISS ? "miss" : "";
    } else if (record.contains("error")) {
      row.code = record["error"].value("code", std::string());
    }
  }
  std::string out = "pseudonym,condition,status,code,trials,sample_count,lag_used,spectral_radius,condition_number";
  for (uint32_t i = 0; i < n; ++i) {
    for (uint32_t j = 0; j < n; ++j) out += ",A_" + std::to_string(i + 1) + "_" + std::to_string(j + 1);
  }
  for (uint32_t i = 0; i < gain_rows; ++i) {
    for (uint32_t j = 0; j < gain_cols; ++j) out += ",K_" + std::to_string(i + 1) + "_" + std::to_string(j + 1);
  }
  out += ",cache\n";
  for (size_t i = 0; i < subjects.size(); ++i) {
    const Row& row = rows[i];
    std::string line = Csv(subjects[i].pseudonym) + "," + Csv(row.condition) + "," + row.status + "," + row.code + ",";
    if (row.status == "ok") {
      const auto& d = row.response.diagnostics();
      line += std::to_string(row.trials) + "," + std::to_string(d.sample_count()) + "," +
              std::to_string(d.lag_used()) + "," + Exact(d.spectral_radius()) + "," + Exact(d.condition_number());
      AppendMatrix(row.response.closed_loop(), n, n, &line);
      AppendMatrix(row.response.controller_gain(), gain_rows, gain_cols, &line);
    } else {
      line += ",,,,";
      line += std::string(n * n + gain_rows * gain_cols, ',');
    }
    out += line + "," + row.cache + "\n";
  }
  return out;
}

}  // namespace balance::clients
