#include "mpcde/sim/files.hpp"

#include <fcntl.h>
#include <unistd.h>

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <stdexcept>
#include <string>

namespace mpcde::sim {

void write_file_atomically(const std::string& path, const std::string& text) {
  // A name of this process's own: batches sharing a folder (shards) never write one another's.
  const std::string part = path + ".part." + std::to_string(::getpid());
  const int fd = ::open(part.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
  if (fd < 0) throw std::runtime_error("cannot write " + part + ": " + std::strerror(errno));
  std::size_t written = 0;
  while (written < text.size()) {
    const ssize_t n = ::write(fd, text.data() + written, text.size() - written);
    if (n < 0 && errno == EINTR) continue;
    if (n < 0) {
      const std::string why = std::strerror(errno);
      ::close(fd);
      throw std::runtime_error("cannot write " + part + ": " + why);
    }
    written += std::size_t(n);
  }
  // On disk before the rename makes it the file: a crash of the machine leaves the old one.
  const bool synced = ::fsync(fd) == 0;
  ::close(fd);
  if (!synced || std::rename(part.c_str(), path.c_str()) != 0) {
    throw std::runtime_error("cannot write " + path + ": " + std::strerror(errno));
  }
}

}  // namespace mpcde::sim
