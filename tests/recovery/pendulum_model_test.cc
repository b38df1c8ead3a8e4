#include "core/recovery/pendulum_model.h"

#include <cmath>

#include <gtest/gtest.h>

#include "core/common/check.h"

namespace balance::recovery {
namespace {

// Subject 9 of Zelei et al. 2021, Table 3: 95 kg, 192 cm. Reference values computed
// by hand from the Methods formulas (independent of the code path):
//   h   = 0.521 * 1.92             = 1.00032 m
//   J_G = 0.6 * 95 * 1.92^2 / 12   = 17.5104 kg m^2
//   J_A = J_G + 95 * h^2           = 112.571209728 kg m^2
//   mgh = 95 * 9.81 * h            = 932.248224 N m
//   a   = 0.09 * mgh / J_A         = 0.745326805697 1/s^2
// Tolerance 1e-12 relative: a few roundings of double arithmetic.
TEST(PendulumModelTest, Subject9MatchesHandComputation) {
  const InvertedPendulumModel m =
      ComputeInvertedPendulum(SubjectBody{95.0, 1.92, std::nullopt});
  EXPECT_NEAR(m.com_height_m, 1.00032, 1e-12);
  EXPECT_NEAR(m.inertia_about_com, 17.5104, 1e-11);
  EXPECT_NEAR(m.inertia_about_ankle, 112.571209728, 1e-10);
  EXPECT_NEAR(m.gravity_stiffness, 932.248224, 1e-9);
  EXPECT_NEAR(m.ankle_stiffness, 0.91 * 932.248224, 1e-9);
  EXPECT_NEAR(m.a, 0.745326805697, 1e-11);
  EXPECT_NEAR(m.gravity_over_inertia, 932.248224 / 112.571209728, 1e-12);
}

TEST(PendulumModelTest, MeasuredComHeightAndOverridesAreUsed) {
  PendulumModelOptions options;
  options.inertia_shape_factor = 1.0;   // homogeneous rod: J_G = m l^2 / 12
  options.ankle_stiffness_ratio = 0.0;  // no passive stiffness
  options.gravity_mps2 = 10.0;
  const InvertedPendulumModel m =
      ComputeInvertedPendulum(SubjectBody{60.0, 1.8, 0.9}, options);
  // Rod pivoted at its end (h = l/2): J_A = m l^2 / 3 = 64.8, a = g h / (l^2/3)
  // = 3 g / (2 l) = 8.3333... (textbook physical pendulum).
  EXPECT_NEAR(m.inertia_about_ankle, 64.8, 1e-12);
  EXPECT_NEAR(m.a, 3.0 * 10.0 / (2.0 * 1.8), 1e-12);
}

TEST(PendulumModelTest, MassCancelsInA) {
  // a = 0.09 g h / (h^2 + v l^2 / 12): independent of m.
  const double a1 = ComputeInvertedPendulum({50.0, 1.75, std::nullopt}).a;
  const double a2 = ComputeInvertedPendulum({100.0, 1.75, std::nullopt}).a;
  EXPECT_NEAR(a1, a2, 1e-14);
}

TEST(PendulumModelTest, NormalizeGainsDividesByInertia) {
  const NormalizedGains g = NormalizeGains(600.0, 400.0, 112.5);
  EXPECT_DOUBLE_EQ(g.p, 600.0 / 112.5);
  EXPECT_DOUBLE_EQ(g.d, 400.0 / 112.5);
}

TEST(PendulumModelTest, InvalidInputsNameTheField) {
  auto message = [](auto&& f) {
    try {
      f();
    } catch (const InvalidInput& e) {
      return std::string(e.what());
    }
    return std::string();
  };
  EXPECT_NE(message([] { ComputeInvertedPendulum({0.0, 1.8, std::nullopt}); })
                .find("body.mass_kg"),
            std::string::npos);
  EXPECT_NE(message([] { ComputeInvertedPendulum({70.0, NAN, std::nullopt}); })
                .find("body.height_m"),
            std::string::npos);
  EXPECT_NE(message([] { ComputeInvertedPendulum({70.0, 1.8, 2.5}); })
                .find("body.com_height_m"),
            std::string::npos);
  PendulumModelOptions bad;
  bad.ankle_stiffness_ratio = 1.0;
  EXPECT_NE(message([&] { ComputeInvertedPendulum({70.0, 1.8, std::nullopt}, bad); })
                .find("ankle_stiffness_ratio"),
            std::string::npos);
  EXPECT_THROW(NormalizeGains(1.0, 1.0, 0.0), InvalidInput);
  std::string error;
  EXPECT_TRUE(PendulumModelOptions{}.IsValid(&error));
}

}  // namespace
}  // namespace balance::recovery
