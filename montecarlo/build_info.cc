#include "montecarlo/build_info.h"

#include <Eigen/Core>
#include <CLI/Version.hpp>
#include <ceres/version.h>
#include <fmt/format.h>
#include <toml++/toml.h>
#ifdef BISAC_WITH_MPI
#include <mpi.h>
#endif

#ifndef BISAC_VERSION
#define BISAC_VERSION "unknown"
#endif
#ifndef BISAC_GIT_COMMIT
#define BISAC_GIT_COMMIT "unknown"
#endif
#ifndef BISAC_GLOG_VERSION  // glog's headers carry no version; CMake passes glog_VERSION
#define BISAC_GLOG_VERSION "unknown"
#endif

// The libraries' id (generated at build time, montecarlo/CMakeLists.txt) and
// the program's, defined by the .cc that bisac_add_build_id adds to it (weak:
// absent from programs without one).
extern "C" const char* bisac_library_build_id();
extern "C" const char* bisac_executable_build_id() __attribute__((weak));

namespace bisac {

std::string BuildId() {
  return bisac_executable_build_id != nullptr ? bisac_executable_build_id() : LibraryBuildId();
}

std::string LibraryBuildId() { return bisac_library_build_id(); }

std::string ProjectVersion() { return BISAC_VERSION; }

std::string GitCommit() { return BISAC_GIT_COMMIT; }

nlohmann::json LibraryVersions() {
  nlohmann::json j;
  j["eigen"] = fmt::format("{}.{}.{}", EIGEN_WORLD_VERSION, EIGEN_MAJOR_VERSION,
                           EIGEN_MINOR_VERSION);
  j["ceres"] = CERES_VERSION_STRING;
  j["tomlplusplus"] = fmt::format("{}.{}.{}", TOML_LIB_MAJOR, TOML_LIB_MINOR, TOML_LIB_PATCH);
  j["fmt"] = fmt::format("{}.{}.{}", FMT_VERSION / 10000, (FMT_VERSION / 100) % 100,
                         FMT_VERSION % 100);
  j["nlohmann_json"] = fmt::format("{}.{}.{}", NLOHMANN_JSON_VERSION_MAJOR,
                                   NLOHMANN_JSON_VERSION_MINOR, NLOHMANN_JSON_VERSION_PATCH);
  j["cli11"] = CLI11_VERSION;
  j["glog"] = BISAC_GLOG_VERSION;
#ifdef _OPENMP
  j["openmp"] = std::to_string(_OPENMP);
#endif
#ifdef BISAC_WITH_MPI
#ifdef OMPI_MAJOR_VERSION
  j["mpi"] = fmt::format("MPI {}.{}, Open MPI {}.{}.{}", MPI_VERSION, MPI_SUBVERSION,
                         OMPI_MAJOR_VERSION, OMPI_MINOR_VERSION, OMPI_RELEASE_VERSION);
#else
  j["mpi"] = fmt::format("MPI {}.{}", MPI_VERSION, MPI_SUBVERSION);
#endif
#endif
  j["compiler"] = __VERSION__;
  return j;
}

std::string VersionText() {
  std::string text = fmt::format("bisac {}\ngit commit {}\nbuild id {}{}\n", ProjectVersion(),
                                 GitCommit(), BuildId(),
                                 BuildId() == LibraryBuildId() ? "" : " (libraries " + LibraryBuildId() + ")");
  const nlohmann::json versions = LibraryVersions();  // kept alive over the loop
  for (const auto& [name, version] : versions.items()) {
    text += fmt::format("{} {}\n", name, version.get<std::string>());
  }
  text += "random123 (header-only; its headers carry no version)";
  return text;
}

}  // namespace bisac
