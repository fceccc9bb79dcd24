// The reference solver (core/reference_solver.h) against brute-force scans.
#include "core/reference_solver.h"

#include <cmath>
#include <string>

#include <gtest/gtest.h>

#include "core/channel.h"
#include "core/crb.h"
#include "core/robust_snr.h"
#include "core/scenario.h"

namespace bisac {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

struct Brute {
  UavPair q{Vec2::Zero(), Vec2::Zero()};
  double crb = kInf;
};

// CRB over a Cartesian grid of UAV-1's mobility disc (UAV-2 held), keeping
// only points meeting every constraint (checked here directly).
Brute ScanUav1(const Scenario& s, const SlotProblem& p, double spacing_m) {
  const CrbModel crb(s);
  const ChannelModel ch(s);
  double r_max = kInf;
  if (p.snr_threshold_db) {
    r_max = ComputeRobustDisc(ch, s.los_angle, p.eps,
                              MakeSnrRequirement(ch, *p.snr_threshold_db))
                .r_max_m;
  }
  Brute best;
  best.q = p.previous;
  auto consider = [&](const Vec2& q1) {
    if ((q1 - p.previous.q1).norm() > p.max_step_m) return;
    if ((q1 - p.previous.q2).norm() < p.min_separation_m) return;
    if ((q1 - p.u_hat).norm() > r_max) return;
    const UavPair q{q1, p.previous.q2};
    const double c = crb.Crb(p.u_hat, q);
    if (c < best.crb) best = {q, c};
  };
  const int n = static_cast<int>(std::ceil(p.max_step_m / spacing_m));
  for (int i = -n; i <= n; ++i) {
    for (int j = -n; j <= n; ++j) consider(p.previous.q1 + spacing_m * Vec2(i, j));
  }
  // The boundaries, finely: the mobility circle and the SNR circle.
  const int m = 400000;
  for (int k = 0; k < m; ++k) {
    const Vec2 e(std::cos(2.0 * M_PI * k / m), std::sin(2.0 * M_PI * k / m));
    consider(p.previous.q1 + p.max_step_m * (1.0 - 1e-15) * e);
    if (std::isfinite(r_max)) consider(p.u_hat + r_max * (1.0 - 1e-15) * e);
  }
  return best;
}

TEST(ReferenceSolver, InteriorOptimumMatchesBruteForceScan) {
  const Scenario s;
  const CrbModel crb(s);
  // UAV-2 held; find the unconstrained best q1 by a wide scan, then put the
  // mobility disc around it so that the optimum is interior.
  const Vec2 u(0.0, 0.0), q2(0.0, -60.0);
  Vec2 best_q1 = Vec2::Zero();
  double best = kInf;
  for (double x = -100.0; x <= 100.0; x += 0.5) {
    for (double y = -100.0; y <= 100.0; y += 0.5) {
      const Vec2 q1(x, y);
      if ((q1 - q2).norm() < 40.0) continue;
      const double c = crb.Crb(u, {q1, q2});
      if (c < best) { best = c; best_q1 = q1; }
    }
  }
  SlotProblem p;
  p.u_hat = u;
  p.previous = {best_q1 + Vec2(3.0, -2.0), q2};
  p.move_uav2 = false;
  p.snr_threshold_db.reset();
  p.max_step_m = 10.0;
  p.min_separation_m = 40.0;

  const ReferenceResult ref = ReferenceSolver(s).Solve(p);
  ASSERT_TRUE(ref.found);
  const Brute brute = ScanUav1(s, p, p.max_step_m / 1000.0);
  // The optimum is interior: the mobility disc does not bind.
  EXPECT_LT((brute.q.q1 - p.previous.q1).norm(), 0.9 * p.max_step_m);
  EXPECT_LE(ref.crb_m2, brute.crb * (1.0 + 1e-9));
  EXPECT_GE(ref.crb_m2, brute.crb * (1.0 - 1e-6));
  EXPECT_LT((ref.q.q1 - brute.q.q1).norm(), 0.1);
  EXPECT_EQ(ref.q.q2, q2);
  std::printf("interior optimum: reference CRB %.12e, brute-force %.12e m^2, "
              "|dq1| = %.3e m, %lld evaluations, %.0f us\n",
              ref.crb_m2, brute.crb, (ref.q.q1 - brute.q.q1).norm(),
              ref.evaluations, ref.solve_time_us);
}

TEST(ReferenceSolver, ConstrainedOptimumMatchesBruteForceScan) {
  const Scenario s;
  const ChannelModel ch(s);
  // UAV-1 closer to u_hat than its best range (it wants to fly outward),
  // and an SNR disc 3 m inside the SNR-free optimum: the SNR circle binds.
  SlotProblem p;
  p.u_hat = Vec2(0.0, 0.0);
  p.previous = {Vec2(15.0, 5.0), Vec2(-20.0, -70.0)};
  p.move_uav2 = false;
  p.snr_threshold_db.reset();
  const Brute free_opt = ScanUav1(s, p, p.max_step_m / 500.0);
  const double r_target = (free_opt.q.q1 - p.u_hat).norm() - 3.0;
  p.snr_threshold_db = 25.0;
  const double h1 = s.altitude1_m;
  const double t = DbToLinear(25.0) * ch.comm_noise_w() / ch.tx_power_w();
  p.eps = std::sqrt(ch.Gain(std::sqrt(r_target * r_target + h1 * h1))) - std::sqrt(t);
  ASSERT_GT(p.eps, 0.0);
  const ReferenceResult ref = ReferenceSolver(s).Solve(p);
  ASSERT_TRUE(ref.found);
  const Brute brute = ScanUav1(s, p, p.max_step_m / 1000.0);
  EXPECT_LE(ref.crb_m2, brute.crb * (1.0 + 1e-9));
  EXPECT_GE(ref.crb_m2, brute.crb * (1.0 - 1e-6));
  // The SNR circle binds at the optimum.
  EXPECT_NEAR((ref.q.q1 - p.u_hat).norm(), r_target, 1e-6);
  EXPECT_LE((ref.q.q1 - p.u_hat).norm(), r_target * (1.0 + 1e-12));
  std::printf("constrained optimum: reference CRB %.12e, brute-force %.12e m^2, "
              "|q1 - u| = %.9f m (r_max %.9f m), step %.9f m\n",
              ref.crb_m2, brute.crb, (ref.q.q1 - p.u_hat).norm(), r_target,
              (ref.q.q1 - p.previous.q1).norm());
}

TEST(ReferenceSolver, TwoUavsNoWorseThanProductScan) {
  const Scenario s;
  const CrbModel crb(s);
  SlotProblem p;
  p.u_hat = Vec2(100.0, 100.0);
  p.previous = {Vec2(140.0, 100.0), Vec2(120.0, 200.0)};
  p.snr_threshold_db.reset();
  const ReferenceResult ref = ReferenceSolver(s).Solve(p);
  ASSERT_TRUE(ref.found);
  // A product of two 41x41 Cartesian grids (~1300 points per disc).
  const double h = p.max_step_m / 20.0;
  std::vector<Vec2> g1, g2;
  for (int i = -20; i <= 20; ++i) {
    for (int j = -20; j <= 20; ++j) {
      const Vec2 o = h * Vec2(i, j);
      if (o.norm() > p.max_step_m) continue;
      g1.push_back(p.previous.q1 + o);
      g2.push_back(p.previous.q2 + o);
    }
  }
  double best = kInf;
  for (const Vec2& a : g1) {
    for (const Vec2& b : g2) {
      if ((a - b).norm() < p.min_separation_m) continue;
      best = std::min(best, crb.Crb(p.u_hat, {a, b}));
    }
  }
  EXPECT_LE(ref.crb_m2, best * (1.0 + 1e-9));
  EXPECT_LE((ref.q.q1 - p.previous.q1).norm(), p.max_step_m * (1.0 + 1e-12));
  EXPECT_LE((ref.q.q2 - p.previous.q2).norm(), p.max_step_m * (1.0 + 1e-12));
  EXPECT_GE((ref.q.q1 - ref.q.q2).norm(), p.min_separation_m * (1.0 - 1e-12));
  std::printf("two UAVs: reference CRB %.12e, product scan %.12e m^2 (%.3e better), "
              "%lld evaluations, %.0f us\n",
              ref.crb_m2, best, 1.0 - ref.crb_m2 / best, ref.evaluations,
              ref.solve_time_us);
}

TEST(ReferenceSolver, ReportsNotFoundWhenSnrDiscIsOutOfReach) {
  const Scenario s;
  SlotProblem p;
  p.u_hat = Vec2(0.0, 0.0);
  p.previous = {Vec2(400.0, 0.0), Vec2(0.0, 200.0)};
  p.snr_threshold_db = 30.0;
  p.eps = 0.0;
  const ReferenceResult ref = ReferenceSolver(s).Solve(p);
  EXPECT_FALSE(ref.found);
  EXPECT_EQ(ref.crb_m2, kInf);
}

TEST(ReferenceSolver, HeldUavsStayPut) {
  const Scenario s;
  SlotProblem p;
  p.u_hat = Vec2(100.0, 100.0);
  p.previous = {Vec2(140.0, 100.0), Vec2(120.0, 200.0)};
  p.move_uav1 = false;
  p.move_uav2 = false;
  const ReferenceResult ref = ReferenceSolver(s).Solve(p);
  ASSERT_TRUE(ref.found);
  EXPECT_EQ(ref.q.q1, p.previous.q1);
  EXPECT_EQ(ref.q.q2, p.previous.q2);
  EXPECT_DOUBLE_EQ(ref.crb_m2, CrbModel(s).Crb(p.u_hat, p.previous));
}

TEST(ReferenceOptions, IsValidNamesTheField) {
  std::string why;
  EXPECT_TRUE(ReferenceOptions().IsValid(&why));
  ReferenceOptions o;
  o.coarse_rings = 0;
  EXPECT_FALSE(o.IsValid(&why));
  EXPECT_NE(why.find("coarse_rings"), std::string::npos) << why;
  o = ReferenceOptions();
  o.final_step_m = 0.0;
  EXPECT_FALSE(o.IsValid(&why));
  EXPECT_NE(why.find("final_step_m"), std::string::npos) << why;
  o = ReferenceOptions();
  o.num_candidates = 0;
  EXPECT_FALSE(o.IsValid(&why));
  EXPECT_NE(why.find("num_candidates"), std::string::npos) << why;
}

}  // namespace
}  // namespace bisac
