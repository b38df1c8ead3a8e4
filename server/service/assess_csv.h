// AssessBalance requests from a CSV/TSV upload (REST Content-Type text/csv
// or text/tab-separated-values): one trial per body, the column mapping
// in query parameters. docs/api.md lists the parameters.
#pragma once

#include <map>
#include <string>
#include <string_view>

#include <google/protobuf/message.h>

#include "balance/v1/assess.pb.h"
#include "server/service/status.h"

namespace balance::server {

/// Query parameters as the REST transport parsed them.
using QueryParams = std::multimap<std::string, std::string>;

/// Fills the AssessBalanceRequest `message` from `body`; INVALID_ARGUMENT
/// naming the parameter, the column and the line otherwise.
Status DecodeAssessCsv(std::string_view body, const QueryParams& params,
                       google::protobuf::Message* message);

}  // namespace balance::server
