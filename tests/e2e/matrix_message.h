// Row-major balance.v1.Matrix <-> Eigen, for building requests and checking
// responses.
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

inline balance::v1::Matrix ToMatrixMessage(const Eigen::MatrixXd& m) {
  balance::v1::Matrix out;
  out.set_rows(static_cast<uint32_t>(m.rows()));
  out.set_cols(static_cast<uint32_t>(m.cols()));
  for (Eigen::Index i = 0; i < m.rows(); ++i) {
    for (Eigen::Index j = 0; j < m.cols(); ++j) out.add_data(m(i, j));
  }
  return out;
}

}  // namespace balance::e2e
