// Turns experiment results into the CSV tables and SVG figures written by the
// `reproduce` tool (one CSV + one SVG per paper figure).
#pragma once

#include <string>
#include <vector>

#include "bench/reproduction/csv_table.h"
#include "bench/reproduction/experiments.h"
#include "core/plot/figure.h"

namespace balance::reproduction {

using plot::Figure;

CsvTable Figure1Csv(const std::vector<ScalarCellResult>& results);
Figure Figure1Svg(const std::vector<ScalarCellResult>& results);

CsvTable Figure2Csv(const HyperparameterResult& results);
Figure Figure2Svg(const HyperparameterResult& results);

/// Figs. 4 (case 1) and 5 (case 2). Values in percent.
CsvTable DipCsv(const std::vector<DipCellResult>& cells);
Figure DipSvg(const std::string& title, const DipGridConfig& config,
              const std::vector<DipCellResult>& cells);

}  // namespace balance::reproduction
