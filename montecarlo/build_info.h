// What built this binary: the git commit (taken by CMake at configure time)
// and the versions of the libraries, read from their headers.
#ifndef BISAC_MONTECARLO_BUILD_INFO_H_
#define BISAC_MONTECARLO_BUILD_INFO_H_

#include <string>

#include <nlohmann/json.hpp>

namespace bisac {

// `git rev-parse HEAD` of the source tree at configure time; "unknown" when
// the tree is not a git checkout.
std::string GitCommit();

// {"eigen": "3.4.0", "ceres": "2.1.0", "tomlplusplus": "3.3.0", "fmt": "9.1.0",
//  "nlohmann_json": "3.11.2", "openmp": "201511", "compiler": "..."}.
nlohmann::json LibraryVersions();

}  // namespace bisac

#endif  // BISAC_MONTECARLO_BUILD_INFO_H_
