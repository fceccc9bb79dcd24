#include "montecarlo/cli/command_support.h"

#include <cmath>
#include <cstdint>
#include <iostream>

#include <fmt/format.h>

#include "montecarlo/signals.h"

namespace bisac {

int Usage(const std::string& cmd, const std::string& message) {
  std::cerr << "bisac " << cmd << ": error: " << message << "\n";
  return kUsageError;
}

int Interrupted(const std::string& cmd, const std::string& what) {
  const int sig = InterruptSignal();
  std::cerr << "bisac " << cmd << ": interrupted by " << SignalName(sig) << ": " << what << "\n";
  return 128 + sig;
}

std::string Example(std::initializer_list<const char*> commands) {
  std::string text = "Example:";
  for (const char* c : commands) text += std::string("\n  ") + c;
  return text;
}

const CLI::Validator& NonNegativeInteger() {
  static const CLI::Validator validator(
      [](std::string& v) -> std::string {
        std::int64_t x = 0;
        if (!CLI::detail::lexical_cast(v, x) || x < 0) return "'" + v + "': must be an integer >= 0";
        return std::string();
      },
      "INT>=0");
  return validator;
}

bool ProgressEveryIsValid(const std::optional<double>& seconds, std::string* why) {
  if (!seconds || (std::isfinite(*seconds) && *seconds > 0.0)) return true;
  *why = fmt::format("--progress-every = {}: must be a finite number of seconds > 0", *seconds);
  return false;
}

std::string WithAllowed(CLI::App& app, const CLI::ParseError& e) {
  std::string msg = e.what();
  const std::string prefix = "Could not convert: ";
  if (msg.rfind(prefix, 0) != 0) return msg;
  const std::size_t eq = msg.find(" = ", prefix.size());
  const std::string name = msg.substr(prefix.size(), eq == std::string::npos ? std::string::npos : eq - prefix.size());
  for (CLI::App* sub : app.get_subcommands()) {
    const CLI::Option* opt = sub->get_option_no_throw(name);
    if (opt == nullptr) continue;
    const std::string type = opt->get_type_name();
    const bool list = opt->get_expected_max() > 1;
    if (type.find("INT") != std::string::npos) return msg + (list ? ": must be integers" : ": must be an integer");
    if (type.find("FLOAT") != std::string::npos) {
      return msg + (list ? ": must be finite numbers, comma-separated" : ": must be a finite number");
    }
  }
  return msg;
}

}  // namespace bisac
