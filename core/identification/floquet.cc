#include "core/identification/floquet.h"

#include "core/common/eigen_decompositions.h"

#include <cmath>
#include <limits>

namespace balance::identification {
namespace {

std::complex<double> LargestModulusEigenvalue(const Eigen::MatrixXd& a) {
  const Eigen::VectorXcd lambda = a.eigenvalues();
  Eigen::Index best = 0;
  lambda.cwiseAbs().maxCoeff(&best);
  return lambda(best);
}

}  // namespace

FloquetResult EstimateFloquetMultiplier(const TrialSet& sections,
                                        const EstimatorOptions& options) {
  FloquetResult result;
  result.map = EstimateCr(sections, options);
  result.multiplier = LargestModulusEigenvalue(result.map.A);
  result.modulus = std::abs(result.multiplier);
  const auto& replicates = result.map.jackknife_replicates;
  if (replicates.size() >= 2) {
    const double n = static_cast<double>(replicates.size());
    Eigen::VectorXd moduli(replicates.size());
    for (std::size_t j = 0; j < replicates.size(); ++j) {
      moduli(j) = std::abs(LargestModulusEigenvalue(replicates[j]));
    }
    const double mean = moduli.mean();
    result.modulus_standard_error =
        std::sqrt((n - 1.0) / n * (moduli.array() - mean).square().sum());
  } else {
    result.modulus_standard_error = std::numeric_limits<double>::quiet_NaN();
  }
  return result;
}

}  // namespace balance::identification
