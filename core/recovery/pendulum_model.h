// Inverted pendulum parameters of a standing subject (Zelei et al. 2021, eqs. 1, 4, 5
// and the "Parameter estimation" paragraph of Methods).
#pragma once

#include <optional>
#include <string>

namespace balance::recovery {

/// Anthropometric and mechanical constants of the single inverted pendulum.
/// Every constant of the paper is a field so that a lab can substitute its own.
struct PendulumModelOptions {
  /// v in J_G = v m l^2 / 12 (Zelei et al. 2021, Methods, after ref. 58). Default 0.6.
  double inertia_shape_factor = 0.6;
  /// c in k_t = c m g h, the passive ankle stiffness relative to the gravity
  /// stiffness (Zelei et al. 2021, Methods, ref. 59). Default 0.91. Must be in [0, 1)
  /// so that a > 0 as eq. (4) requires.
  double ankle_stiffness_ratio = 0.91;
  /// Gravitational acceleration g [m/s^2]. Default 9.81.
  double gravity_mps2 = 9.81;
  /// Used only when the COM height is not given: height of the whole-body
  /// centre of mass above the floor as a fraction of body height. Default 0.56
  /// (McGinnis 2005; Winter 2005, as used by Duarte's inverted-pendulum notes).
  double com_height_ratio = 0.56;
  /// Used only when the COM height is not given: ankle joint height above the
  /// floor as a fraction of body height. Default 0.039 (Winter 2009,
  /// segment-length table). The default h is (0.56 - 0.039) l = 0.521 l.
  double ankle_height_ratio = 0.039;

  bool IsValid(std::string* error) const;
};

/// A subject as Table 3 of Zelei et al. 2021 lists it, plus an optional measured COM
/// height above the ankle joint.
struct SubjectBody {
  double mass_kg = 0.0;
  double height_m = 0.0;
  /// h: distance from the ankle joint A to the centre of gravity [m]. When
  /// empty, h = (com_height_ratio - ankle_height_ratio) * height_m.
  std::optional<double> com_height_m;
};

/// Pendulum quantities of eqs. (1) and (4).
struct InvertedPendulumModel {
  double com_height_m = 0.0;            ///< h [m]
  double inertia_about_com = 0.0;       ///< J_G = v m l^2 / 12 [kg m^2]
  double inertia_about_ankle = 0.0;     ///< J_A = J_G + m h^2 [kg m^2]
  double gravity_stiffness = 0.0;       ///< m g h [N m / rad]
  double ankle_stiffness = 0.0;         ///< k_t = c m g h [N m / rad]
  double a = 0.0;                       ///< (m g h - k_t) / J_A [s^-2], eq. (4)
  /// m g h / J_A [s^-2]: the coefficient of sin(theta) in the nonlinear
  /// eq. (1) divided by J_A; used by the nonlinear simulator.
  double gravity_over_inertia = 0.0;
};

/// Computes the pendulum model of a subject. Throws InvalidInput naming the
/// field when mass, height or h is non-positive or non-finite, or when the
/// options are invalid.
InvertedPendulumModel ComputeInvertedPendulum(
    const SubjectBody& body, const PendulumModelOptions& options = {});

/// Normalized gains of eq. (5).
struct NormalizedGains {
  double p = 0.0;  ///< P / J_A [s^-2]
  double d = 0.0;  ///< D / J_A [s^-1]
};

/// p = P / J_A, d = D / J_A (eq. 5). P [N m/rad], D [N m s/rad].
NormalizedGains NormalizeGains(double proportional_gain,
                               double derivative_gain,
                               double inertia_about_ankle);

}  // namespace balance::recovery
