// Versions reported in every response and folded into every cache key.
#pragma once

namespace balance::server {

/// The server build, e.g. in Capabilities.server_version.
inline constexpr const char* kServerVersion = "balance-id 0.2.0";

/// Version of the numerical algorithms behind the methods. Bump it whenever
/// a core change can alter a result: it is hashed into every cache key, so
/// stale entries are never served after an upgrade.
inline constexpr const char* kAlgorithmVersion = "2026.12.4";

}  // namespace balance::server
