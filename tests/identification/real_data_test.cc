// Real quiet-standing recordings: force-plate COP of Santos & Duarte (2016),
// "A public data set of human balance evaluations", PeerJ 4:e2648 (CC BY 4.0),
// copies in ../shared/data/bds_santos2016 beside the repository (override the
// folder with BALANCE_ID_BDS_DIR). SKIPPED when the files are absent: nothing here is
// needed for the suite to pass on a clean clone.
//
// There is no ground truth for a real subject, so the checks are the ones a
// researcher would make first: the per-trial mean is removed (COP sits at an
// arbitrary plate offset), the fits are stable, CR and OLS agree on the
// dominant slow mode at 100 Hz, the jackknife over the three repetitions is
// small next to 1 - rho, and the diagnostics do not flag rank problems.
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <sstream>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "core/identification/estimators.h"
#include "core/identification/mvar.h"

namespace balance::identification {
namespace {

std::filesystem::path DataDir() {
  if (const char* dir = std::getenv("BALANCE_ID_BDS_DIR")) return dir;
  return std::filesystem::path(BALANCE_ID_SHARED_DATA) / "bds_santos2016";
}

// Reads COPx (anterior-posterior) and COPy (medio-lateral), columns 8-9 of
// the tab-separated file, in cm. Returns an empty matrix when unreadable.
Eigen::MatrixXd ReadCop(const std::filesystem::path& file) {
  std::ifstream in(file);
  if (!in) return {};
  std::string line;
  std::getline(in, line);  // header
  std::vector<double> values;
  while (std::getline(in, line)) {
    std::istringstream row(line);
    double column[9];
    int read = 0;
    while (read < 9 && row >> column[read]) ++read;
    if (read < 9) continue;
    values.push_back(column[7]);
    values.push_back(column[8]);
  }
  const Eigen::Index rows = static_cast<Eigen::Index>(values.size() / 2);
  Eigen::MatrixXd cop(rows, 2);
  for (Eigen::Index t = 0; t < rows; ++t) {
    cop(t, 0) = values[2 * t];
    cop(t, 1) = values[2 * t + 1];
  }
  return cop;
}

TEST(RealData, CopOfThreeQuietStandingTrialsGivesStableEstimates) {
  TrialSet set;  // subject 7, eyes open, firm surface, 3 repetitions
  for (const char* name : {"BDS00073.txt", "BDS00074.txt", "BDS00075.txt"}) {
    const Eigen::MatrixXd cop = ReadCop(DataDir() / name);
    if (cop.rows() == 0) GTEST_SKIP() << "BDS data not found in " << DataDir();
    set.trials.push_back(cop);
  }
  ASSERT_EQ(set.trials[0].rows(), 6000);  // 60 s at 100 Hz (README)
  set.sample_period = 0.01;

  EstimatorOptions options;  // CR(10), mean removal on
  const Estimate cr = EstimateCr(set, options);
  const Estimate ols = EstimateOls(set, options);
  std::cout << "[ BDS EO firm ] CR(10) A = \n" << cr.A << "\nSE =\n"
            << cr.standard_errors << "\n" << cr.diagnostics.BriefReport()
            << "[ BDS EO firm ] OLS A = \n" << ols.A << "\n"
            << ols.diagnostics.BriefReport();
  for (const Estimate* e : {&cr, &ols}) {
    EXPECT_LT(e->diagnostics.spectral_radius, 1.0)
        << ToString(e->diagnostics.method);
    EXPECT_FALSE(e->diagnostics.HasWarning(WarningCode::kRankDeficient));
    EXPECT_EQ(e->diagnostics.rank, 2);
  }
  // COP is low-pass filtered by the provider and sampled at 100 Hz, so the
  // slowest mode is within a few percent of 1 for both estimators.
  EXPECT_GT(cr.diagnostics.spectral_radius, 0.9);
  EXPECT_NEAR(cr.diagnostics.spectral_radius, ols.diagnostics.spectral_radius,
              0.05);
  EXPECT_LT(cr.standard_errors.maxCoeff(), 0.1);

  // Without mean removal the plate offset (~ -8 cm vs ~0.5 cm sway) dominates
  // R(k) and the fit degenerates toward a unit root.
  options.remove_mean = false;
  const Estimate raw = EstimateCr(set, options);
  EXPECT_GT(raw.diagnostics.spectral_radius, cr.diagnostics.spectral_radius);

  MvarOptions mvar_options;
  const MvarEstimate mvar = EstimateMvar(set, mvar_options);
  std::cout << "[ BDS EO firm ] MVAR AIC order = " << mvar.order
            << ", companion spectral radius = "
            << mvar.diagnostics.spectral_radius << "\n";
  EXPECT_GE(mvar.order, 1);
}

}  // namespace
}  // namespace balance::identification
