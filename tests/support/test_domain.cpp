#include "test_domain.hpp"

#include <fcntl.h>
#include <unistd.h>

#include <cerrno>
#include <string>

#include <sys/file.h>

namespace swarmsight::testing {

std::string domain_lock_path(int d, const std::string& lock_dir) {
  return lock_dir + "/swarmsight-domain-" + std::to_string(d) + ".lock";
}

std::optional<int> lock_free_domain(int first, int count, int start, const std::string& lock_dir) {
  if (count <= 0) return std::nullopt;
  for (int k = 0; k < count; ++k) {
    const int d = first + ((start % count) + count + k) % count;
    const std::string path = domain_lock_path(d, lock_dir);
    // Read-write to note the owner's pid; read-only if another user made the
    // file (0666 is cut by the umask): flock needs no write access.
    int fd = open(path.c_str(), O_RDWR | O_CREAT, 0666);
    const bool writable = fd >= 0;
    if (fd < 0) fd = open(path.c_str(), O_RDONLY);
    if (fd < 0) continue;  // cannot even read it: leave that domain alone
    if (flock(fd, LOCK_EX | LOCK_NB) != 0) {
      close(fd);  // taken (EWOULDBLOCK) by a live process
      continue;
    }
    if (writable) {
      const std::string pid = std::to_string(getpid()) + "\n";
      if (ftruncate(fd, 0) == 0) (void)!write(fd, pid.data(), pid.size());
    }
    // Deliberately not closed: held until this process and every child that
    // inherited the descriptor have exited.
    return d;
  }
  return std::nullopt;
}

}  // namespace swarmsight::testing
