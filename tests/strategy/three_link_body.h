// Test fixture shared by tests/strategy and tests/e2e: a linearized
// three-link body (eq. 11) derived from plausible segment data of a 73 kg
// adult, independently of the library. The tests check relations that hold
// for any invertible body, so these numbers are a fixture, not a reference.
#pragma once

#include "core/common/eigen_decompositions.h"
#include "core/strategy/joint_torques.h"

namespace balance::strategy::testing {

// Linearized three-link inverted pendulum (shank, thigh, HAT) about upright,
// built from segment data independently of the library: absolute segment
// angles phi = L theta, kinetic energy with COM positions a_i' phi, gravity
// G_kk = g (m_k c_k + l_k sum_{i>k} m_i), joint torques mapped by S.
inline ThreeLinkModel MakeThreeLinkModel() {
  const double g = 9.81;
  const Eigen::Vector3d m(7.0, 16.0, 50.0), l(0.45, 0.45, 0.8), c(0.25, 0.2, 0.3),
      J(0.12, 0.3, 3.0);
  Eigen::Matrix3d M = J.asDiagonal();
  Eigen::Matrix3d G = Eigen::Matrix3d::Zero();
  for (int i = 0; i < 3; ++i) {
    Eigen::Vector3d a = Eigen::Vector3d::Zero();
    for (int k = 0; k < i; ++k) a(k) = l(k);
    a(i) = c(i);
    M += m(i) * a * a.transpose();
    for (int k = 0; k <= i; ++k) G(k, k) += g * m(i) * a(k);
  }
  Eigen::Matrix3d L;  // phi = L theta (ankle, knee, hip joint angles)
  L << 1, 0, 0, 1, 1, 0, 1, 1, 1;
  Eigen::Matrix3d S;  // generalized forces from joint torques
  S << 1, -1, 0, 0, 1, -1, 0, 0, 1;
  const Eigen::Matrix3d Minv = (M * L).inverse();
  ThreeLinkModel model;
  model.A_m.setZero();
  model.A_m.topRightCorner<3, 3>().setIdentity();
  model.A_m.bottomLeftCorner<3, 3>() = Minv * G * L;
  model.B_m.setZero();
  model.B_m.bottomRows<3>() = Minv * S;
  return model;
}

}  // namespace balance::strategy::testing
