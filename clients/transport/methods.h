// The RPC methods of balance.v1.BalanceService the clients call, with their
// REST routes (the mapping documented in balance.proto).
#pragma once

#include <string>

namespace balance::clients {

struct MethodRoute {
  /// gRPC method name, e.g. "IdentifySystem".
  const char* name;
  /// REST path, e.g. "/v1:identifySystem".
  const char* rest_path;
  /// REST GET (no body) instead of POST.
  bool rest_get = false;
};

/// The route of `name`; nullptr when unknown.
const MethodRoute* FindMethod(const std::string& name);

}  // namespace balance::clients
