#include "montecarlo/atomic_file.h"

#include <fcntl.h>
#include <unistd.h>

#include <cerrno>
#include <cstdio>
#include <cstring>

namespace bisac {

namespace {

// Writes and flushes `content` to `tmp`; on failure removes it.
bool WriteTemporary(const std::string& tmp, std::string_view content, std::string* why) {
  auto fail = [&](const char* what, int err) {
    if (why != nullptr) {
      *why = std::string(what) + " " + tmp + ": " + std::strerror(err);
    }
    ::unlink(tmp.c_str());
    return false;
  };
  const int fd = ::open(tmp.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
  if (fd < 0) return fail("cannot create", errno);
  const char* p = content.data();
  std::size_t left = content.size();
  while (left > 0) {
    const ssize_t n = ::write(fd, p, left);
    if (n < 0) {
      if (errno == EINTR) continue;
      const int err = errno;
      ::close(fd);
      return fail("cannot write", err);
    }
    p += n;
    left -= static_cast<std::size_t>(n);
  }
  if (::fsync(fd) != 0) {
    const int err = errno;
    ::close(fd);
    return fail("cannot sync", err);
  }
  if (::close(fd) != 0) return fail("cannot close", errno);
  return true;
}

std::string TemporaryName(const std::string& path) {
  return path + ".tmp." + std::to_string(::getpid());
}

}  // namespace

bool WriteFileAtomically(const std::string& path, std::string_view content,
                         std::string* why) {
  const std::string tmp = TemporaryName(path);
  if (!WriteTemporary(tmp, content, why)) return false;
  if (std::rename(tmp.c_str(), path.c_str()) != 0) {
    const int err = errno;
    if (why != nullptr) {
      *why = "cannot rename " + tmp + " to " + path + ": " + std::strerror(err);
    }
    ::unlink(tmp.c_str());
    return false;
  }
  return true;
}

bool WriteFilesAtomically(const std::vector<std::pair<std::string, std::string>>& files,
                          std::string* why) {
  std::vector<std::string> written;
  auto remove_all = [&written] {
    for (const std::string& t : written) ::unlink(t.c_str());
  };
  for (const auto& [path, content] : files) {
    const std::string tmp = TemporaryName(path);
    if (!WriteTemporary(tmp, content, why)) {
      remove_all();
      return false;
    }
    written.push_back(tmp);
  }
  for (std::size_t i = 0; i < files.size(); ++i) {
    if (std::rename(written[i].c_str(), files[i].first.c_str()) != 0) {
      const int err = errno;
      if (why != nullptr) {
        *why = "cannot rename " + written[i] + " to " + files[i].first + ": " + std::strerror(err);
      }
      for (std::size_t k = i; k < written.size(); ++k) ::unlink(written[k].c_str());
      return false;
    }
  }
  return true;
}

}  // namespace bisac
