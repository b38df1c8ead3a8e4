#include "clients/cohort/journal.h"

#include <fcntl.h>
#include <unistd.h>

#include <nlohmann/json.hpp>

#include "clients/io/input_error.h"
#include "clients/io/recording_reader.h"

namespace balance::clients {

Journal::Journal(const std::string& path) : path_(path) {
  if (::access(path.c_str(), F_OK) == 0) {
    const std::string text = ReadWholeFile(path);
    size_t start = 0;
    while (start < text.size()) {
      const size_t nl = text.find('\n', start);
      if (nl == std::string::npos) break;  // torn last line of a killed run
      const auto record = nlohmann::json::parse(text.substr(start, nl - start), nullptr, false);
      start = nl + 1;
      if (!record.is_object() || !record.contains("pseudonym") || !record["pseudonym"].is_string()) continue;
      JournalEntry entry;
      entry.ok = record.value("status", std::string()) == "ok";
      entry.code = record.value("code", std::string());
      entries_[record["pseudonym"].get<std::string>()] = entry;
    }
    // Terminate a torn line so the next record starts on its own line.
    if (!text.empty() && text.back() != '\n') {
      fd_ = ::open(path.c_str(), O_WRONLY | O_APPEND | O_CLOEXEC);
      if (fd_ >= 0 && ::write(fd_, "\n", 1) != 1) {
        ::close(fd_);
        fd_ = -1;
      }
    }
  }
  if (fd_ < 0) fd_ = ::open(path.c_str(), O_WRONLY | O_APPEND | O_CREAT | O_CLOEXEC, 0644);
  if (fd_ < 0) throw InputError(path + ": cannot open the journal for appending");
}

Journal::~Journal() {
  if (fd_ >= 0) ::close(fd_);
}

void Journal::Record(const std::string& pseudonym, const JournalEntry& entry, const std::string& cache) {
  nlohmann::ordered_json record = {{"pseudonym", pseudonym}, {"status", entry.ok ? "ok" : "error"}};
  if (!entry.ok) record["code"] = entry.code;
  if (!cache.empty()) record["cache"] = cache;
  const std::string line = record.dump() + "\n";
  std::lock_guard<std::mutex> lock(mu_);
  // One write per line: appends of a few hundred bytes are not interleaved.
  if (::write(fd_, line.data(), line.size()) != static_cast<ssize_t>(line.size())) {
    throw InputError(path_ + ": cannot append to the journal");
  }
  entries_[pseudonym] = entry;
}

}  // namespace balance::clients
