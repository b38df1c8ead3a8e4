// A small deterministic parallel loop for independent per-item work (the
// trials of a recording): every index runs exactly once and writes only its
// own result slot, so results do not depend on the thread count. When
// bodies throw, the exception of the lowest index is rethrown: the error a
// serial loop would have stopped at.
#pragma once

#include <algorithm>
#include <atomic>
#include <exception>
#include <system_error>
#include <thread>
#include <vector>

namespace balance {

/// Calls body(i) for i in [0, count) on up to `threads` threads (the
/// calling thread is one of them; threads <= 1 is a plain loop).
template <class Body>
void ParallelFor(int count, int threads, const Body& body) {
  threads = std::min(threads, count);
  if (threads <= 1) {
    for (int i = 0; i < count; ++i) body(i);
    return;
  }
  std::vector<std::exception_ptr> errors(static_cast<size_t>(count));
  std::atomic<int> next{0};
  std::atomic<int> first_error{count};  // indices above it need not run
  auto work = [&] {
    for (int i = next++; i < count; i = next++) {
      if (i > first_error.load()) continue;
      try {
        body(i);
      } catch (...) {
        errors[static_cast<size_t>(i)] = std::current_exception();
        int seen = first_error.load();
        while (i < seen && !first_error.compare_exchange_weak(seen, i)) {
        }
      }
    }
  };
  std::vector<std::thread> helpers;
  helpers.reserve(static_cast<size_t>(threads - 1));
  for (int t = 1; t < threads; ++t) {
    try {
      helpers.emplace_back(work);
    } catch (const std::system_error&) {
      break;  // no thread to be had: the others (at least this one) do it all
    }
  }
  work();
  for (std::thread& h : helpers) h.join();
  for (const std::exception_ptr& e : errors) {
    if (e) std::rethrow_exception(e);
  }
}

}  // namespace balance
