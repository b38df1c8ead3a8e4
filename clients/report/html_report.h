// One self-contained HTML page per subject from an AssessBalanceResponse:
// per trial the sway traces (AP and ML against time) and the stabilogram
// (AP against ML), the sway measures of Prieto et al. 1996, the CR(m)
// closed-loop eigenvalues (Lee, Zhang & Hogan 2021, eq. 9), the gains K̂
// (eq. 13) with their jackknife standard errors, the calibration and the
// warnings, and with push-recovery trials their delayed-PD fits and
// stability chart. Inline SVG and CSS only: it opens offline in any browser.
// No reference ranges are drawn: none with a citable source is built in.
#pragma once

#include <string>

#include "balance/v1/assess.pb.h"
#include "clients/report/push_analysis.h"

namespace balance::clients {

struct ReportInfo {
  /// Pseudonym or title of the page (never a real name: health data).
  std::string subject = "subject";
  /// What was assessed, e.g. the file names.
  std::string source;
};

/// `push`, when given, adds the push-recovery section (fits, summary and the
/// delayed-PD stability chart of Zelei et al. 2021, Fig. 3 style).
std::string RenderHtmlReport(const v1::AssessBalanceResponse& response, const ReportInfo& info,
                             const PushAnalysis* push = nullptr);

}  // namespace balance::clients
