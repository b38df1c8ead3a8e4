// The one service layer both transports call: request message in, response
// message or Status out. It owns validation (via each method's normalize),
// the result cache (key = XXH3-128 of algorithm version + method + the
// deterministic serialization of the normalized request, options cleared),
// bounded concurrency, and the mapping of core exceptions to codes:
//   balance::InvalidInput     -> INVALID_ARGUMENT (message forwarded)
//   balance::NumericalFailure -> FAILED_PRECONDITION (message forwarded)
//   std::bad_alloc            -> RESOURCE_EXHAUSTED
//   anything else             -> INTERNAL (no detail leaked)
#pragma once

#include <atomic>
#include <memory>
#include <string>
#include <string_view>
#include <vector>

#include "balance/v1/balance.pb.h"
#include "server/service/call_context.h"
#include "server/service/limiter.h"
#include "server/service/limits.h"
#include "server/service/method.h"
#include "server/service/status.h"
#include "storage/result_cache.h"

namespace balance::server {

/// What happened in one call, for headers (X-Cache), logs and metrics.
struct CallOutcome {
  balance::v1::CacheStatus cache = balance::v1::CACHE_STATUS_UNSPECIFIED;
};

/// Counters of cache use by the service (the storage keeps its own too).
struct ServiceCacheCounters {
  std::atomic<uint64_t> hits{0}, misses{0}, bypassed{0}, write_failures{0};
};

/// The `ResponseMetadata metadata = 15` of an analysis response (null for
/// messages without one).
balance::v1::ResponseMetadata* MutableResponseMetadata(google::protobuf::Message* response);

/// Cache values are `method + "\n" + serialized response`, so an entry is
/// only ever read back as the response type of the method that stored it
/// (LookupResult takes the method from the client).
std::string EncodeCachedResponse(const std::string& method,
                                 const google::protobuf::Message& response);
/// False when `stored` is not `method`'s entry or does not parse.
bool DecodeCachedResponse(const std::string& method, std::string_view stored,
                          google::protobuf::Message* response);

class BalanceService {
 public:
  /// `cache` may be a disabled cache; `cache_enabled` false means --no-cache.
  BalanceService(ServiceLimits limits,
                 std::shared_ptr<balance::storage::ResultCache> cache,
                 bool cache_enabled);

  const std::vector<MethodSpec>& methods() const { return methods_; }
  const MethodSpec* FindMethod(std::string_view name) const;
  const MethodSpec* FindRestRoute(std::string_view verb,
                                  std::string_view path) const;
  /// The method whose request message type is `request_type` (or null).
  const MethodSpec* FindMethodByRequestType(
      const google::protobuf::Descriptor* request_type) const;

  /// Runs one unary method. `request` is normalized in place.
  Status Call(const MethodSpec& method, google::protobuf::Message* request,
              google::protobuf::Message* response, const CallContext& ctx,
              CallOutcome* outcome);

  /// One item of ScoreCohort: dispatches on the oneof, errors inline.
  void ScoreCohortItem(balance::v1::CohortRequest* request,
                       balance::v1::CohortResult* result,
                       const CallContext& ctx);

  balance::v1::Capabilities Capabilities() const;
  const ServiceLimits& limits() const { return limits_; }
  balance::storage::CacheStats CacheStats() const { return cache_->Stats(); }
  balance::storage::ResultCache& cache() { return *cache_; }
  const ServiceCacheCounters& cache_counters() const { return counters_; }
  ServiceCacheCounters& mutable_cache_counters() { return counters_; }
  bool cache_enabled() const { return cache_enabled_; }
  uint32_t running() const { return limiter_.running(); }

  /// The cache key of a normalized request (exposed for tests).
  std::string CacheKey(const MethodSpec& method,
                       const google::protobuf::Message& normalized) const;

 private:
  Status Compute(const MethodSpec& method,
                 const google::protobuf::Message& request,
                 google::protobuf::Message* response, const CallContext& ctx);

  ServiceLimits limits_;
  std::shared_ptr<balance::storage::ResultCache> cache_;
  bool cache_enabled_;
  std::vector<MethodSpec> methods_;
  mutable ConcurrencyLimiter limiter_;
  ServiceCacheCounters counters_;
};

}  // namespace balance::server
