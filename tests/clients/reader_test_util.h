// Helpers of the client reader tests: a temp directory, a file writer and
// an independent parser (std::istringstream) to check the fast one against.
#pragma once

#include <filesystem>
#include <fstream>
#include <random>
#include <sstream>
#include <string>
#include <vector>

namespace balance::clients::testing {

class TempDir {
 public:
  TempDir() {
    std::random_device rd;
    path_ = std::filesystem::temp_directory_path() /
            ("balance-clients-" + std::to_string(rd()) + std::to_string(rd()));
    std::filesystem::create_directories(path_);
  }
  ~TempDir() {
    std::error_code ec;
    std::filesystem::remove_all(path_, ec);
  }
  std::string File(const std::string& name, const std::string& contents) const {
    const std::string p = (path_ / name).string();
    std::filesystem::create_directories(std::filesystem::path(p).parent_path());
    std::ofstream(p, std::ios::binary) << contents;
    return p;
  }
  std::string Path(const std::string& name) const { return (path_ / name).string(); }

 private:
  std::filesystem::path path_;
};

/// Column `column` (0-based) of every line after `skip` header lines, split
/// on `delimiter`, each field converted by istream >> double: a second,
/// independent parser.
inline std::vector<double> ColumnByIstream(const std::string& path, size_t skip, size_t column,
                                           char delimiter) {
  std::ifstream in(path);
  std::string line;
  for (size_t i = 0; i < skip; ++i) std::getline(in, line);
  std::vector<double> values;
  while (std::getline(in, line)) {
    if (!line.empty() && line.back() == '\r') line.pop_back();
    if (line.empty()) break;
    std::stringstream fields(line);
    std::string field;
    for (size_t c = 0; c <= column; ++c) std::getline(fields, field, delimiter);
    std::istringstream number(field);
    double v = 0;
    number >> v;
    values.push_back(v);
  }
  return values;
}

}  // namespace balance::clients::testing
