// Maps the argument a core check names (balance::InvalidInput::argument(),
// e.g. "trials[2]" or "options.H") to the request field path the client
// sent (e.g. "recording.trials[2].data" or "measurement_matrix"). Each
// method's adapter lists how its request feeds the core; the longest
// matching prefix wins, matched on path-component boundaries, and the rest
// of the path (indices, members) is kept.
#pragma once

#include <string>
#include <string_view>
#include <utility>
#include <vector>

namespace balance::server {

class ArgumentMap {
 public:
  struct Rule {
    std::string core_prefix;   ///< e.g. "trials"
    std::string request_path;  ///< e.g. "recording.trials"
    /// Appended after the kept remainder: {"trials", "recording.trials",
    /// ".data"} maps "trials[2]" to "recording.trials[2].data".
    std::string request_suffix = "";
  };

  ArgumentMap() = default;
  ArgumentMap(std::initializer_list<Rule> rules) : rules_(rules) {}

  /// For adapters that already rethrow core errors with request paths
  /// (several core calls per request): every argument is kept as it is.
  static ArgumentMap PassThrough() {
    ArgumentMap m;
    m.pass_through_ = true;
    return m;
  }

  /// The request path for `core_argument`, or `fallback` when no rule
  /// matches (or the core named no argument).
  std::string ToRequestPath(std::string_view core_argument,
                            const std::string& fallback) const {
    const Rule* best = nullptr;
    for (const Rule& r : rules_) {
      const std::string_view p = r.core_prefix;
      if (core_argument.substr(0, p.size()) != p) continue;
      if (core_argument.size() > p.size() && core_argument[p.size()] != '.' &&
          core_argument[p.size()] != '[') {
        continue;  // "trialsX" is not "trials"
      }
      if (best == nullptr || p.size() > best->core_prefix.size()) best = &r;
    }
    if (best == nullptr) {
      return pass_through_ && !core_argument.empty() ? std::string(core_argument) : fallback;
    }
    return best->request_path +
           std::string(core_argument.substr(best->core_prefix.size())) +
           best->request_suffix;
  }

 private:
  std::vector<Rule> rules_;
  bool pass_through_ = false;
};

}  // namespace balance::server
