// Anderson acceleration on a linear fixed-point map, where the answer is
// known in closed form: x* = (I - M)^{-1} b for g(x) = M x + b.
#include <gtest/gtest.h>

#include "core/common/eigen_decompositions.h"
#include "core/identification/anderson_acceleration.h"

namespace balance::identification {
namespace {

// A contraction with spectral radius 0.995 (as slow as EM where the noise is
// as large as the sway): plain iteration needs ~log(1e-10)/log(0.995) ~ 4600
// steps for 1e-10.
struct LinearMap {
  Eigen::MatrixXd m;
  Eigen::VectorXd b;
  explicit LinearMap(int n) {
    Eigen::MatrixXd q = Eigen::MatrixXd::Random(n, n);
    q = Eigen::HouseholderQR<Eigen::MatrixXd>(q).householderQ();
    Eigen::VectorXd eig = Eigen::VectorXd::LinSpaced(n, 0.1, 0.995);
    m = q * eig.asDiagonal() * q.transpose();
    b = Eigen::VectorXd::LinSpaced(n, -1.0, 2.0);
  }
  Eigen::VectorXd operator()(const Eigen::VectorXd& x) const { return m * x + b; }
  Eigen::VectorXd FixedPoint() const {
    return (Eigen::MatrixXd::Identity(m.rows(), m.rows()) - m).lu().solve(b);
  }
};

int StepsTo(const LinearMap& g, AndersonAcceleration* mixer, double tol) {
  const Eigen::VectorXd target = g.FixedPoint();
  Eigen::VectorXd x = Eigen::VectorXd::Zero(g.b.size());
  for (int k = 1; k <= 100000; ++k) {
    x = mixer != nullptr ? mixer->Next(x, g(x)) : g(x);
    if ((x - target).norm() <= tol * target.norm()) return k;
  }
  return -1;
}

TEST(AndersonAcceleration, SolvesALinearFixedPointInAboutDimensionSteps) {
  const LinearMap g(8);
  const int plain = StepsTo(g, nullptr, 1e-10);
  // Memory >= dimension: GMRES-equivalent in exact arithmetic, so about
  // dim + 1 steps; 3 x dim allows for rounding in the least squares.
  AndersonAcceleration full(8);
  const int accelerated = StepsTo(g, &full, 1e-10);
  EXPECT_GT(plain, 3000);
  ASSERT_GT(accelerated, 0);
  EXPECT_LE(accelerated, 24);
  // A short memory still beats the plain iteration by far.
  AndersonAcceleration short_memory(3);
  const int short_steps = StepsTo(g, &short_memory, 1e-10);
  ASSERT_GT(short_steps, 0);
  EXPECT_LT(short_steps, plain / 10);
}

TEST(AndersonAcceleration, FirstStepAndStepAfterResetArePlain) {
  const LinearMap g(4);
  AndersonAcceleration mixer(4);
  const Eigen::VectorXd x0 = Eigen::VectorXd::Ones(4);
  EXPECT_EQ(mixer.history(), 0);
  EXPECT_EQ((mixer.Next(x0, g(x0)) - g(x0)).norm(), 0.0);
  const Eigen::VectorXd x1 = g(x0);
  mixer.Next(x1, g(x1));
  EXPECT_EQ(mixer.history(), 1);
  mixer.Reset();
  EXPECT_EQ(mixer.history(), 0);
  EXPECT_EQ((mixer.Next(x1, g(x1)) - g(x1)).norm(), 0.0);
}

}  // namespace
}  // namespace balance::identification
