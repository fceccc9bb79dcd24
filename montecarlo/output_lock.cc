#include "montecarlo/output_lock.h"

#include <fcntl.h>
#include <sys/file.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <csignal>
#include <cstring>
#include <ctime>
#include <filesystem>
#include <iostream>
#include <sstream>

#include <fmt/format.h>

namespace bisac {
namespace {

// What a lock file says about its holder.
struct Holder {
  long pid = 0;
  std::string host, started, command;
};

Holder ParseHolder(const std::string& text) {
  Holder h;
  std::istringstream in(text);
  std::string line;
  while (std::getline(in, line)) {
    const std::size_t sp = line.find(' ');
    const std::string key = line.substr(0, sp), value = sp == std::string::npos ? "" : line.substr(sp + 1);
    if (key == "pid") h.pid = std::atol(value.c_str());
    if (key == "host") h.host = value;
    if (key == "started") h.started = value;
    if (key == "command") h.command = value;
  }
  return h;
}

std::string ReadAll(int fd) {
  std::string out;
  char buf[4096];
  off_t at = 0;
  for (ssize_t n; (n = ::pread(fd, buf, sizeof buf, at)) > 0; at += n) out.append(buf, static_cast<std::size_t>(n));
  return out;
}

std::string UtcNow() {
  const std::time_t t = std::time(nullptr);
  std::tm tm{};
  gmtime_r(&t, &tm);
  char buf[32];
  std::strftime(buf, sizeof buf, "%Y-%m-%dT%H:%M:%SZ", &tm);
  return buf;
}

// A process with this pid runs on this host (EPERM: it runs, as another user).
bool Alive(long pid) { return pid > 0 && (::kill(static_cast<pid_t>(pid), 0) == 0 || errno == EPERM); }

std::string Describe(const Holder& h) {
  return fmt::format("pid {} on host {} (started {}: {})", h.pid, h.host.empty() ? "?" : h.host,
                     h.started.empty() ? "?" : h.started, h.command.empty() ? "?" : h.command);
}

// The file at `path` is still the inode `fd` has open (not removed or replaced).
bool SameFile(int fd, const std::string& path) {
  struct stat a {}, b {};
  return ::fstat(fd, &a) == 0 && ::stat(path.c_str(), &b) == 0 && a.st_ino == b.st_ino &&
         a.st_dev == b.st_dev;
}

}  // namespace

std::string OutputLockPath(const std::string& dir) {
  return (std::filesystem::path(dir) / "bisac-run.lock").string();
}

std::string ShardLockPath(const std::string& dir, std::uint64_t index, std::uint64_t count) {
  return (std::filesystem::path(dir) / fmt::format("shard-{}-of-{}.lock", index, count)).string();
}

std::string HostName() {
  char buf[256] = {};
  if (::gethostname(buf, sizeof buf - 1) != 0 || buf[0] == '\0') return "unknown";
  return buf;
}

OutputLock::~OutputLock() { Release(); }

void OutputLock::Release() {
  if (fd_ >= 0) {
    ::unlink(path_.c_str());  // while the flock is held: a waiting process then sees another inode
    ::close(fd_);
    fd_ = -1;
  }
  // A folder made for the lock alone goes with it (a run that wrote nothing leaves nothing).
  if (!made_dir_.empty()) ::rmdir(made_dir_.c_str());
  made_dir_.clear();
}

bool OutputLock::Acquire(const std::string& path, const std::string& command, std::string* why,
                         std::string* note) {
  Release();
  io_error_ = false;
  std::error_code ec;
  const std::filesystem::path dir = std::filesystem::path(path).parent_path();
  if (!dir.empty() && !std::filesystem::exists(dir, ec)) {
    std::filesystem::create_directories(dir, ec);
    if (!ec) made_dir_ = dir.string();
  }
  const std::string me = HostName();
  for (int attempt = 0; attempt < 100; ++attempt) {
    const int fd = ::open(path.c_str(), O_RDWR | O_CREAT | O_CLOEXEC, 0644);
    if (fd < 0) {
      *why = fmt::format("cannot create the lock {}: {}", path, std::strerror(errno));
      io_error_ = true;
      return false;
    }
    const bool flocked = ::flock(fd, LOCK_EX | LOCK_NB) == 0;
    const int flock_errno = errno;
    if (!flocked && flock_errno == EWOULDBLOCK) {
      const Holder h = ParseHolder(ReadAll(fd));
      ::close(fd);
      *why = fmt::format("{} is in use by another run: {} holds {}; wait for it to end, or write "
                         "to another folder", dir.string(), Describe(h), path);
      return false;
    }
    if (!SameFile(fd, path)) {  // removed by its holder between our open and flock: again
      ::close(fd);
      continue;
    }
    const std::string text = ReadAll(fd);
    if (!text.empty()) {
      const Holder h = ParseHolder(text);
      if (h.host != me) {
        ::close(fd);
        *why = fmt::format(
            "{} is held by {}, another host than this one ({}); bisac cannot tell from here whether "
            "that run still goes on, so it does not take the lock over: once that run is known to "
            "be gone (no bisac of it left on {}), remove the lock (rm {}) and run again",
            path, Describe(h), me, h.host, path);
        return false;
      }
      if (Alive(h.pid)) {
        ::close(fd);
        *why = fmt::format("{} is in use by another run: {} holds {} (it runs, though its lock is "
                           "not held: on a file system without flock); wait for it to end, or "
                           "write to another folder", dir.string(), Describe(h), path);
        return false;
      }
      if (note != nullptr) {
        *note = fmt::format("took over the lock {} of {}: no process {} runs on this host any "
                            "more (killed or crashed)", path, Describe(h), h.pid);
      }
    }
    const std::string mine = fmt::format("pid {}\nhost {}\nstarted {}\ncommand {}\n",
                                         static_cast<long>(::getpid()), me, UtcNow(), command);
    if (::ftruncate(fd, 0) != 0 ||
        ::pwrite(fd, mine.data(), mine.size(), 0) != static_cast<ssize_t>(mine.size()) ||
        ::fsync(fd) != 0) {
      *why = fmt::format("cannot write the lock {}: {}", path, std::strerror(errno));
      ::unlink(path.c_str());  // ours (or a stale one) under our flock: leave nothing behind
      ::close(fd);
      io_error_ = true;
      Release();  // the folder, if made for it
      return false;
    }
    path_ = path;
    fd_ = fd;
    return true;
  }
  *why = fmt::format("cannot take the lock {}: it was replaced 100 times in a row", path);
  return false;
}

std::string CommandLine(int argc, char** argv) {
  std::string out;
  for (int i = 0; i < argc; ++i) {
    if (i > 0) out += ' ';
    out += argv[i];
  }
  return out;
}

int LockForCommand(const std::string& path, const std::string& cmd,
                   const std::string& command_line, OutputLock* lock) {
  std::string why, note;
  if (!lock->Acquire(path, command_line, &why, &note)) {
    std::cerr << "bisac " << cmd << ": error: " << why << "\n";
    return lock->io_error() ? 1 : 2;
  }
  if (!note.empty()) std::cerr << "bisac " << cmd << ": " << note << "\n";
  return 0;
}

int LockForCommand(const std::string& path, const std::string& cmd, int argc, char** argv,
                   OutputLock* lock) {
  return LockForCommand(path, cmd, CommandLine(argc, argv), lock);
}

}  // namespace bisac
