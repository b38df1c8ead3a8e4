// AnalyzeStrategies requests shared by the e2e tests.
#pragma once

#include <cmath>

#include "balance/v1/strategy.pb.h"

namespace balance::e2e {

/// Kuo 1995 Figs. 7-8: weights (mu, sigma), recoveries from theta_0 = 5 and
/// 10 deg over `duration_s`.
inline balance::v1::AnalyzeStrategiesRequest KuoFigure78Request(double mu, double sigma,
                                                                double duration_s) {
  constexpr double kDeg = M_PI / 180.0;
  balance::v1::AnalyzeStrategiesRequest r;
  r.set_mu(mu);
  r.set_sigma(sigma);
  r.add_initial_angles_rad(5 * kDeg);
  r.add_initial_angles_rad(10 * kDeg);
  r.set_duration_s(duration_s);
  return r;
}

}  // namespace balance::e2e
