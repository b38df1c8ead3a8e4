#include "core/identification/pseudo_inverse.h"

#include "core/common/eigen_decompositions.h"

#include <limits>

namespace balance::identification::internal {

RightSolve SolveRightPseudoInverse(const Eigen::Ref<const Eigen::MatrixXd>& y,
                                   const Eigen::Ref<const Eigen::MatrixXd>& x,
                                   double relative_tolerance) {
  // Y X^+ = Y V S^+ U^T. Jacobi SVD: the matrices are at most a few dozen
  // rows/columns and Jacobi is accurate to the small singular values that the
  // condition number reports.
  const Eigen::JacobiSVD<Eigen::MatrixXd> svd(
      x, Eigen::ComputeThinU | Eigen::ComputeThinV);
  const Eigen::VectorXd& sigma = svd.singularValues();
  RightSolve result;
  const double largest = sigma.size() > 0 ? sigma(0) : 0.0;
  const double smallest = sigma.size() > 0 ? sigma(sigma.size() - 1) : 0.0;
  result.condition_number = smallest > 0.0
                                ? largest / smallest
                                : std::numeric_limits<double>::infinity();
  const double cutoff = relative_tolerance * largest;
  Eigen::VectorXd inverse_sigma = Eigen::VectorXd::Zero(sigma.size());
  for (Eigen::Index i = 0; i < sigma.size(); ++i) {
    if (sigma(i) > cutoff && sigma(i) > 0.0) {
      inverse_sigma(i) = 1.0 / sigma(i);
      ++result.rank;
    }
  }
  result.solution = (y * svd.matrixV()) * inverse_sigma.asDiagonal() *
                    svd.matrixU().transpose();
  return result;
}

}  // namespace balance::identification::internal
