// The infeasibility policies (core/infeasible_policy.h; SPEC section 5,
// "Infeasibility policy") on constructed slots whose robust SNR disc is out
// of reach, checked from first principles: the channel gain of
// core/channel.h at d = sqrt(r^2 + H1^2) and SPEC section 4's closed form
// worst-case SNR = Pt (|h_hat| - eps)^2 / sigma_c^2, not SlotEvaluator.
#include "core/infeasible_policy.h"

#include <algorithm>
#include <cmath>
#include <random>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "core/channel.h"
#include "core/episode.h"
#include "core/least_violation_plan.h"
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

// The feasibility boundary: ZenithMisses with eps lowered until the zenith
// meets the robust constraint with 0.5 dB to spare (feasible, disc radius of
// a few metres). relaxed_threshold enforces min(gamma_c, Gamma_best - 1 dB),
// Gamma_best the best reachable worst-case SNR (SPEC section 4's closed
// form): here 0.5 dB below gamma_c, so UAV-1 leaves the tiny disc and the slot
// is flagged, missing gamma_c by at most 0.5 dB; least_violation meets the
// constraint inside the disc.
SlotProblem ZenithMeetsBy(const Scenario& s, double spare_db) {
  SlotProblem p = ZenithMisses(s);
  const ChannelModel ch(s);
  const double sqrt_t = std::sqrt(DbToLinear(40.0) * ch.comm_noise_w() / ch.tx_power_w());
  p.eps = NormAt(s, 0.0) - sqrt_t * std::pow(10.0, spare_db / 20.0);
  return p;
}

double WorstCaseSnrDb(const Scenario& s, double r_m, double eps) {
  const ChannelModel ch(s);
  const double a = NormAt(s, r_m) - eps;
  return 10.0 * std::log10(a * a * ch.tx_power_w() / ch.comm_noise_w());
}

TEST(InfeasiblePolicy, RelaxedThresholdRelaxesSlotsMetWithLessThanItsMargin) {
  const Scenario s;  // infeasible_margin_db = 1
  const SlotProblem p = ZenithMeetsBy(s, 0.5);
  ScaSummary lv, rt;
  const UavPair q_lv = SolveWith(s, InfeasiblePolicy::kLeastViolation, p, &lv);
  const UavPair q_rt = SolveWith(s, InfeasiblePolicy::kRelaxedThreshold, p, &rt);
  ASSERT_TRUE(lv.feasible) << lv.Message();
  const double r_lv = (q_lv.q1 - p.u_hat).norm(), r_rt = (q_rt.q1 - p.u_hat).norm();
  EXPECT_GE(WorstCaseSnrDb(s, r_lv, p.eps), 40.0 - 1e-6);
  EXPECT_FALSE(rt.feasible);
  EXPECT_EQ(rt.unmet, SlotConstraint::kSnr);
  EXPECT_GT(rt.max_violation_m, 0.0);
  const double worst = WorstCaseSnrDb(s, r_rt, p.eps);
  EXPECT_LT(worst, 40.0);
  EXPECT_GE(worst, 40.0 - 0.5 - 1e-6);  // Gamma_best - 1 dB = gamma_c - 0.5 dB
  EXPECT_GT(r_rt, r_lv + 1.0);          // the 0.5 dB buys metres of geometry
  EXPECT_LT(rt.crb_m2, lv.crb_m2);
}

// relaxed_threshold relaxes a feasible slot exactly where the best reachable
// worst-case SNR keeps less than its margin (1 dB) over gamma_c: random slots
// with UAV-1 0-60 m from u_hat (Vmax dT = 10 m, UAV-2 far), gamma_c 25-40 dB
// and eps set so that the best reachable distance max(0, |p1 - u_hat| - 10)
// has 0.01-6 dB to spare (SPEC section 4's closed form, from the gain here).
// Many are decided without the gain at that distance (the disc's boundary
// d_max >= d_best 10^(margin / (10 alpha)): the gain falls at least as
// d^-alpha), the rest by it: both must agree with first principles. Halving
// the distance factor's exponent fails 19 slots of the power-law scenario.
TEST(InfeasiblePolicy, RelaxedThresholdRelaxesExactlyWhereTheBestSnrKeepsLessThanItsMargin) {
  // The default scenario (infeasible_margin_db = 1, alpha = 2.76), where the
  // LoS probability makes the gain fall much faster than d^-alpha, and
  // eps_NLoS = 1, a pure power law, where the bound is tight.
  for (double nlos : {0.2, 1.0}) {
    SCOPED_TRACE("nlos_factor " + std::to_string(nlos));
    Scenario s;
    s.nlos_factor = nlos;
    const SlotModel model(s);
    const ChannelModel ch(s);
    const InfeasiblePolicyOptions options = ScaOptions::FromScenario(s).infeasible;
    std::mt19937_64 rng(99);
    std::uniform_real_distribution<double> u01(0.0, 1.0);
    int relaxed = 0, by_bound = 0, by_gain_kept = 0;
    for (int i = 0; i < 1500; ++i) {
      SlotProblem p;
      p.u_hat = Vec2(0.0, 0.0);
      const double dist0 = 60.0 * u01(rng), phi = 2.0 * M_PI * u01(rng);
      p.previous = {dist0 * Vec2(std::cos(phi), std::sin(phi)), Vec2(1000.0, 1000.0)};
      p.max_step_m = 10.0;
      p.min_separation_m = 40.0;
      const double gamma_db = 25.0 + 15.0 * u01(rng), spare_db = 0.01 + 5.99 * u01(rng);
      p.snr_threshold_db = gamma_db;
      const double sqrt_t = std::sqrt(DbToLinear(gamma_db) * ch.comm_noise_w() / ch.tx_power_w());
      const double r_best = std::max(0.0, dist0 - p.max_step_m);
      p.eps = NormAt(s, r_best) - sqrt_t * std::pow(10.0, spare_db / 20.0);
      if (!(p.eps >= 0.0)) continue;
      const double best_db = WorstCaseSnrDb(s, r_best, p.eps);
      if (std::abs(best_db - gamma_db - options.margin_db) < 1e-9) continue;  // a tie
      const SlotEvaluator ev(model, p);
      const SlotPlan plan = LeastViolationPlan(ev);
      ASSERT_TRUE(plan.enforce_snr) << "slot " << i;
      const bool expect_relaxed = best_db < gamma_db + options.margin_db;
      const bool got = RelaxedSnrProblem(s, ev, plan, options).has_value();
      EXPECT_EQ(got, expect_relaxed) << "slot " << i << ": " << best_db - gamma_db << " dB spare";
      const double h1 = s.altitude1_m, d_best = std::sqrt(r_best * r_best + h1 * h1);
      const double factor = std::pow(10.0, options.margin_db / (10.0 * s.path_loss_exponent));
      const bool bound = ev.disc().d_max_m >= d_best * factor * (1.0 + 1e-9);
      relaxed += expect_relaxed;
      by_bound += bound;
      by_gain_kept += !bound && !expect_relaxed;
    }
    // Drawn: 215 / 377 / 635 of 1227 (eps_NLoS 0.2), 233 / 719 / 390 (1).
    EXPECT_GE(relaxed, 150);
    EXPECT_GE(by_bound, 250);
    EXPECT_GE(by_gain_kept, 250);
  }
}

// Continuity across the boundary: UAV-1's distance from u_hat under
// relaxed_threshold moves by less than 0.1 m when eps crosses the point where
// the zenith meets the robust constraint exactly (+-0.01 dB). The
// rule that relaxed only out-of-reach slots jumped from 13.7 m to 0.73 m
// there; least_violation goes to the zenith on the infeasible side.
TEST(InfeasiblePolicy, RelaxedThresholdIsContinuousAcrossTheFeasibilityBoundary) {
  const Scenario s;
  ScaSummary below, above;
  const SlotProblem p_below = ZenithMeetsBy(s, -0.01), p_above = ZenithMeetsBy(s, 0.01);
  const UavPair q_below = SolveWith(s, InfeasiblePolicy::kRelaxedThreshold, p_below, &below);
  const UavPair q_above = SolveWith(s, InfeasiblePolicy::kRelaxedThreshold, p_above, &above);
  const double r_below = (q_below.q1 - p_below.u_hat).norm();
  const double r_above = (q_above.q1 - p_above.u_hat).norm();
  EXPECT_GT(r_below, 1.0);
  EXPECT_NEAR(r_above, r_below, 0.1);
}

// The trace says which constraint was missed and by how much, for every
// policy: a closed-loop episode at 40 dB (psi of the 25 dB calibration, so
// almost every slot is out of reach, some within the margin). At every slot
// n >= 2: feasible <=> unmet = none <=> violation_m = 0, and an infeasible
// slot misses the robust SNR (not mobility or separation) by violation_m > 0
// metres and by gamma_c - snr_worst_db > 0 dB (the worst-case SNR at the
// point flown); a feasible one meets gamma_c to the contract's tolerance.
// (least_violation: see the comment in the loop.)
TEST(InfeasiblePolicy, TraceFlagsTheUnmetConstraintAndByHowMuchForEveryPolicy) {
  for (InfeasiblePolicy policy : {InfeasiblePolicy::kLeastViolation,
                                  InfeasiblePolicy::kRelaxedThreshold, InfeasiblePolicy::kNominal,
                                  InfeasiblePolicy::kDistanceSlack}) {
    SCOPED_TRACE(std::string(ToString(policy)));
    Scenario s;
    s.snr_threshold_db = 40.0;
    s.psi = 3.32e-7;
    s.infeasible_policy = policy;
    int infeasible = 0;
    for (std::uint64_t trial = 0; trial < 3; ++trial) {
      const std::vector<SlotRecord> rec = Episode(s, SchemeConfig{"maneuverable"}).Run(7, trial);
      for (const SlotRecord& r : rec) {
        if (r.slot < 2) continue;
        SCOPED_TRACE("trial " + std::to_string(trial) + " slot " + std::to_string(r.slot));
        if (r.feasible) {
          EXPECT_EQ(r.unmet, SlotConstraint::kNone);
          EXPECT_EQ(r.violation_m, 0.0);
          EXPECT_GE(r.snr_worst_db, 40.0 - 1e-6);
        } else {
          ++infeasible;
          EXPECT_NE(r.unmet, SlotConstraint::kNone);
          EXPECT_LT(r.snr_worst_db, 40.0);  // the dB shortfall gamma_c - snr_worst_db > 0
          if (policy == InfeasiblePolicy::kLeastViolation) continue;
          // least_violation holds UAV-1 at the zenith, where violation_m =
          // |q1 - u_hat| = 0 and SlotViolations::Worst() may then name a
          // rounding-level (1e-15 m) mobility excess; the relaxing policies
          // keep UAV-1 off the zenith, so the metres are informative.
          EXPECT_EQ(r.unmet, SlotConstraint::kSnr);
          EXPECT_GT(r.violation_m, 0.0);
        }
      }
    }
    EXPECT_GT(infeasible, 3 * 29 / 2);  // the constraint binds: most slots miss it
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
