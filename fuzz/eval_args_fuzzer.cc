// Fuzz target (issue 6): the argument handling of `bisac eval`
// (bisac::EvalCommandMain, the same CLI11 options and checks as the binary).
// The input is split at newlines into arguments. Every outcome must be exit 0
// with JSON on stdout, or exit 2 with exactly one line on stderr; nothing may
// crash or hit undefined behaviour. --scenario is dropped (it reads a file;
// the scenario parser has its own target).
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <sstream>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "montecarlo/eval_command.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  if (size > 1024) return 0;
  const std::string text(reinterpret_cast<const char*>(data), size);
  std::vector<std::string> args;
  std::size_t start = 0;
  while (start <= text.size()) {
    std::size_t nl = text.find('\n', start);
    if (nl == std::string::npos) nl = text.size();
    args.push_back(text.substr(start, nl - start));
    start = nl + 1;
  }
  for (std::size_t i = 0; i < args.size(); ++i) {
    if (args[i].rfind("--scenario", 0) == 0) {
      args.erase(args.begin() + static_cast<std::ptrdiff_t>(i), args.end());
      break;
    }
  }
  std::ostringstream out, err;
  const int rc = bisac::EvalCommandMain(args, out, err);
  if (rc == 0) {
    if (!err.str().empty()) std::abort();
    if (out.str().rfind("{", 0) != 0) {  // --help / -h: the usage text
      if (out.str().find("Usage") == std::string::npos) std::abort();
      return 0;
    }
    const nlohmann::json j = nlohmann::json::parse(out.str(), nullptr, /*allow_exceptions=*/false);
    if (j.is_discarded() || !j.is_object()) std::abort();
  } else if (rc == 2) {
    const std::string e = err.str();
    // One line naming the problem, and no output.
    if (e.empty() || e.back() != '\n' || e.find('\n') != e.size() - 1) std::abort();
    if (!out.str().empty()) std::abort();
  } else {
    std::abort();  // no other status for bad arguments
  }
  return 0;
}
