// Input checks for core/ functions. A failed check throws InvalidInput that
// carries three parts: the function, the argument it is about (as the
// function names it: a parameter "sample_period", a member path "options.H",
// an element "trials[2]") and the rule it broke, e.g.
//   what()     "EstimateCr: trials[2] has 3 samples; lag m+1 = 11 needs at least 12"
//   argument() "trials[2]"
//   rule()     "has 3 samples; lag m+1 = 11 needs at least 12"
// The server maps argument() to the request field path (each method's
// adapter knows how its request feeds the core) and reports rule() as the
// field violation, so messages must never contain sample values.
#pragma once

#include <cmath>
#include <cstddef>
#include <sstream>
#include <stdexcept>
#include <string>
#include <string_view>
#include <utility>

#include <Eigen/Core>

namespace balance {

/// The argument of a core function that a check is about: "sample_period",
/// "options.H", "trials[2]", "trials[2].data". Built by the caller of
/// Require, read by the server's field mapping.
class Argument {
 public:
  Argument(const char* path) : path_(path) {}  // NOLINT: implicit by design
  explicit Argument(std::string path) : path_(std::move(path)) {}
  /// "name[index]".
  template <typename Index>
  Argument(std::string_view name, Index index)
      : path_(std::string(name) + "[" + std::to_string(index) + "]") {}

  /// "path.member".
  Argument Member(std::string_view member) const {
    return Argument(path_ + "." + std::string(member));
  }
  /// "path[index]".
  template <typename Index>
  Argument Element(Index index) const {
    return Argument(path_ + "[" + std::to_string(index) + "]");
  }
  const std::string& path() const { return path_; }

 private:
  std::string path_;
};

namespace internal {

template <typename... Parts>
std::string Concat(const Parts&... parts) {
  std::ostringstream out;
  (out << ... << parts);
  return out.str();
}

// "function: argument rule", or "function: rule" without an argument.
inline std::string CheckMessage(const std::string& function,
                                const std::string& argument,
                                const std::string& rule) {
  std::string out = function;
  if (!out.empty()) out += ": ";
  out += argument;
  if (!argument.empty() && !rule.empty()) out += ' ';
  out += rule;
  return out;
}

// Splits an IsValid message that starts with the offending field
// ("m must be >= 0", "window.fit_duration_s must be finite") into the field
// and the rule. Returns an empty field when the message starts otherwise
// ("m1, l1 and g must be finite", "tau_min_s and tau_max_s must ...").
inline std::pair<std::string, std::string> SplitLeadingField(
    const std::string& message) {
  auto is_start = [](char c) {
    return (c >= 'A' && c <= 'Z') || (c >= 'a' && c <= 'z') || c == '_';
  };
  auto is_field = [&](char c) {
    return is_start(c) || (c >= '0' && c <= '9') || c == '.' || c == '[' ||
           c == ']';
  };
  std::size_t end = 0;
  if (message.empty() || !is_start(message[0])) return {"", message};
  while (end < message.size() && is_field(message[end])) ++end;
  if (end + 1 >= message.size() || message[end] != ' ' ||
      message[end - 1] == '.') {
    return {"", message};
  }
  const std::string rest = message.substr(end + 1);
  if (!(rest[0] >= 'a' && rest[0] <= 'z') || rest.rfind("and ", 0) == 0 ||
      rest.rfind("or ", 0) == 0) {
    return {"", message};
  }
  return {message.substr(0, end), rest};
}

}  // namespace internal

namespace internal {

// The parts every core error carries, on top of the standard exception it
// derives from (so callers may still catch std::invalid_argument or
// std::runtime_error).
template <typename StandardError>
class CoreError : public StandardError {
 public:
  /// An error that concerns no single argument (argument() is empty).
  explicit CoreError(const std::string& message)
      : StandardError(message), rule_(message) {}
  CoreError(std::string function, std::string argument, std::string rule)
      : StandardError(CheckMessage(function, argument, rule)),
        function_(std::move(function)),
        argument_(std::move(argument)),
        rule_(std::move(rule)) {}

  const std::string& function() const { return function_; }
  /// The offending argument as the core function names it; empty if none.
  const std::string& argument() const { return argument_; }
  /// The rule it broke (what() without the function and argument).
  const std::string& rule() const { return rule_; }

 private:
  std::string function_, argument_, rule_;
};

}  // namespace internal

/// Thrown for every violated precondition of a core function.
class InvalidInput : public internal::CoreError<std::invalid_argument> {
 public:
  using CoreError::CoreError;
};

/// Thrown when the inputs are well formed but the numerics cannot produce a
/// meaningful answer (singular system, no convergence, unstable fit). Like
/// InvalidInput it may name the argument whose value caused it.
class NumericalFailure : public internal::CoreError<std::runtime_error> {
 public:
  using CoreError::CoreError;
};

/// Throws InvalidInput(function, argument, parts...) unless condition:
///   Require(n > m + 1, kFunction, Argument("trials", i), "has ", n, " samples");
template <typename... Parts>
inline void Require(bool condition, const char* function,
                    const Argument& argument, const Parts&... parts) {
  if (!condition) {
    throw InvalidInput(function, argument.path(), internal::Concat(parts...));
  }
}

/// Throws InvalidInput("<function>: <message parts...>") unless condition,
/// for checks that concern no single argument (argument() is empty).
template <typename First, typename... Parts>
inline void Require(bool condition, const char* function, const First& first,
                    const Parts&... parts) {
  if (!condition) {
    throw InvalidInput(function, "", internal::Concat(first, parts...));
  }
}

/// Throws InvalidInput unless value.IsValid(&error) (an Options or
/// parameter struct). IsValid messages start with the offending field, which
/// becomes a member of `argument` ("options.m"); a message that starts
/// otherwise names `argument` itself. what() reads "function: options.m must
/// be >= 0".
template <typename Validated>
inline void RequireValid(const Validated& value, const char* function,
                         const Argument& argument = Argument("options")) {
  std::string error;
  if (value.IsValid(&error)) return;
  auto [field, rule] = internal::SplitLeadingField(error);
  throw InvalidInput(
      function, field.empty() ? argument.path() : argument.Member(field).path(),
      std::move(rule));
}

/// True when every coefficient is finite (no NaN, no Inf).
template <typename Derived>
inline bool AllFinite(const Eigen::DenseBase<Derived>& m) {
  return m.derived().array().isFinite().all();
}

}  // namespace balance
