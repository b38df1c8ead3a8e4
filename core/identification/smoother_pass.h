// One steady-state Kalman filter and Rauch-Tung-Striebel smoother pass over
// a four-channel trial (the double inverted pendulum's [q1, q2, q1', q2']):
// the O(N) work of every E-step of EstimateMl, and so of its whole cost.
//
//   forward   e_t = z_t - x_{t|t-1},  x_{t|t} = x_{t|t-1} + K e_t,
//             x_{t+1|t} = Phi x_{t|t-1} + A K z_t,  Phi = A (I - K);
//   backward  x_{t|N} = (I - J A) x_{t|t} + J x_{t+1|N},
//
// starting from x_{0|-1} = 0. The gains are the steady-state ones, so the
// pass is two chains of 4 x 4 matrix-vector products, written on 4-double
// vectors and compiled once per instruction set (core/common/simd_isa.h).
// Every clone does the same IEEE operations in the same order (no fused
// multiply-add), so every clone returns the same bits.
#pragma once

#include <Eigen/Core>

#include "core/common/simd_isa.h"

namespace balance::identification {

/// Steady-state gains of the pass (column-major 4 x 4).
struct SmootherGains4 {
  Eigen::Matrix4d phi;     ///< A (I - K)
  Eigen::Matrix4d a_gain;  ///< A K
  Eigen::Matrix4d gain;    ///< K, the filter gain P S^-1
  Eigen::Matrix4d jgain;   ///< J, the smoother gain P_f A^T P^-1
  Eigen::Matrix4d smooth;  ///< I - J A
};

/// Sums of one pass; x_t below is the smoothed x_{t|N}.
struct SmootherPassSums4 {
  Eigen::Matrix4d s00 = Eigen::Matrix4d::Zero();  ///< sum_{t<N-1} x_t x_t^T
  Eigen::Matrix4d s10 = Eigen::Matrix4d::Zero();  ///< sum_{t<N-1} x_{t+1} x_t^T
  Eigen::Matrix4d innovations = Eigen::Matrix4d::Zero();  ///< sum_t e_t e_t^T
  Eigen::Vector4d residual = Eigen::Vector4d::Zero();  ///< sum_t (z_t - x_t)^2
  Eigen::Vector4d first = Eigen::Vector4d::Zero();     ///< x_0
  Eigen::Vector4d last = Eigen::Vector4d::Zero();      ///< x_{N-1}
};

/// The pass over `z` (4 x N, column t = z_t, N >= 1), by the clone `isa`
/// (which must be supported: SimdIsaSupported). `filtered` is scratch,
/// resized to 4 x N if smaller; on return its first N columns hold x_{t|t}.
SmootherPassSums4 SmootherPass4(const SmootherGains4& gains,
                                const Eigen::MatrixXd& z,
                                Eigen::MatrixXd& filtered,
                                SimdIsa isa = ActiveSimdIsa());

}  // namespace balance::identification
