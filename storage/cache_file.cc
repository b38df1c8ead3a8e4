#include "storage/cache_file.h"

#include <sys/stat.h>

#include <ctime>
#include <filesystem>
#include <system_error>

namespace balance::storage::internal {
namespace {

// "20261213T063000Z" for a time in ms since the epoch.
std::string UtcStamp(int64_t ms) {
  const std::time_t seconds = static_cast<std::time_t>(ms / 1000);
  std::tm parts{};
  gmtime_r(&seconds, &parts);
  char buffer[32];
  std::strftime(buffer, sizeof(buffer), "%Y%m%dT%H%M%SZ", &parts);
  return buffer;
}

}  // namespace

FileIdentity IdentityOf(const std::string& path) {
  struct stat info {};
  if (::stat(path.c_str(), &info) != 0) return {};
  return {info.st_dev, info.st_ino, true};
}

std::string MoveCorruptFileAside(const std::string& path,
                                 const FileIdentity& opened, int64_t now_ms,
                                 const std::string& reason) {
  std::string note = "corrupt cache file (" + reason + ")";
  const FileIdentity current = IdentityOf(path);
  if (!current.valid || (opened.valid && !(opened == current))) return note;
  std::string aside = path + ".corrupt-" + UtcStamp(now_ms);
  for (int n = 1; std::filesystem::exists(aside); ++n) {
    aside = path + ".corrupt-" + UtcStamp(now_ms) + "-" + std::to_string(n);
  }
  std::error_code ec;
  std::filesystem::rename(path, aside, ec);
  if (ec) return note + "; could not move it aside: " + ec.message();
  std::filesystem::rename(path + "-wal", aside + "-wal", ec);
  std::filesystem::remove(path + "-shm", ec);
  return note + " moved to " + aside + " and recreated";
}

}  // namespace balance::storage::internal
