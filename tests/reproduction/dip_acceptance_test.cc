// Monte-Carlo acceptance tests of the DIP reproduction (Figs. 4-5 of Lee,
// Zhang & Hogan 2021) against the numbers stated in the paper's text.
//
// Sizing: each test runs the paper's own protocol (n_T = 5, N = 9000,
// dt = 0.01 s, 10 iterations per cell, CR(10)) with the same seeds as
// `reproduce`, so the asserted means are exactly the ones in
// docs/REPRODUCTION.md. The full 3 x 5 grid of one case is 150 iterations of
// 5 x 9000 nonlinear steps plus OLS/CR fits, about 1.5 s of CPU on this
// machine, so the whole grid is tested for both cases (no subset is needed).
// Under ctest (one process per test) the 7 grid tests cost ~10 s of CPU in
// total. The grid results are computed once per case per process.
#include <cmath>

#include <gtest/gtest.h>

#include "bench/reproduction/experiments.h"
#include "bench/reproduction/paper_reference.h"

namespace balance::reproduction {
namespace {

DipGridConfig PaperConfig(LqrCase c) {
  DipGridConfig config;  // defaults are the paper's protocol (Table 2, 10 iterations)
  config.lqr_case = c;
  config.threads = 1;  // the suite must fit 90 s on one core; results are thread-independent
  return config;
}

// Computed lazily per case: ctest runs each test in its own process, so a
// case-2 test must not pay for the case-1 grid.
const std::vector<DipCellResult>& Case1Grid() {
  static const std::vector<DipCellResult> grid = RunDipGrid(PaperConfig(LqrCase::kCase1));
  return grid;
}
const std::vector<DipCellResult>& Case2Grid() {
  static const std::vector<DipCellResult> grid = RunDipGrid(PaperConfig(LqrCase::kCase2));
  return grid;
}
const std::vector<DipCellResult>& Grid(LqrCase c) {
  return c == LqrCase::kCase1 ? Case1Grid() : Case2Grid();
}

const DipCellResult& Cell(LqrCase c, double sigma_e, double sigma_v) {
  for (const DipCellResult& r : Grid(c)) {
    if (std::abs(r.sigma_e - sigma_e) < 1e-12 && std::abs(r.sigma_v - sigma_v) < 1e-12) return r;
  }
  throw std::logic_error("cell not in grid");
}

// ------------------------------------------------------------------ case 1

TEST(DipCase1Acceptance, OlsSystemErrorAtLowMeasurementNoise) {
  // Paper: mean e_A,OLS = 40.5 % at sigma_e = 0.01, sigma_v = 0.001.
  // Band 35-46 %: +/- ~5.5 points covers the Monte-Carlo error of a
  // 10-iteration mean (SD of e_A,OLS across iterations is reported next to the
  // mean in docs/REPRODUCTION.md) and the unspecified details of the paper's
  // simulator (initial state, noise discretisation).
  const DipCellResult& r = Cell(LqrCase::kCase1, 0.01, 0.001);
  EXPECT_GE(r.ols_e_a_mean, 0.35);
  EXPECT_LE(r.ols_e_a_mean, 0.46);
}

TEST(DipCase1Acceptance, OlsSystemErrorAtHighMeasurementNoise) {
  // Paper: 86.9 % at sigma_v = 0.005; band 80-92 % as above.
  const DipCellResult& r = Cell(LqrCase::kCase1, 0.01, 0.005);
  EXPECT_GE(r.ols_e_a_mean, 0.80);
  EXPECT_LE(r.ols_e_a_mean, 0.92);
}

TEST(DipCase1Acceptance, OlsGainErrorAtHighMeasurementNoise) {
  // Paper: OLS e_K "reached about 150 %"; require > 120 %.
  EXPECT_GT(Cell(LqrCase::kCase1, 0.01, 0.005).ols_e_k_mean, 1.20);
}

TEST(DipCase1Acceptance, CrGridMeansStaySmall) {
  // Paper: CR about 10 % (e_A) and 11 % (e_K) over all conditions; <= 15 %.
  const GridSummary s = Summarize(Grid(LqrCase::kCase1));
  EXPECT_LE(s.cr_e_a_mean, 0.15);
  EXPECT_LE(s.cr_e_k_mean, 0.15);
}

TEST(DipCase1Acceptance, MeasurementNoiseDegradesOlsButNotCr) {
  // "In general, increasing measurement noise degraded performance" for OLS;
  // CR is unbiased under white measurement noise (eq. 2). At every sigma_e the
  // OLS error must rise from sigma_v = 0.001 to 0.005 and CR must beat OLS at
  // sigma_v = 0.005 by a wide margin (factor 2; observed factors are larger).
  for (double sigma_e : {0.01, 0.02, 0.03}) {
    const DipCellResult& low = Cell(LqrCase::kCase1, sigma_e, 0.001);
    const DipCellResult& high = Cell(LqrCase::kCase1, sigma_e, 0.005);
    EXPECT_GT(high.ols_e_a_mean, low.ols_e_a_mean) << "sigma_e = " << sigma_e;
    EXPECT_LT(2.0 * high.cr_e_a_mean, high.ols_e_a_mean) << "sigma_e = " << sigma_e;
    EXPECT_LT(2.0 * high.cr_e_k_mean, high.ols_e_k_mean) << "sigma_e = " << sigma_e;
  }
}

// ------------------------------------------------------------------ case 2

TEST(DipCase2Acceptance, OlsGainErrorAtHighMeasurementNoise) {
  // Paper: OLS e_K "reached over 400 %"; require > 300 % at sigma_e = 0.01,
  // sigma_v = 0.005 (the largest measurement-to-process noise ratio).
  EXPECT_GT(Cell(LqrCase::kCase2, 0.01, 0.005).ols_e_k_mean, 3.0);
}

TEST(DipCase2Acceptance, CrGridMeansStaySmall) {
  // Paper: CR about 10 % (e_A) and 9 % (e_K) over all conditions; <= 15 %.
  const GridSummary s = Summarize(Grid(LqrCase::kCase2));
  EXPECT_LE(s.cr_e_a_mean, 0.15);
  EXPECT_LE(s.cr_e_k_mean, 0.15);
}

// -------------------------------------------------------------- determinism

TEST(DipGridDeterminism, SubsetAndThreadCountDoNotChangeResults) {
  // Seeds depend only on (case, cell, iteration): one cell run alone on two
  // threads must equal the same cell of the one-thread full grid bit for bit.
  DipGridConfig config = PaperConfig(LqrCase::kCase1);
  config.threads = 2;
  const int cell = DipCellIndex(config, 2, 3);  // sigma_e = 0.03, sigma_v = 0.004
  const std::vector<DipCellResult> one = RunDipGrid(config, {cell});
  ASSERT_EQ(one.size(), 1u);
  const DipCellResult& full = Grid(LqrCase::kCase1)[cell];
  EXPECT_EQ(one[0].ols_e_a, full.ols_e_a);
  EXPECT_EQ(one[0].cr_e_k, full.cr_e_k);
}

}  // namespace
}  // namespace balance::reproduction
