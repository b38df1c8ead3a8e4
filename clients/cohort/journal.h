// The resume journal of a cohort run: one JSON line per finished subject,
// appended (O_APPEND, one write per line) only after the subject's result
// file is in place, so a subject in the journal is never redone and a
// killed run loses at most the subjects in flight. A torn last line is
// ignored.
#pragma once

#include <map>
#include <mutex>
#include <string>

namespace balance::clients {

struct JournalEntry {
  bool ok = false;
  /// Canonical code of a failed subject ("" when ok).
  std::string code;
};

class Journal {
 public:
  /// Opens (creating) the journal at path; throws InputError.
  explicit Journal(const std::string& path);
  ~Journal();
  Journal(const Journal&) = delete;
  Journal& operator=(const Journal&) = delete;

  /// Entries already recorded, by pseudonym (the last one wins).
  const std::map<std::string, JournalEntry>& entries() const { return entries_; }
  /// Appends one line; thread-safe. `cache` is the server's cache outcome.
  void Record(const std::string& pseudonym, const JournalEntry& entry, const std::string& cache);

 private:
  int fd_ = -1;
  std::string path_;
  std::map<std::string, JournalEntry> entries_;
  std::mutex mu_;
};

}  // namespace balance::clients
