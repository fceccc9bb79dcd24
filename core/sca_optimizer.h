// Successive convex approximation for the per-slot problem (SPEC section 5;
// the letter's eq. 28-36 and Algorithm 1). The units, top-down: the plan of
// an infeasible slot (least_violation_plan.h), the scaled slot and its
// constraints (sca_slot.h), the surrogate (sca_surrogate.h), the convex
// subproblem and its KKT solve (sca_subproblem.h: semismooth Newton, or
// Ceres' TinySolver), the starts and the basin check (sca_starts.h);
// docs/optimizer.md describes the design and its measurements.
#ifndef BISAC_CORE_SCA_OPTIMIZER_H_
#define BISAC_CORE_SCA_OPTIMIZER_H_

#include <string>
#include <vector>

#include "core/crb.h"
#include "core/geometry.h"
#include "core/infeasible_policy.h"
#include "core/measurement.h"
#include "core/scenario.h"
#include "core/sca_subproblem.h"
#include "core/sca_surrogate.h"
#include "core/slot_problem.h"

namespace bisac {

struct ScaOptions {
  ScaSurrogate surrogate = ScaSurrogate::kProximal;  // SPEC section 5
  int max_iterations = 20;       // k_max
  double rel_tolerance = 1e-4;   // eta: stop when |F^{k+1} - F^k| <= eta |F^k|
  // Extra deterministic starts in the feasible set (the movable UAVs on
  // rings of their mobility discs), tried after the run from q^0 by the
  // proximal surrogate only: when a sample has a lower CRB than the run's
  // result (a better basin), or when that run stopped at k_max without
  // converging. The best feasible result is returned. 0 disables.
  int max_restarts = 2;
  // Curvature of the proximal surrogate (sca_surrogate.h): the positive
  // part of the exact Hessian plus tau I (Newton-type, default), or tau I.
  ScaCurvature curvature = ScaCurvature::kHessian;
  // What solves each subproblem's KKT system (sca_subproblem.h).
  SubproblemSolver subproblem_solver = SubproblemSolver::kNewton;
  // Hessian curvature: the first tau as a fraction of |grad F| (scaled,
  // normalized units; 1 would be the first-order scheme's unit step). 0.3:
  // at 1e-2 the first step from q^0 was rejected ~3 times per semi-dynamic
  // slot (the positive part of the Hessian is nearly singular there), at
  // 0.3 almost never, for ~0.4 more accepted iterations per maneuverable
  // slot (docs/optimizer.md, "Initial tau").
  double initial_tau_fraction = 0.3;
  // What is optimized where the robust SNR constraint cannot be met
  // (infeasible_policy.h; SPEC section 5, "Infeasibility policy").
  InfeasiblePolicyOptions infeasible;

  // From the scenario's sca_* fields.
  static ScaOptions FromScenario(const Scenario& s);
  bool IsValid(std::string* why) const;
};

enum class ScaTermination {
  kConverged,       // relative change below eta
  kMaxIterations,   // k = k_max
  kInfeasible,      // no point meets every original constraint: least violation
  kInvalidInput,    // the problem itself was not valid (non-finite input)
};
std::string_view ToString(ScaTermination t);

struct ScaSummary {
  int iterations = 0;                   // SCA iterations taken
  // CRB at q^0, q^1, ... (Fig. 2) of the run from q^0 = the previous
  // positions (a UAV held by the infeasibility analysis enters q^0 at its
  // least-violation point); +inf where the geometry is singular.
  std::vector<double> crb_history_m2;
  ScaTermination termination = ScaTermination::kConverged;
  bool feasible = true;                 // the returned point meets all constraints
  SlotConstraint unmet = SlotConstraint::kNone;  // the one not met, if infeasible
  double max_violation_m = 0.0;         // of the original constraints at the result
  // (No wall time: Solve reads no clock, two reads being ~5 % of a one-UAV
  // slot; a caller that records it times the call, as ScaPlanner does for
  // the episode trace's solve_us.)
  // One line for logs, formatted from the fields of this summary when asked
  // (Solve does not pay for it at every slot), e.g. "sca proximal: converged
  // after 3 iterations, CRB 1.234568e+01 -> 9.876543e+00 m^2"; with
  // kInvalidInput, input_error.
  std::string Message() const;
  ScaSurrogate surrogate = ScaSurrogate::kProximal;  // the scheme that ran
  // kInvalidInput only: "invalid input: <field = value: rule>" or
  // "internal error: <what>"; empty otherwise.
  std::string input_error;

  // --- Beyond the declared contract (diagnostics) ---
  double crb_m2 = 0.0;                  // CRB at the returned point
  // Index into crb_history_m2 of the first iterate meeting every constraint
  // the SCA enforces (-1: none). From there on the proximal history is
  // non-increasing; before it (an infeasible q^0) the restoration step may
  // raise the CRB.
  int first_feasible_iterate = -1;
  int subproblem_solves = 0;            // KKT solver runs (Newton or TinySolver)
  int subproblem_failures = 0;          // runs that did not reach a KKT point
  int subproblem_fallbacks = 0;         // Newton -> TinySolver fallbacks (SolveSubproblem)
  int majorization_rejections = 0;      // proximal steps rejected (tau raised)
  int starts = 0;                       // SCA runs (q^0 plus any restarts)
  // The start whose result was returned (0: q^0; crb_history_m2 is always
  // the run from q^0, as in the letter's Fig. 2).
  int best_start = 0;
};

class ScaOptimizer {
 public:
  ScaOptimizer(const Scenario& scenario, const ScaOptions& options);

  // Solves the slot problem from q^0 = previous positions. Never throws and
  // never returns NaN: an infeasible slot returns the least-violation point
  // with summary->feasible = false.
  UavPair Solve(const SlotProblem& problem, ScaSummary* summary) const;

  const ScaOptions& options() const { return options_; }

 private:
  UavPair SolveImpl(const SlotProblem& problem, ScaSummary* summary) const;

  Scenario scenario_;
  ScaOptions options_;
  // Checked once here, reported at every Solve (kInvalidInput).
  bool options_valid_ = false;
  std::string options_why_;
  // The scenario's constants of every slot's SlotEvaluator.
  SlotModel model_;
};

}  // namespace bisac

#endif  // BISAC_CORE_SCA_OPTIMIZER_H_
