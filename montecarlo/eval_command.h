// `bisac eval`: the model at one geometry, as one JSON object (issue 2).
#ifndef BISAC_MONTECARLO_EVAL_COMMAND_H_
#define BISAC_MONTECARLO_EVAL_COMMAND_H_

#include <optional>
#include <ostream>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "core/geometry.h"
#include "core/scenario.h"

namespace bisac {

struct EvalInput {
  Vec2 u_m;    // target position (true = predicted) [m]
  Vec2 q1_m;   // UAV-1 [m]
  Vec2 q2_m;   // UAV-2 [m]
  double eps = 0.0;  // channel-error bound epsilon (same unit as |h|)
  // The position block of M[n|n-1] [m^2] (`--mpp xx,xy,yy`): eval then
  // reports pcrb_m2 = trace((M_pos^-1 + P)^-1) (SPEC section 5, "Objective").
  std::optional<Mat2> mpp_m2;
};

// Every quantity of SPEC sections 2 and 4 at the geometry. Non-finite values
// (an unbounded CRB) print as null with a flag saying why.
nlohmann::json Evaluate(const Scenario& s, const EvalInput& in);

// Parses "X,Y" into a vector; false with a message naming `arg` otherwise.
bool ParseVec2(const std::string& text, const std::string& arg, Vec2* out,
               std::string* why);

// Parses "XX,XY,YY" into a symmetric 2x2 covariance block [m^2]; false with a
// message naming `arg` unless the three numbers are finite and the block is
// positive definite (XX > 0, YY > 0, XX YY > XY^2: its inverse is A).
bool ParseCovBlock(const std::string& text, const std::string& arg, Mat2* out,
                   std::string* why);

// Parses a gamma_c argument: a finite number [dB] or "off".
bool ParseGammaC(const std::string& text, const std::string& arg,
                 std::optional<double>* out, std::string* why);

// The `bisac eval` command line (issue 6: callable in-process, for the fuzzer
// and the bad-input tests). AddEvalOptions registers the options on a CLI11
// subcommand (CLI::App, forward-declared to keep CLI11 out of this header);
// RunEval validates them and prints the JSON to `out` (exit 0) or one line
// "bisac eval: error: ..." to `err` (exit 2).
struct EvalArgs {
  std::string u_text, q1_text, q2_text;
  std::string eps_text;    // "" = 0
  std::string scenario_path;
  std::string gamma_text;  // "" = the scenario's
  std::string pt_text;     // "" = the scenario's
  std::string objective_text;  // "" = the scenario's; crb | pcrb
  std::string mpp_text;        // "" = none; "XX,XY,YY" [m^2]
};

}  // namespace bisac
namespace CLI { class App; }
namespace bisac {

void AddEvalOptions(CLI::App* cmd, EvalArgs* args);

// The scenario options as text, over *s (the defaults, or what the caller set):
// the scenario file, then gamma_c and Pt, then Scenario::IsValid. False with
// *why = the command line's message (without "bisac eval: error: "). The
// Python module (issue 14) resolves its arguments here too.
bool ResolveScenarioArgs(const std::string& scenario_path, const std::string& gamma_text,
                         const std::string& pt_text, Scenario* s, std::string* why);

// Every `bisac eval` argument: the scenario (as above), the positions, eps.
bool ResolveEvalArgs(const EvalArgs& args, Scenario* s, EvalInput* in, std::string* why);

int RunEval(const EvalArgs& args, std::ostream& out, std::ostream& err);

// The whole of `bisac eval ARGS...` (args exclude "bisac" and "eval"):
// parses with CLI11 exactly as the binary does, then RunEval. Returns the
// exit status; never throws.
int EvalCommandMain(const std::vector<std::string>& args, std::ostream& out,
                    std::ostream& err);

}  // namespace bisac

#endif  // BISAC_MONTECARLO_EVAL_COMMAND_H_
