// Shared by the delay and recovery adapters.
#pragma once

#include <string>

#include "balance/v1/delay.pb.h"

namespace balance::server {

/// The stability chart of core/plot (Zelei et al. 2021, Fig. 3 style): the
/// stable region and its boundary, the separation line's branches, gamma_1
/// shading when a grid was requested, (p*, d*), (p^, d^), the measured point
/// and the request's points numbered in order.
std::string RenderStabilityChartSvg(
    const balance::v1::AnalyzeDelayStabilityRequest& request,
    const balance::v1::AnalyzeDelayStabilityResponse& response);

}  // namespace balance::server
