// One self-contained HTML page per subject from an AssessBalanceResponse:
// per trial the sway traces (AP and ML against time) and the stabilogram
// (AP against ML), the sway measures of Prieto et al. 1996, the CR(m)
// closed-loop eigenvalues (Lee, Zhang & Hogan 2021, eq. 9), the gains K̂
// (eq. 13) with their jackknife standard errors, the calibration and the
// warnings. Inline SVG and CSS only: it opens offline in any browser.
// No reference ranges are drawn: none with a citable source is built in.
#pragma once

#include <string>

#include "balance/v1/assess.pb.h"

namespace balance::clients {

struct ReportInfo {
  /// Pseudonym or title of the page (never a real name: health data).
  std::string subject = "subject";
  /// What was assessed, e.g. the file names.
  std::string source;
};

std::string RenderHtmlReport(const v1::AssessBalanceResponse& response, const ReportInfo& info);

}  // namespace balance::clients
