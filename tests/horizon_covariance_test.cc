// Tests of the lookahead planner's covariance recursion (core/horizon_covariance.h;
// SPEC section 6, "lookahead"): against the EKF itself run on the planned
// positions with the truth starting at the prediction and zero process and
// measurement noise (so every update linearizes at u_hat[n+k] exactly), and
// the adjoint gradient against central differences with an error budget.
#include "core/horizon_covariance.h"

#include <cmath>
#include <random>
#include <vector>

#include <gtest/gtest.h>

#include "core/ekf.h"
#include "core/episode.h"
#include "core/scenario.h"

namespace bisac {
namespace {

// A prediction from a seeded maneuverable episode (slot `slot`).
SlotRecord RecordAt(const Scenario& s, int slot, std::uint64_t trial) {
  return Episode(s, SchemeConfig{"maneuverable"}).Run(7, trial)[slot - 1];
}

// Random positions around the predicted target: UAVs at 20-120 m, any bearing.
std::vector<UavPair> RandomPlan(const std::vector<Vec2>& u, std::mt19937_64* rng) {
  std::uniform_real_distribution<double> r(20.0, 120.0), a(0.0, 2.0 * M_PI);
  std::vector<UavPair> plan;
  for (const Vec2& uk : u) {
    const double a1 = a(*rng), a2 = a(*rng), r1 = r(*rng), r2 = r(*rng);
    plan.push_back({uk + r1 * Vec2(std::cos(a1), std::sin(a1)),
                    uk + r2 * Vec2(std::cos(a2), std::sin(a2))});
  }
  return plan;
}

TEST(HorizonCovariance, IsTheEkfRunOnThePlanWithoutNoise) {
  std::mt19937_64 rng(11);
  for (const double reflection : {1e-6, 1e-4}) {  // delay noise ~0.1 m, and ~0.01 m
    Scenario s;
    s.reflection_power = reflection;
    const Ekf ekf(s);
    for (int trial = 0; trial < 6; ++trial) {
      const SlotRecord rec = RecordAt(s, 3 + 4 * trial, trial);
      const int k_steps = 1 + trial * 3;  // 1, 4, ..., 16
      const std::vector<Vec2> u = PredictPositions(s, rec.x_pred, k_steps);
      const HorizonCovariance cov(s, u, rec.m_pred);
      const std::vector<UavPair> plan = RandomPlan(u, &rng);
      HorizonCovariances out;
      const double j = cov.Objective(plan, nullptr, &out);
      Belief pred{rec.x_pred, rec.m_pred};
      double j_ekf = 0.0;
      for (int k = 0; k < k_steps; ++k) {
        // The truth at the prediction, no measurement noise: y = e(x_hat[n+k|n+k-1]).
        const Meas y = ekf.measurement().Ranges_m(pred.mean, plan[k]);
        ASSERT_LT((PositionOf(pred.mean) - u[k]).norm(), 1e-9 * (1.0 + u[k].norm()));
        EXPECT_LT((pred.cov - out.prior[k]).norm(), 1e-10 * pred.cov.norm()) << k;
        const Belief post = ekf.Update(pred, y, plan[k]);
        EXPECT_LT((post.cov - out.posterior[k]).norm(), 1e-9 * post.cov.norm())
            << "trial " << trial << " k " << k;
        j_ekf += post.cov(0, 0) + post.cov(1, 1);
        pred = ekf.Predict(post);
      }
      EXPECT_NEAR(j, j_ekf, 1e-9 * j_ekf);
    }
  }
}

// Central differences: truncation h^2 |J'''| / 6 with |J'''| <~ 6 J / d^3
// (J a sum of d^6-type ratios, d >= 50 m the slant range) and rounding
// ~ 2 eps_mach |J| / h; at h = 1e-3 m both are below 1e-11 J per metre, so
// the budget is 1e-8 |J| per metre plus 1e-6 of the gradient's norm (the
// adjoint's own rounding through K covariance products).
TEST(HorizonCovariance, GradientMatchesCentralDifferences) {
  std::mt19937_64 rng(5);
  Scenario s;
  for (int trial = 0; trial < 12; ++trial) {
    const SlotRecord rec = RecordAt(s, 2 + 2 * trial, trial);
    const int k_steps = 2 + trial % 6;
    const std::vector<Vec2> u = PredictPositions(s, rec.x_pred, k_steps);
    const HorizonCovariance cov(s, u, rec.m_pred);
    std::vector<UavPair> plan = RandomPlan(u, &rng);
    std::vector<UavPair> g;
    const double j = cov.Objective(plan, &g);
    ASSERT_TRUE(std::isfinite(j));
    double gnorm = 0.0;
    for (const UavPair& p : g) gnorm += p.q1.squaredNorm() + p.q2.squaredNorm();
    gnorm = std::sqrt(gnorm);
    const double h = 1e-3, budget = 1e-8 * j + 1e-6 * gnorm;
    for (int k = 0; k < k_steps; ++k) {
      for (int c = 0; c < 4; ++c) {
        Vec2& x = c < 2 ? plan[k].q1 : plan[k].q2;
        const double x0 = x[c % 2];
        x[c % 2] = x0 + h;
        const double jp = cov.Objective(plan);
        x[c % 2] = x0 - h;
        const double jm = cov.Objective(plan);
        x[c % 2] = x0;
        const double fd = (jp - jm) / (2.0 * h);
        const double an = c < 2 ? g[k].q1[c % 2] : g[k].q2[c % 2];
        EXPECT_NEAR(an, fd, budget) << "trial " << trial << " step " << k << " coord " << c;
      }
    }
  }
}

TEST(HorizonCovariance, PredictsByTheMotionModel) {
  Scenario s;
  State x;
  x << 10.0, -5.0, 3.0, 4.0;
  const std::vector<Vec2> u = PredictPositions(s, x, 4);
  ASSERT_EQ(u.size(), 4u);
  for (int k = 0; k < 4; ++k) {
    EXPECT_DOUBLE_EQ(u[k].x(), 10.0 + 3.0 * k * s.slot_s);
    EXPECT_DOUBLE_EQ(u[k].y(), -5.0 + 4.0 * k * s.slot_s);
  }
}

}  // namespace
}  // namespace bisac
