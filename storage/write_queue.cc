#include "storage/write_queue.h"

#include <algorithm>

namespace balance::storage::internal {

void PendingValue::MarkUsed(int64_t now_ms) {
  int64_t seen = used_ms.load(std::memory_order_relaxed);
  while (seen < now_ms &&
         !used_ms.compare_exchange_weak(seen, now_ms, std::memory_order_relaxed)) {
  }
}

WriteQueue::WriteQueue(size_t max_bytes, size_t max_batch_bytes,
                       size_t max_touches)
    : max_bytes_(max_bytes), max_batch_bytes_(max_batch_bytes),
      max_touches_(max_touches) {}

WriteQueue::PushResult WriteQueue::Push(const std::string& key,
                                        std::string_view value,
                                        int64_t now_ms) {
  const size_t bytes = key.size() + value.size();
  {
    // Checked before copying the value, so a full queue costs no copy.
    std::lock_guard<std::mutex> lock(mu_);
    if (stopped_) return PushResult::kStopped;
    if (queued_bytes_ + bytes > max_bytes_) return PushResult::kFull;
  }
  // The copy happens outside the lock (a 1.4 MB value takes ~0.1 ms).
  auto item = std::make_shared<PendingValue>(key, std::string(value), now_ms);
  std::lock_guard<std::mutex> lock(mu_);
  if (stopped_) return PushResult::kStopped;
  if (queued_bytes_ + bytes > max_bytes_) return PushResult::kFull;
  item->seq = ++last_seq_;
  queued_bytes_ += bytes;
  pending_[key] = item;
  queue_.push_back(std::move(item));
  work_cv_.notify_one();
  return PushResult::kQueued;
}

std::shared_ptr<PendingValue> WriteQueue::Pending(const std::string& key) const {
  std::lock_guard<std::mutex> lock(mu_);
  const auto it = pending_.find(key);
  return it == pending_.end() ? nullptr : it->second;
}

void WriteQueue::Touch(const std::string& key, int64_t used_ms) {
  std::lock_guard<std::mutex> lock(mu_);
  if (stopped_) return;
  const auto it = touches_.find(key);
  if (it != touches_.end()) {
    it->second = std::max(it->second, used_ms);
  } else if (touches_.size() < max_touches_) {
    touches_.emplace(key, used_ms);
  }
  work_cv_.notify_one();
}

void WriteQueue::RequestPurge() {
  std::lock_guard<std::mutex> lock(mu_);
  purge_requested_ = true;
  work_cv_.notify_one();
}

bool WriteQueue::Take(WriteBatch* batch) {
  std::unique_lock<std::mutex> lock(mu_);
  work_cv_.wait(lock, [&] {
    return stopped_ || !queue_.empty() || !touches_.empty() ||
           purge_requested_ || flush_waiters_ > 0;
  });
  batch->writes.clear();
  batch->touches.assign(touches_.begin(), touches_.end());
  touches_.clear();
  batch->purge_requested = purge_requested_;
  purge_requested_ = false;
  size_t bytes = 0;
  while (!queue_.empty() &&
         (batch->writes.empty() ||
          bytes + queue_.front()->charged_bytes() <= max_batch_bytes_)) {
    bytes += queue_.front()->charged_bytes();
    batch->writes.push_back(std::move(queue_.front()));
    queue_.pop_front();
  }
  if (stopped_ && batch->empty() && queue_.empty()) {
    drained_ = true;
    done_cv_.notify_all();
    return false;
  }
  batch->cycle = ++cycles_taken_;
  return true;
}

void WriteQueue::Done(const WriteBatch& batch, size_t failed_writes) {
  std::lock_guard<std::mutex> lock(mu_);
  for (const auto& item : batch.writes) {
    queued_bytes_ -= item->charged_bytes();
    const auto it = pending_.find(item->key);
    if (it != pending_.end() && it->second == item) pending_.erase(it);
    done_seq_ = std::max(done_seq_, item->seq);
  }
  failures_since_flush_ += failed_writes;
  cycles_done_ = batch.cycle;
  done_cv_.notify_all();
}

bool WriteQueue::Flush() {
  std::unique_lock<std::mutex> lock(mu_);
  // Touches and purges recorded before now are in the next cycle taken;
  // values may span several cycles, so wait for their sequence number too.
  const uint64_t target_seq = last_seq_;
  const uint64_t target_cycle = cycles_taken_ + 1;
  ++flush_waiters_;
  work_cv_.notify_one();
  done_cv_.wait(lock, [&] {
    return drained_ || (done_seq_ >= target_seq && cycles_done_ >= target_cycle);
  });
  --flush_waiters_;
  const bool ok = failures_since_flush_ == 0;
  failures_since_flush_ = 0;
  return ok;
}

void WriteQueue::Stop() {
  std::lock_guard<std::mutex> lock(mu_);
  stopped_ = true;
  work_cv_.notify_all();
}

size_t WriteQueue::queued_bytes() const {
  std::lock_guard<std::mutex> lock(mu_);
  return queued_bytes_;
}

}  // namespace balance::storage::internal
