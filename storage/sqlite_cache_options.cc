#include <string>

#include "storage/result_cache.h"

namespace balance::storage {
namespace {

bool Fail(std::string* error, const char* message) {
  if (error != nullptr) *error = std::string("SqliteCacheOptions: ") + message;
  return false;
}

}  // namespace

bool SqliteCacheOptions::IsValid(std::string* error) const {
  if (path.empty()) return Fail(error, "path must not be empty");
  if (path.find('\0') != std::string::npos) {
    return Fail(error, "path must not contain NUL bytes");
  }
  if (max_bytes < 4096) return Fail(error, "max_bytes must be >= 4096");
  if (ttl_seconds < 0) return Fail(error, "ttl_seconds must be >= 0");
  if (ttl_seconds > int64_t{100} * 365 * 24 * 3600) {
    return Fail(error, "ttl_seconds must be <= 100 years");
  }
  if (busy_timeout_ms < 0 || busy_timeout_ms > 60000) {
    return Fail(error, "busy_timeout_ms must be in [0, 60000]");
  }
  if (reopen_interval_ms < 0) {
    return Fail(error, "reopen_interval_ms must be >= 0");
  }
  if (touch_interval_ms < 0) {
    return Fail(error, "touch_interval_ms must be >= 0");
  }
  if (max_page_count < 0) return Fail(error, "max_page_count must be >= 0");
  if (max_readers < 1 || max_readers > 64) {
    return Fail(error, "max_readers must be in [1, 64]");
  }
  if (max_queue_bytes < 0) return Fail(error, "max_queue_bytes must be >= 0");
  return true;
}

}  // namespace balance::storage
