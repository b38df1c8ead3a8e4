#include "clients/cohort/progress.h"

#include <cstdio>
#include <ostream>

namespace balance::clients {

Progress::Progress(std::ostream& out, bool terminal, size_t total, size_t already)
    : out_(out), terminal_(terminal), total_(total), already_(already),
      start_(std::chrono::steady_clock::now()), last_draw_(start_ - std::chrono::seconds(10)) {}

void Progress::Finished(bool ok) {
  std::lock_guard<std::mutex> lock(mu_);
  (ok ? ok_ : failed_)++;
  Draw(false);
}

void Progress::Done() {
  std::lock_guard<std::mutex> lock(mu_);
  Draw(true);
  if (terminal_) out_ << "\n";
  out_.flush();
}

void Progress::Draw(bool force) {
  const auto now = std::chrono::steady_clock::now();
  const size_t done = already_ + ok_ + failed_;
  const size_t decile = total_ == 0 ? 10 : done * 10 / total_;
  const double since_draw = std::chrono::duration<double>(now - last_draw_).count();
  if (!force) {
    if (terminal_ && since_draw < 0.1) return;
    if (!terminal_ && (decile == last_decile_ || since_draw < 1.0)) return;
  }
  last_draw_ = now;
  last_decile_ = decile;
  const double elapsed = std::chrono::duration<double>(now - start_).count();
  const size_t this_run = ok_ + failed_;
  const double rate = elapsed > 0 ? static_cast<double>(this_run) / elapsed : 0.0;
  const double eta = rate > 0 ? static_cast<double>(total_ - done) / rate : 0.0;
  char line[200];
  if (terminal_) {
    constexpr int kWidth = 30;
    const int filled = total_ == 0 ? kWidth : static_cast<int>(kWidth * done / total_);
    std::string bar(filled, '#');
    bar.resize(kWidth, '.');
    std::snprintf(line, sizeof(line), "\r[%s] %zu/%zu  ok %zu  failed %zu  %.1f/s  ETA %.0f s ", bar.c_str(),
                  done, total_, already_ + ok_, failed_, rate, eta);
  } else {
    std::snprintf(line, sizeof(line), "cohort: %zu/%zu done (%zu this run, %zu failed), %.1f/s, ETA %.0f s\n",
                  done, total_, this_run, failed_, rate, eta);
  }
  out_ << line;
  out_.flush();
}

}  // namespace balance::clients
