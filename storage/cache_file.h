// The cache file on disk: its identity (device + inode, to notice that
// another process replaced it) and moving a corrupt file out of the way.
#pragma once

#include <sys/types.h>

#include <cstdint>
#include <string>

namespace balance::storage::internal {

struct FileIdentity {
  dev_t device = 0;
  ino_t inode = 0;
  bool valid = false;
  bool operator==(const FileIdentity& other) const {
    return valid == other.valid && device == other.device &&
           inode == other.inode;
  }
};

/// The identity of the file at path now (invalid when it does not exist).
FileIdentity IdentityOf(const std::string& path);

/// Renames path (and its WAL) to <path>.corrupt-<UTC stamp of now_ms> and
/// removes its -shm, unless the file at path is no longer `opened` (another
/// process already recovered it; an invalid `opened` means "whatever is
/// there"). Returns the note for the cache status.
std::string MoveCorruptFileAside(const std::string& path,
                                 const FileIdentity& opened, int64_t now_ms,
                                 const std::string& reason);

}  // namespace balance::storage::internal
