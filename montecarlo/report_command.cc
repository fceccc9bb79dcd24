#include "montecarlo/report_command.h"

#include <spawn.h>
#include <sys/wait.h>

#include <fcntl.h>

#include <algorithm>
#include <cerrno>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <system_error>

#include <fmt/format.h>

extern char** environ;

namespace bisac {
namespace {

namespace fs = std::filesystem;

constexpr int kUsageError = 2;

bool IsExecutableFile(const fs::path& p) {
  std::error_code ec;
  return fs::is_regular_file(p, ec) &&
         (fs::status(p, ec).permissions() & fs::perms::owner_exec) != fs::perms::none;
}

// The first `name` on PATH, or "".
std::string OnPath(const std::string& name) {
  const char* path = std::getenv("PATH");
  std::string rest = path != nullptr ? path : "";
  while (!rest.empty()) {
    const std::size_t colon = rest.find(':');
    const std::string dir = rest.substr(0, colon);
    rest = colon == std::string::npos ? "" : rest.substr(colon + 1);
    if (!dir.empty() && IsExecutableFile(fs::path(dir) / name)) return (fs::path(dir) / name).string();
  }
  return "";
}

// The caller's environment, with `dir` in front of PYTHONPATH unless `dir` is empty.
std::vector<std::string> Environment(const std::string& dir) {
  std::vector<std::string> env;
  std::string old;
  for (char** e = environ; *e != nullptr; ++e) {
    if (!dir.empty() && std::strncmp(*e, "PYTHONPATH=", 11) == 0) {
      old = *e + 11;
    } else {
      env.emplace_back(*e);
    }
  }
  if (!dir.empty()) env.push_back("PYTHONPATH=" + dir + (old.empty() ? "" : ":" + old));
  return env;
}

// Runs argv[0] (a path) with `env`; its exit status (128 + signal if killed, 127 if it could
// not start). silent: stdout and stderr to /dev/null.
int Spawn(const std::vector<std::string>& args, const std::vector<std::string>& env, bool silent) {
  std::vector<char*> argv, envp;
  for (const std::string& a : args) argv.push_back(const_cast<char*>(a.c_str()));
  for (const std::string& e : env) envp.push_back(const_cast<char*>(e.c_str()));
  argv.push_back(nullptr);
  envp.push_back(nullptr);
  posix_spawn_file_actions_t actions;
  posix_spawn_file_actions_init(&actions);
  if (silent) {
    posix_spawn_file_actions_addopen(&actions, 1, "/dev/null", O_WRONLY, 0);
    posix_spawn_file_actions_addopen(&actions, 2, "/dev/null", O_WRONLY, 0);
  }
  pid_t pid = 0;
  const int rc = posix_spawn(&pid, argv[0], &actions, nullptr, argv.data(), envp.data());
  posix_spawn_file_actions_destroy(&actions);
  if (rc != 0) return 127;
  int status = 0;
  while (waitpid(pid, &status, 0) < 0) {
    if (errno != EINTR) return 127;
  }
  if (WIFEXITED(status)) return WEXITSTATUS(status);
  return WIFSIGNALED(status) ? 128 + WTERMSIG(status) : 1;
}

bool ImportsMatplotlib(const std::string& python) {
  return Spawn({python, "-c", "import matplotlib"}, Environment(""), true) == 0;
}

std::string ExecutablePath() {
  std::error_code ec;
  const fs::path exe = fs::read_symlink("/proc/self/exe", ec);
  return ec ? std::string() : exe.string();
}

bool HoldsPackage(const std::string& dir) {
  std::error_code ec;
  return fs::is_regular_file(fs::path(dir) / "bisac" / "report" / "__main__.py", ec);
}

// What is missing to draw, or "": no python3, no matplotlib, no package (both said when both).
std::string MissingText(const std::vector<std::string>& pythons, const std::string& python,
                        const std::vector<std::string>& dirs, bool has_package) {
  std::string missing;
  if (pythons.empty()) {
    missing = "no python3 found (/usr/bin/python3, PATH, /usr/local/bin/python3; "
              "Debian: apt-get install python3 python3-matplotlib)";
  } else if (python.empty()) {
    missing = fmt::format("matplotlib is missing: {} cannot import matplotlib (Debian: apt-get "
                          "install python3-matplotlib; scripts/setup.sh installs it)",
                          fmt::join(pythons, ", "));
  }
  if (!has_package) {
    missing += fmt::format("{}the Python package bisac (bisac/report/) is missing: not in {} "
                           "(build it: cmake --build build; or install: cmake --install build)",
                           missing.empty() ? "" : "; ", fmt::join(dirs, ", "));
  }
  return missing;
}

}  // namespace

std::vector<std::string> ReportPythonCandidates() {
  std::vector<std::string> out;
  if (const char* forced = std::getenv("BISAC_PYTHON"); forced != nullptr && *forced != '\0') {
    return {forced};
  }
  for (const std::string& p : {std::string("/usr/bin/python3"), OnPath("python3"),
                               std::string("/usr/local/bin/python3")}) {
    if (!p.empty() && IsExecutableFile(p) && std::find(out.begin(), out.end(), p) == out.end()) {
      out.push_back(p);
    }
  }
  return out;
}

std::vector<std::string> ReportPackageDirs(const std::string& exe) {
  const fs::path prefix = fs::path(exe).parent_path().parent_path();
  std::vector<std::string> out = {(prefix / "python").string()};
  std::vector<std::string> installed;
  std::error_code ec;
  for (const fs::directory_entry& e : fs::directory_iterator(prefix / "lib", ec)) {
    if (e.path().filename().string().rfind("python3", 0) == 0) {
      installed.push_back((e.path() / "site-packages").string());
    }
  }
  std::sort(installed.begin(), installed.end());
  out.insert(out.end(), installed.begin(), installed.end());
  return out;
}

int ReportCommand(const ReportOptions& options, std::ostream& err) {
  auto fail = [&](const std::string& m) {
    err << "bisac report: error: " << m << "\n";
    return kUsageError;
  };
  std::error_code ec;
  if (!fs::is_directory(options.dir, ec)) {
    return fail(options.dir + (fs::exists(options.dir, ec) ? ": not a folder" : ": no such folder") +
                " (give a campaign folder: summary.csv, meta.json, as `bisac run` writes)");
  }
  const std::vector<std::string> pythons = ReportPythonCandidates();
  if (const char* forced = std::getenv("BISAC_PYTHON");
      forced != nullptr && *forced != '\0' && !IsExecutableFile(forced)) {
    return fail(fmt::format("BISAC_PYTHON = {}: not an executable file (the python3 to draw "
                            "with; unset it to use Debian's /usr/bin/python3)", forced));
  }
  std::string python;
  for (const std::string& p : pythons) {
    if (ImportsMatplotlib(p)) {
      python = p;
      break;
    }
  }
  const std::vector<std::string> dirs = ReportPackageDirs(ExecutablePath());
  const auto package = std::find_if(dirs.begin(), dirs.end(), HoldsPackage);
  const std::string missing = MissingText(pythons, python, dirs, package != dirs.end());
  if (!missing.empty()) return fail(missing);
  std::vector<std::string> args = {python, "-m", "bisac.report", options.dir, "--prog", "bisac report"};
  if (options.quiet) args.push_back("--quiet");
  const int status = Spawn(args, Environment(*package), false);
  if (status == 127) return fail("could not start " + python);
  return status;
}

}  // namespace bisac
