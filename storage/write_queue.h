// The bounded hand-off between Put (on the request path) and the cache's
// background writer: accepted values waiting to be written (also served to
// Get, so a process reads its own writes), deferred LRU re-stamps, purge
// requests, and Flush tickets. Every lock here is held for a few map or
// deque operations only, never across I/O.
#pragma once

#include <atomic>
#include <condition_variable>
#include <cstdint>
#include <deque>
#include <memory>
#include <mutex>
#include <string>
#include <string_view>
#include <unordered_map>
#include <utility>
#include <vector>

namespace balance::storage::internal {

/// An accepted value. used_ms moves forward when a Get serves it from the
/// queue, so an entry read before it reached the file keeps its LRU place.
struct PendingValue {
  PendingValue(std::string key, std::string bytes, int64_t now_ms)
      : key(std::move(key)), bytes(std::move(bytes)), created_ms(now_ms),
        used_ms(now_ms) {}
  const std::string key;
  const std::string bytes;
  const int64_t created_ms;
  std::atomic<int64_t> used_ms;
  uint64_t seq = 0;  // set under the queue lock; read by the writer only

  size_t charged_bytes() const { return key.size() + bytes.size(); }
  void MarkUsed(int64_t now_ms);
};

/// What the writer takes in one go: applied in one transaction, touches
/// first (they were recorded before the writes that follow them).
struct WriteBatch {
  std::vector<std::shared_ptr<PendingValue>> writes;
  std::vector<std::pair<std::string, int64_t>> touches;  // key, used_ms
  bool purge_requested = false;
  uint64_t cycle = 0;
  bool empty() const {
    return writes.empty() && touches.empty() && !purge_requested;
  }
};

class WriteQueue {
 public:
  /// max_bytes bounds the queued key + value bytes; one batch carries at
  /// most max_batch_bytes (but at least one value); at most max_touches
  /// distinct keys wait to be re-stamped (more are dropped: LRU is best
  /// effort).
  WriteQueue(size_t max_bytes, size_t max_batch_bytes, size_t max_touches);

  enum class PushResult { kQueued, kFull, kStopped };
  PushResult Push(const std::string& key, std::string_view value, int64_t now_ms);
  /// The newest accepted value for key that is not yet written, or null.
  std::shared_ptr<PendingValue> Pending(const std::string& key) const;
  void Touch(const std::string& key, int64_t used_ms);
  void RequestPurge();

  /// Writer side: blocks until there is work or a Flush waits; false once
  /// Stop was called and everything queued has been taken.
  bool Take(WriteBatch* batch);
  /// The writer finished batch; failed_writes of its values were not stored.
  void Done(const WriteBatch& batch, size_t failed_writes);

  /// Waits until everything queued before the call is Done; true when no
  /// write failed since the previous Flush.
  bool Flush();
  /// Take drains the queue, then returns false; Push refuses new values.
  void Stop();
  size_t queued_bytes() const;

 private:
  const size_t max_bytes_, max_batch_bytes_, max_touches_;
  mutable std::mutex mu_;
  std::condition_variable work_cv_, done_cv_;
  std::deque<std::shared_ptr<PendingValue>> queue_;
  // Newest value per key, queued or being written.
  std::unordered_map<std::string, std::shared_ptr<PendingValue>> pending_;
  std::unordered_map<std::string, int64_t> touches_;
  bool purge_requested_ = false;
  size_t queued_bytes_ = 0;  // queue_ plus the batch being written
  uint64_t last_seq_ = 0, done_seq_ = 0;
  uint64_t cycles_taken_ = 0, cycles_done_ = 0;
  int flush_waiters_ = 0;
  size_t failures_since_flush_ = 0;
  bool stopped_ = false, drained_ = false;
};

}  // namespace balance::storage::internal
