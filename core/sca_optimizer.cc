// Successive convex approximation for the per-slot problem (SPEC section 5;
// the letter's eq. 28-36 and Algorithm 1), read top-down:
//
//   Solve                      the slot: plan, runs, result and summary
//     LeastViolationPlan       infeasible slots (least_violation_plan.h),
//     RelaxedSnrProblem          and what the policy enforces there
//                                (infeasible_policy.h)
//     ScaRun::Run              Algorithm 1 from one start:
//       ScaRun::Step             one iteration k:
//         ScaSlot::Linearize       constraints at q^k (eq. 23c, 35; SPEC 4)
//         SetSurrogate             objective model (eq. 28 + curvature,
//                                  sca_surrogate.h)
//         SolveSubproblem          Problem 2 (eq. 36) by its KKT system
//                                  (sca_subproblem.h)
//         Accept                   majorization on the true objective
//       stop                     |F^{k+1} - F^k| <= eta |F^k| or k = k_max
//     RestartCandidates        basin check, then restarts (sca_starts.h)
//
// The objective f is the slot's (SlotEvaluator::Crb: the CRB, eq. 24, or
// with prior information trace((A + P)^-1)). Iteration k works with
// F = f / f(q^k) (normalized at every iterate, so tolerances and tau mean the
// same at any CRB level, and a near-singular start with f ~1e30 does not
// distort later iterations); tau is carried across iterations in these
// units. Only points meeting every enforced constraint to 1e-11 relative are
// accepted, so the best accepted iterate meets them far better than the
// contract's 1e-9. docs/optimizer.md has the design and its measurements.
#include "core/sca_optimizer.h"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <exception>
#include <limits>
#include <optional>
#include <sstream>
#include <utility>
#include <vector>

#include "core/least_violation_plan.h"
#include "core/sca_slot.h"
#include "core/sca_starts.h"
#include "core/sca_subproblem.h"
#include "core/sca_surrogate.h"
#include "core/scientific_format.h"

namespace bisac {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

struct RunResult {
  bool found_feasible = false;
  UavPair best;
  double best_crb = kInf;
  bool converged = false;
  int iterations = 0;
  std::vector<double> history;
  int first_feasible = -1;
};

// An SCA iterate q^k with the objective's derivatives in scaled units.
struct Iterate {
  UavPair q;
  Vec4 x = Vec4::Zero();
  double f = kInf;
  Vec4 J_f_x = Vec4::Zero();
  Mat4 H_f_x = Mat4::Zero();  // only for the Hessian surrogate
  bool feasible = false;      // meets the enforced constraints
  double model_change = 0.0;  // the surrogate's change g^T d + 1/2 d^T B d at the step to here
};

// Algorithm 1 from one start on one slot.
class ScaRun {
 public:
  ScaRun(const ScaSlot& slot, const ScaOptions& options, ScaSummary* summary)
      : slot_(slot), opt_(options), sum_(summary),
        letter_(options.surrogate == ScaSurrogate::kLetter),
        hessian_(!letter_ && options.curvature == ScaCurvature::kHessian) {}

  RunResult Run(const UavPair& start) const;

 private:
  Iterate At(const UavPair& q) const;
  void TrialAt(const UavPair& q, Iterate* it) const;
  bool Complete(Iterate* it) const;
  bool Start(const UavPair& start, RunResult* res, Iterate* it) const;
  bool Step(const Iterate& it, double* tau, KktVector* warm, Iterate* next) const;
  SubproblemSolution SolveLetter(ConvexSubproblem sp, const Iterate& it,
                                 const KktVector& warm) const;
  double NextTau(double tau, const Iterate& it, const Iterate& next) const;
  void Record(const Iterate& it, RunResult* res) const;

  const ScaSlot& slot_;
  const ScaOptions& opt_;
  ScaSummary* const sum_;
  const bool letter_;
  const bool hessian_;
};

Iterate ScaRun::At(const UavPair& q) const {
  Iterate it;
  it.q = q;
  it.x = slot_.ToScaled(q);
  it.f = slot_.Objective(q, &it.J_f_x, hessian_ ? &it.H_f_x : nullptr);
  it.feasible = slot_.EnforcedFeasible(q);
  return it;
}

// A trial point that ScaSlot::Repair has certified (it meets the enforced
// constraints to kScaAcceptRelTol): the objective value only; the
// derivatives are paid for once the step is accepted (Complete), which
// overwrites *it's stale ones (written in place: no Iterate built and copied
// per trial).
void ScaRun::TrialAt(const UavPair& q, Iterate* it) const {
  it->q = q;
  it->x = slot_.ToScaled(q);
  it->f = slot_.Objective(q, nullptr, nullptr);
  it->feasible = true;
  it->model_change = 0.0;
}

// The derivatives of an accepted trial point (its f stays the value the
// step was accepted on); false when they are not finite.
bool ScaRun::Complete(Iterate* it) const {
  const double f = slot_.Objective(it->q, &it->J_f_x, hessian_ ? &it->H_f_x : nullptr);
  return std::isfinite(f) && std::isfinite(it->f) && it->J_f_x.allFinite();
}

void ScaRun::Record(const Iterate& it, RunResult* res) const {
  if (!it.feasible || !(it.f < res->best_crb)) return;
  res->found_feasible = true;
  res->best = it.q;
  res->best_crb = it.f;
}

// q^0, moved off a singular geometry if needed (sca_starts.h). False when no
// run is possible.
bool ScaRun::Start(const UavPair& start, RunResult* res, Iterate* it) const {
  *it = At(start);
  res->history.push_back(it->f);
  Record(*it, res);
  if (res->found_feasible) res->first_feasible = 0;
  if (!NearSingular(it->f, it->J_f_x)) return true;
  UavPair q = start;
  if (!LeaveSingularStart(slot_, &q) && !std::isfinite(it->f)) return false;
  *it = At(q);
  Record(*it, res);  // not an SCA iterate: no history
  return true;
}

// The letter's linear objective, reached by continuation in tau (|g|,
// 1e-2 |g|, 1e-4 |g|, 1e-6 |g|), each stage warm-started from the previous
// one: the first is a well-posed projection, and the KKT solves stay near
// their solutions (from y = 0 with a vanishing tau the iteration can stall
// where the Lagrangian is concave).
SubproblemSolution ScaRun::SolveLetter(ConvexSubproblem sp, const Iterate& it,
                                       const KktVector& warm) const {
  const Vec4 g = it.J_f_x / it.f;
  KktVector v = warm;
  SubproblemSolution sol;
  for (double factor : {1.0, 1e-2, 1e-4, 1e-6}) {
    SetSurrogate(g, Mat4::Zero(), factor * g.norm(), &sp);
    sol = SolveSubproblem(sp, v, opt_.subproblem_solver, &sum_->subproblem_solves,
                          &sum_->subproblem_fallbacks);
    v = sol.v;
  }
  return sol;
}

// One iteration: linearize at q^k, solve the subproblem, and accept the
// step when the surrogate majorizes F there (and, from a feasible q^k, F
// does not increase); else raise tau and solve again. False: no step. The
// proximal step's derivatives at q^{k+1} are left to the caller (Complete),
// which needs them only when the run goes on.
bool ScaRun::Step(const Iterate& it, double* tau, KktVector* warm, Iterate* next) const {
  // The constraints at q^k; each attempt below rewrites the objective terms
  // (SetSurrogate sets g and B whole), so one copy serves them all.
  ConvexSubproblem sp = slot_.Linearize(it.q);
  const Vec4 g = it.J_f_x / it.f;
  const Mat4 hess_plus =
      hessian_ ? PositivePart(it.H_f_x / it.f, slot_.num_vars()) : Mat4::Zero();
  int failures = 0;
  for (int attempt = 0; attempt < (letter_ ? 1 : 60); ++attempt) {
    warm->head<kScaMaxVars>() = it.x;
    SubproblemSolution sol;
    if (letter_) {
      sol = SolveLetter(sp, it, *warm);
    } else {
      SetSurrogate(g, hess_plus, *tau, &sp);
      sol = SolveSubproblem(sp, *warm, opt_.subproblem_solver, &sum_->subproblem_solves,
                            &sum_->subproblem_fallbacks);
    }
    if (!sol.ok) ++sum_->subproblem_failures;
    // The letter needs the subproblem's minimizer; the proximal step is
    // guarded by feasibility and majorization on the true functions, so an
    // inexact KKT point is still a valid candidate there.
    const bool usable = sol.x.allFinite() && (sol.ok || (!letter_ && sol.kkt_residual < 1.0));
    UavPair q_new = slot_.ToPair(sol.x);
    if (!usable || !slot_.Repair(&q_new)) {
      if (++failures >= 3 || letter_) return false;
      *tau *= 2.0;
      continue;
    }
    TrialAt(q_new, next);
    if (letter_) {
      const bool finite = Complete(next);
      if (finite) *warm = sol.v;
      return finite;
    }
    const double f_ratio = next->f / it.f;
    const double model_change = sp.ModelChange(next->x - it.x);
    if (std::isfinite(next->f) && Majorized(model_change, f_ratio) &&
        (!it.feasible || f_ratio <= 1.0)) {
      next->model_change = model_change;
      *warm = sol.v;
      return true;
    }
    ++sum_->majorization_rejections;
    *tau *= hessian_ ? 4.0 : 2.0;
  }
  return false;
}

// The next trial tau in the units of F_{k+1}. Hessian curvature: the
// accepted tau over 16 when the step lowered F at least as much as the model
// promised, else over 4 (the proximal term fades and the step becomes
// Newton's; docs/optimizer.md, "Initial tau"). Identity: the Barzilai-Borwein curvature of the step,
// s^T y / s^T s, clamped to [tau/64, tau/2]. The majorization loop raises it
// again where needed.
double ScaRun::NextTau(double tau, const Iterate& it, const Iterate& next) const {
  tau *= it.f / next.f;  // the same curvature in the new units
  const Vec4 g = next.J_f_x / next.f;
  if (hessian_) {
    // The step lowered F by at least what the model promised (the model
    // was conservative): a sixteenth, else a quarter.
    const double realized = (next.f / it.f - 1.0) / next.model_change;
    const double fade = realized >= 1.0 ? 1.0 / 16.0 : 0.25;
    return std::max(fade * tau, 1e-9 * g.norm());
  }
  const Vec4 step = next.x - it.x;
  const double tau_bb = step.dot((next.J_f_x - it.J_f_x) / next.f) /
                        std::max(step.squaredNorm(), 1e-300);
  const double lo = tau / 64.0, hi = 0.5 * tau;
  tau = std::isfinite(tau_bb) && tau_bb > 0.0 ? std::clamp(tau_bb, lo, hi) : hi;
  return std::max(tau, 1e-12 * g.norm());
}

RunResult ScaRun::Run(const UavPair& start) const {
  RunResult res;
  res.history.reserve(static_cast<std::size_t>(opt_.max_iterations) + 1);
  Iterate it;
  if (!Start(start, &res, &it)) return res;
  const Vec4 g0 = it.J_f_x / it.f;
  double tau = hessian_ ? opt_.initial_tau_fraction * g0.norm() : g0.norm();
  tau = std::max(tau, 1e-300);
  KktVector warm = KktVector::Zero();
  Iterate next;  // every trial's fields are written by Step (TrialAt, Complete)
  for (int k = 0; k < opt_.max_iterations; ++k) {
    if (!it.J_f_x.allFinite() || !(it.f > 0.0) || !std::isfinite(it.f)) break;
    if (it.J_f_x.norm() == 0.0) {
      res.converged = true;
      break;
    }
    if (!Step(it, &tau, &warm, &next)) {
      res.converged = it.feasible;  // no further decrease is possible
      break;
    }
    ++res.iterations;
    res.history.push_back(next.f);
    Record(next, &res);
    if (next.feasible && res.first_feasible < 0) {
      res.first_feasible = static_cast<int>(res.history.size()) - 1;
    }
    // Stopping (Algorithm 1): |F^{k+1} - F^k| <= eta |F^k| between two
    // iterates meeting the enforced constraints.
    const bool small_change = std::abs(next.f - it.f) <= opt_.rel_tolerance * std::abs(it.f);
    if (next.feasible && it.feasible && small_change) {
      res.converged = true;
      break;
    }
    // The run goes on from q^{k+1}: its derivatives (the letter's step has
    // them already). Not finite (overflow at a near-singular point): stop.
    if (!letter_ && !Complete(&next)) {
      res.converged = next.feasible;
      break;
    }
    tau = NextTau(tau, it, next);
    it = next;
  }
  return res;
}

UavPair SafePrevious(const SlotProblem& p) {
  UavPair q = p.previous;
  if (!q.q1.allFinite()) q.q1 = Vec2::Zero();
  if (!q.q2.allFinite()) q.q2 = Vec2::Zero();
  return q;
}

// q^0: previous positions of the free UAVs, the held ones as planned.
UavPair StartOf(const SlotPlan& plan, const SlotProblem& p) {
  UavPair q = plan.fixed;
  if (plan.free[0]) q.q1 = p.previous.q1;
  if (plan.free[1]) q.q2 = p.previous.q2;
  return q;
}

}  // namespace

std::string_view ToString(ScaTermination t) {
  switch (t) {
    case ScaTermination::kConverged: return "converged";
    case ScaTermination::kMaxIterations: return "max_iterations";
    case ScaTermination::kInfeasible: return "infeasible";
    case ScaTermination::kInvalidInput: return "invalid_input";
  }
  return "unknown";
}

// The numbers as std::to_chars(..., scientific, 6) writes them, by
// AppendScientific6 at a tenth of its cost. Appended piece by piece into one
// reserved buffer (no temporaries).
std::string ScaSummary::Message() const {
  if (termination == ScaTermination::kInvalidInput) return input_error;
  std::string m;
  m.reserve(160);
  m += "sca ";
  m += ToString(surrogate);
  m += ": ";
  m += ToString(termination);
  m += " after ";
  m += std::to_string(iterations);
  m += " iterations";
  if (!crb_history_m2.empty()) {
    m += ", CRB ";
    AppendScientific6(crb_history_m2.front(), &m);
    m += " -> ";
    AppendScientific6(crb_m2, &m);
    m += " m^2";
  }
  if (!feasible) {
    m += ", unmet ";
    m += ToString(unmet);
    m += " by ";
    AppendScientific6(max_violation_m, &m);
    m += " m";
  }
  if (starts > 1) {
    m += ", ";
    m += std::to_string(starts);
    m += " starts";
  }
  return m;
}

ScaOptions ScaOptions::FromScenario(const Scenario& s) {
  ScaOptions o;
  o.surrogate = s.sca_surrogate;
  o.max_iterations = s.sca_max_iterations;
  o.rel_tolerance = s.sca_rel_tolerance;
  o.infeasible.policy = s.infeasible_policy;
  o.infeasible.margin_db = s.infeasible_margin_db;
  o.infeasible.slack_m = s.infeasible_slack_m;
  return o;
}

bool ScaOptions::IsValid(std::string* why) const {
  auto fail = [why](const std::string& msg) {
    if (why != nullptr) *why = msg;
    return false;
  };
  auto num = [](double v) {
    std::ostringstream os;
    os.precision(17);
    os << v;
    return os.str();
  };
  if (surrogate != ScaSurrogate::kLetter && surrogate != ScaSurrogate::kProximal) {
    return fail("surrogate = " + std::to_string(static_cast<int>(surrogate)) +
                ": must be letter or proximal");
  }
  if (max_iterations < 1) {
    return fail("max_iterations = " + std::to_string(max_iterations) +
                ": must be an integer >= 1");
  }
  if (!std::isfinite(rel_tolerance) || !(rel_tolerance > 0.0) || !(rel_tolerance < 1.0)) {
    return fail("rel_tolerance = " + num(rel_tolerance) +
                ": must lie in the open interval (0, 1)");
  }
  if (max_restarts < 0) {
    return fail("max_restarts = " + std::to_string(max_restarts) +
                ": must be an integer >= 0");
  }
  if (curvature != ScaCurvature::kHessian && curvature != ScaCurvature::kIdentity) {
    return fail("curvature = " + std::to_string(static_cast<int>(curvature)) +
                ": must be hessian or identity");
  }
  if (subproblem_solver != SubproblemSolver::kNewton &&
      subproblem_solver != SubproblemSolver::kCeresTinySolver) {
    return fail("subproblem_solver = " + std::to_string(static_cast<int>(subproblem_solver)) +
                ": must be newton or ceres_tiny_solver");
  }
  if (!std::isfinite(initial_tau_fraction) || !(initial_tau_fraction > 0.0)) {
    return fail("initial_tau_fraction = " + num(initial_tau_fraction) +
                ": must be a finite number > 0");
  }
  if (!std::isfinite(infeasible.margin_db) || !(infeasible.margin_db >= 0.0)) {
    return fail("infeasible.margin_db = " + num(infeasible.margin_db) +
                ": must be a finite number >= 0 [dB]");
  }
  if (!std::isfinite(infeasible.slack_m) || !(infeasible.slack_m >= 0.0)) {
    return fail("infeasible.slack_m = " + num(infeasible.slack_m) +
                ": must be a finite number >= 0 [m]");
  }
  return true;
}

ScaOptimizer::ScaOptimizer(const Scenario& scenario, const ScaOptions& options)
    : scenario_(scenario), options_(options), model_(scenario) {
  options_valid_ = options_.IsValid(&options_why_);
}

UavPair ScaOptimizer::Solve(const SlotProblem& problem, ScaSummary* summary) const {
  ScaSummary local;
  ScaSummary* sum = summary != nullptr ? summary : &local;
  {
    // Every field reset; the history keeps its capacity for a caller that
    // reuses its summary.
    std::vector<double> history = std::move(sum->crb_history_m2);
    *sum = ScaSummary();
    history.clear();
    sum->crb_history_m2 = std::move(history);
  }
  UavPair result = SafePrevious(problem);
  try {
    result = SolveImpl(problem, sum);
  } catch (const std::exception& e) {
    sum->termination = ScaTermination::kInvalidInput;
    sum->feasible = false;
    sum->input_error = std::string("internal error: ") + e.what();
    result = SafePrevious(problem);
  } catch (...) {
    sum->termination = ScaTermination::kInvalidInput;
    sum->feasible = false;
    sum->input_error = "internal error: unknown exception";
    result = SafePrevious(problem);
  }
  return result;
}

namespace {

// The runs of one slot: from q^0, from the plan's constructive point when
// q^0's run met no constraint set, and the proximal restarts after the basin
// check. Fills the run statistics of *sum; returns the best run.
RunResult RunStarts(const ScaSlot& slot, const ScaOptions& opt, const UavPair& start,
                    ScaSummary* sum) {
  const ScaRun run(slot, opt, sum);
  RunResult best = run.Run(start);
  sum->starts = 1;
  sum->iterations = best.iterations;
  // Moved, not copied: the summary takes another run's history below only
  // when that run replaced this one (best_start != 0).
  sum->crb_history_m2 = std::move(best.history);
  sum->first_feasible_iterate = best.first_feasible;
  auto consider = [&](RunResult r, bool need_better) {
    ++sum->starts;
    if (r.found_feasible && (!need_better || r.best_crb < best.best_crb)) {
      best = std::move(r);
      sum->best_start = sum->starts - 1;
    }
  };
  if (!best.found_feasible && slot.plan().has_constructive) {
    consider(run.Run(slot.plan().constructive), false);
  }
  // Restarts belong to the proximal scheme; `letter` is the letter's single
  // run from q^0.
  if (best.found_feasible && opt.max_restarts > 0 && opt.surrogate == ScaSurrogate::kProximal) {
    for (const UavPair& s : RestartCandidates(slot, best.best, best.best_crb, best.converged,
                                              opt.rel_tolerance, opt.max_restarts)) {
      consider(run.Run(s), true);
    }
  }
  if (sum->first_feasible_iterate < 0 && best.found_feasible && sum->best_start != 0) {
    // The run from q^0 never met the constraints: report the run whose
    // result is returned (best_start says which).
    sum->iterations = best.iterations;
    sum->crb_history_m2 = std::move(best.history);
    sum->first_feasible_iterate = best.first_feasible;
  }
  return best;
}

// The result's feasibility and termination (the log line is formatted by
// ScaSummary::Message when asked).
void Finish(const SlotEvaluator& ev, const UavPair& result, bool converged,
            ScaSurrogate surrogate, ScaSummary* sum) {
  const SlotViolations v = ev.ViolationsWithoutMargin(result);
  sum->surrogate = surrogate;
  sum->crb_m2 = ev.Crb(result);
  sum->feasible = ev.IsFeasible(result);
  sum->max_violation_m = v.MaxViolation_m();
  sum->unmet = sum->feasible ? SlotConstraint::kNone : v.Worst();
  if (!sum->feasible && sum->unmet == SlotConstraint::kNone) {
    sum->unmet = SlotConstraint::kSnr;  // only the tolerance-free SNR test fails
  }
  sum->termination = !sum->feasible ? ScaTermination::kInfeasible
                     : converged    ? ScaTermination::kConverged
                                    : ScaTermination::kMaxIterations;
}

}  // namespace

UavPair ScaOptimizer::SolveImpl(const SlotProblem& problem, ScaSummary* sum) const {
  std::string why;
  if (!options_valid_ || !IsValid(problem, &why)) {
    sum->surrogate = options_.surrogate;
    sum->termination = ScaTermination::kInvalidInput;
    sum->feasible = false;
    sum->input_error = "invalid input: " + (options_valid_ ? why : options_why_);
    return SafePrevious(problem);
  }
  // The SNR disc's boundary only where UAV-1 can reach it (slot_problem.h).
  const SlotEvaluator ev(model_, problem, SnrDiscExtent::kWithinReach);
  // The SCA enforces the policy's constraints; the result is judged (and
  // flagged) against the original ones in Finish.
  SlotPlan plan = LeastViolationPlan(ev);
  std::optional<SlotEvaluator> relaxed;
  if (auto p = RelaxedSnrProblem(scenario_, ev, plan, options_.infeasible)) {
    relaxed.emplace(model_, *p, SnrDiscExtent::kWithinReach);
    plan = LeastViolationPlan(*relaxed);
  }
  const ScaSlot slot(relaxed ? *relaxed : ev, plan, &model_.crb());
  const UavPair start = StartOf(slot.plan(), problem);
  UavPair result = start;
  bool converged = true;
  if (slot.plan().NumFree() == 0) {
    sum->crb_history_m2.push_back(ev.Crb(start));
    sum->first_feasible_iterate = slot.EnforcedFeasible(start) ? 0 : -1;
  } else {
    const RunResult best = RunStarts(slot, options_, start, sum);
    converged = best.converged;
    if (best.found_feasible) {
      result = best.best;
    } else if (slot.plan().has_constructive && slot.EnforcedFeasible(slot.plan().constructive)) {
      result = slot.plan().constructive;
    }
  }
  Finish(ev, result, converged, options_.surrogate, sum);
  return result;
}

}  // namespace bisac
