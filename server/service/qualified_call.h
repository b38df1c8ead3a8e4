// When one method calls several core functions whose argument names clash
// ("model.C" of the Kalman filter and of the sensor-augmented filter, "p" of
// each of many points), the adapter runs each call through QualifiedCall,
// which rethrows a core error with its argument rewritten ("model.C" ->
// "estimator.model.C"), function and rule unchanged. The method's
// ArgumentMap then maps the qualified name to the request field.
#pragma once

#include <string>
#include <utility>
#include <vector>

#include "core/common/check.h"

namespace balance::server {

/// Runs f(); a balance::InvalidInput / NumericalFailure from it is rethrown
/// with argument rename(argument) (same type, function and rule).
template <class Rename, class F>
decltype(auto) QualifiedCall(const Rename& rename, F&& f) {
  try {
    return std::forward<F>(f)();
  } catch (const balance::InvalidInput& e) {
    throw balance::InvalidInput(e.function(), rename(e.argument()), e.rule());
  } catch (const balance::NumericalFailure& e) {
    throw balance::NumericalFailure(e.function(), rename(e.argument()),
                                    e.rule());
  }
}

/// The usual rename: "prefix.argument", or "prefix" when the core named
/// none.
inline auto Prefixed(std::string prefix) {
  return [prefix = std::move(prefix)](const std::string& argument) {
    return argument.empty() ? prefix : prefix + "." + argument;
  };
}

/// "prefix.argument" for the arguments in `known`, else `otherwise`: for
/// calls whose other arguments are derived by the adapter rather than sent
/// (so blaming the request block as a whole is the precise answer).
inline auto PrefixedOr(std::string prefix, std::vector<std::string> known,
                       std::string otherwise) {
  return [prefix = std::move(prefix), known = std::move(known),
          otherwise = std::move(otherwise)](const std::string& argument) {
    for (const std::string& k : known) {
      if (argument == k) return prefix + "." + argument;
    }
    return otherwise;
  };
}

}  // namespace balance::server
