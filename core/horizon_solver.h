// The solver of the K-slot problem (horizon_problem.h): NLopt's SLSQP
// (sequential quadratic programming, Kraft's) over the 4K (semi-dynamic: 2K)
// positions, from each of the given starts, the best plan meeting every
// constraint to kSlotFeasibilityRelTol returned. Why SLSQP and not the slot
// SCA generalized (docs/optimizer.md, "Planning ahead"): the horizon's
// objective couples the steps through the covariance recursion, so the slot
// SCA's per-UAV closed forms do not carry over, while a quasi-Newton SQP on
// the analytic gradient (horizon_covariance.h) handles 4K variables and the
// 3-4 constraints per step as they are.
//
// Scaling: q_m[k] = p_m + L x (L = Vmax dT, p = q[n-1]), the objective over
// its value at the first start, constraints as |.|^2 / scale^2 - 1 <= 0.
#ifndef BISAC_CORE_HORIZON_SOLVER_H_
#define BISAC_CORE_HORIZON_SOLVER_H_

#include <span>
#include <string>
#include <vector>

#include "core/horizon_covariance.h"
#include "core/horizon_problem.h"

namespace bisac {

struct HorizonSolverOptions {
  int max_evaluations = 300;       // per start (objective evaluations)
  double rel_tolerance = 1e-10;    // NLopt ftol_rel on the scaled objective
  double x_tolerance = 1e-9;       // NLopt xtol_abs on x [L]
  // Every constraint tightened by this fraction inside the solve, so the
  // returned plan meets the original ones to kSlotFeasibilityRelTol.
  double constraint_margin = 1e-11;
  bool IsValid(std::string* why) const;
};

struct HorizonSolution {
  std::vector<UavPair> plan;       // q[n..n+K-1] [m] (empty: no feasible plan)
  double objective_m2 = 0.0;       // J at plan (+inf when none)
  double max_violation = 0.0;      // MaxRelativeViolation at plan
  int evaluations = 0;             // objective evaluations, all starts
  int best_start = -1;             // the start whose result was returned
  bool feasible = false;           // a plan met every constraint
};

// Runs the algorithm from every start (each of size K); a start itself is a
// candidate too (a feasible start is never made worse).
HorizonSolution SolveHorizon(const HorizonProblem& problem, const HorizonCovariance& cov,
                             std::span<const std::vector<UavPair>> starts,
                             const HorizonSolverOptions& options = {});

}  // namespace bisac

#endif  // BISAC_CORE_HORIZON_SOLVER_H_
