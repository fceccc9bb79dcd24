// Test helpers for the Monte Carlo runner suites: a scratch folder, files,
// and the `bisac` binary run as a child process (stderr captured).
#ifndef BISAC_TESTS_BISAC_PROCESS_H_
#define BISAC_TESTS_BISAC_PROCESS_H_

#include <fcntl.h>
#include <signal.h>
#include <sys/resource.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <stdexcept>
#include <string>
#include <thread>
#include <vector>

extern char** environ;

namespace bisac::testing {

inline std::string BisacBinary() { return BISAC_BINARY_DIR "/montecarlo/bisac"; }

// A fresh folder under the system temp dir, removed with its contents.
class ScratchDir {
 public:
  explicit ScratchDir(const std::string& tag) {
    std::string tmpl = (std::filesystem::temp_directory_path() / ("bisac_" + tag + "_XXXXXX")).string();
    if (::mkdtemp(tmpl.data()) == nullptr) throw std::runtime_error("mkdtemp failed");
    path_ = tmpl;
  }
  ~ScratchDir() {
    std::error_code ec;
    std::filesystem::remove_all(path_, ec);
  }
  ScratchDir(const ScratchDir&) = delete;
  ScratchDir& operator=(const ScratchDir&) = delete;
  const std::string& path() const { return path_; }
  std::string operator/(const std::string& name) const { return path_ + "/" + name; }

 private:
  std::string path_;
};

inline void WriteText(const std::string& path, const std::string& text) {
  std::ofstream out(path, std::ios::binary);
  out << text;
  if (!out) throw std::runtime_error("cannot write " + path);
}

inline std::string ReadText(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::ostringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

// A running child process with stderr redirected to a file.
class Child {
 public:
  Child(const std::vector<std::string>& args, const std::string& stderr_path) {
    std::vector<char*> argv;
    for (const std::string& a : args) argv.push_back(const_cast<char*>(a.c_str()));
    argv.push_back(nullptr);
    posix_spawn_file_actions_t fa;
    posix_spawn_file_actions_init(&fa);
    posix_spawn_file_actions_addopen(&fa, 2, stderr_path.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    posix_spawn_file_actions_addopen(&fa, 1, "/dev/null", O_WRONLY, 0);
    const int rc = posix_spawn(&pid_, argv[0], &fa, nullptr, argv.data(), environ);
    posix_spawn_file_actions_destroy(&fa);
    if (rc != 0) throw std::runtime_error("posix_spawn failed");
  }
  ~Child() {
    if (pid_ > 0 && !reaped_) {
      ::kill(pid_, SIGKILL);
      ::waitpid(pid_, nullptr, 0);
    }
  }
  pid_t pid() const { return pid_; }
  void Signal(int sig) { ::kill(pid_, sig); }

  // Waits up to `timeout`; returns the exit status (128 + signal when killed
  // by a signal), or -1 on timeout.
  int Wait(std::chrono::milliseconds timeout) {
    const auto deadline = std::chrono::steady_clock::now() + timeout;
    while (true) {
      int status = 0;
      const pid_t r = ::waitpid(pid_, &status, WNOHANG);
      if (r == pid_) {
        reaped_ = true;
        if (WIFEXITED(status)) return WEXITSTATUS(status);
        if (WIFSIGNALED(status)) return 128 + WTERMSIG(status);
        return -2;
      }
      if (std::chrono::steady_clock::now() > deadline) return -1;
      std::this_thread::sleep_for(std::chrono::milliseconds(5));
    }
  }

 private:
  pid_t pid_ = -1;
  bool reaped_ = false;
};

struct RunResult {
  int status = -1;
  std::string err;  // stderr
};

// Runs `bisac ARGS...` to completion (at most `timeout`).
inline RunResult RunBisac(const std::vector<std::string>& args, const std::string& scratch,
                          std::chrono::milliseconds timeout = std::chrono::minutes(5)) {
  std::vector<std::string> full = {BisacBinary()};
  full.insert(full.end(), args.begin(), args.end());
  const std::string err_path = scratch + "/stderr.txt";
  Child child(full, err_path);
  RunResult r;
  r.status = child.Wait(timeout);
  r.err = ReadText(err_path);
  return r;
}

// Starts `bisac ARGS`, sends `sig` after `after`, waits (at most `timeout`)
// for the exit.
inline RunResult RunAndSignal(const std::vector<std::string>& args, const std::string& scratch,
                              int sig, std::chrono::milliseconds after,
                              std::chrono::milliseconds timeout = std::chrono::minutes(2)) {
  std::vector<std::string> full = {BisacBinary()};
  full.insert(full.end(), args.begin(), args.end());
  const std::string err_path = scratch + "/signal_stderr.txt";
  Child child(full, err_path);
  std::this_thread::sleep_for(after);
  child.Signal(sig);
  RunResult r;
  r.status = child.Wait(timeout);
  r.err = ReadText(err_path);
  return r;
}

// Runs `bisac ARGS` with a file size limit of `limit_bytes` (SIGXFSZ ignored:
// a write past the limit fails with EFBIG, as on a full disk).
inline RunResult RunWithFileSizeLimit(const std::vector<std::string>& args, rlim_t limit_bytes) {
  std::vector<std::string> full = {BisacBinary()};
  full.insert(full.end(), args.begin(), args.end());
  std::vector<char*> argv;
  for (std::string& a : full) argv.push_back(a.data());
  argv.push_back(nullptr);
  int fds[2];
  if (::pipe(fds) != 0) throw std::runtime_error("pipe failed");
  const pid_t pid = ::fork();
  if (pid == 0) {
    // stderr into a pipe: the limit applies to files only.
    ::dup2(fds[1], 2);
    ::close(fds[0]);
    ::close(fds[1]);
    const int null = ::open("/dev/null", O_WRONLY);
    if (null >= 0) ::dup2(null, 1);
    ::signal(SIGXFSZ, SIG_IGN);  // kept across exec
    const struct rlimit rl = {limit_bytes, limit_bytes};
    ::setrlimit(RLIMIT_FSIZE, &rl);
    ::execv(argv[0], argv.data());
    ::_exit(127);
  }
  ::close(fds[1]);
  RunResult r;
  char buf[4096];
  ssize_t n;
  while ((n = ::read(fds[0], buf, sizeof buf)) > 0) r.err.append(buf, static_cast<std::size_t>(n));
  ::close(fds[0]);
  int status = 0;
  ::waitpid(pid, &status, 0);
  r.status = WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
  return r;
}

// CSV helpers: the lines of a text, the cells of one line.
inline std::vector<std::string> Lines(const std::string& text) {
  std::vector<std::string> out;
  std::istringstream in(text);
  for (std::string l; std::getline(in, l);) out.push_back(l);
  return out;
}

inline std::vector<std::string> Split(const std::string& line) {
  std::vector<std::string> out;
  std::string cell;
  std::istringstream in(line);
  while (std::getline(in, cell, ',')) out.push_back(cell);
  if (!line.empty() && line.back() == ',') out.push_back("");
  return out;
}

// The CSV without one column (e.g. trajectories.csv without its wall-time
// column solve_us).
inline std::string DropColumn(const std::string& csv, const std::string& column) {
  const std::vector<std::string> lines = Lines(csv);
  const std::vector<std::string> header = Split(lines.at(0));
  const auto it = std::find(header.begin(), header.end(), column);
  if (it == header.end()) return csv;
  const std::size_t k = it - header.begin();
  std::string out;
  for (const std::string& l : lines) {
    std::vector<std::string> cells = Split(l);
    cells.erase(cells.begin() + k);
    for (std::size_t i = 0; i < cells.size(); ++i) out += (i ? "," : "") + cells[i];
    out += "\n";
  }
  return out;
}

}  // namespace bisac::testing

#endif  // BISAC_TESTS_BISAC_PROCESS_H_
