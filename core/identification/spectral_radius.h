// Largest eigenvalue modulus of a square matrix (0 for an empty one): the
// stability margin the estimators report for an identified A.
#pragma once

#include "core/common/eigen_decompositions.h"

namespace balance::identification::internal {

inline double SpectralRadius(const Eigen::MatrixXd& a) {
  if (a.size() == 0) return 0.0;
  return a.eigenvalues().cwiseAbs().maxCoeff();
}

}  // namespace balance::identification::internal
