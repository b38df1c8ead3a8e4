// What the REST clients share: connecting an httplib client as the
// ConnectionOptions say (timeouts, keep-alive, bearer token, CA bundle) and
// reading a non-200 answer in the service's error model (the AIP-193 body
// {"error": {code, message, status, details}}). Includes <httplib.h>, whose
// <resolv.h> defines `_res`: keep this header out of unity builds with Eigen.
#pragma once

#include <httplib.h>

#include "clients/transport/balance_client.h"

namespace balance::clients {

/// Timeouts from options.timeout_s, TCP_NODELAY, keep-alive, the bearer
/// token and, when given (and httplib has TLS), the CA bundle.
void ConfigureRestClient(const ConnectionOptions& options, httplib::Client* client);

/// The status of an answer that is not a 200, or of no answer at all
/// (unreachable): the error body's status name, message and field
/// violations; HTTP 502/503/504 are UNAVAILABLE (retried), as in gRPC's
/// HTTP-to-status mapping.
CallStatus StatusOfFailedRestCall(const httplib::Result& result);

}  // namespace balance::clients
