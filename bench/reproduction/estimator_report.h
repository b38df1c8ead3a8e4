// The --estimators sections of docs/REPRODUCTION.md: GMM and ML beside
// CR(m) on the Figs. 4-5 grids and on the scalar system of Fig. 1.
#pragma once

#include <ostream>

#include "bench/reproduction/report.h"

namespace balance::reproduction {

/// The Fig. 1 sweep behind the scalar table: the Fig. 1 setup and seed (so
/// OLS and CR match Fig. 1) with OLS, CR(1), CR(10), GMM (L = 10), ML.
ScalarSweepConfig ScalarEstimatorConfig(const ScalarSweepConfig& figure1);

/// Writes the sections from r.estimators_* and r.scalar_estimators.
void EstimatorSections(const ReproductionResults& r, std::ostream& md);

}  // namespace balance::reproduction
