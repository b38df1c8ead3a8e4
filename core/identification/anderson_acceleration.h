// Anderson acceleration of a fixed-point iteration x <- g(x) (Anderson 1965;
// "type II" form of Walker & Ni 2011, SIAM J. Numer. Anal. 49:1715): from the
// last `memory` iterates and residuals f = g(x) - x,
//   gamma = argmin || f_k - dF gamma ||_2,
//   x_{k+1} = g(x_k) - (dX + dF) gamma,
// with dX, dF the differences of consecutive x and f. On a linear map with
// memory >= dim(x) this is GMRES on (I - G) x = b; for EM, whose plain
// iteration creeps at rate 1 - (missing information fraction), it turns
// thousands of E-steps into tens. The caller owns any safeguard (e.g. reject
// a step that lowers the likelihood and call Reset()).
#pragma once

#include <deque>

#include <Eigen/Core>

namespace balance::identification {

class AndersonAcceleration {
 public:
  /// memory >= 1: number of difference pairs kept.
  explicit AndersonAcceleration(int memory);

  /// The next iterate from x_k and g(x_k); g(x_k) itself while no history.
  Eigen::VectorXd Next(const Eigen::VectorXd& x, const Eigen::VectorXd& gx);

  /// Forgets the history (the next Next() returns g(x)).
  void Reset();

  /// Difference pairs currently used (0 = the next step is plain).
  int history() const { return static_cast<int>(dx_.size()); }

 private:
  int memory_;
  bool has_last_ = false;
  Eigen::VectorXd last_x_, last_f_;
  std::deque<Eigen::VectorXd> dx_, df_;
};

}  // namespace balance::identification
