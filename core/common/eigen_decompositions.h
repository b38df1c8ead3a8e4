// Eigen's dense decompositions of dynamic-size double matrices, and the
// eigensolvers of the 4-state models and of 2 x 2 weights, compiled once in
// the eigen_decompositions_*.cc files instead of in every file that uses
// them. Each is heavy to instantiate: an EigenSolver<MatrixXd> alone adds
// about 20 s of compile CPU to a translation unit (Eigen 3.4, g++ 12, -O3),
// and more than twenty files use it. Include this header in place of
// <Eigen/Dense> where a file computes a decomposition (the precompiled
// headers of core/ and of the tests include it everywhere).
//
// Only a decomposition computed from a plain matrix of the listed type uses
// the shared copy: the constructors and compute() are templates on their
// argument, so passing an expression or an Eigen::Ref instantiates a private
// copy. That is still correct, only slower to compile; evaluate the argument
// into a matrix first.
#pragma once

#include <Eigen/Dense>

// One list per compiled file; EXTERN is `extern` in the declarations below
// and empty in the file that instantiates the group.
#define BALANCE_ID_EIGEN_REAL_EIGENSOLVER(EXTERN)                   \
  EXTERN template class Eigen::EigenSolver<Eigen::MatrixXd>;        \
  EXTERN template Eigen::EigenSolver<Eigen::MatrixXd>&              \
  Eigen::EigenSolver<Eigen::MatrixXd>::compute(                     \
      const Eigen::EigenBase<Eigen::MatrixXd>&, bool);              \
  EXTERN template class Eigen::EigenSolver<Eigen::Matrix4d>;        \
  EXTERN template Eigen::EigenSolver<Eigen::Matrix4d>&              \
  Eigen::EigenSolver<Eigen::Matrix4d>::compute(                     \
      const Eigen::EigenBase<Eigen::Matrix4d>&, bool);

#define BALANCE_ID_EIGEN_SYMMETRIC_AND_SVD(EXTERN)                       \
  EXTERN template class Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd>;   \
  EXTERN template Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd>&         \
  Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd>::compute(                \
      const Eigen::EigenBase<Eigen::MatrixXd>&, int);                     \
  EXTERN template class Eigen::SelfAdjointEigenSolver<Eigen::Matrix2d>;   \
  EXTERN template Eigen::SelfAdjointEigenSolver<Eigen::Matrix2d>&         \
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix2d>::compute(                \
      const Eigen::EigenBase<Eigen::Matrix2d>&, int);                     \
  EXTERN template class Eigen::JacobiSVD<Eigen::MatrixXd>;

#define BALANCE_ID_EIGEN_LU_CHOLESKY_QR(EXTERN)                              \
  EXTERN template class Eigen::PartialPivLU<Eigen::MatrixXd>;                \
  EXTERN template class Eigen::FullPivLU<Eigen::MatrixXd>;                   \
  EXTERN template class Eigen::LLT<Eigen::MatrixXd>;                         \
  EXTERN template Eigen::LLT<Eigen::MatrixXd>&                               \
  Eigen::LLT<Eigen::MatrixXd>::compute(                                      \
      const Eigen::EigenBase<Eigen::MatrixXd>&);                             \
  EXTERN template class Eigen::LDLT<Eigen::MatrixXd>;                        \
  EXTERN template Eigen::LDLT<Eigen::MatrixXd>&                              \
  Eigen::LDLT<Eigen::MatrixXd>::compute(                                     \
      const Eigen::EigenBase<Eigen::MatrixXd>&);                             \
  EXTERN template class Eigen::ColPivHouseholderQR<Eigen::MatrixXd>;         \
  EXTERN template Eigen::ColPivHouseholderQR<Eigen::MatrixXd>&               \
  Eigen::ColPivHouseholderQR<Eigen::MatrixXd>::compute(                      \
      const Eigen::EigenBase<Eigen::MatrixXd>&);

BALANCE_ID_EIGEN_REAL_EIGENSOLVER(extern)
BALANCE_ID_EIGEN_SYMMETRIC_AND_SVD(extern)
BALANCE_ID_EIGEN_LU_CHOLESKY_QR(extern)
