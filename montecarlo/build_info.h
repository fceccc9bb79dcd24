// What built this binary: the project version and the git commit (taken by
// CMake at configure time) and the versions of the libraries, read from their
// headers (meta.json's "versions", `bisac --version`).
#ifndef BISAC_MONTECARLO_BUILD_INFO_H_
#define BISAC_MONTECARLO_BUILD_INFO_H_

#include <string>

#include <nlohmann/json.hpp>

namespace bisac {

// The project version of CMakeLists.txt's project() (e.g. "0.1.0").
std::string ProjectVersion();

// `git rev-parse HEAD` of the source tree at configure time; "unknown" when
// the tree is not a git checkout.
std::string GitCommit();

// The build identity of this program: 16 hex digits of the hash of what was
// compiled into it (every bisac source and header, the program's own sources,
// the compiler and the flags), computed at build time (cmake/BisacBuildId.cmake),
// so an edit rebuilt without reconfiguring changes it. A program built with
// bisac_add_build_id reports its own id; any other (the test suites) the
// libraries' (LibraryBuildId). Checkpoints and shard files record it.
std::string BuildId();
// The bisac libraries' id (their sources, headers, compiler and flags).
std::string LibraryBuildId();

// {"eigen": "3.4.0", "ceres": "2.1.0", "tomlplusplus": "3.3.0", "fmt": "9.1.0",
//  "nlohmann_json": "3.11.2", "cli11": "2.1.2", "glog": "0.6.0", "openmp": "201511",
//  "mpi": "MPI 3.1, Open MPI 4.1.4" (BISAC_WITH_MPI builds only), "compiler": "..."}.
// Random123 has no version macro in its headers, so it is not listed.
nlohmann::json LibraryVersions();

// What `bisac --version` prints, one item per line:
//   bisac 0.1.0
//   git commit 0123abc...
//   build id 0123456789abcdef (BuildId(); the libraries' id follows when it differs)
//   eigen 3.4.0
//   ... (every entry of LibraryVersions(), in its key order)
//   random123 (header-only; its headers carry no version)
// with no newline after the last line (CLI11's --version adds one).
std::string VersionText();

}  // namespace bisac

#endif  // BISAC_MONTECARLO_BUILD_INFO_H_
