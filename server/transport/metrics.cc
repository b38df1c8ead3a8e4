#include "server/transport/metrics.h"

#include <algorithm>
#include <cstdarg>
#include <cstdio>

#include "server/service/balance_service.h"

namespace balance::server {

void Metrics::Record(const std::string& transport, const std::string& method,
                     const std::string& code, double seconds, size_t bytes_in,
                     size_t bytes_out) {
  std::lock_guard<std::mutex> lock(mu_);
  ++requests_[{transport, method, code}];
  Histogram& h = latency_[{transport, method}];
  for (size_t i = 0; i < kBuckets.size(); ++i) {
    if (seconds <= kBuckets[i]) ++h.counts[i];  // cumulative buckets
  }
  ++h.count;
  h.sum += seconds;
  bytes_in_ += bytes_in;
  bytes_out_ += bytes_out;
}

namespace {
void Line(std::string* out, const char* fmt, ...) __attribute__((format(printf, 2, 3)));
void Line(std::string* out, const char* fmt, ...) {
  char buf[512];
  va_list args;
  va_start(args, fmt);
  const int n = std::vsnprintf(buf, sizeof buf, fmt, args);
  va_end(args);
  if (n > 0) out->append(buf, std::min<size_t>(n, sizeof buf - 1));
  out->push_back('\n');
}
}  // namespace

std::string Metrics::Render(const BalanceService& service) const {
  std::string out;
  {
    std::lock_guard<std::mutex> lock(mu_);
    out += "# HELP balance_requests_total Requests by transport, method and status code.\n";
    out += "# TYPE balance_requests_total counter\n";
    for (const auto& [key, n] : requests_) {
      const auto& [transport, method, code] = key;
      Line(&out, "balance_requests_total{transport=\"%s\",method=\"%s\",code=\"%s\"} %llu",
           transport.c_str(), method.c_str(), code.c_str(),
           static_cast<unsigned long long>(n));
    }
    out += "# HELP balance_request_duration_seconds Request latency.\n";
    out += "# TYPE balance_request_duration_seconds histogram\n";
    for (const auto& [key, h] : latency_) {
      const auto& [transport, method] = key;
      for (size_t i = 0; i < kBuckets.size(); ++i) {
        Line(&out, "balance_request_duration_seconds_bucket{transport=\"%s\",method=\"%s\",le=\"%g\"} %llu",
             transport.c_str(), method.c_str(), kBuckets[i],
             static_cast<unsigned long long>(h.counts[i]));
      }
      Line(&out, "balance_request_duration_seconds_bucket{transport=\"%s\",method=\"%s\",le=\"+Inf\"} %llu",
           transport.c_str(), method.c_str(), static_cast<unsigned long long>(h.count));
      Line(&out, "balance_request_duration_seconds_sum{transport=\"%s\",method=\"%s\"} %.9g",
           transport.c_str(), method.c_str(), h.sum);
      Line(&out, "balance_request_duration_seconds_count{transport=\"%s\",method=\"%s\"} %llu",
           transport.c_str(), method.c_str(), static_cast<unsigned long long>(h.count));
    }
    out += "# HELP balance_request_bytes_total Request body bytes received.\n";
    out += "# TYPE balance_request_bytes_total counter\n";
    Line(&out, "balance_request_bytes_total %llu", static_cast<unsigned long long>(bytes_in_));
    out += "# HELP balance_response_bytes_total Response body bytes sent.\n";
    out += "# TYPE balance_response_bytes_total counter\n";
    Line(&out, "balance_response_bytes_total %llu", static_cast<unsigned long long>(bytes_out_));
  }
  out += "# HELP balance_requests_in_flight Requests being handled now.\n";
  out += "# TYPE balance_requests_in_flight gauge\n";
  Line(&out, "balance_requests_in_flight %lld", static_cast<long long>(in_flight_.load()));
  out += "# HELP balance_computations_running Computations holding a concurrency slot.\n";
  out += "# TYPE balance_computations_running gauge\n";
  Line(&out, "balance_computations_running %u", service.running());
  const ServiceCacheCounters& c = service.cache_counters();
  out += "# HELP balance_cache_hits_total Results served from the cache.\n";
  out += "# TYPE balance_cache_hits_total counter\n";
  Line(&out, "balance_cache_hits_total %llu", static_cast<unsigned long long>(c.hits.load()));
  out += "# HELP balance_cache_misses_total Cacheable requests computed.\n";
  out += "# TYPE balance_cache_misses_total counter\n";
  Line(&out, "balance_cache_misses_total %llu", static_cast<unsigned long long>(c.misses.load()));
  out += "# HELP balance_cache_bypass_total Requests that asked to bypass the cache.\n";
  out += "# TYPE balance_cache_bypass_total counter\n";
  Line(&out, "balance_cache_bypass_total %llu", static_cast<unsigned long long>(c.bypassed.load()));
  out += "# HELP balance_cache_write_failures_total Results that could not be stored.\n";
  out += "# TYPE balance_cache_write_failures_total counter\n";
  Line(&out, "balance_cache_write_failures_total %llu", static_cast<unsigned long long>(c.write_failures.load()));
  const balance::storage::CacheStats s = service.CacheStats();
  out += "# HELP balance_cache_storage_errors_total SQLite failures seen by the cache.\n";
  out += "# TYPE balance_cache_storage_errors_total counter\n";
  Line(&out, "balance_cache_storage_errors_total %llu", static_cast<unsigned long long>(s.errors));
  out += "# HELP balance_cache_dropped_total Results not queued for storage (write queue full).\n";
  out += "# TYPE balance_cache_dropped_total counter\n";
  Line(&out, "balance_cache_dropped_total %llu", static_cast<unsigned long long>(s.dropped));
  out += "# HELP balance_cache_queued_bytes Result bytes waiting for the background writer.\n";
  out += "# TYPE balance_cache_queued_bytes gauge\n";
  Line(&out, "balance_cache_queued_bytes %llu", static_cast<unsigned long long>(s.queued_bytes));
  out += "# HELP balance_cache_evictions_total Entries evicted (size cap or TTL).\n";
  out += "# TYPE balance_cache_evictions_total counter\n";
  Line(&out, "balance_cache_evictions_total %llu", static_cast<unsigned long long>(s.evictions));
  out += "# HELP balance_cache_degraded 1 while the cache is not fully working.\n";
  out += "# TYPE balance_cache_degraded gauge\n";
  Line(&out, "balance_cache_degraded %d", service.cache_enabled() && s.degraded ? 1 : 0);
  return out;
}

}  // namespace balance::server
