// The per-slot evaluator built from the scenario's shared constants
// (SlotModel, core/slot_problem.h) against the evaluator built from the
// scenario and against the models it is made of (CrbModel, ChannelModel,
// ComputeRobustDisc, MakeSnrRequirement), built here on their own; and the
// plan's best reachable SNR distance (core/least_violation_plan.h).
//
// Error budget: none. The shared constants are the same numbers computed by
// the same functions, so every result must be bit-identical (EXPECT_EQ on
// doubles, NaN compared as NaN).
#include "core/slot_problem.h"

#include <cmath>
#include <cstdint>
#include <cstdio>
#include <limits>
#include <optional>
#include <random>
#include <vector>

#include <gtest/gtest.h>

#include "core/channel.h"
#include "core/crb.h"
#include "core/least_violation_plan.h"
#include "core/robust_snr.h"
#include "core/scenario.h"

namespace bisac {
namespace {

// Deterministic uniform numbers (std::mt19937_64 is specified bit-exactly;
// the distributions of <random> are not).
class Rng {
 public:
  explicit Rng(uint64_t seed) : gen_(seed) {}
  double Uniform(double lo, double hi) {
    return lo + (hi - lo) * static_cast<double>(gen_() >> 11) * 0x1.0p-53;
  }
  bool Coin(double p_true) { return Uniform(0.0, 1.0) < p_true; }
  Vec2 Point(double half_width) {
    const double x = Uniform(-half_width, half_width);
    return Vec2(x, Uniform(-half_width, half_width));
  }

 private:
  std::mt19937_64 gen_;
};

// Bit equality, NaN equal to NaN.
bool Same(double a, double b) { return a == b || (std::isnan(a) && std::isnan(b)); }
bool Same(const Vec2& a, const Vec2& b) { return Same(a.x(), b.x()) && Same(a.y(), b.y()); }

// A random slot problem around the scenario's geometry: gamma_c the
// scenario's, another value or off; eps from 0 to well beyond the disc's
// reach; a prior information that is zero or a random PSD matrix.
SlotProblem RandomProblem(const Scenario& s, Rng* rng) {
  SlotProblem p;
  p.u_hat = rng->Point(300.0);
  p.previous = {p.u_hat + rng->Point(150.0), p.u_hat + rng->Point(250.0)};
  p.move_uav2 = rng->Coin(0.5);
  const double g = rng->Uniform(0.0, 1.0);
  if (g < 0.4) {
    p.snr_threshold_db = s.snr_threshold_db;
  } else if (g < 0.8) {
    p.snr_threshold_db = rng->Uniform(-10.0, 60.0);
  } else {
    p.snr_threshold_db.reset();
  }
  p.eps = rng->Coin(0.1) ? 0.0 : std::exp(rng->Uniform(std::log(1e-9), std::log(1e-4)));
  if (s.los_angle == LosAngle::kLetter && p.snr_threshold_db && rng->Coin(0.7)) {
    // The required |h| near the gain at 0-200 m, where it rises with the
    // distance: an annulus (not a disc) for most draws.
    const ChannelModel ch(s);
    const double h1 = s.altitude1_m, r = rng->Uniform(0.0, 200.0);
    const double t = DbToLinear(*p.snr_threshold_db) * ch.comm_noise_w() / ch.tx_power_w();
    const double eps = std::sqrt(ch.Gain(std::sqrt(r * r + h1 * h1))) * rng->Uniform(0.9, 1.0) -
                       std::sqrt(t);
    if (eps > 0.0) p.eps = eps;
  }
  p.max_step_m = rng->Uniform(0.0, 20.0);
  p.min_separation_m = rng->Uniform(0.0, 80.0);
  if (rng->Coin(0.3)) {
    Mat2 b;
    b << rng->Uniform(-1e-3, 1e-3), rng->Uniform(-1e-3, 1e-3), rng->Uniform(-1e-3, 1e-3),
        rng->Uniform(-1e-3, 1e-3);
    p.prior_information = b * b.transpose();
  }
  return p;
}

// Every result of two evaluators of the same problem is the same double.
void ExpectSameEvaluator(const SlotEvaluator& a, const SlotEvaluator& b, Rng* rng) {
  ASSERT_EQ(a.snr_on(), b.snr_on());
  EXPECT_EQ(a.disc().is_disc, b.disc().is_disc);
  EXPECT_EQ(a.disc().reachable, b.disc().reachable);
  EXPECT_TRUE(Same(a.disc().required_gain, b.disc().required_gain));
  EXPECT_TRUE(Same(a.disc().r_max_m, b.disc().r_max_m));
  EXPECT_TRUE(Same(a.disc().d_max_m, b.disc().d_max_m));
  EXPECT_TRUE(Same(a.required_channel_norm(), b.required_channel_norm()));
  ASSERT_EQ(a.snr_intervals_m().size(), b.snr_intervals_m().size());
  for (std::size_t i = 0; i < a.snr_intervals_m().size(); ++i) {
    EXPECT_TRUE(Same(a.snr_intervals_m()[i].first, b.snr_intervals_m()[i].first));
    EXPECT_TRUE(Same(a.snr_intervals_m()[i].second, b.snr_intervals_m()[i].second));
  }
  const SlotProblem& p = a.problem();
  for (int k = 0; k < 4; ++k) {
    const UavPair q{p.previous.q1 + rng->Point(15.0), p.previous.q2 + rng->Point(15.0)};
    Vec2 ja1, ja2, jb1, jb2;
    EXPECT_TRUE(Same(a.Crb(q, &ja1, &ja2), b.Crb(q, &jb1, &jb2)));
    EXPECT_TRUE(Same(ja1, jb1) && Same(ja2, jb2));
    Vec4 ja, jb;
    Mat4 ha, hb;
    EXPECT_TRUE(Same(a.CrbHessian(q, &ja, &ha), b.CrbHessian(q, &jb, &hb)));
    for (int i = 0; i < 16; ++i) EXPECT_TRUE(Same(ha(i), hb(i)));
    const SlotViolations va = a.Violations(q), vb = b.Violations(q);
    EXPECT_TRUE(Same(va.mobility1_m, vb.mobility1_m));
    EXPECT_TRUE(Same(va.mobility2_m, vb.mobility2_m));
    EXPECT_TRUE(Same(va.separation_m, vb.separation_m));
    EXPECT_TRUE(Same(va.snr_m, vb.snr_m));
    EXPECT_EQ(va.snr_met, vb.snr_met);
    EXPECT_TRUE(Same(va.snr_margin_db, vb.snr_margin_db));
    EXPECT_EQ(a.IsFeasible(q), b.IsFeasible(q));
    // ViolationsWithoutMargin: the same metres and SNR test, the margin NaN.
    const SlotViolations vw = a.ViolationsWithoutMargin(q);
    EXPECT_TRUE(Same(vw.mobility1_m, va.mobility1_m) && Same(vw.mobility2_m, va.mobility2_m) &&
                Same(vw.separation_m, va.separation_m) && Same(vw.snr_m, va.snr_m));
    EXPECT_EQ(vw.snr_met, va.snr_met);
    EXPECT_TRUE(std::isnan(vw.snr_margin_db));
  }
}

// The scenarios: the default (elevation angle: a disc), the letter's angle
// with a small path-loss exponent (the gain rises first: not a disc), and
// the default with gamma_c off in the scenario (no cached requirement).
std::vector<Scenario> Scenarios() {
  std::vector<Scenario> out(3);
  out[1].los_angle = LosAngle::kLetter;
  out[1].path_loss_exponent = 1.0;
  out[2].snr_threshold_db.reset();
  return out;
}

TEST(SlotModel, SharedEvaluatorIsBitIdenticalToTheScenarioBuiltOne) {
  Rng rng(20261215);
  int discs = 0, non_discs = 0, off = 0, unreachable = 0;
  for (const Scenario& s : Scenarios()) {
    const SlotModel model(s);  // one model for every problem of the scenario
    const int n = s.los_angle == LosAngle::kLetter ? 300 : 1500;  // a grid scan each
    for (int i = 0; i < n; ++i) {
      const SlotProblem p = RandomProblem(s, &rng);
      const SlotEvaluator shared(model, p);
      const SlotEvaluator own(s, p);
      ExpectSameEvaluator(shared, own, &rng);
      if (!p.snr_threshold_db) {
        ++off;
      } else if (!shared.disc().reachable) {
        ++unreachable;
      } else {
        ++(shared.disc().is_disc ? discs : non_discs);
      }
      if (HasFailure()) return;
    }
  }
  std::printf("[slot_model] %d discs, %d not discs, %d off, %d out of reach\n", discs,
              non_discs, off, unreachable);
  // The draw covers every kind of robust set.
  EXPECT_GT(discs, 500);
  EXPECT_GT(non_discs, 20);
  EXPECT_GT(off, 300);
  EXPECT_GT(unreachable, 20);
}

TEST(SlotModel, SharedEvaluatorMatchesTheModelsBuiltOnTheirOwn) {
  // The references: each model from the scenario, the requirement from
  // MakeSnrRequirement at the problem's gamma_c, the disc from
  // ComputeRobustDisc, the objective from CrbModel::Pcrb.
  Rng rng(7);
  for (const Scenario& s : Scenarios()) {
    const SlotModel model(s);
    const ChannelModel channel(s);
    const CrbModel crb(s);
    for (int i = 0; i < 200; ++i) {
      const SlotProblem p = RandomProblem(s, &rng);
      const SlotEvaluator ev(model, p);
      const UavPair q{p.previous.q1 + rng.Point(10.0), p.previous.q2 + rng.Point(10.0)};
      EXPECT_TRUE(Same(ev.Crb(q), crb.Pcrb(p.u_hat, q, p.prior_information)));
      const double inf = std::numeric_limits<double>::infinity();
      const auto intervals = ev.snr_intervals_m();
      if (!p.snr_threshold_db) {
        EXPECT_EQ(ev.disc().r_max_m, inf);
        ASSERT_EQ(intervals.size(), 1u);  // off: every distance
        EXPECT_TRUE(intervals[0].first == 0.0 && intervals[0].second == inf);
        continue;
      }
      const SnrRequirement req = MakeSnrRequirement(channel, *p.snr_threshold_db);
      const SnrRequirement shared_req = model.Requirement(*p.snr_threshold_db);
      EXPECT_TRUE(Same(shared_req.gamma_c, req.gamma_c));
      EXPECT_TRUE(Same(shared_req.pt_w, req.pt_w));
      EXPECT_TRUE(Same(shared_req.noise_w, req.noise_w));
      const RobustDisc disc = ComputeRobustDisc(channel, s.los_angle, p.eps, req);
      EXPECT_TRUE(Same(ev.disc().r_max_m, disc.r_max_m));
      EXPECT_TRUE(Same(ev.disc().d_max_m, disc.d_max_m));
      EXPECT_EQ(ev.disc().is_disc, disc.is_disc);
      EXPECT_EQ(ev.disc().reachable, disc.reachable);
      EXPECT_TRUE(Same(ev.required_channel_norm(), p.eps + std::sqrt(req.RequiredWorstGain())));
      if (disc.is_disc) {  // {[0, r_max]}, or empty out of reach
        ASSERT_EQ(intervals.size(), disc.reachable ? 1u : 0u);
        if (disc.reachable) {
          EXPECT_TRUE(intervals[0].first == 0.0 && intervals[0].second == disc.r_max_m);
        }
      } else {  // the gain test inside each interval (midpoints)
        for (const auto& [lo, hi] : intervals) {
          const double r = std::isfinite(hi) ? 0.5 * (lo + hi) : lo + 100.0;
          EXPECT_GE(ev.ChannelNorm(r), ev.required_channel_norm()) << "r = " << r;
        }
      }
      if (HasFailure()) return;
    }
  }
}

TEST(LeastViolationPlan, BestSnrDistanceIsTheBestReachableDistance) {
  // The plan carries BestReachableDistance_m wherever it enforces the SNR
  // constraint (the relaxed policy reads it there), the same double.
  Rng rng(11);
  int enforced = 0;
  for (const Scenario& s : Scenarios()) {
    const SlotModel model(s);
    const int n = s.los_angle == LosAngle::kLetter ? 100 : 1000;
    for (int i = 0; i < n; ++i) {
      const SlotProblem p = RandomProblem(s, &rng);
      const SlotEvaluator ev(model, p);
      const SlotPlan plan = LeastViolationPlan(ev);
      if (!plan.enforce_snr) continue;
      ++enforced;
      EXPECT_EQ(plan.best_snr_distance_m, BestReachableDistance_m(ev));
    }
  }
  EXPECT_GT(enforced, 300);
}

TEST(SlotEvaluator, WithinReachAgreesWithTheFullDiscWhereverUavOneCanBe) {
  // SnrDiscExtent::kWithinReach (the optimizer's evaluators) against the
  // full disc: at random points of UAV-1's mobility disc (to the contract's
  // 1e-9 beyond it) the same feasibility and the same SNR violation and test;
  // the disc is truncated exactly when the full disc contains the reach
  // |p1 - u_hat| + Vmax dT (held UAV-1: + 0), to within the full disc's 1e-13
  // bracket; and the plan then has no SNR constraint to enforce, where the
  // full disc's plan enforces one that cannot bind.
  Rng rng(23);
  int truncated = 0, whole = 0;
  for (const Scenario& s : Scenarios()) {
    const SlotModel model(s);
    const int n = s.los_angle == LosAngle::kLetter ? 100 : 2000;
    for (int i = 0; i < n; ++i) {
      SlotProblem p = RandomProblem(s, &rng);
      p.move_uav1 = rng.Coin(0.9);
      if (rng.Coin(0.5)) {  // UAV-1 near the disc's edge, where both cases occur
        p.previous.q1 = p.u_hat + rng.Point(60.0);
      }
      const SlotEvaluator full(model, p), within(model, p, SnrDiscExtent::kWithinReach);
      if (!full.snr_on()) continue;
      const double reach = (p.previous.q1 - p.u_hat).norm() + (p.move_uav1 ? p.max_step_m : 0.0);
      if (within.disc().truncated) {
        ++truncated;
        EXPECT_TRUE(full.disc().is_disc && full.disc().reachable);
        EXPECT_GE(full.disc().r_max_m, reach * (1.0 - 1e-12));
        EXPECT_FALSE(LeastViolationPlan(within).enforce_snr);
        EXPECT_FALSE(LeastViolationPlan(full).snr_held);
      } else {
        ++whole;
        EXPECT_EQ(within.disc().r_max_m, full.disc().r_max_m);
        if (s.los_angle == LosAngle::kElevation && full.disc().reachable) {
          EXPECT_LT(full.disc().r_max_m, reach * (1.0 + 1e-6) * (1.0 + 1e-12));
        }
      }
      const double step = p.move_uav1 ? p.max_step_m * (1.0 + 1e-9) : 0.0;
      for (int k = 0; k < 8; ++k) {
        // Uniform over the disc; the first on its edge, the farthest from u_hat.
        const double r = k == 0 ? step : step * std::sqrt(rng.Uniform(0.0, 1.0));
        const double phi = rng.Uniform(0.0, 2.0 * M_PI);
        const Vec2 dir = k == 0 ? UnitOr(p.previous.q1 - p.u_hat, Vec2(1.0, 0.0))
                                : Vec2(std::cos(phi), std::sin(phi));
        const UavPair q{p.previous.q1 + r * dir, p.previous.q2 + rng.Point(10.0)};
        EXPECT_EQ(within.IsFeasible(q), full.IsFeasible(q)) << "problem " << i;
        const SlotViolations vw = within.ViolationsWithoutMargin(q);
        const SlotViolations vf = full.ViolationsWithoutMargin(q);
        EXPECT_EQ(vw.snr_m, vf.snr_m) << "problem " << i;
        EXPECT_EQ(vw.snr_met, vf.snr_met) << "problem " << i;
      }
    }
  }
  EXPECT_GE(truncated, 300);
  EXPECT_GE(whole, 300);
}

}  // namespace
}  // namespace bisac
