#include "clients/cohort/manifest.h"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <filesystem>
#include <map>
#include <set>

#include "clients/io/input_error.h"
#include "clients/io/recording_reader.h"

namespace balance::clients {
namespace {

namespace fs = std::filesystem;

std::string Trim(std::string_view s) {
  while (!s.empty() && (s.front() == ' ' || s.front() == '\t' || s.front() == '"')) s.remove_prefix(1);
  while (!s.empty() && (s.back() == ' ' || s.back() == '\t' || s.back() == '\r' || s.back() == '"')) s.remove_suffix(1);
  return std::string(s);
}

std::vector<std::string> SplitCsv(std::string_view line) {
  std::vector<std::string> fields;
  std::string current;
  bool quoted = false;
  for (char c : line) {
    if (c == '"') {
      quoted = !quoted;
    } else if (c == ',' && !quoted) {
      fields.push_back(Trim(current));
      current.clear();
    } else {
      current += c;
    }
  }
  fields.push_back(Trim(current));
  return fields;
}

double PositiveManifestNumber(const std::string& text, const std::string& source, size_t line,
                      const std::string& column) {
  if (text.empty()) return 0.0;
  double value = 0.0;
  const auto [end, ec] = std::from_chars(text.data(), text.data() + text.size(), value);
  if (ec != std::errc() || end != text.data() + text.size() || !std::isfinite(value) || value <= 0.0) {
    FailAt(source, line, column, "is not a positive number");
  }
  return value;
}

}  // namespace

void CheckPseudonym(const std::string& pseudonym, const std::string& source, size_t line) {
  if (pseudonym.empty()) FailAt(source, line, "pseudonym", "is empty");
  const bool ok = pseudonym.size() <= 128 && pseudonym[0] != '.' &&
                  std::all_of(pseudonym.begin(), pseudonym.end(), [](char c) {
                    return std::isalnum(static_cast<unsigned char>(c)) || c == '.' || c == '_' || c == '-';
                  });
  if (!ok) FailAt(source, line, "pseudonym", "may hold only letters, digits, '.', '_' and '-'");
}

std::vector<CohortSubject> ReadManifest(const std::string& path) {
  const std::string text = ReadWholeFile(path);
  const fs::path base = fs::path(path).parent_path();
  std::vector<CohortSubject> subjects;
  std::map<std::string, int> column;
  std::set<std::string> seen;
  size_t line_number = 0, start = 0;
  while (start < text.size()) {
    const size_t nl = text.find('\n', start);
    const std::string_view line(text.data() + start, (nl == std::string::npos ? text.size() : nl) - start);
    start = nl == std::string::npos ? text.size() : nl + 1;
    ++line_number;
    if (Trim(line).empty() || Trim(line)[0] == '#') continue;
    const std::vector<std::string> fields = SplitCsv(line);
    if (column.empty()) {
      for (size_t i = 0; i < fields.size(); ++i) column[fields[i]] = static_cast<int>(i);
      for (const char* required : {"pseudonym", "trials"}) {
        if (!column.count(required)) {
          FailAt(path, line_number, required, "the header lacks this column (pseudonym,trials[,body_mass_kg,body_height_m,condition])");
        }
      }
      for (const auto& [name, index] : column) {
        static const std::set<std::string> kKnown = {"pseudonym", "trials", "body_mass_kg", "body_height_m", "condition"};
        if (!kKnown.count(name)) FailAt(path, line_number, name, "unknown manifest column");
      }
      continue;
    }
    if (fields.size() != column.size()) {
      FailAt(path, line_number, "", "has " + std::to_string(fields.size()) + " fields, the header has " +
                                        std::to_string(column.size()));
    }
    const auto field = [&](const char* name) -> std::string {
      const auto it = column.find(name);
      return it == column.end() ? std::string() : fields[it->second];
    };
    CohortSubject subject;
    subject.pseudonym = field("pseudonym");
    CheckPseudonym(subject.pseudonym, path, line_number);
    if (!seen.insert(subject.pseudonym).second) FailAt(path, line_number, "pseudonym", "is a duplicate");
    const std::string trials = field("trials");
    size_t from = 0;
    while (from <= trials.size()) {
      const size_t semi = trials.find(';', from);
      const std::string name = Trim(std::string_view(trials).substr(from, semi == std::string::npos ? std::string::npos : semi - from));
      if (!name.empty()) {
        const fs::path p(name);
        subject.files.push_back(p.is_absolute() ? p.string() : (base / p).string());
      }
      if (semi == std::string::npos) break;
      from = semi + 1;
    }
    if (subject.files.empty()) FailAt(path, line_number, "trials", "names no file");
    subject.body_mass_kg = PositiveManifestNumber(field("body_mass_kg"), path, line_number, "body_mass_kg");
    subject.body_height_m = PositiveManifestNumber(field("body_height_m"), path, line_number, "body_height_m");
    subject.condition = field("condition");
    subjects.push_back(std::move(subject));
  }
  if (subjects.empty()) throw InputError(path + ": the manifest lists no subjects");
  return subjects;
}

std::vector<CohortSubject> ListCohortDirectory(const std::string& dir) {
  std::error_code ec;
  if (!fs::is_directory(dir, ec)) throw InputError(dir + ": not a directory");
  std::vector<fs::path> entries;
  for (const auto& entry : fs::directory_iterator(dir, ec)) entries.push_back(entry.path());
  std::sort(entries.begin(), entries.end());
  std::vector<CohortSubject> subjects;
  for (const fs::path& p : entries) {
    const std::string name = p.filename().string();
    if (name.empty() || name[0] == '.') continue;
    CohortSubject subject;
    if (fs::is_directory(p, ec)) {
      subject.pseudonym = name;
      std::vector<fs::path> files;
      for (const auto& f : fs::directory_iterator(p, ec)) {
        if (f.is_regular_file() && f.path().filename().string()[0] != '.') files.push_back(f.path());
      }
      std::sort(files.begin(), files.end());
      for (const auto& f : files) subject.files.push_back(f.string());
      if (subject.files.empty()) continue;
    } else if (fs::is_regular_file(p, ec)) {
      subject.pseudonym = p.stem().string();
      subject.files.push_back(p.string());
    } else {
      continue;
    }
    CheckPseudonym(subject.pseudonym, p.string(), 0);
    subjects.push_back(std::move(subject));
  }
  if (subjects.empty()) throw InputError(dir + ": no recordings in the directory");
  return subjects;
}

}  // namespace balance::clients
