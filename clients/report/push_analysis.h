// The push-recovery part of the report (Zelei, Milton, Stepan & Insperger
// 2021): FitDelayedPd over the trials, then AnalyzeDelayStability at the
// subject's a and mean delay with the fitted (p_i, d_i) as points, their mean
// as the measured point and a gamma_1 grid over the chart, and the section
// that shows the fits, the summary and the server's stability chart.
#pragma once

#include <string>
#include <vector>

#include "balance/v1/balance.pb.h"
#include "clients/transport/balance_client.h"

namespace balance::clients {

struct PushAnalysis {
  std::vector<std::string> sources;  ///< file name of each trial
  std::vector<v1::PushDirection> directions;  ///< push direction of each trial
  v1::FitDelayedPdResponse fit;
  v1::AnalyzeDelayStabilityRequest stability_request;
  v1::AnalyzeDelayStabilityResponse stability;  ///< with the SVG chart
};

/// p and d values of the gamma_1 grid behind the chart (per axis).
constexpr int kChartGridP = 72, kChartGridD = 54;

/// Runs the calls; on failure returns the status and sets *failed_method.
CallStatus AnalyzePush(BalanceClient& client, const v1::FitDelayedPdRequest& request, PushAnalysis* out,
                       std::string* failed_method);

/// The HTML section: per-trial fits, the subject summary, the chart.
std::string RenderPushSection(const PushAnalysis& push);

}  // namespace balance::clients
