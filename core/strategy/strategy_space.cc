#include "core/strategy/strategy_space.h"

#include "core/common/check.h"
#include "core/common/eigen_decompositions.h"

namespace balance::strategy {

Matrix32 KuoStrategyBasis() {
  Matrix32 b;
  b << 1.0, -7.7,  //
      0.0, 0.0,    //
      0.0, 24.5;   // eq. (4)
  return b;
}

bool StrategySpaceOptions::IsValid(std::string* error) const {
  auto fail = [error](const char* message) {
    if (error != nullptr) *error = message;
    return false;
  };
  if (!AllFinite(basis)) return fail("basis must be finite");
  if (basis(1, 0) != 0.0 || basis(1, 1) != 0.0) {
    return fail("basis knee row (row 1) must be zero: strategies keep the knee straight");
  }
  Eigen::Matrix2d b2;
  b2 << basis.row(0), basis.row(2);
  // Reciprocal condition number from singular values (FullPivLU::rcond is
  // only an estimate and is not reliable for exactly singular matrices).
  const Eigen::Vector2d sv = Eigen::JacobiSVD<Eigen::Matrix2d>(b2).singularValues();
  if (!(sv(1) > 1e-12 * sv(0))) {
    return fail("basis ankle and hip rows must be invertible (independent strategies)");
  }
  return true;
}

StrategySpace MakeStrategySpace(const StrategySpaceOptions& options) {
  RequireValid(options, "MakeStrategySpace");
  StrategySpace space;
  space.basis = options.basis;
  space.B_r2 << options.basis.row(0), options.basis.row(2);  // eq. (10)
  space.A_r.setZero();
  space.A_r.topRightCorner<2, 2>().setIdentity();  // eq. (8)
  space.B_r.setZero();
  space.B_r.bottomRows<2>() = space.B_r2;
  return space;
}

}  // namespace balance::strategy
