// The cohort summary CSV, built from the per-subject result files (so a
// resumed run's summary holds the subjects of every earlier run).
#pragma once

#include <string>
#include <vector>

#include "clients/cohort/manifest.h"

namespace balance::clients {

/// One row per subject in manifest order: pseudonym, condition, status,
/// code, trials, sample_count, lag_used, spectral_radius, condition_number,
/// A_<i>_<j> (closed-loop matrix, row-major), K_<i>_<j> when gains were
/// computed, cache. Numbers with 17 significant digits (the response's
/// exact doubles). Subjects without a result file have status "missing".
std::string FormatSummaryCsv(const std::string& out_dir, const std::vector<CohortSubject>& subjects);

}  // namespace balance::clients
