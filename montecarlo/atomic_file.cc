#include "montecarlo/atomic_file.h"

#include <fcntl.h>
#include <unistd.h>

#include <cerrno>
#include <csignal>
#include <cstdlib>
#include <cstdio>
#include <cstring>
#include <filesystem>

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

bool SyncParentDirectory(const std::string& path, std::string* why) {
  const std::size_t slash = path.find_last_of('/');
  const std::string dir = slash == std::string::npos ? "." : slash == 0 ? "/" : path.substr(0, slash);
  const int fd = ::open(dir.c_str(), O_RDONLY | O_DIRECTORY | O_CLOEXEC);
  if (fd < 0 || ::fsync(fd) != 0) {
    const int err = errno;
    if (fd >= 0) ::close(fd);
    // Some file systems cannot sync a folder (EINVAL); the rename is done.
    if (fd >= 0 && (err == EINVAL || err == ENOTSUP)) return true;
    if (why != nullptr) *why = "cannot sync the folder " + dir + ": " + std::strerror(err);
    return false;
  }
  ::close(fd);
  return true;
}

void RemoveStaleTemporaries(const std::string& path) {
  const std::filesystem::path p(path);
  const std::string prefix = p.filename().string() + ".tmp.";
  const std::filesystem::path dir = p.has_parent_path() ? p.parent_path() : ".";
  std::error_code ec;
  for (const auto& entry : std::filesystem::directory_iterator(dir, ec)) {
    const std::string name = entry.path().filename().string();
    if (name.rfind(prefix, 0) != 0) continue;
    // A writer that still runs on this host keeps its temporary file (the
    // output folder's lock keeps other runs out; this keeps them harmless).
    const long pid = std::atol(name.c_str() + prefix.size());
    if (pid > 0 && (::kill(static_cast<pid_t>(pid), 0) == 0 || errno == EPERM)) continue;
    std::filesystem::remove(entry.path(), ec);
  }
}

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
  return SyncParentDirectory(path, why);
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
  return files.empty() || SyncParentDirectory(files.back().first, why);
}

}  // namespace bisac
