#include "core/identification/anderson_acceleration.h"

#include "core/common/eigen_decompositions.h"

#include <algorithm>

namespace balance::identification {

AndersonAcceleration::AndersonAcceleration(int memory)
    : memory_(std::max(1, memory)) {}

void AndersonAcceleration::Reset() {
  has_last_ = false;
  dx_.clear();
  df_.clear();
}

Eigen::VectorXd AndersonAcceleration::Next(const Eigen::VectorXd& x,
                                           const Eigen::VectorXd& gx) {
  const Eigen::VectorXd f = gx - x;
  if (has_last_) {
    dx_.push_back(x - last_x_);
    df_.push_back(f - last_f_);
    if (static_cast<int>(dx_.size()) > memory_) {
      dx_.pop_front();
      df_.pop_front();
    }
  }
  last_x_ = x;
  last_f_ = f;
  has_last_ = true;
  if (dx_.empty()) return gx;
  const Eigen::Index m = static_cast<Eigen::Index>(dx_.size());
  Eigen::MatrixXd dx(x.size(), m), df(x.size(), m);
  for (Eigen::Index j = 0; j < m; ++j) {
    dx.col(j) = dx_[j];
    df.col(j) = df_[j];
  }
  // Rank-revealing QR: near-collinear differences (a stalled direction)
  // get a zero coefficient instead of a huge one.
  const Eigen::VectorXd gamma = df.colPivHouseholderQr().solve(f);
  return gx - (dx + df) * gamma;
}

}  // namespace balance::identification
