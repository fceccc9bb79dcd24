#include "core/lookahead_planner.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <random>

#include "core/builtin_planners.h"

namespace bisac {
namespace {

Scenario WithPcrb(Scenario s) {
  s.objective = Objective::kPcrb;
  return s;
}

ScaPlannerOptions GreedyOptions(const LookaheadPlannerOptions& o) {
  ScaPlannerOptions g;
  g.move_uav2 = o.move_uav2;
  g.uav2_start_m = o.uav2_start_m;
  return g;
}

bool SamePair(const UavPair& a, const UavPair& b) { return a.q1 == b.q1 && a.q2 == b.q2; }

// x_hat[n|n-1]; a caller that filled only u_hat (x_pred not at u_hat): u_hat at rest.
State PredictedState(const PlannerContext& c) {
  if (PositionOf(c.x_pred) == c.u_hat) return c.x_pred;
  State x = State::Zero();
  x.head<2>() = c.u_hat;
  return x;
}

// Random-walk starts for UAV-1 (UAV-2 held): each step a uniform point of
// the mobility disc about the previous step's, from a generator seeded by the
// slot (deterministic, no shared state). With UAV-2 held the horizon's
// objective has a basin for each choice of side of the line from u_hat[k] to
// UAV-2 at each step (the legs' bearings 90 degrees apart either way), which
// the warm start and the rollout alone miss (tests/horizon_solver_test.cc).
std::vector<std::vector<UavPair>> RandomWalkStarts(const HorizonProblem& p, int count, int slot) {
  std::mt19937_64 rng(0x9e3779b97f4a7c15ULL ^ static_cast<std::uint64_t>(slot));
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  std::vector<std::vector<UavPair>> starts;
  for (int i = 0; i < count; ++i) {
    std::vector<UavPair> plan(p.num_steps(), p.previous);
    Vec2 q1 = p.previous.q1;
    for (int k = 0; k < p.num_steps(); ++k) {
      const double r = p.max_step_m * std::sqrt(unit(rng)), a = 2.0 * M_PI * unit(rng);
      q1 += r * Vec2(std::cos(a), std::sin(a));
      plan[k].q1 = q1;
    }
    starts.push_back(std::move(plan));
  }
  return starts;
}

}  // namespace

LookaheadPlanner::LookaheadPlanner(const Scenario& scenario, const LookaheadPlannerOptions& options)
    : options_(options),
      horizon_slots_(scenario.horizon_slots),
      pcrb_scenario_(WithPcrb(scenario)),
      greedy_(pcrb_scenario_, GreedyOptions(options)),
      optimizer_(pcrb_scenario_, ScaOptions::FromScenario(pcrb_scenario_)),
      model_(pcrb_scenario_) {}

std::vector<UavPair> LookaheadPlanner::WarmStart(const PlannerContext& c, int k) const {
  std::vector<UavPair> warm;
  const PlannerMemory* memory = c.memory;
  if (memory != nullptr && memory->plan.size() >= 2 && SamePair(memory->plan[0], c.previous)) {
    warm.assign(memory->plan.begin() + 1, memory->plan.end());
  }
  if (warm.empty()) warm.push_back(c.previous);
  warm.resize(k, warm.back());
  if (!options_.move_uav2) {
    for (UavPair& q : warm) q.q2 = c.previous.q2;
  }
  return warm;
}

std::vector<UavPair> LookaheadPlanner::Rollout(const HorizonProblem& p,
                                               const HorizonCovariance& cov) const {
  const int n = p.num_steps();
  std::vector<UavPair> plan(n, p.previous);
  for (int k = 0; k < n; ++k) {
    SlotProblem slot = p.steps[k].enforced;
    slot.previous = k == 0 ? p.previous : plan[k - 1];
    if (!p.move_uav2) slot.previous.q2 = p.previous.q2;
    slot.prior_information = InverseOfPositionBlock(cov.Priors(plan)[k]);
    ScaSummary sca;
    plan[k] = optimizer_.Solve(slot, &sca);
    for (int j = k + 1; j < n; ++j) plan[j] = plan[k];
  }
  return plan;
}

void LookaheadPlanner::Judge(const PlannerContext& c, const UavPair& q,
                             PlannerSummary* summary) const {
  PlannerContext pc = c;
  pc.scenario = &pcrb_scenario_;
  const SlotEvaluator ev(model_, MakeSlotProblem(pc, options_.move_uav2));
  const SlotViolations v = ev.ViolationsWithoutMargin(q);
  summary->feasible = ev.IsFeasible(q);
  summary->unmet = summary->feasible ? SlotConstraint::kNone : v.Worst();
  summary->max_violation_m = v.MaxViolation_m();
}

LookaheadResult LookaheadPlanner::PlanHorizon(const PlannerContext& c, std::vector<UavPair> warm,
                                              PlannerSummary* summary) const {
  LookaheadResult r;
  PlannerContext pc = c;
  pc.scenario = &pcrb_scenario_;
  auto greedy = [&]() {
    r.greedy = true;
    r.objective_m2 = std::numeric_limits<double>::quiet_NaN();
    r.plan = {greedy_.Plan(pc, summary)};
    return r;
  };
  const int k = std::min(horizon_slots_, c.scenario->num_slots - c.slot + 1);
  if (k <= 1) return greedy();
  const HorizonCovariance cov(*c.scenario, PredictPositions(*c.scenario, PredictedState(c), k),
                              c.m_pred);
  if (static_cast<int>(warm.size()) != k) warm = WarmStart(c, k);
  r.problem = MakeHorizonProblem(pc, options_.move_uav2, model_, cov, warm);
  if (!r.problem.first_step_plannable) return greedy();
  std::vector<std::vector<UavPair>> starts = {warm, Rollout(r.problem, cov)};
  if (!options_.move_uav2) {
    for (std::vector<UavPair>& st : RandomWalkStarts(r.problem, options_.random_starts, c.slot)) {
      starts.push_back(std::move(st));
    }
  }
  const HorizonSolution sol = SolveHorizon(r.problem, cov, starts, options_.solver);
  if (!sol.feasible ||
      !SlotEvaluator(model_, r.problem.steps[0].enforced).IsFeasible(sol.plan[0])) {
    return greedy();
  }
  r.plan = sol.plan;
  r.objective_m2 = sol.objective_m2;
  summary->iterations = sol.evaluations;
  summary->crb_history_m2 = {sol.objective_m2};
  Judge(c, r.plan[0], summary);
  return r;
}

UavPair LookaheadPlanner::Plan(const PlannerContext& context, PlannerSummary* summary) const {
  const auto t0 = std::chrono::steady_clock::now();
  const LookaheadResult r = PlanHorizon(context, {}, summary);
  if (context.memory != nullptr) {
    context.memory->plan = r.greedy ? std::vector<UavPair>{} : r.plan;
  }
  summary->solve_time_us =
      std::chrono::duration<double, std::micro>(std::chrono::steady_clock::now() - t0).count();
  return r.plan[0];
}

std::unique_ptr<Planner> MakeLookaheadPlanner(const Scenario& s) {
  return std::make_unique<LookaheadPlanner>(s, LookaheadPlannerOptions{});
}

std::unique_ptr<Planner> MakeLookaheadSemiDynamicF1Planner(const Scenario& s) {
  return std::make_unique<LookaheadPlanner>(s, LookaheadPlannerOptions{false, s.uav2_fixed1_m, {}});
}

std::unique_ptr<Planner> MakeLookaheadSemiDynamicF2Planner(const Scenario& s) {
  return std::make_unique<LookaheadPlanner>(s, LookaheadPlannerOptions{false, s.uav2_fixed2_m, {}});
}

}  // namespace bisac
