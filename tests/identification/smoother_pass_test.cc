// The E-step's SIMD filter + smoother pass: every clone this CPU supports
// returns the same bits, and the sums equal a textbook implementation of
// the same recursions written here with dynamic-size Eigen matrices.
#include <cmath>
#include <cstring>
#include <limits>
#include <random>

#include <gtest/gtest.h>

#include "core/common/check.h"
#include "core/identification/smoother_pass.h"

namespace balance::identification {
namespace {

using Eigen::Matrix4d;
using Eigen::MatrixXd;
using Eigen::VectorXd;

// Random gains; Phi and J scaled to spectral norm 0.95 so that both chains
// contract, as the steady-state filter's and smoother's do.
SmootherGains4 RandomGains(std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::normal_distribution<double> normal(0.0, 1.0);
  auto random = [&] {
    Matrix4d m;
    for (int i = 0; i < 16; ++i) m.data()[i] = normal(rng);
    return m;
  };
  auto contracting = [&] {
    const Matrix4d m = random();
    return Matrix4d(0.95 * m / m.operatorNorm());
  };
  return {contracting(), 0.3 * random(), 0.3 * random(), contracting(),
          random()};
}

MatrixXd RandomSignal(Eigen::Index samples, std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::normal_distribution<double> normal(0.0, 1.0);
  MatrixXd z(4, samples);
  for (Eigen::Index i = 0; i < z.size(); ++i) z.data()[i] = normal(rng);
  return z;
}

// The recursions of smoother_pass.h, one state vector at a time.
SmootherPassSums4 Textbook(const SmootherGains4& g, const MatrixXd& z) {
  const Eigen::Index n = z.cols();
  const MatrixXd phi = g.phi, a_gain = g.a_gain, gain = g.gain,
                 jgain = g.jgain, smooth = g.smooth;
  MatrixXd filtered(4, n), smoothed(4, n);
  VectorXd predicted = VectorXd::Zero(4);
  SmootherPassSums4 out;
  for (Eigen::Index t = 0; t < n; ++t) {
    const VectorXd e = z.col(t) - predicted;
    out.innovations += e * e.transpose();
    filtered.col(t) = predicted + gain * e;
    predicted = phi * predicted + a_gain * z.col(t);
  }
  smoothed.col(n - 1) = filtered.col(n - 1);
  for (Eigen::Index t = n - 2; t >= 0; --t) {
    smoothed.col(t) = smooth * filtered.col(t) + jgain * smoothed.col(t + 1);
  }
  for (Eigen::Index t = 0; t + 1 < n; ++t) {
    out.s00 += smoothed.col(t) * smoothed.col(t).transpose();
    out.s10 += smoothed.col(t + 1) * smoothed.col(t).transpose();
  }
  out.residual = (z - smoothed).cwiseAbs2().rowwise().sum();
  out.first = smoothed.col(0);
  out.last = smoothed.col(n - 1);
  return out;
}

bool SameBits(const SmootherPassSums4& a, const SmootherPassSums4& b) {
  return std::memcmp(&a, &b, sizeof(a)) == 0;
}

TEST(SmootherPass4, EverySupportedCloneReturnsTheSameBits) {
  for (Eigen::Index samples : {1, 2, 3, 7, 9000}) {
    const SmootherGains4 gains = RandomGains(11 + samples);
    const MatrixXd z = RandomSignal(samples, 3 * samples);
    MatrixXd scratch;
    const SmootherPassSums4 baseline =
        SmootherPass4(gains, z, scratch, SimdIsa::kBaseline);
    const MatrixXd filtered = scratch.leftCols(samples);
    for (SimdIsa isa : SupportedSimdIsas()) {
      MatrixXd other;
      EXPECT_TRUE(SameBits(SmootherPass4(gains, z, other, isa), baseline))
          << SimdIsaName(isa) << ", N = " << samples;
      EXPECT_EQ(other.leftCols(samples), filtered) << SimdIsaName(isa);
    }
  }
}

// Both compute every state by the same recursions, summed in a different
// order; each step rounds to a few ulps of |state| and the chains contract
// (norm 0.95), so the states agree to ~1e-15 relative and each sum of N
// products to N eps of the sum of their magnitudes (Higham, eq. 3.5).
TEST(SmootherPass4, SumsMatchTheTextbookRecursion) {
  constexpr double kEps = std::numeric_limits<double>::epsilon();
  for (Eigen::Index samples : {1, 2, 5, 4099}) {
    const SmootherGains4 gains = RandomGains(samples);
    const MatrixXd z = RandomSignal(samples, 7 + samples);
    MatrixXd scratch;
    const SmootherPassSums4 fast = SmootherPass4(gains, z, scratch);
    const SmootherPassSums4 ref = Textbook(gains, z);
    const double n = static_cast<double>(samples);
    auto near = [&](const MatrixXd& a, const MatrixXd& b, const char* what) {
      const double bound = 100.0 * (n + 10.0) * kEps * (1.0 + b.cwiseAbs().maxCoeff());
      EXPECT_LE((a - b).cwiseAbs().maxCoeff(), bound) << what << ", N = " << samples;
    };
    near(fast.s00, ref.s00, "s00");
    near(fast.s10, ref.s10, "s10");
    near(fast.innovations, ref.innovations, "innovations");
    near(fast.residual, ref.residual, "residual");
    near(fast.first, ref.first, "first");
    near(fast.last, ref.last, "last");
  }
}

TEST(SmootherPass4, RefusesOtherShapes) {
  MatrixXd scratch;
  EXPECT_THROW(SmootherPass4(RandomGains(1), MatrixXd::Zero(3, 10), scratch),
               InvalidInput);
  EXPECT_THROW(SmootherPass4(RandomGains(1), MatrixXd::Zero(4, 0), scratch),
               InvalidInput);
}

}  // namespace
}  // namespace balance::identification
