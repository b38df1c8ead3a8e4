#include "core/control/scalar_simulator.h"

#include <cmath>

#include "core/common/check.h"
#include "core/control/normal_rng.h"

namespace balance::control {

const char* ToString(InitialCondition condition) {
  switch (condition) {
    case InitialCondition::kZero:
      return "ZERO";
    case InitialCondition::kStationary:
      return "STATIONARY";
  }
  return "UNKNOWN";
}

bool ScalarSimulationOptions::IsValid(std::string* error) const {
  auto fail = [error](const char* message) {
    if (error != nullptr) *error = message;
    return false;
  };
  if (!std::isfinite(a) || !(std::fabs(a) < 1.0)) return fail("a must satisfy |a| < 1");
  if (!std::isfinite(g)) return fail("g must be finite");
  if (!std::isfinite(h)) return fail("h must be finite");
  if (!std::isfinite(sigma_w) || sigma_w < 0.0) return fail("sigma_w must be finite and >= 0");
  if (!std::isfinite(sigma_v) || sigma_v < 0.0) return fail("sigma_v must be finite and >= 0");
  if (num_samples < 1 || num_samples > 100'000'000) return fail("num_samples must be in [1, 1e8]");
  if (num_trials < 1 || num_trials > 100'000) return fail("num_trials must be in [1, 1e5]");
  if (burn_in_samples < 0) return fail("burn_in_samples must be >= 0");
  if (initial_condition != InitialCondition::kZero &&
      initial_condition != InitialCondition::kStationary) {
    return fail("initial_condition must be a known InitialCondition");
  }
  return true;
}

std::vector<Eigen::MatrixXd> SimulateScalarSystem(const ScalarSimulationOptions& o) {
  RequireValid(o, "SimulateScalarSystem");
  std::vector<Eigen::MatrixXd> trials;
  trials.reserve(o.num_trials);
  const double gw = o.g * o.sigma_w;
  for (int i = 0; i < o.num_trials; ++i) {
    NormalRng rng(TrialStreamSeed(o.seed, static_cast<std::uint64_t>(i)));
    double x = 0.0;
    if (o.initial_condition == InitialCondition::kStationary) {
      x = rng.Next() * std::fabs(gw) / std::sqrt(1.0 - o.a * o.a);  // P of eq. (14)
    }
    for (int t = 0; t < o.burn_in_samples; ++t) x = o.a * x + gw * rng.Next();
    Eigen::MatrixXd z(o.num_samples, 1);
    for (int t = 0; t < o.num_samples; ++t) {
      const double w = rng.Next();
      const double v = rng.Next();
      z(t, 0) = o.h * x + o.sigma_v * v;
      x = o.a * x + gw * w;
    }
    trials.push_back(std::move(z));
  }
  return trials;
}

}  // namespace balance::control
