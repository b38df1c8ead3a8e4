// Table 1 linearisation written out by hand in the tests (independent of
// core/control/dip_model.*): A_c = [0 I; -M^-1 dG/dq 0], B_c = [0; M^-1]
// (Lee et al. 2021, App. 3) with M and dG/dq from the textbook planar
// double-pendulum Lagrangian at q = 0.
#pragma once

#include "core/common/eigen_decompositions.h"

namespace balance::control::testing {

struct HandLinearization {
  Eigen::MatrixXd A, B, M;
};

inline HandLinearization Table1ByHand() {
  const double m1 = 25.89, l1 = 0.857, c1 = 0.582, j1 = 1.350;
  const double m2 = 42.20, c2 = 0.328, j2 = 2.547, g = 9.81;
  Eigen::Matrix2d M;
  M(0, 0) = j1 + m1 * c1 * c1 + j2 + m2 * (l1 * l1 + c2 * c2 + 2 * l1 * c2);
  M(0, 1) = M(1, 0) = j2 + m2 * (c2 * c2 + l1 * c2);
  M(1, 1) = j2 + m2 * c2 * c2;
  Eigen::Matrix2d dG;  // d/dq of the gravity torque vector G(q) at q = 0
  dG << -g * (m1 * c1 + m2 * l1 + m2 * c2), -g * m2 * c2, -g * m2 * c2,
      -g * m2 * c2;
  HandLinearization h;
  h.M = M;
  h.A = Eigen::MatrixXd::Zero(4, 4);
  h.A.topRightCorner(2, 2).setIdentity();
  h.A.bottomLeftCorner(2, 2) = -M.inverse() * dG;
  h.B = Eigen::MatrixXd::Zero(4, 2);
  h.B.bottomRows(2) = M.inverse();
  return h;
}

inline Eigen::MatrixXd Case1R() { return Eigen::Vector2d(5.0, 0.2).asDiagonal(); }
inline Eigen::MatrixXd Case2R() {
  return (1e6 * Eigen::Vector2d(0.3, 10.0 / 3.0)).asDiagonal();
}

}  // namespace balance::control::testing
