// The bisac command line (CLI11). Subcommands:
//   eval   the model at one geometry (JSON)
#include <iostream>
#include <optional>
#include <string>

#include <CLI/CLI.hpp>

#include "montecarlo/eval_command.h"
#include "montecarlo/scenario_file.h"

namespace {

constexpr int kUsageError = 2;

int Usage(const std::string& cmd, const std::string& message) {
  std::cerr << "bisac " << cmd << ": error: " << message << "\n";
  return kUsageError;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"bisac: Monte Carlo harness for an airborne maneuverable bi-static ISAC system"};
  app.require_subcommand(1);

  // --- eval ---
  std::string u_text, q1_text, q2_text, gamma_text, scenario_path;
  double eps = 0.0;
  CLI::App* eval = app.add_subcommand("eval", "CRB, FIM, SNR and robust-SNR radius at one geometry (JSON)");
  eval->add_option("--u", u_text, "target position X,Y [m]")->required();
  eval->add_option("--q1", q1_text, "UAV-1 (transmitter) position X,Y [m]")->required();
  eval->add_option("--q2", q2_text, "UAV-2 (receiver) position X,Y [m]")->required();
  eval->add_option("--eps", eps, "channel-error bound epsilon (>= 0)");
  eval->add_option("--gamma-c-db", gamma_text, "SNR threshold [dB] or 'off' (default: scenario)");
  eval->add_option("--scenario", scenario_path, "scenario TOML file (default: the paper scenario)");

  try {
    app.parse(argc, argv);
  } catch (const CLI::CallForHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForAllHelp& e) {
    return app.exit(e);
  } catch (const CLI::ParseError& e) {
    std::string sub = "command";
    for (const CLI::App* s : app.get_subcommands()) sub = s->get_name();
    return Usage(sub, e.what());
  }

  if (eval->parsed()) {
    bisac::Scenario s;
    std::string why;
    if (!scenario_path.empty() && !bisac::LoadScenarioFile(scenario_path, &s, &why)) {
      return Usage("eval", "--scenario: " + why);
    }
    bisac::EvalInput in;
    if (!bisac::ParseVec2(u_text, "--u", &in.u_m, &why) ||
        !bisac::ParseVec2(q1_text, "--q1", &in.q1_m, &why) ||
        !bisac::ParseVec2(q2_text, "--q2", &in.q2_m, &why)) {
      return Usage("eval", why);
    }
    if (!std::isfinite(eps) || eps < 0.0) {
      return Usage("eval", "--eps = " + std::to_string(eps) + ": must be a finite number >= 0");
    }
    in.eps = eps;
    if (!gamma_text.empty() && !bisac::ParseGammaC(gamma_text, "--gamma-c-db", &s.snr_threshold_db, &why)) {
      return Usage("eval", why);
    }
    std::cout << bisac::Evaluate(s, in).dump(2) << "\n";
    return 0;
  }
  return 0;
}
