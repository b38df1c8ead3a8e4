// Cohort progress on stderr: a redrawn bar (counts, rate, ETA) when stderr
// is a terminal, otherwise a plain line every 10 % (at most one per second).
// Only counts: never pseudonyms, file names or values.
#pragma once

#include <chrono>
#include <iosfwd>
#include <mutex>

namespace balance::clients {

class Progress {
 public:
  /// total subjects, of which `already` were done by an earlier run.
  Progress(std::ostream& out, bool terminal, size_t total, size_t already);
  /// One more subject finished (ok or failed).
  void Finished(bool ok);
  /// Final line.
  void Done();

 private:
  void Draw(bool force);
  std::ostream& out_;
  const bool terminal_;
  const size_t total_, already_;
  size_t ok_ = 0, failed_ = 0;
  size_t last_decile_ = 0;
  std::chrono::steady_clock::time_point start_, last_draw_;
  std::mutex mu_;
};

}  // namespace balance::clients
