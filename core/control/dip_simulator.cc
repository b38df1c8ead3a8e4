#include "core/control/dip_simulator.h"

#include <cmath>
#include <string>
#include <utility>

#include "core/common/check.h"
#include "core/common/eigen_decompositions.h"
#include "core/control/discretization.h"
#include "core/control/lyapunov.h"
#include "core/control/normal_rng.h"

namespace balance::control {
namespace {

constexpr double kFallAngle = 1.5707963267948966;  // |q| beyond pi/2: fallen

// Nonlinear DIP right-hand side with the constant parts of M, C and G
// precomputed (same formulas as dip_model.cc, without per-call checks).
struct NonlinearKernel {
  double a11, a12, a22, b, g1, g2;
  explicit NonlinearKernel(const DipParameters& p)
      : a11(p.j1 + p.m1 * p.c1 * p.c1 + p.j2 + p.m2 * (p.l1 * p.l1 + p.c2 * p.c2)),
        a12(p.j2 + p.m2 * p.c2 * p.c2),
        a22(p.j2 + p.m2 * p.c2 * p.c2),
        b(p.m2 * p.l1 * p.c2),
        g1(p.g * (p.m1 * p.c1 + p.m2 * p.l1)),
        g2(p.g * p.m2 * p.c2) {}

  // qddot = M(q)^{-1} (tau - C(q, qdot) qdot - G(q)).
  void Acceleration(const double* x, double tau1, double tau2, double* qdd) const {
    const double s2 = std::sin(x[1]), c2 = std::cos(x[1]);
    const double s12 = std::sin(x[0] + x[1]);
    const double m11 = a11 + 2.0 * b * c2, m12 = a12 + b * c2;
    const double h = b * s2;
    const double r1 = tau1 + h * (2.0 * x[2] * x[3] + x[3] * x[3]) +
                      g1 * std::sin(x[0]) + g2 * s12;
    const double r2 = tau2 - h * x[2] * x[2] + g2 * s12;
    const double inv_det = 1.0 / (m11 * a22 - m12 * m12);
    qdd[0] = (a22 * r1 - m12 * r2) * inv_det;
    qdd[1] = (m11 * r2 - m12 * r1) * inv_det;
  }
};

struct LinearKernel {
  Eigen::Matrix<double, 2, 4> A_lower;
  Eigen::Matrix2d B_lower;
  explicit LinearKernel(const DipParameters& p) {
    const LinearModel lin = LinearizeDipUpright(p);
    A_lower = lin.A.bottomRows(2);
    B_lower = lin.B.bottomRows(2);
  }
  void Acceleration(const double* x, double tau1, double tau2, double* qdd) const {
    const Eigen::Map<const Eigen::Vector4d> xv(x);
    const Eigen::Vector2d a = A_lower * xv + B_lower * Eigen::Vector2d(tau1, tau2);
    qdd[0] = a(0);
    qdd[1] = a(1);
  }
};

// Stationary covariance of the linearised semi-implicit-Euler closed loop:
// S = A_cl S A_cl^T + B_d (sigma_e^2 K K^T + sigma_eta^2 I) B_d^T.
Eigen::Matrix4d StationaryCovariance(const DipParameters& p, const Eigen::Matrix<double, 2, 4>& K,
                                     const DipSimulationOptions& o) {
  const LinearModel d =
      ContinuousToDiscrete(LinearizeDipUpright(p), o.dt, DiscretizationMethod::kSemiImplicitEuler);
  const Eigen::MatrixXd A_cl = d.A - d.B * K;
  const double rho = Eigen::EigenSolver<Eigen::MatrixXd>(A_cl, false).eigenvalues().cwiseAbs().maxCoeff();
  Require(rho < 1.0, "SimulateDip", Argument("K"),
          "must stabilise the linearised model for initial_condition "
          "STATIONARY");
  const Eigen::MatrixXd noise =
      d.B * (o.sensory_noise_sd * o.sensory_noise_sd * K * K.transpose() +
             o.motor_noise_sd * o.motor_noise_sd * Eigen::Matrix2d::Identity()) *
      d.B.transpose();
  return SolveDiscreteLyapunov(A_cl.transpose(), 0.5 * (noise + noise.transpose()));
}

template <typename Kernel>
Eigen::MatrixXd SimulateTrial(const Kernel& kernel, const Eigen::Matrix<double, 2, 4>& K,
                              const DipSimulationOptions& o, const Eigen::Matrix4d* stationary_chol,
                              std::uint64_t stream_seed) {
  NormalRng rng(stream_seed);
  double x[4];
  if (stationary_chol != nullptr) {
    Eigen::Vector4d n;
    for (int k = 0; k < 4; ++k) n(k) = rng.Next();
    const Eigen::Vector4d x0 = *stationary_chol * n;
    for (int k = 0; k < 4; ++k) x[k] = x0(k);
  } else {
    for (int k = 0; k < 4; ++k) x[k] = o.initial_state(k);
  }
  const double se = o.sensory_noise_sd, sn = o.motor_noise_sd, sv = o.measurement_noise_sd;
  const double dt = o.dt;
  // Row-major scratch so each sample is written contiguously; transposed once.
  Eigen::Matrix<double, 4, Eigen::Dynamic> zt(4, o.num_samples);
  const int total = o.burn_in_samples + o.num_samples;
  for (int t = 0; t < total; ++t) {
    double y[4];
    for (int k = 0; k < 4; ++k) y[k] = x[k] + se * rng.Next();  // x + e
    const double eta1 = sn * rng.Next(), eta2 = sn * rng.Next();
    double v[4];
    for (int k = 0; k < 4; ++k) v[k] = sv * rng.Next();
    const int s = t - o.burn_in_samples;
    if (s >= 0) {
      for (int k = 0; k < 4; ++k) zt(k, s) = x[k] + v[k];  // z[t] = x[t] + v[t]
    }
    const double tau1 = -(K(0, 0) * y[0] + K(0, 1) * y[1] + K(0, 2) * y[2] + K(0, 3) * y[3]) + eta1;
    const double tau2 = -(K(1, 0) * y[0] + K(1, 1) * y[1] + K(1, 2) * y[2] + K(1, 3) * y[3]) + eta2;
    double qdd[2];
    kernel.Acceleration(x, tau1, tau2, qdd);
    x[2] += dt * qdd[0];  // semi-implicit Euler: velocities first,
    x[3] += dt * qdd[1];
    x[0] += dt * x[2];    // then positions with the new velocities (App. 4)
    x[1] += dt * x[3];
    if (!(std::fabs(x[0]) < kFallAngle) || !(std::fabs(x[1]) < kFallAngle) ||
        !std::isfinite(x[2]) || !std::isfinite(x[3])) {
      throw NumericalFailure(
          "SimulateDip: the pendulum fell (|q| > pi/2); K does not stabilise it at this noise level");
    }
  }
  return zt.transpose();
}

}  // namespace

const char* ToString(DipDynamicsModel model) {
  switch (model) {
    case DipDynamicsModel::kNonlinear:
      return "NONLINEAR";
    case DipDynamicsModel::kLinearized:
      return "LINEARIZED";
  }
  return "UNKNOWN";
}

bool DipSimulationOptions::IsValid(std::string* error) const {
  auto fail = [error](const std::string& message) {
    if (error != nullptr) *error = message;
    return false;
  };
  if (!std::isfinite(dt) || !(dt > 0.0) || dt > 1.0) return fail("dt must be in (0, 1] s");
  if (num_samples < 1 || num_samples > 100'000'000) return fail("num_samples must be in [1, 1e8]");
  if (num_trials < 1 || num_trials > 100'000) return fail("num_trials must be in [1, 1e5]");
  if (burn_in_samples < 0) return fail("burn_in_samples must be >= 0");
  const std::pair<const char*, double> noise[] = {
      {"sensory_noise_sd", sensory_noise_sd},
      {"motor_noise_sd", motor_noise_sd},
      {"measurement_noise_sd", measurement_noise_sd}};
  for (const auto& [name, sd] : noise) {
    if (!std::isfinite(sd) || sd < 0.0) {
      return fail(std::string(name) + " must be finite and >= 0");
    }
  }
  if (!initial_state.allFinite()) return fail("initial_state must be finite");
  if (initial_condition != InitialCondition::kZero &&
      initial_condition != InitialCondition::kStationary) {
    return fail("initial_condition must be a known InitialCondition");
  }
  if (dynamics != DipDynamicsModel::kNonlinear && dynamics != DipDynamicsModel::kLinearized) {
    return fail("dynamics must be a known DipDynamicsModel");
  }
  return true;
}

std::vector<Eigen::MatrixXd> SimulateDip(const DipParameters& parameters,
                                         const Eigen::Ref<const Eigen::MatrixXd>& K,
                                         const DipSimulationOptions& options) {
  constexpr const char* kFn = "SimulateDip";
  RequireValid(options, kFn);
  RequireValid(parameters, kFn, Argument("parameters"));
  Require(K.rows() == 2 && K.cols() == 4, kFn, Argument("K"), "must be 2 x 4");
  Require(AllFinite(K), kFn, Argument("K"), "must be finite");
  const Eigen::Matrix<double, 2, 4> gain = K;
  Eigen::Matrix4d chol;
  const Eigen::Matrix4d* chol_ptr = nullptr;
  if (options.initial_condition == InitialCondition::kStationary) {
    const Eigen::Matrix4d S = StationaryCovariance(parameters, gain, options);
    const Eigen::LDLT<Eigen::Matrix4d> ldlt(S);
    // Square root via LDLT (S may be only semi-definite when noise is 0).
    const Eigen::Vector4d d = ldlt.vectorD().cwiseMax(0.0).cwiseSqrt();
    Eigen::Matrix4d L = ldlt.matrixL();
    chol = ldlt.transpositionsP().transpose() * (L * d.asDiagonal());
    chol_ptr = &chol;
  }
  std::vector<Eigen::MatrixXd> trials;
  trials.reserve(options.num_trials);
  for (int i = 0; i < options.num_trials; ++i) {
    const std::uint64_t stream = TrialStreamSeed(options.seed, static_cast<std::uint64_t>(i));
    if (options.dynamics == DipDynamicsModel::kNonlinear) {
      trials.push_back(SimulateTrial(NonlinearKernel(parameters), gain, options, chol_ptr, stream));
    } else {
      trials.push_back(SimulateTrial(LinearKernel(parameters), gain, options, chol_ptr, stream));
    }
  }
  return trials;
}

}  // namespace balance::control
