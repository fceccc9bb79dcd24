// The infeasibility policies (core/infeasible_policy.h; SPEC section 5,
// "Infeasibility policy") on constructed slots whose robust SNR disc is out
// of reach, checked from first principles: the channel gain of
// core/channel.h at d = sqrt(r^2 + H1^2) and SPEC section 4's closed form
// worst-case SNR = Pt (|h_hat| - eps)^2 / sigma_c^2, not SlotEvaluator.
#include "core/infeasible_policy.h"

#include <cmath>

#include <gtest/gtest.h>

#include "core/channel.h"
#include "core/sca_optimizer.h"
#include "core/scenario.h"
#include "core/slot_problem.h"

namespace bisac {
namespace {

constexpr double kTol = 1e-9;  // the contract's relative feasibility tolerance

double NormAt(const Scenario& s, double r_m) {
  const ChannelModel ch(s);
  return std::sqrt(ch.Gain(std::sqrt(r_m * r_m + s.altitude1_m * s.altitude1_m)));
}

// gamma_c = 40 dB with eps set so that even the zenith misses the robust
// constraint by 10 % of the worst-case amplitude: |h(0)| = eps + 0.9 sqrt(t).
// UAV-1 starts 4 m from u_hat, so least_violation holds it over u_hat.
SlotProblem ZenithMisses(const Scenario& s) {
  SlotProblem p;
  p.u_hat = Vec2(0.0, 0.0);
  p.max_step_m = 10.0;
  p.min_separation_m = 40.0;
  p.snr_threshold_db = 40.0;
  const ChannelModel ch(s);
  const double sqrt_t = std::sqrt(DbToLinear(40.0) * ch.comm_noise_w() / ch.tx_power_w());
  p.eps = NormAt(s, 0.0) - 0.9 * sqrt_t;
  p.previous = {Vec2(4.0, 0.0), Vec2(-10.0, 60.0)};
  return p;
}

UavPair SolveWith(const Scenario& base, InfeasiblePolicy policy, const SlotProblem& p,
                  ScaSummary* sum) {
  Scenario s = base;
  s.infeasible_policy = policy;
  return ScaOptimizer(s, ScaOptions::FromScenario(s)).Solve(p, sum);
}

// Mobility and separation (the constraints that can be met) hold, and the
// slot is flagged with the robust SNR as the unmet constraint, by r = |q1 -
// u_hat| (the disc is empty: the violation is the distance itself).
void ExpectFlaggedAndSafe(const SlotProblem& p, const UavPair& q, const ScaSummary& sum) {
  EXPECT_LE((q.q1 - p.previous.q1).norm(), p.max_step_m * (1 + kTol));
  EXPECT_LE((q.q2 - p.previous.q2).norm(), p.max_step_m * (1 + kTol));
  EXPECT_GE((q.q1 - q.q2).norm(), p.min_separation_m * (1 - kTol));
  EXPECT_FALSE(sum.feasible);
  EXPECT_EQ(sum.termination, ScaTermination::kInfeasible);
  EXPECT_EQ(sum.unmet, SlotConstraint::kSnr);
  EXPECT_NEAR(sum.max_violation_m, (q.q1 - p.u_hat).norm(), 1e-9);
}

// Solves ZenithMisses(s) with the policy and checks ExpectFlaggedAndSafe.
UavPair SolveFlagged(const Scenario& s, InfeasiblePolicy policy, SlotProblem* p) {
  *p = ZenithMisses(s);
  ScaSummary sum;
  const UavPair q = SolveWith(s, policy, *p, &sum);
  ExpectFlaggedAndSafe(*p, q, sum);
  return q;
}

TEST(InfeasiblePolicy, LeastViolationHoldsUavOneOverTarget) {
  const Scenario s;
  SlotProblem p;
  const UavPair q = SolveFlagged(s, InfeasiblePolicy::kLeastViolation, &p);
  EXPECT_NEAR((q.q1 - p.u_hat).norm(), 0.0, 1e-9);
}

TEST(InfeasiblePolicy, RelaxedThresholdKeepsWorstCaseWithinMargin) {
  const Scenario s;  // infeasible_margin_db = 1
  SlotProblem p;
  const UavPair q = SolveFlagged(s, InfeasiblePolicy::kRelaxedThreshold, &p);
  const double r = (q.q1 - p.u_hat).norm();
  // The best worst-case amplitude is at the zenith; the result keeps it
  // within 1 dB (rounding: the relaxed disc is met to 1e-9 relative).
  const double best = NormAt(s, 0.0) - p.eps;
  const double got = NormAt(s, r) - p.eps;
  EXPECT_GE(20.0 * std::log10(got / best), -1.0 - 1e-6);
  // And leaves the zenith: the 1 dB buys a horizontal distance of metres.
  EXPECT_GT(r, 1.0);
}

TEST(InfeasiblePolicy, DistanceSlackStaysWithinSlackOfLeastViolation) {
  Scenario s;
  s.infeasible_slack_m = 6.0;
  SlotProblem p;
  const UavPair q = SolveFlagged(s, InfeasiblePolicy::kDistanceSlack, &p);
  const double r = (q.q1 - p.u_hat).norm();
  EXPECT_LE(r, 6.0 * (1 + 1e-6));
  // The CRB falls with r over [0, H/sqrt 2] for this geometry, so the SCA
  // goes to the edge of the slack.
  EXPECT_GT(r, 6.0 * (1 - 1e-3));
}

TEST(InfeasiblePolicy, NominalMeetsTheNonRobustConstraint) {
  const Scenario s;
  SlotProblem p;
  const UavPair q = SolveFlagged(s, InfeasiblePolicy::kNominal, &p);
  const ChannelModel ch(s);
  const double sqrt_t = std::sqrt(DbToLinear(40.0) * ch.comm_noise_w() / ch.tx_power_w());
  EXPECT_GE(NormAt(s, (q.q1 - p.u_hat).norm()), sqrt_t * (1 - 1e-9));
  EXPECT_GT((q.q1 - p.u_hat).norm(), 5.0);
}

TEST(InfeasiblePolicy, RelaxedPoliciesLowerTheCrbAndAreDeterministic) {
  const Scenario s;
  const SlotProblem p = ZenithMisses(s);
  ScaSummary lv;
  SolveWith(s, InfeasiblePolicy::kLeastViolation, p, &lv);
  for (InfeasiblePolicy policy : {InfeasiblePolicy::kRelaxedThreshold, InfeasiblePolicy::kNominal,
                                  InfeasiblePolicy::kDistanceSlack}) {
    SCOPED_TRACE(std::string(ToString(policy)));
    ScaSummary a, b;
    const UavPair qa = SolveWith(s, policy, p, &a);
    const UavPair qb = SolveWith(s, policy, p, &b);
    EXPECT_EQ(qa.q1, qb.q1);
    EXPECT_EQ(qa.q2, qb.q2);
    EXPECT_LT(a.crb_m2, lv.crb_m2);
  }
}

TEST(InfeasiblePolicy, FeasibleSlotsAreUntouched) {
  const Scenario s;
  SlotProblem p = ZenithMisses(s);
  p.eps = 0.0;  // 40 dB nominal: a disc of tens of metres
  ScaSummary lv;
  const UavPair q_lv = SolveWith(s, InfeasiblePolicy::kLeastViolation, p, &lv);
  ASSERT_TRUE(lv.feasible);
  for (InfeasiblePolicy policy : {InfeasiblePolicy::kRelaxedThreshold, InfeasiblePolicy::kNominal,
                                  InfeasiblePolicy::kDistanceSlack}) {
    ScaSummary sum;
    const UavPair q = SolveWith(s, policy, p, &sum);
    EXPECT_EQ(q.q1, q_lv.q1);
    EXPECT_EQ(q.q2, q_lv.q2);
    EXPECT_TRUE(sum.feasible);
  }
}

TEST(InfeasiblePolicy, NamesRoundTrip) {
  for (InfeasiblePolicy policy : {InfeasiblePolicy::kLeastViolation,
                                  InfeasiblePolicy::kRelaxedThreshold, InfeasiblePolicy::kNominal,
                                  InfeasiblePolicy::kDistanceSlack}) {
    InfeasiblePolicy back = InfeasiblePolicy::kLeastViolation;
    ASSERT_TRUE(FromString(ToString(policy), &back));
    EXPECT_EQ(back, policy);
  }
  InfeasiblePolicy v;
  EXPECT_FALSE(FromString("lenient", &v));
}

}  // namespace
}  // namespace bisac
