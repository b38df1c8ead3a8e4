// A row-major balance.v1.Matrix as Eigen, for checking responses.
#pragma once

#include <Eigen/Core>

#include "balance/v1/common.pb.h"

namespace balance::e2e {

inline Eigen::MatrixXd ToEigen(const balance::v1::Matrix& m) {
  Eigen::MatrixXd out(m.rows(), m.cols());
  for (uint32_t i = 0; i < m.rows(); ++i) {
    for (uint32_t j = 0; j < m.cols(); ++j) out(i, j) = m.data(i * m.cols() + j);
  }
  return out;
}

}  // namespace balance::e2e
