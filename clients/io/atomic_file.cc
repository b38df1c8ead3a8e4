#include "clients/io/atomic_file.h"

#include <fcntl.h>
#include <unistd.h>

#include <cstdio>

#include "clients/io/input_error.h"

namespace balance::clients {

void WriteFileAtomically(const std::string& path, std::string_view contents, bool durable) {
  const std::string temp = path + ".tmp." + std::to_string(::getpid());
  const int fd = ::open(temp.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
  if (fd < 0) throw InputError(path + ": cannot create the file");
  size_t written = 0;
  while (written < contents.size()) {
    const ssize_t n = ::write(fd, contents.data() + written, contents.size() - written);
    if (n <= 0) {
      ::close(fd);
      ::unlink(temp.c_str());
      throw InputError(path + ": cannot write the file");
    }
    written += static_cast<size_t>(n);
  }
  // fdatasync: after a crash the renamed file has its contents, not zeros.
  const bool synced = !durable || ::fdatasync(fd) == 0;
  if (::close(fd) != 0 || !synced || std::rename(temp.c_str(), path.c_str()) != 0) {
    ::unlink(temp.c_str());
    throw InputError(path + ": cannot write the file");
  }
}

}  // namespace balance::clients
