// Feedback gains of Kuo (1995): K_r = R^-1 B_r' S from the CARE (B.1)-(B.2)
// and the sigma decomposition K_r = [sigma K1, sqrt(sigma) K2] (eq. 17,
// Appendix B).
#pragma once

#include <string>

#include <Eigen/Core>

#include "core/strategy/objectives.h"
#include "core/strategy/strategy_space.h"

namespace balance::strategy {

struct GainOptions {
  /// Weight on the strategy controls, eq. (6). Default I (eq. 14): equal
  /// neural effort for the ankle and hip strategies. Must be symmetric
  /// positive definite.
  Eigen::Matrix2d R = Eigen::Matrix2d::Identity();
  /// [cm]/[up] vectors and rotation phi used in Q(mu, sigma).
  ObjectiveOptions objective;

  /// True when R is finite, symmetric and positive definite and objective
  /// is valid.
  bool IsValid(std::string* error) const;
};

struct StrategyGains {
  Matrix24 K_r;          ///< u_r = -K_r x_r, eq. (9), at the requested sigma.
  Eigen::Matrix2d K1;    ///< angle gain at sigma = 1, eq. (17).
  Eigen::Matrix2d K2;    ///< velocity gain at sigma = 1, eq. (17).
  Eigen::Matrix4d S;     ///< stabilizing CARE solution of (B.2).
  double mu = 0.0;
  double sigma = 0.0;
  /// Relative CARE residual reported by the control LQR at sigma.
  double riccati_relative_residual = 0.0;
  /// ||K_r - [sigma K1, sqrt(sigma) K2]||_F / ||K_r||_F: the eq. (17)
  /// identity checked between two independent CARE solves.
  double decomposition_relative_error = 0.0;
};

/// Largest sigma ComputeStrategyGains takes: Q ~ sigma^2, K_r ~ sigma.
inline constexpr double kMaxSigma = 1e6;

/// Solves the CARE of (B.2) with Q = Q(mu, sigma) of eq. (16) through
/// balance::control::SolveContinuousLqr, and a second one at sigma = 1 for
/// K1, K2 of eq. (17). Throws InvalidInput for mu outside [0, 1), sigma <= 0
/// or invalid options.
StrategyGains ComputeStrategyGains(const StrategySpace& space, double mu,
                                   double sigma,
                                   const GainOptions& options = {});

/// [sigma K1, sqrt(sigma) K2] of eq. (17).
Matrix24 ComposeGains(const Eigen::Matrix2d& K1, const Eigen::Matrix2d& K2,
                      double sigma);

/// Closed-form stabilizing Riccati solution for the double integrator
/// theta'' = B_r2 u with angle-only weight Q11 (> 0), derived from (B.4):
/// with Z = B_r2 R^-1 B_r2', W = Z^{1/2},
/// \f$ T = (W Q_{11} W)^{1/2},\ U = (2T)^{1/2} \f$,
/// \f$ S_{21} = W^{-1} T W^{-1},\ S_{22} = W^{-1} U W^{-1},\
///     S_{11} = W^{-1} T U W^{-1} \f$,
/// which satisfy S21'Z S21 = Q11, S21 + S21' = S22 Z S22, S11 = S21'Z S22.
/// The closed loop is theta'' = -W (T theta + U theta') W^-1 in p = W^-1
/// theta: decoupled modes s^2 + sqrt(2 t_i) s + t_i with damping 1/sqrt(2).
/// Used as an independent check of the CARE and of the delay margin.
Eigen::Matrix4d AppendixBRiccatiSolution(const Eigen::Matrix2d& B_r2,
                                         const Eigen::Matrix2d& Q11,
                                         const Eigen::Matrix2d& R);

}  // namespace balance::strategy
