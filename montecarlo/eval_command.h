// `bisac eval`: the model at one geometry, as one JSON object (issue 2).
#ifndef BISAC_MONTECARLO_EVAL_COMMAND_H_
#define BISAC_MONTECARLO_EVAL_COMMAND_H_

#include <optional>
#include <string>

#include <nlohmann/json.hpp>

#include "core/geometry.h"
#include "core/scenario.h"

namespace bisac {

struct EvalInput {
  Vec2 u_m;    // target position (true = predicted) [m]
  Vec2 q1_m;   // UAV-1 [m]
  Vec2 q2_m;   // UAV-2 [m]
  double eps = 0.0;  // channel-error bound epsilon (same unit as |h|)
};

// Every quantity of SPEC sections 2 and 4 at the geometry. Non-finite values
// (an unbounded CRB) print as null with a flag saying why.
nlohmann::json Evaluate(const Scenario& s, const EvalInput& in);

// Parses "X,Y" into a vector; false with a message naming `arg` otherwise.
bool ParseVec2(const std::string& text, const std::string& arg, Vec2* out,
               std::string* why);

// Parses a gamma_c argument: a finite number [dB] or "off".
bool ParseGammaC(const std::string& text, const std::string& arg,
                 std::optional<double>* out, std::string* why);

}  // namespace bisac

#endif  // BISAC_MONTECARLO_EVAL_COMMAND_H_
