// Tests of the counter-based random streams (core/random.h): draws are a pure
// function of (seed, trial, purpose, slot, block), different keys give
// different numbers, and the normals/uniforms have the right moments.
#include "core/random.h"

#include <cmath>
#include <cstdint>

#include <Eigen/Dense>
#include <gtest/gtest.h>

namespace bisac {
namespace {

TEST(RandomStream, SameKeyGivesIdenticalNumbers) {
  // Two independently constructed streams with the same key, queried in
  // different orders, agree bit for bit.
  const RandomStream a(12345, 7);
  Eigen::Vector4d first[3];
  for (int slot = 0; slot < 3; ++slot) first[slot] = a.Normals4(RandomPurpose::kProcessNoise, slot);
  const RandomStream b(12345, 7);
  for (int slot = 2; slot >= 0; --slot) {
    // Unrelated draws in between must not matter (no hidden state).
    b.Normals4(RandomPurpose::kMeasurementNoise, 100 + slot);
    const Eigen::Vector4d again = b.Normals4(RandomPurpose::kProcessNoise, slot);
    for (int k = 0; k < 4; ++k) EXPECT_EQ(again[k], first[slot][k]) << slot << " " << k;
  }
  const Eigen::Vector4d u1 = a.Uniforms4(RandomPurpose::kTest, 3, 9);
  const Eigen::Vector4d u2 = RandomStream(12345, 7).Uniforms4(RandomPurpose::kTest, 3, 9);
  for (int k = 0; k < 4; ++k) EXPECT_EQ(u1[k], u2[k]);
}

TEST(RandomStream, DifferentKeysDiffer) {
  const Eigen::Vector4d base = RandomStream(1, 2).Normals4(RandomPurpose::kProcessNoise, 3, 4);
  struct Case {
    const char* what;
    Eigen::Vector4d v;
  };
  const Case cases[] = {
      {"seed", RandomStream(2, 2).Normals4(RandomPurpose::kProcessNoise, 3, 4)},
      {"trial", RandomStream(1, 3).Normals4(RandomPurpose::kProcessNoise, 3, 4)},
      {"purpose", RandomStream(1, 2).Normals4(RandomPurpose::kMeasurementNoise, 3, 4)},
      {"purpose (channel)", RandomStream(1, 2).Normals4(RandomPurpose::kChannelErrorSample, 3, 4)},
      {"slot", RandomStream(1, 2).Normals4(RandomPurpose::kProcessNoise, 4, 4)},
      {"block", RandomStream(1, 2).Normals4(RandomPurpose::kProcessNoise, 3, 5)},
      {"seed/trial swapped", RandomStream(2, 1).Normals4(RandomPurpose::kProcessNoise, 3, 4)},
      {"slot/block swapped", RandomStream(1, 2).Normals4(RandomPurpose::kProcessNoise, 4, 3)},
  };
  for (const Case& c : cases) {
    // Continuous draws: any coincidence of even one coordinate would be a bug.
    for (int k = 0; k < 4; ++k) EXPECT_NE(c.v[k], base[k]) << c.what << " coordinate " << k;
  }
  // The four numbers of one block are distinct too.
  for (int i = 0; i < 4; ++i)
    for (int j = i + 1; j < 4; ++j) EXPECT_NE(base[i], base[j]);
}

TEST(RandomStream, NormalMomentsWithinMonteCarloError) {
  // N = 100000 vectors of 4 normals (slot = 0..N-1). For i.i.d. N(0, 1):
  //   sample mean: standard error 1/sqrt(N) = 3.16e-3;
  //   sample variance: standard error sqrt(2/N) = 4.47e-3;
  //   sample covariance of independent coordinates: 1/sqrt(N) = 3.16e-3;
  //   4th moment (3): standard error sqrt((105 - 9)/N) = 3.10e-2.
  // Bound: 5 standard errors per statistic (a two-sided 5-sigma event has
  // probability 5.7e-7; with 4 + 4 + 6 + 4 statistics the chance of a false
  // alarm under a correct generator is < 1e-5, and with a fixed seed the
  // outcome is deterministic anyway).
  constexpr int kN = 100000;
  const RandomStream rs(2024, 1);
  Eigen::Vector4d sum = Eigen::Vector4d::Zero();
  Eigen::Matrix4d sum_sq = Eigen::Matrix4d::Zero();
  Eigen::Vector4d sum4 = Eigen::Vector4d::Zero();
  for (int i = 0; i < kN; ++i) {
    const Eigen::Vector4d z = rs.Normals4(RandomPurpose::kTest, i);
    sum += z;
    sum_sq += z * z.transpose();
    sum4 += z.array().pow(4).matrix();
  }
  const Eigen::Vector4d mean = sum / kN;
  const Eigen::Matrix4d cov = sum_sq / kN - mean * mean.transpose();
  const double se_mean = 1.0 / std::sqrt(kN);
  const double se_var = std::sqrt(2.0 / kN);
  const double se_cov = 1.0 / std::sqrt(kN);
  const double se_m4 = std::sqrt(96.0 / kN);
  for (int i = 0; i < 4; ++i) {
    EXPECT_NEAR(mean[i], 0.0, 5 * se_mean) << i;
    EXPECT_NEAR(cov(i, i), 1.0, 5 * se_var) << i;
    EXPECT_NEAR(sum4[i] / kN, 3.0, 5 * se_m4) << i;
    for (int j = i + 1; j < 4; ++j) EXPECT_NEAR(cov(i, j), 0.0, 5 * se_cov) << i << "," << j;
  }
  // Consecutive slots are uncorrelated as well (lag-1 autocorrelation of the
  // first coordinate, standard error 1/sqrt(N)).
  double lag = 0.0;
  Eigen::Vector4d prev = rs.Normals4(RandomPurpose::kTest, 0);
  for (int i = 1; i < kN; ++i) {
    const Eigen::Vector4d z = rs.Normals4(RandomPurpose::kTest, i);
    lag += prev[0] * z[0];
    prev = z;
  }
  EXPECT_NEAR(lag / (kN - 1), 0.0, 5 * se_cov);
}

TEST(RandomStream, UniformsInOpenUnitIntervalWithRightMoments) {
  // U(0, 1): mean 1/2 (standard error sqrt(1/12 / N) = 9.13e-4), variance
  // 1/12 (standard error sqrt((1/80 - 1/144) / N) = 2.36e-4); 5-sigma bounds.
  // The fraction below 0.1 is 0.1 (standard error sqrt(0.09 / N) = 9.5e-4).
  constexpr int kN = 100000;
  const RandomStream rs(99, 0);
  double sum = 0.0, sum_sq = 0.0;
  int below = 0;
  for (int i = 0; i < kN; ++i) {
    const Eigen::Vector4d u = rs.Uniforms4(RandomPurpose::kTest, i, 1);
    for (int k = 0; k < 4; ++k) {
      ASSERT_GT(u[k], 0.0);
      ASSERT_LT(u[k], 1.0);
    }
    sum += u[0];
    sum_sq += u[0] * u[0];
    below += u[1] < 0.1;
  }
  const double mean = sum / kN;
  EXPECT_NEAR(mean, 0.5, 5 * std::sqrt(1.0 / 12.0 / kN));
  EXPECT_NEAR(sum_sq / kN - mean * mean, 1.0 / 12.0, 5 * std::sqrt((1.0 / 80 - 1.0 / 144) / kN));
  EXPECT_NEAR(static_cast<double>(below) / kN, 0.1, 5 * std::sqrt(0.09 / kN));
}

}  // namespace
}  // namespace bisac
