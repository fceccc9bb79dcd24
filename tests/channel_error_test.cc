// Tests of the channel prediction error and its bound (SPEC section 3):
// |dh| against its definition, eps = psi |M|_F by hand, and the per-slot
// p-quantile against the coverage it must give on fresh draws.
#include "core/channel_error.h"

#include <cmath>
#include <complex>
#include <cstdint>

#include <Eigen/Dense>
#include <gtest/gtest.h>

#include "core/channel.h"
#include "core/random.h"
#include "core/scenario.h"

namespace bisac {
namespace {

TEST(ChannelError, NormIsDistanceBetweenChannelVectors) {
  const ChannelModel ch{Scenario{}};
  const Vec2 q1(140, 100), u_hat(100, 100);
  EXPECT_EQ(ChannelErrorNorm(ch, u_hat, u_hat, q1), 0.0);
  // Same slant range, different point (mirror through q1): identical h, |dh| = 0
  // (the channel depends on u only through d1).
  EXPECT_NEAR(ChannelErrorNorm(ch, Vec2(180, 100), u_hat, q1), 0.0, 1e-22);
  // A hand case: u_true at d1' from q1; h and h' have gains g, g' and
  // phases pi k H/d; |dh|^2 = sum_k |sqrt(g/16) e^{j a k} - sqrt(g'/16) e^{j b k}|^2.
  const Vec2 u_true(110, 95);
  const double d = std::sqrt(40.0 * 40.0 + 2500.0);
  const double dp = std::sqrt(30.0 * 30.0 + 5.0 * 5.0 + 2500.0);
  const double a = std::sqrt(ch.Gain(d) / 16), b = std::sqrt(ch.Gain(dp) / 16);
  double sum = 0.0;
  for (int k = 0; k < 16; ++k) {
    const std::complex<double> hk = std::polar(a, M_PI * k * 50.0 / d);
    const std::complex<double> hpk = std::polar(b, M_PI * k * 50.0 / dp);
    sum += std::norm(hpk - hk);
  }
  EXPECT_NEAR(ChannelErrorNorm(ch, u_true, u_hat, q1), std::sqrt(sum), 1e-12 * std::sqrt(sum));
}

TEST(ChannelError, EpsFromPsiIsPsiTimesFrobeniusNorm) {
  // M = diag(1, 1, 0.5, 0.5): |M|_F = sqrt(1 + 1 + 0.25 + 0.25) = sqrt(2.5)
  // = 1.58113883; eps = 3e-7 * 1.58113883 = 4.74341649e-7.
  const Cov4 m = Eigen::Vector4d(1.0, 1.0, 0.5, 0.5).asDiagonal();
  EXPECT_NEAR(EpsFromPsi(3e-7, m), 4.743416490252569e-07, 1e-20);
  // Off-diagonal entries count twice: add 0.25 at (0,2) and (2,0):
  // sqrt(2.5 + 2 * 0.0625) = sqrt(2.625).
  Cov4 m2 = m;
  m2(0, 2) = m2(2, 0) = 0.25;
  EXPECT_NEAR(EpsFromPsi(1.0, m2), std::sqrt(2.625), 1e-15);
}

TEST(ChannelError, PerSlotQuantileGivesCoveragePOnFreshDraws) {
  // EpsPerSlot returns the order statistic k = ceil(p n) of n = 512 draws of
  // |dh| with u ~ N(u_hat, M_pos). For continuous i.i.d. draws the coverage
  // F(X_(k)) of the k-th order statistic is Beta(k, n + 1 - k), mean
  // k / (n + 1) = 487 / 513 = 0.949318 (p = 0.95), standard deviation
  // sqrt(k (n + 1 - k) / ((n + 1)^2 (n + 2))) = 0.00967.
  // We estimate the coverage in each of 200 slots with 2000 fresh draws (a
  // different stream), so the mean over slots has standard error
  // sqrt(0.00967^2 / 200 + 0.0507 * 0.9493 / (200 * 2000)) = 7.7e-4;
  // the bound is 5 standard errors, 3.9e-3.
  const ChannelModel ch{Scenario{}};
  const Vec2 u_hat(100, 100), q1_prev(140, 100);
  Mat2 m_pos;
  m_pos << 2.1, 0.3, 0.3, 1.6;
  const Mat2 l = m_pos.llt().matrixL();
  const RandomStream stream(7, 3);
  const RandomStream fresh(8, 3);
  const CVec h_hat = ch.Vector(u_hat, q1_prev);
  double coverage_sum = 0.0;
  constexpr int kSlots = 200, kFresh = 2000;
  for (int slot = 0; slot < kSlots; ++slot) {
    const double eps = EpsPerSlot(ch, u_hat, m_pos, q1_prev, 0.95, stream, slot);
    ASSERT_GT(eps, 0.0);
    // Deterministic: the same stream and slot give the same bound.
    ASSERT_EQ(eps, EpsPerSlot(ch, u_hat, m_pos, q1_prev, 0.95, stream, slot));
    int covered = 0;
    for (int i = 0; i < kFresh / 2; ++i) {
      const Eigen::Vector4d z = fresh.Normals4(RandomPurpose::kTest, slot, i);
      for (int j = 0; j < 2; ++j) {
        const Vec2 u = u_hat + l * z.segment<2>(2 * j);
        covered += (ch.Vector(u, q1_prev) - h_hat).norm() <= eps;
      }
    }
    coverage_sum += static_cast<double>(covered) / kFresh;
  }
  EXPECT_NEAR(coverage_sum / kSlots, 487.0 / 513.0, 3.9e-3);
}

}  // namespace
}  // namespace bisac
