// The method table: every RPC of balance.v1.BalanceService, in proto order.
#pragma once

#include <vector>

#include "server/service/method.h"

namespace balance::server {

class BalanceService;

/// One entry per rpc of balance.v1.BalanceService. `service` serves the
/// entries that read the service itself (capabilities, cache, cohorts).
std::vector<MethodSpec> MethodTable(BalanceService& service);

}  // namespace balance::server
