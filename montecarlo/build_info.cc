#include "montecarlo/build_info.h"

#include <Eigen/Core>
#include <ceres/version.h>
#include <fmt/format.h>
#include <toml++/toml.h>

#ifndef BISAC_GIT_COMMIT
#define BISAC_GIT_COMMIT "unknown"
#endif

namespace bisac {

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
#ifdef _OPENMP
  j["openmp"] = std::to_string(_OPENMP);
#endif
  j["compiler"] = __VERSION__;
  return j;
}

}  // namespace bisac
