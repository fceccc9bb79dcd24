#include "montecarlo/text_file.h"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <string>
#include <utility>

namespace bisac {

bool ReadConfigFile(const std::string& path, std::string* text, std::string* why, std::size_t max_bytes) {
  const int fd = ::open(path.c_str(), O_RDONLY | O_CLOEXEC);
  if (fd < 0) {
    if (why != nullptr) *why = path + ": cannot open: " + std::strerror(errno);
    return false;
  }
  struct stat st {};
  if (::fstat(fd, &st) == 0 && S_ISDIR(st.st_mode)) {
    ::close(fd);
    if (why != nullptr) *why = path + ": is a directory, not a file";
    return false;
  }
  std::string out;
  char buf[1 << 16];
  while (true) {
    const ssize_t n = ::read(fd, buf, sizeof buf);
    if (n < 0) {
      if (errno == EINTR) continue;
      const int err = errno;
      ::close(fd);
      if (why != nullptr) *why = path + ": cannot read: " + std::strerror(err);
      return false;
    }
    if (n == 0) break;
    out.append(buf, static_cast<std::size_t>(n));
    if (out.size() > max_bytes) {
      ::close(fd);
      if (why != nullptr) {
        *why = path + ": longer than " + std::to_string(max_bytes) +
               " bytes (a campaign or scenario file is a few kB)";
      }
      return false;
    }
  }
  ::close(fd);
  *text = std::move(out);
  return true;
}

}  // namespace bisac
