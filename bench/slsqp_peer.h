// Peer solver of the benchmark issue: NLopt's SLSQP (C++ API) on the
// NONCONVEX slot problem directly (SPEC section 5, eq. 23a-d at u_hat):
//
//   minimize   CRB(u_hat; q1, q2)                    analytic gradient (CrbModel)
//   subject to |q_m - p_m|^2 <= (Vmax dT)^2          per movable UAV
//              |q1 - q2|^2 >= d_min^2
//              |q1 - u_hat|^2 <= r_max^2             robust SNR disc (SPEC 4), when on
//
// started from the previous positions, as a user picking a general-purpose
// local NLP solver instead of SCA would write it. Variables are scaled,
// x = (q - p) / (Vmax dT), the objective is CRB / CRB(p) and every constraint
// is written dimensionless (|x_m|^2 - 1, 1 - |q1 - q2|^2 / d_min^2,
// |q1 - u|^2 / r_max^2 - 1): SLSQP starts its quasi-Newton Hessian at the
// identity, so a unit-free formulation is the ordinary way to call it.
// Stopping: xtol_rel = 1e-6 (on x, |x| <= 1), ftol_rel = 1e-8, constraint
// tolerance 1e-10 (dimensionless), maxeval = 500. No repair, no restarts:
// the point NLopt returns is what is scored.
#ifndef BISAC_BENCH_SLSQP_PEER_H_
#define BISAC_BENCH_SLSQP_PEER_H_

#include <string>

#include "core/crb.h"
#include "core/measurement.h"
#include "core/scenario.h"
#include "core/slot_problem.h"

namespace bisac::bench {

struct SlsqpOptions {
  double xtol_rel = 1e-6;
  double ftol_rel = 1e-8;
  double constraint_tol = 1e-10;
  int maxeval = 500;
};

struct SlsqpResult {
  UavPair q{Vec2::Zero(), Vec2::Zero()};
  int result_code = 0;       // nlopt::result (negative: failure)
  std::string result;        // its name, or the exception text
  bool failed = false;       // NLopt reported failure (code < 0 other than roundoff)
  int evaluations = 0;       // objective evaluations
};

class SlsqpPeer {
 public:
  SlsqpPeer(const Scenario& scenario, const SlsqpOptions& options = SlsqpOptions());
  SlsqpResult Solve(const SlotProblem& problem) const;
  const SlsqpOptions& options() const { return options_; }

 private:
  Scenario scenario_;
  CrbModel crb_;
  SlsqpOptions options_;
};

}  // namespace bisac::bench

#endif  // BISAC_BENCH_SLSQP_PEER_H_
