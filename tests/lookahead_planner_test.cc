// Tests of the receding-horizon planner (core/lookahead_planner.h; SPEC
// section 6, "lookahead"): K = 1 is the maneuverable (semi-dynamic) scheme
// with objective = pcrb, episode for episode; the horizon is cut at slot N;
// a horizon whose first slot cannot meet the robust SNR requirement follows
// the infeasibility policy there; horizon_slots is checked.
#include "core/lookahead_planner.h"

#include <cmath>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "core/episode.h"
#include "core/infeasible_policy.h"
#include "core/least_violation_plan.h"
#include "core/planner_registry.h"
#include "core/scenario.h"

namespace bisac {
namespace {

void ExpectSameEpisode(const std::vector<SlotRecord>& a, const std::vector<SlotRecord>& b,
                       const std::string& what) {
  ASSERT_EQ(a.size(), b.size());
  for (std::size_t i = 0; i < a.size(); ++i) {
    SCOPED_TRACE(what + ", slot " + std::to_string(a[i].slot));
    EXPECT_EQ(a[i].q.q1, b[i].q.q1);
    EXPECT_EQ(a[i].q.q2, b[i].q.q2);
    EXPECT_EQ(a[i].x_hat, b[i].x_hat);
    EXPECT_EQ(a[i].m_post, b[i].m_post);
    EXPECT_EQ(a[i].eps, b[i].eps);
    EXPECT_EQ(a[i].feasible, b[i].feasible);
    EXPECT_EQ(a[i].sca_iters, b[i].sca_iters);
    EXPECT_EQ(a[i].violation_m, b[i].violation_m);
    EXPECT_EQ(a[i].objective_value, b[i].objective_value);
  }
}

// K = 1 runs the greedy scheme's own code with objective = pcrb: the same
// episodes bit for bit (wall times aside), whatever the scenario's objective.
TEST(LookaheadPlanner, OneSlotHorizonIsTheGreedyPcrbScheme) {
  const std::pair<const char*, const char*> pairs[] = {
      {"lookahead", "maneuverable"},
      {"lookahead_semi_dynamic_f1", "semi_dynamic_f1"},
      {"lookahead_semi_dynamic_f2", "semi_dynamic_f2"}};
  for (const double gamma : {25.0, 38.0}) {
    for (const Objective scenario_objective : {Objective::kCrb, Objective::kPcrb}) {
      Scenario s;
      s.snr_threshold_db = gamma;
      s.horizon_slots = 1;
      s.objective = scenario_objective;
      Scenario greedy_s = s;
      greedy_s.objective = Objective::kPcrb;
      for (const auto& [look, greedy] : pairs) {
        const Episode a(s, SchemeConfig{look}), b(greedy_s, SchemeConfig{greedy});
        for (std::uint64_t trial = 0; trial < 4; ++trial) {
          std::vector<SlotRecord> ra = a.Run(3, trial), rb = b.Run(3, trial);
          if (scenario_objective == Objective::kCrb) {
            // The record's objective_value is the scenario's (crb): compare the rest.
            for (SlotRecord& r : ra) r.objective_value = 0.0;
            for (SlotRecord& r : rb) r.objective_value = 0.0;
          }
          ExpectSameEpisode(ra, rb, std::string(look) + " at " + std::to_string(gamma));
        }
      }
    }
  }
}

PlannerContext ContextOf(const Scenario& s, const SlotRecord& rec, const UavPair& previous) {
  PlannerContext c;
  c.slot = rec.slot;
  c.u_hat = PositionOf(rec.x_pred);
  c.x_pred = rec.x_pred;
  c.m_pred = rec.m_pred;
  c.eps = rec.eps;
  c.previous = previous;
  c.scenario = &s;
  return c;
}

TEST(LookaheadPlanner, HorizonIsCutAtTheLastSlot) {
  Scenario s;
  s.horizon_slots = 5;
  const LookaheadPlanner planner(s, LookaheadPlannerOptions{});
  const std::vector<SlotRecord> recs = Episode(s, SchemeConfig{"lookahead"}).Run(1, 0);
  for (int n = s.num_slots - 6; n <= s.num_slots; ++n) {
    const PlannerContext c = ContextOf(s, recs[n - 1], recs[n - 2].q);
    PlannerSummary summary;
    const LookaheadResult r = planner.PlanHorizon(c, {}, &summary);
    const int expected = std::min(5, s.num_slots - n + 1);
    if (expected == 1) {
      EXPECT_TRUE(r.greedy) << n;
    } else if (!r.greedy) {
      EXPECT_EQ(static_cast<int>(r.plan.size()), expected) << n;
      EXPECT_EQ(r.problem.num_steps(), expected) << n;
    }
  }
}

// A slot whose robust SNR disc is out of UAV-1's reach (gamma_c 42 dB, UAV-1
// 150 m from u_hat): the horizon's first step follows the policy. Under
// relaxed_threshold q[n] meets the relaxed requirement (and is flagged
// against the original one, as the greedy scheme flags it); under
// least_violation the slot is the greedy solve's (UAV-1 held at the point of
// least violation), bit for bit.
TEST(LookaheadPlanner, InfeasibleFirstSlotFollowsThePolicy) {
  for (const InfeasiblePolicy policy :
       {InfeasiblePolicy::kRelaxedThreshold, InfeasiblePolicy::kLeastViolation}) {
    Scenario s;
    s.snr_threshold_db = 42.0;
    s.infeasible_policy = policy;
    s.horizon_slots = 5;
    const std::vector<SlotRecord> recs = Episode(s, SchemeConfig{"maneuverable"}).Run(2, 0);
    const SlotRecord& rec = recs[4];
    const Vec2 u = PositionOf(rec.x_pred);
    const UavPair previous{u + Vec2(150.0, 0.0), u + Vec2(0.0, 60.0)};
    const PlannerContext c = ContextOf(s, rec, previous);
    const LookaheadPlanner planner(s, LookaheadPlannerOptions{});
    PlannerSummary summary, greedy_summary;
    const LookaheadResult r = planner.PlanHorizon(c, {}, &summary);
    Scenario pcrb = s;
    pcrb.objective = Objective::kPcrb;
    PlannerContext gc = c;
    gc.scenario = &pcrb;
    const UavPair greedy = CreatePlanner("maneuverable", pcrb)->Plan(gc, &greedy_summary);
    EXPECT_FALSE(summary.feasible);
    EXPECT_EQ(summary.unmet, SlotConstraint::kSnr);
    EXPECT_EQ(greedy_summary.unmet, SlotConstraint::kSnr);
    const SlotModel model(pcrb);
    const SlotProblem original = MakeSlotProblem(gc, true);
    const SlotEvaluator ev(model, original);
    const SlotPlan plan = LeastViolationPlan(ev);
    ASSERT_TRUE(plan.snr_held);
    InfeasiblePolicyOptions o;
    o.policy = policy;
    o.margin_db = s.infeasible_margin_db;
    const std::optional<SlotProblem> relaxed = RelaxedSnrProblem(pcrb, ev, plan, o);
    if (policy == InfeasiblePolicy::kRelaxedThreshold) {
      ASSERT_TRUE(relaxed.has_value());
      ASSERT_FALSE(r.greedy);  // planned ahead, under the relaxed requirement at k = 0
      EXPECT_TRUE(SlotEvaluator(model, *relaxed).IsFeasible(r.plan[0]));
      EXPECT_EQ(r.problem.steps[0].enforced.snr_threshold_db, relaxed->snr_threshold_db);
    } else {
      EXPECT_FALSE(relaxed.has_value());
      EXPECT_TRUE(r.greedy);
      EXPECT_EQ(r.plan[0].q1, greedy.q1);
      EXPECT_EQ(r.plan[0].q2, greedy.q2);
      EXPECT_EQ(r.plan[0].q1, plan.fixed.q1);  // held at the least-violation point
    }
  }
}

TEST(LookaheadPlanner, HorizonSlotsIsChecked) {
  std::string why;
  Scenario s;
  for (const int bad : {0, 21, -3}) {
    s.horizon_slots = bad;
    EXPECT_FALSE(s.IsValid(&why));
    EXPECT_EQ(why, "horizon_slots = " + std::to_string(bad) + ": must be an integer in [1, 20]");
  }
  s.horizon_slots = 20;
  EXPECT_TRUE(s.IsValid(&why)) << why;
}

TEST(LookaheadPlanner, RegisteredWithTheirFixedPlacements) {
  ASSERT_NE(FindPlanner("lookahead"), nullptr);
  EXPECT_EQ(FindPlanner("lookahead")->fixed, "none");
  EXPECT_EQ(FindPlanner("lookahead_semi_dynamic_f1")->fixed, "f1");
  EXPECT_EQ(FindPlanner("lookahead_semi_dynamic_f2")->fixed, "f2");
  Scenario s;
  const auto p = CreatePlanner("lookahead_semi_dynamic_f2", s);
  EXPECT_EQ(p->Start(s).q2, s.uav2_fixed2_m);
}

}  // namespace
}  // namespace bisac
