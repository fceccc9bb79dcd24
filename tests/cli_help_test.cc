// Tests of the bisac binary's `--version` and `--help` (issue 14): --version prints the project
// version, the git commit and one line per library, each equal to the version the library's own
// headers (or CMake, for glog) give this test; every subcommand's --help ends with "Example:"
// and commands, and those commands run as written from a folder laid out like the source tree.
#include <sys/wait.h>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>
#include <regex>
#include <set>
#include <string>
#include <vector>

#include <CLI/Version.hpp>
#include <Eigen/Core>
#include <ceres/version.h>
#include <fmt/format.h>
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>
#include <toml++/toml.h>

#include "bisac_process.h"

namespace bisac::testing {
namespace {

struct Output {
  int status = -1;
  std::string out;  // stdout (stderr goes to the test log)
};

// Runs a shell command line, `bisac` meaning the build's binary, in `cwd`.
Output Shell(const std::string& command, const std::string& cwd) {
  std::string line = command;
  if (line.rfind("bisac ", 0) == 0) line = BisacBinary() + line.substr(5);
  FILE* p = ::popen(("cd '" + cwd + "' && " + line).c_str(), "r");
  Output o;
  if (p == nullptr) return o;
  char buf[4096];
  for (std::size_t n; (n = std::fread(buf, 1, sizeof buf, p)) > 0;) o.out.append(buf, n);
  const int st = ::pclose(p);
  o.status = WIFEXITED(st) ? WEXITSTATUS(st) : -1;
  return o;
}

// A folder laid out like the source tree, so the examples' campaign paths resolve.
void CopyCampaigns(const ScratchDir& dir) {
  std::filesystem::create_directories(dir / "montecarlo");
  std::filesystem::copy(BISAC_SOURCE_DIR "/montecarlo/campaigns", dir / "montecarlo/campaigns",
                        std::filesystem::copy_options::recursive);
}

// "key value" lines of --version, by key (the first word).
std::map<std::string, std::string> VersionLines(const std::string& text) {
  std::map<std::string, std::string> m;
  for (const std::string& l : Lines(text)) {
    const std::size_t sp = l.find(' ');
    if (sp != std::string::npos) m[l.substr(0, sp)] = l.substr(sp + 1);
  }
  return m;
}

TEST(CliVersion, PrintsTheVersionTheCommitAndEveryLibrary) {
  ScratchDir dir("version");
  const Output o = Shell("bisac --version", dir.path());
  ASSERT_EQ(o.status, 0) << o.out;
  const std::map<std::string, std::string> v = VersionLines(o.out);
  EXPECT_EQ(Lines(o.out).at(0), std::string("bisac ") + BISAC_EXPECTED_VERSION);
  ASSERT_TRUE(v.count("git")) << o.out;
  EXPECT_TRUE(std::regex_match(v.at("git"), std::regex("commit ([0-9a-f]{40}|unknown)"))) << v.at("git");
  // The build id: the program's own (16 hex digits), then the libraries' as the build wrote it
  // (bisac_libraries.buildid, hashed at build time by cmake/bisac_build_id.cmake).
  ASSERT_TRUE(v.count("build")) << o.out;
  std::ifstream id_file(BISAC_BINARY_DIR "/bisac_libraries.buildid");
  std::string library_id;
  id_file >> library_id;
  ASSERT_EQ(library_id.size(), 16u);
  EXPECT_TRUE(std::regex_match(v.at("build"), std::regex("id [0-9a-f]{16} \\(libraries " + library_id + "\\)")))
      << v.at("build");
  // The references: each library's own version macros, read here independently.
  const std::map<std::string, std::string> expected = {
      {"eigen", fmt::format("{}.{}.{}", EIGEN_WORLD_VERSION, EIGEN_MAJOR_VERSION, EIGEN_MINOR_VERSION)},
      {"ceres", CERES_VERSION_STRING},
      {"fmt", fmt::format("{}.{}.{}", FMT_VERSION / 10000, FMT_VERSION / 100 % 100, FMT_VERSION % 100)},
      {"tomlplusplus", fmt::format("{}.{}.{}", TOML_LIB_MAJOR, TOML_LIB_MINOR, TOML_LIB_PATCH)},
      {"nlohmann_json", fmt::format("{}.{}.{}", NLOHMANN_JSON_VERSION_MAJOR, NLOHMANN_JSON_VERSION_MINOR,
                                    NLOHMANN_JSON_VERSION_PATCH)},
      {"cli11", CLI11_VERSION},
      {"glog", BISAC_EXPECTED_GLOG_VERSION},
      {"openmp", std::to_string(_OPENMP)},
      {"compiler", __VERSION__},
  };
  for (const auto& [name, version] : expected) {
    ASSERT_TRUE(v.count(name)) << "no '" << name << "' line in:\n" << o.out;
    EXPECT_EQ(v.at(name), version) << name;
  }
  EXPECT_NE(std::string(BISAC_EXPECTED_GLOG_VERSION), "unknown") << "CMake found no glog version";
  ASSERT_TRUE(v.count("random123"));
#ifdef BISAC_WITH_MPI
  ASSERT_TRUE(v.count("mpi")) << o.out;
  EXPECT_TRUE(std::regex_search(v.at("mpi"), std::regex("^MPI [0-9]+\\.[0-9]+"))) << v.at("mpi");
#else
  EXPECT_FALSE(v.count("mpi"));
#endif
}

// The subcommands `bisac --help` lists (at least the six of today, so the loop below cannot
// pass over an empty list).
std::vector<std::string> Subcommands() {
  ScratchDir dir("help");
  const Output o = Shell("bisac --help", dir.path());
  EXPECT_EQ(o.status, 0);
  std::vector<std::string> names;
  bool in_list = false;
  for (const std::string& l : Lines(o.out)) {
    if (l.rfind("Subcommands:", 0) == 0) {
      in_list = true;
      continue;
    }
    if (in_list && l.empty()) break;
    std::smatch m;
    if (in_list && std::regex_match(l, m, std::regex("^  ([a-z-]+)\\s.*"))) names.push_back(m[1]);
  }
  const std::set<std::string> got(names.begin(), names.end());
  for (const char* want : {"eval", "episode", "convergence", "run", "merge", "calibrate-psi"}) {
    EXPECT_TRUE(got.count(want)) << "bisac --help lists no '" << want << "':\n" << o.out;
  }
  return names;
}

// The commands after the last "Example:" line of a help text; empty when the text does not end
// with them.
std::vector<std::string> ExampleCommands(const std::string& help) {
  std::vector<std::string> lines = Lines(help);
  while (!lines.empty() && lines.back().find_first_not_of(" \t") == std::string::npos) lines.pop_back();
  std::vector<std::string> commands;
  for (auto it = lines.rbegin(); it != lines.rend(); ++it) {
    if (*it == "Example:") return {commands.rbegin(), commands.rend()};
    if (it->rfind("  bisac ", 0) != 0) return {};
    commands.push_back(it->substr(2));
  }
  return {};
}

TEST(CliHelp, TheTopLevelHelpEndsWithAnExample) {
  ScratchDir dir("help_top");
  const Output o = Shell("bisac --help", dir.path());
  ASSERT_EQ(o.status, 0);
  EXPECT_FALSE(ExampleCommands(o.out).empty()) << o.out;
}

TEST(CliHelp, EverySubcommandsHelpEndsWithAnExampleThatRuns) {
  for (const std::string& sub : Subcommands()) {
    ScratchDir dir("example_" + sub);
    CopyCampaigns(dir);
    const Output help = Shell("bisac " + sub + " --help", dir.path());
    ASSERT_EQ(help.status, 0) << sub;
    const std::vector<std::string> commands = ExampleCommands(help.out);
    ASSERT_FALSE(commands.empty()) << "bisac " << sub << " --help does not end with an example:\n" << help.out;
    EXPECT_EQ(commands.back().rfind("bisac " + sub + " ", 0), 0u)
        << "the example of " << sub << " ends with another subcommand: " << commands.back();
    for (const std::string& c : commands) {
      const Output r = Shell(c + " 2>stderr.txt", dir.path());
      EXPECT_EQ(r.status, 0) << c << "\n" << ReadText(dir / "stderr.txt");
    }
  }
}

TEST(CliHelp, TheRunAndMergeExamplesWriteACampaignsFiles) {
  // What the examples above leave behind is what they say: run and merge both write smoke/.
  for (const std::string sub : {"run", "merge"}) {
    ScratchDir dir("example_files_" + sub);
    CopyCampaigns(dir);
    for (const std::string& c : ExampleCommands(Shell("bisac " + sub + " --help", dir.path()).out)) {
      ASSERT_EQ(Shell(c + " 2>/dev/null", dir.path()).status, 0) << c;
    }
    const nlohmann::json meta = nlohmann::json::parse(ReadText(dir / "smoke/meta.json"));
    EXPECT_EQ(meta["campaign"]["name"], "smoke") << sub;
    EXPECT_GT(Lines(ReadText(dir / "smoke/summary.csv")).size(), 1u) << sub;
  }
}

}  // namespace
}  // namespace bisac::testing
