#include "core/strategy/objectives.h"

#include <cmath>

#include "core/common/check.h"
#include "core/common/eigen_decompositions.h"

namespace balance::strategy {

const char* ToString(Objective objective) {
  switch (objective) {
    case Objective::kCenterOfMass:
      return "cm";
    case Objective::kUpright:
      return "up";
    case Objective::kHead:
      return "hd";
  }
  return "unknown";
}

bool ObjectiveOptions::IsValid(std::string* error) const {
  auto fail = [error](const char* message) {
    if (error != nullptr) *error = message;
    return false;
  };
  if (!AllFinite(c_cm) || c_cm.norm() == 0.0) {
    return fail("c_cm must be finite and non-zero");
  }
  if (!AllFinite(c_hd) || c_hd.norm() == 0.0) {
    return fail("c_hd must be finite and non-zero");
  }
  if (!std::isfinite(phi)) return fail("phi must be finite");
  return true;
}

namespace {

void CheckOptions(const ObjectiveOptions& options, const char* function) {
  RequireValid(options, function);
}

void CheckMu(double mu, const char* function) {
  Require(std::isfinite(mu) && mu >= 0.0 && mu < 1.0, function, Argument("mu"),
          "must satisfy 0 <= mu < 1 (eq. 16)");
}

}  // namespace

Eigen::Matrix2d ObjectiveAngleWeight(Objective objective,
                                     const ObjectiveOptions& options) {
  CheckOptions(options, "ObjectiveAngleWeight");
  switch (objective) {
    case Objective::kCenterOfMass:
      return options.c_cm * options.c_cm.transpose();  // Table I, [cm]
    case Objective::kUpright:
      return Eigen::Matrix2d::Identity();  // Table I, [up]
    case Objective::kHead:
      return options.c_hd * options.c_hd.transpose();  // Table I, [hd]
  }
  Require(false, "ObjectiveAngleWeight", Argument("objective"),
          "is not a known Objective");
  return {};
}

Eigen::Matrix2d NormalizedAngleWeight(double mu,
                                      const ObjectiveOptions& options) {
  CheckOptions(options, "NormalizedAngleWeight");
  CheckMu(mu, "NormalizedAngleWeight");
  const Eigen::Matrix2d mix =
      mu * options.c_cm * options.c_cm.transpose() +
      (1.0 - mu) * Eigen::Matrix2d::Identity();  // eq. (16) numerator
  // Symmetric positive definite, so the largest singular value is the
  // largest eigenvalue.
  const double sigma_max =
      Eigen::SelfAdjointEigenSolver<Eigen::Matrix2d>(mix, Eigen::EigenvaluesOnly)
          .eigenvalues()(1);
  Require(sigma_max > 0.0, "NormalizedAngleWeight", Argument("mu"),
          "gives, with options.c_cm, a zero angle weight");
  const double c = std::cos(options.phi);
  const double s = std::sin(options.phi);
  Eigen::Matrix2d rotation;
  rotation << c, -s, s, c;  // rotation phi in the ankle-hip plane, Sec. IV-D
  return rotation * (mix / sigma_max) * rotation.transpose();
}

Eigen::Matrix4d StateWeight(double mu, double sigma,
                            const ObjectiveOptions& options) {
  Require(std::isfinite(sigma) && sigma > 0.0, "StateWeight", Argument("sigma"),
          "must be finite and > 0 (eq. 16)");
  Eigen::Matrix4d q = Eigen::Matrix4d::Zero();
  q.topLeftCorner<2, 2>() = sigma * sigma * NormalizedAngleWeight(mu, options);
  return q;  // eq. (15): velocities unweighted
}

}  // namespace balance::strategy
