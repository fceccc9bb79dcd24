// Tests of the `geometric` planner (core/geometric_planner.cc; SPEC section
// 6): closed-form checks of the target geometry, a property test stamped
// over random slot contexts that every constraint the planner claims is met
// is met to the contract's 1e-9, and a comparison with the SCA on seeded
// instances (a rule of thumb must not beat the optimizer).
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <memory>
#include <random>
#include <string>

#include <gtest/gtest.h>

#include "core/channel.h"
#include "core/episode.h"
#include "core/planner.h"
#include "core/planner_registry.h"
#include "core/sca_optimizer.h"
#include "core/scenario.h"
#include "core/slot_problem.h"

namespace bisac {
namespace {

constexpr double kPi = 3.14159265358979323846;

Vec2 Polar(double r, double deg) {
  return r * Vec2(std::cos(deg * kPi / 180.0), std::sin(deg * kPi / 180.0));
}

PlannerContext Context(const Scenario& s, const Vec2& u_hat, const UavPair& previous,
                       double eps) {
  PlannerContext c;
  c.u_hat = u_hat;
  c.previous = previous;
  c.eps = eps;
  c.scenario = &s;
  return c;
}

double BearingDeg(const Vec2& v) { return std::atan2(v.y(), v.x()) * 180.0 / kPi; }

// From previous positions within Vmax dT = 10 m of their targets, both UAVs
// land on them: horizontal distance H/sqrt(2) = 35.355 m, bearings 90 degrees
// apart about the bisector of the current bearings, each on its own side.
// Hand case: bearings 10 and 110 deg -> bisector 60 deg -> targets at 15 deg
// (UAV-1) and 105 deg (UAV-2); separation 50 m >= d_min. Error budget: the
// target is u_hat + r (cos, sin), a few roundings of 1e2 m: 1e-12 relative.
TEST(GeometricPlanner, LandsOnTheOptimalGeometryFromInsideTheStep) {
  const Scenario s;
  const std::unique_ptr<Planner> planner = CreatePlanner("geometric", s);
  const double r_star = 50.0 / std::sqrt(2.0);
  const Vec2 u_hat(100, 100);
  PlannerSummary summary;
  const UavPair q = planner->Plan(
      Context(s, u_hat, {u_hat + Polar(38, 10), u_hat + Polar(33, 110)}, 1e-7), &summary);
  EXPECT_NEAR((q.q1 - u_hat).norm(), r_star, 1e-12 * r_star);
  EXPECT_NEAR((q.q2 - u_hat).norm(), r_star, 1e-12 * r_star);
  EXPECT_NEAR(BearingDeg(q.q1 - u_hat), 15.0, 1e-10);
  EXPECT_NEAR(BearingDeg(q.q2 - u_hat), 105.0, 1e-10);
  EXPECT_TRUE(summary.feasible);
  EXPECT_EQ(summary.iterations, 0);
  EXPECT_EQ(summary.unmet, SlotConstraint::kNone);

  // Stamped: random u_hat, bisector, opening and offsets inside the step.
  std::mt19937_64 gen(1313);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  for (int i = 0; i < 500; ++i) {
    const Vec2 u(300 * unit(gen), 300 * unit(gen));
    const double mid = 360 * unit(gen), half_open = 5 + 80 * unit(gen);
    const double side = unit(gen) < 0.5 ? 1.0 : -1.0;
    const Vec2 t1 = u + Polar(r_star, mid + side * 45), t2 = u + Polar(r_star, mid - side * 45);
    // Previous positions about the same bisector, each on its side, opened
    // by 45 +- 4 deg instead of 45 and 1 m off the radius: at most
    // 2 r sin(2 deg) + 1 = 3.5 m from the targets, inside the 10 m step.
    const double open = 45 + (half_open - 45) * 0.1;
    const Vec2 p1 = u + Polar(r_star + 2 * (unit(gen) - 0.5), mid + side * open);
    const Vec2 p2 = u + Polar(r_star + 2 * (unit(gen) - 0.5), mid - side * open);
    ASSERT_LT((p1 - t1).norm(), 10.0);
    ASSERT_LT((p2 - t2).norm(), 10.0);
    const UavPair qi = planner->Plan(Context(s, u, {p1, p2}, 1e-7), &summary);
    EXPECT_NEAR((qi.q1 - t1).norm(), 0.0, 1e-11) << i;
    EXPECT_NEAR((qi.q2 - t2).norm(), 0.0, 1e-11) << i;
    const double cos_angle = (qi.q1 - u).normalized().dot((qi.q2 - u).normalized());
    EXPECT_NEAR(cos_angle, 0.0, 1e-12) << i;
  }
}

// Property (stamped over 20000 random slot contexts): the returned point is
// finite, always meets both mobility discs to 1e-9 relative, the summary's
// feasibility is the truth of SlotEvaluator::IsFeasible at 1e-9, and
// whenever the previous positions meet every constraint of this slot (so
// the feasible set is not empty) the planner returns a feasible point.
TEST(GeometricPlanner, MeetsTheConstraintsOverRandomContexts) {
  std::mt19937_64 gen(20261215);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  const std::optional<double> gammas[] = {std::nullopt, 25.0, 35.0, 38.0, 40.0};
  int previous_feasible = 0, infeasible = 0, fallbacks = 0, fallbacks_previous_feasible = 0;
  for (int i = 0; i < 20000; ++i) {
    Scenario s;
    s.snr_threshold_db = gammas[i % 5];
    s.min_separation_m = 10 + 60 * unit(gen);
    s.max_speed_mps = 2 + 40 * unit(gen);
    if (i % 7 == 0) s.los_angle = LosAngle::kLetter;  // SNR set not always a disc
    const std::unique_ptr<Planner> planner = CreatePlanner("geometric", s);
    const Vec2 u(300 * unit(gen), 300 * unit(gen));
    const Vec2 p1 = u + Polar(150 * unit(gen) * unit(gen), 360 * unit(gen));
    Vec2 p2 = u + Polar(150 * unit(gen), 360 * unit(gen));
    if (i % 3 == 0) p2 = p1 + Polar(s.min_separation_m * (1 + 0.2 * unit(gen)), 360 * unit(gen));
    const double eps = 3e-6 * unit(gen) * unit(gen);
    const PlannerContext c = Context(s, u, {p1, p2}, eps);
    PlannerSummary summary;
    const UavPair q = planner->Plan(c, &summary);
    ASSERT_TRUE(q.q1.allFinite() && q.q2.allFinite()) << i;
    const SlotEvaluator eval(s, MakeSlotProblem(c, true));
    const double step = s.max_speed_mps * s.slot_s;
    EXPECT_LE((q.q1 - p1).norm(), step * (1 + kSlotFeasibilityRelTol)) << i;
    EXPECT_LE((q.q2 - p2).norm(), step * (1 + kSlotFeasibilityRelTol)) << i;
    EXPECT_EQ(summary.feasible, eval.IsFeasible(q)) << i;
    EXPECT_EQ(summary.unmet == SlotConstraint::kNone, summary.feasible) << i;
    // Step 4 is counted, and taken only with the previous positions returned.
    ASSERT_TRUE(summary.fallbacks == 0 || summary.fallbacks == 1) << i;
    if (summary.fallbacks == 1) {
      ++fallbacks;
      EXPECT_EQ(q.q1, p1) << i;
      EXPECT_EQ(q.q2, c.previous.q2) << i;
    }
    if (eval.IsFeasible(c.previous)) {
      ++previous_feasible;
      EXPECT_TRUE(summary.feasible) << i;
      fallbacks_previous_feasible += summary.fallbacks;
    }
    if (!summary.feasible) ++infeasible;
  }
  std::printf("[geometric] %d of %d feasible starts needed the fallback (%d fallbacks in all)\n",
              fallbacks_previous_feasible, previous_feasible, fallbacks);
  // Not vacuous: most draws have a feasible start, some do not.
  EXPECT_GT(previous_feasible, 5000);
  EXPECT_GT(infeasible, 100);
  // "Previous feasible => planned feasible" is the projection's doing, not
  // the fallback's: measured, no feasible start needs it (0 of 10310; with
  // UAV-1 left unprojected, 687 do).
  EXPECT_EQ(fallbacks_previous_feasible, 0);
  EXPECT_EQ(fallbacks, 0);
}

// The projection (steps 1-2) against a brute force: UAV-1's planned point is
// the point nearest its step point c1 of {|x - q1[n-1]| <= Vmax dT} and the
// robust SNR set, the latter checked independently of SlotEvaluator:
// sqrt(Gain(d1)) >= eps + sqrt(gamma_c sigma_c^2 / Pt) from ChannelModel.
// Contexts with UAV-2 far away (separation inactive), the step point c1
// recomputed from the header's closed form. The brute force samples the
// mobility disc (radius 10 m) on a polar grid of 200 radii x 720 angles
// (0.05 m radially, at most 0.087 m apart along the rim). A feasible
// sample's distance bounds the true nearest one from above, so the planner's
// must be <= brute + 1e-9; and the samples come within 0.1 m of every
// feasible point unless the feasible set is a sliver narrower than the grid,
// so the planner's must be >= brute - 0.1 m; its point feasible by the same
// independent check to 1e-9 relative.
TEST(GeometricPlanner, ProjectionIsTheNearestFeasiblePointOfABruteForce) {
  std::mt19937_64 gen(4242);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  int moved = 0;
  for (int i = 0; i < 60; ++i) {
    Scenario s;
    s.snr_threshold_db = i % 2 == 0 ? 35.0 : 38.0;
    const ChannelModel ch(s);
    const double need = std::sqrt(std::pow(10.0, *s.snr_threshold_db / 10.0) * ch.comm_noise_w() /
                                  ch.tx_power_w());
    const Vec2 u(100, 100);
    const Vec2 p1 = u + Polar(10 + 40 * unit(gen), 360 * unit(gen));
    const Vec2 p2 = u + Polar(300, 360 * unit(gen));
    const double eps = 1.5e-6 * unit(gen);
    auto snr_ok = [&](const Vec2& x, double tol) {
      return std::sqrt(ch.Gain(ch.SlantRange1_m((x - u).norm()))) >= (eps + need) * (1 - tol);
    };
    const double step = s.max_speed_mps * s.slot_s;
    // c1: toward t1 = u + (H1/sqrt(2)) (cos phi1, sin phi1) by at most the step.
    const Vec2 r1 = p1 - u, r2 = p2 - u;
    const double b1 = std::atan2(r1.y(), r1.x()), b2 = std::atan2(r2.y(), r2.x());
    const double delta = std::remainder(b1 - b2, 2 * kPi);
    const double phi1 = b2 + 0.5 * delta + (delta >= 0.0 ? 1.0 : -1.0) * kPi / 4;
    const Vec2 t1 = u + s.altitude1_m / std::sqrt(2.0) * Vec2(std::cos(phi1), std::sin(phi1));
    const Vec2 c1 = (t1 - p1).norm() <= step ? t1 : Vec2(p1 + step / (t1 - p1).norm() * (t1 - p1));
    double brute = INFINITY;
    for (int a = 0; a < 720; ++a) {
      for (int k = 0; k <= 200; ++k) {
        const Vec2 x = p1 + Polar(step * k / 200.0, a * 0.5);
        if (snr_ok(x, 0.0)) brute = std::min(brute, (x - c1).norm());
      }
    }
    if (!std::isfinite(brute)) continue;  // the SNR set misses the disc: step 3
    const std::unique_ptr<Planner> planner = CreatePlanner("geometric", s);
    PlannerSummary summary;
    const UavPair q = planner->Plan(Context(s, u, {p1, p2}, eps), &summary);
    SCOPED_TRACE(::testing::Message() << "context " << i);
    EXPECT_EQ(summary.fallbacks, 0);
    EXPECT_LE((q.q1 - p1).norm(), step * (1 + 1e-9));
    EXPECT_TRUE(snr_ok(q.q1, 1e-9));
    EXPECT_LE((q.q1 - c1).norm(), brute + 1e-9);
    EXPECT_GE((q.q1 - c1).norm(), brute - 0.1);
    if (brute > 0.5) ++moved;
  }
  EXPECT_GE(moved, 10);  // the SNR set bound the projection in enough contexts
}

// On the slot problems of seeded maneuverable episodes (gamma_c off, 25, 38
// dB; 4 trials of 20 slots), the SCA's point is feasible wherever the
// geometric one is and its CRB is never above the geometric CRB by more
// than the SCA's own stopping tolerance eta = 1e-4 (a local method stops
// within eta of a stationary point; rounding is far below that).
TEST(GeometricPlanner, NeverBeatsTheScaOnSeededInstances) {
  int compared = 0, sca_strictly_better = 0;
  for (const std::optional<double> gamma : {std::optional<double>(), std::optional<double>(25.0),
                                            std::optional<double>(38.0)}) {
    Scenario s;
    s.num_slots = 20;
    s.snr_threshold_db = gamma;
    const ScaOptimizer sca(s, ScaOptions::FromScenario(s));
    const std::unique_ptr<Planner> geometric = CreatePlanner("geometric", s);
    const Episode episode(s, SchemeConfig{"maneuverable"});
    for (std::uint64_t trial = 0; trial < 4; ++trial) {
      const std::vector<SlotRecord> rec = episode.Run(31, trial);
      for (std::size_t i = 1; i < rec.size(); ++i) {
        PlannerContext c = Context(s, PositionOf(rec[i].x_pred), rec[i - 1].q, rec[i].eps);
        c.m_pred = rec[i].m_pred;
        PlannerSummary g;
        const UavPair qg = geometric->Plan(c, &g);
        ScaSummary summary;
        const SlotProblem p = MakeSlotProblem(c, true);
        const UavPair qs = sca.Solve(p, &summary);
        const SlotEvaluator eval(s, p);
        if (!g.feasible) continue;
        EXPECT_TRUE(summary.feasible) << "trial " << trial << " slot " << rec[i].slot;
        const double crb_g = eval.Crb(qg), crb_s = eval.Crb(qs);
        EXPECT_GE(crb_g, crb_s * (1 - 1e-4)) << "trial " << trial << " slot " << rec[i].slot;
        ++compared;
        if (crb_s < crb_g * (1 - 1e-3)) ++sca_strictly_better;
      }
    }
  }
  EXPECT_GT(compared, 150);
  EXPECT_GT(sca_strictly_better, 0);  // the comparison can tell them apart
}

}  // namespace
}  // namespace bisac
