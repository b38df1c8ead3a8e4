// Output formatting of the reproduce tool on synthetic results (no
// simulation): CSV shapes, SVG panels, and the markdown's paper references.
#include <gtest/gtest.h>

#include "bench/reproduction/figures.h"
#include "bench/reproduction/paper_reference.h"
#include "bench/reproduction/report.h"

namespace balance::reproduction {
namespace {

std::vector<DipCellResult> SyntheticGrid(const DipGridConfig& config) {
  std::vector<DipCellResult> cells;
  for (double se : config.sigma_e) {
    for (double sv : config.sigma_v) {
      DipCellResult c;
      c.sigma_e = se;
      c.sigma_v = sv;
      c.iterations = 2;
      c.ols_e_a = {0.4, 0.42};
      c.ols_e_k = {1.4, 1.5};
      c.cr_e_a = {0.1, 0.12};
      c.cr_e_k = {0.1, 0.1};
      c.ols_e_a_mean = 0.41;
      c.ols_e_k_mean = 1.45;
      c.cr_e_a_mean = 0.11;
      c.cr_e_k_mean = 0.1;
      cells.push_back(c);
    }
  }
  return cells;
}

TEST(FiguresTest, DipCsvHasOneRowPerCellInPercent) {
  DipGridConfig config;
  const auto cells = SyntheticGrid(config);
  const CsvTable t = DipCsv(cells);
  EXPECT_EQ(t.rows(), 15u);
  EXPECT_EQ(t.header().size(), 11u);
  EXPECT_NE(t.ToString().find("0.01,0.001,2,41,"), std::string::npos);  // 0.41 -> 41 %
}

TEST(FiguresTest, DipSvgHasFourHeatmapsOfTheGrid) {
  DipGridConfig config;
  const Figure fig = DipSvg("t", config, SyntheticGrid(config));
  ASSERT_EQ(fig.heatmap_panels.size(), 4u);
  EXPECT_EQ(fig.heatmap_panels[0].values.size(), 3u);
  EXPECT_EQ(fig.heatmap_panels[0].values[0].size(), 5u);
  EXPECT_DOUBLE_EQ(fig.heatmap_panels[1].values[2][4], 145.0);
}

TEST(FiguresTest, Figure1HasOnePanelPerSigmaAndOneSeriesPerMethod) {
  std::vector<ScalarCellResult> rows;
  for (double s : {0.0, 1.0}) {
    for (const char* m : {"OLS", "CR(1)", "CR(10)"}) {
      ScalarCellResult r;
      r.sigma_r = s;
      r.a = 0.5;
      r.method = m;
      rows.push_back(r);
    }
  }
  const Figure fig = Figure1Svg(rows);
  ASSERT_EQ(fig.line_panels.size(), 2u);
  EXPECT_EQ(fig.line_panels[0].series.size(), 4u);  // three methods and the zero line
  EXPECT_EQ(Figure1Csv(rows).rows(), 6u);
}

TEST(ReportTest, OlsBiasMatchesEq17ByHand) {
  // a = 0.9, sigma_r = 1: 0.9 / (1 + 0.19) - 0.9 = -0.14370...
  EXPECT_NEAR(OlsBiasEq17(0.9, 1.0), 0.9 / 1.19 - 0.9, 1e-15);
  EXPECT_DOUBLE_EQ(OlsBiasEq17(0.5, 0.0), 0.0);  // no measurement noise, no bias
}

TEST(ReportTest, MarkdownQuotesThePaperBesideTheRun) {
  ReproductionResults r;
  r.quick = true;
  r.figure4 = SyntheticGrid(r.figure4_config);
  r.figure5_config.lqr_case = LqrCase::kCase2;
  r.figure5 = SyntheticGrid(r.figure5_config);
  const std::string md = RenderReproductionMarkdown(r, "figures");
  EXPECT_NE(md.find("| OLS mean e_A, σ_e = 0.01, σ_v = 0.001 | 40.5 % | 41.0 % |"),
            std::string::npos);
  EXPECT_NE(md.find("figures/fig4.svg"), std::string::npos);
  EXPECT_NE(md.find("--quick"), std::string::npos);
}

}  // namespace
}  // namespace balance::reproduction
