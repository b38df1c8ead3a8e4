#include "core/control/discretization.h"

#include <cmath>

#include <unsupported/Eigen/MatrixFunctions>

#include "core/common/check.h"
#include "core/common/eigen_decompositions.h"

namespace balance::control {
namespace {

void CheckModel(const char* function, const LinearModel& m, double dt,
                DiscretizationMethod method) {
  const auto n = m.A.rows();
  Require(n > 0 && m.A.cols() == n, function, Argument("A"),
          "must be square and non-empty");
  Require(m.B.size() == 0 || m.B.rows() == n, function, Argument("B"),
          "must have as many rows as A (or be empty)");
  Require(AllFinite(m.A), function, Argument("A"), "must be finite");
  Require(AllFinite(m.B), function, Argument("B"), "must be finite");
  Require(std::isfinite(dt) && dt > 0.0, function, Argument("dt"),
          "must be finite and > 0");
  Require(method == DiscretizationMethod::kSemiImplicitEuler ||
              method == DiscretizationMethod::kZeroOrderHold,
          function, Argument("method"), "must be a known DiscretizationMethod");
  if (method == DiscretizationMethod::kSemiImplicitEuler) {
    Require(n % 2 == 0, function, Argument("A"),
            "must have an even state size for semi-implicit Euler (positions "
            "then velocities)");
  }
}

Eigen::MatrixXd BOrEmpty(const LinearModel& m) {
  return m.B.size() == 0 ? Eigen::MatrixXd(m.A.rows(), 0) : m.B;
}

// U = [dt I, dt^2 I; 0, dt I] and its inverse (1/dt)[I, -dt I; 0, I].
Eigen::MatrixXd EulerU(Eigen::Index n, double dt) {
  const Eigen::Index h = n / 2;
  Eigen::MatrixXd U = Eigen::MatrixXd::Zero(n, n);
  U.topLeftCorner(h, h).diagonal().setConstant(dt);
  U.topRightCorner(h, h).diagonal().setConstant(dt * dt);
  U.bottomRightCorner(h, h).diagonal().setConstant(dt);
  return U;
}

Eigen::MatrixXd EulerUInverse(Eigen::Index n, double dt) {
  const Eigen::Index h = n / 2;
  Eigen::MatrixXd V = Eigen::MatrixXd::Zero(n, n);
  V.topLeftCorner(h, h).diagonal().setConstant(1.0 / dt);
  V.topRightCorner(h, h).diagonal().setConstant(-1.0);
  V.bottomRightCorner(h, h).diagonal().setConstant(1.0 / dt);
  return V;
}

Eigen::MatrixXd Augmented(const Eigen::MatrixXd& A, const Eigen::MatrixXd& B,
                          double bottom_right) {
  const auto n = A.rows(), m = B.cols();
  Eigen::MatrixXd X = Eigen::MatrixXd::Zero(n + m, n + m);
  X.topLeftCorner(n, n) = A;
  X.topRightCorner(n, m) = B;
  X.bottomRightCorner(m, m).diagonal().setConstant(bottom_right);
  return X;
}

}  // namespace

const char* ToString(DiscretizationMethod method) {
  switch (method) {
    case DiscretizationMethod::kSemiImplicitEuler:
      return "SEMI_IMPLICIT_EULER";
    case DiscretizationMethod::kZeroOrderHold:
      return "ZERO_ORDER_HOLD";
  }
  return "UNKNOWN";
}

LinearModel ContinuousToDiscrete(const LinearModel& continuous, double dt,
                                 DiscretizationMethod method) {
  constexpr const char* kFn = "ContinuousToDiscrete";
  CheckModel(kFn, continuous, dt, method);
  const auto n = continuous.A.rows();
  const Eigen::MatrixXd B = BOrEmpty(continuous);
  LinearModel d;
  if (method == DiscretizationMethod::kSemiImplicitEuler) {
    const Eigen::MatrixXd U = EulerU(n, dt);
    d.A = Eigen::MatrixXd::Identity(n, n) + U * continuous.A;  // App. 4
    d.B = U * B;
  } else {
    const Eigen::MatrixXd E = (Augmented(continuous.A, B, 0.0) * dt).exp();
    d.A = E.topLeftCorner(n, n);
    d.B = E.topRightCorner(n, B.cols());
  }
  if (!AllFinite(d.A) || !AllFinite(d.B)) {
    throw NumericalFailure("ContinuousToDiscrete: matrix exponential overflowed");
  }
  return d;
}

LinearModel DiscreteToContinuous(const LinearModel& discrete, double dt,
                                 DiscretizationMethod method) {
  constexpr const char* kFn = "DiscreteToContinuous";
  CheckModel(kFn, discrete, dt, method);
  const auto n = discrete.A.rows();
  const Eigen::MatrixXd B = BOrEmpty(discrete);
  LinearModel c;
  if (method == DiscretizationMethod::kSemiImplicitEuler) {
    const Eigen::MatrixXd V = EulerUInverse(n, dt);
    c.A = V * (discrete.A - Eigen::MatrixXd::Identity(n, n));  // App. 4
    c.B = V * B;
    return c;
  }
  const Eigen::EigenSolver<Eigen::MatrixXd> es(discrete.A, false);
  Require(es.info() == Eigen::Success, kFn, Argument("A_d"),
          "has eigenvalues that could not be computed");
  for (Eigen::Index i = 0; i < n; ++i) {
    const std::complex<double> lambda = es.eigenvalues()(i);
    Require(!(lambda.real() <= 0.0 &&
              std::abs(lambda.imag()) <= 1e-12 * (1.0 + std::abs(lambda))),
            kFn, Argument("A_d"),
            "has an eigenvalue on the closed negative real axis; no real "
            "zero-order-hold continuous model exists");
  }
  const Eigen::MatrixXd L = Augmented(discrete.A, B, 1.0).log() / dt;
  c.A = L.topLeftCorner(n, n);
  c.B = L.topRightCorner(n, B.cols());
  if (!AllFinite(c.A) || !AllFinite(c.B)) {
    throw NumericalFailure("DiscreteToContinuous: matrix logarithm failed");
  }
  return c;
}

Eigen::MatrixXd ContinuousToDiscreteA(const Eigen::Ref<const Eigen::MatrixXd>& A_c,
                                      double dt, DiscretizationMethod method) {
  return ContinuousToDiscrete(LinearModel{A_c, Eigen::MatrixXd(A_c.rows(), 0)}, dt, method).A;
}

Eigen::MatrixXd DiscreteToContinuousA(const Eigen::Ref<const Eigen::MatrixXd>& A_d,
                                      double dt, DiscretizationMethod method) {
  return DiscreteToContinuous(LinearModel{A_d, Eigen::MatrixXd(A_d.rows(), 0)}, dt, method).A;
}

}  // namespace balance::control
