// Tests of the surrogate's curvature (core/sca_surrogate.h): the positive
// part [H]_+ of a symmetric block (n = 2 in closed form, n = 4 by Jacobi)
// against the matrix built from known eigenvalues and eigenvectors, on many
// random spectra: definite, indefinite, semi-definite, near-repeated.
#include "core/sca_surrogate.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <random>

#include <Eigen/Dense>
#include <gtest/gtest.h>

namespace bisac {
namespace {

constexpr double kEps = std::numeric_limits<double>::epsilon();

// h = V diag(lambda) V^T with V a random orthogonal n x n matrix (QR of a
// Gaussian one) and the spectrum drawn by kind: 0 all positive, 1 mixed
// signs, 2 all non-positive (one exactly 0), 3 mixed with one eigenvalue
// ~1e-9 of the largest, 4 a positive pair 1e-7 apart and the rest of either
// sign, 5 exactly one negative, 6 the same with one positive ~1e-9 of the
// largest, 7 exactly three negative, 8 one negative and three positive ~1e-6
// of it; scaled by 10^[-6, 6]. expected = V diag(max(lambda, 0)) V^T.
struct Case {
  Mat4 h = Mat4::Zero();
  Mat4 expected = Mat4::Zero();
  double norm = 0.0;  // max |lambda|
};

Case RandomCase(std::mt19937_64& rng, int n, int kind) {
  std::normal_distribution<double> gauss;
  std::uniform_real_distribution<double> unit(0.1, 1.0), sign(-1.0, 1.0);
  Eigen::MatrixXd g(n, n);
  for (int i = 0; i < n; ++i) {
    for (int j = 0; j < n; ++j) g(i, j) = gauss(rng);
  }
  const Eigen::MatrixXd v = Eigen::HouseholderQR<Eigen::MatrixXd>(g).householderQ();
  Eigen::VectorXd lambda(n);
  for (int i = 0; i < n; ++i) {
    switch (kind) {
      case 0: lambda[i] = unit(rng); break;
      case 1: lambda[i] = (i % 2 == 0 ? 1.0 : -1.0) * unit(rng); break;
      case 2: lambda[i] = i == 0 ? 0.0 : -unit(rng); break;
      case 3: lambda[i] = i == 0 ? 1e-9 * sign(rng) : (i % 2 == 0 ? 1.0 : -1.0) * unit(rng); break;
      case 4: lambda[i] = i < 2 ? 0.5 + 1e-7 * i : sign(rng); break;
      // Exactly one negative eigenvalue (the CRB Hessian's common indefinite
      // case, PositivePartOneNegative), the last positive one ~1e-9 of the
      // largest where the kind is 6.
      case 5: lambda[i] = i == 0 ? -unit(rng) : unit(rng); break;
      case 6: lambda[i] = i == 0 ? -unit(rng) : (i == 3 ? 1e-9 * unit(rng) : unit(rng)); break;
      // Exactly three negative (det < 0, as with one: the odd-count path
      // must reject it and fall back).
      case 7: lambda[i] = i == 0 ? unit(rng) : -unit(rng); break;
      // One negative, the three positive ones ~1e-6 of the largest: the
      // deflated polynomial's signs too close to 0 to certify them.
      default: lambda[i] = i == 0 ? -unit(rng) : 1e-6 * unit(rng); break;
    }
  }
  const double scale = std::pow(10.0, 12.0 * std::uniform_real_distribution<double>()(rng) - 6.0);
  lambda *= scale;
  Case c;
  const Eigen::MatrixXd h = v * lambda.asDiagonal() * v.transpose();
  const Eigen::MatrixXd e = v * lambda.cwiseMax(0.0).asDiagonal() * v.transpose();
  for (int i = 0; i < n; ++i) {
    for (int j = 0; j < n; ++j) {
      c.h(i, j) = 0.5 * (h(i, j) + h(j, i));  // exactly symmetric
      c.expected(i, j) = e(i, j);
    }
  }
  c.norm = lambda.cwiseAbs().maxCoeff();
  return c;
}

// Error budget, per entry, relative to max |lambda|:
//  * the reference itself: h and expected are each formed in ~2n^2 operations
//    on entries <= max|lambda|: 4 n eps; [.]_+ is 1-Lipschitz (Frobenius),
//    so h's rounding moves [h]_+ by no more: 8 n eps together;
//  * n = 2, closed form: the eigenvalues to ~4 eps max|lambda| (the smaller
//    as det / larger, det to 2 eps max|lambda|^2), then 3 operations: 8 eps;
//  * n = 4, cyclic Jacobi: stopped when off(a)^2 <= 1e-16 sum a_pp^2, so the
//    neglected off-diagonal part (and by 1-Lipschitz the error of [h]_+) is
//    <= 1e-8 max|lambda| sqrt(n) in the worst case; the quadratic
//    convergence leaves ~rounding in practice, but 1e-8 is what is promised;
//    the ~20 rotations add 64 eps;
//  * n = 4 with one negative eigenvalue: h - lambda v v^T with the Rayleigh
//    quotient iteration's residual |h v - lambda v| <= 16 eps max|h_ij| and a
//    gap >= |lambda| to the rest: <= 32 eps max|lambda| sqrt(n), inside the
//    same bound.
TEST(PositivePart, MatchesTheSpectralDefinitionForTwoByTwo) {
  std::mt19937_64 rng(2222);
  for (int trial = 0; trial < 5000; ++trial) {
    const Case c = RandomCase(rng, 2, trial % 5);  // kinds 0-4
    const Mat4 p = PositivePart(c.h, 2);
    const double tol = (16.0 + 8.0) * kEps * c.norm;
    for (int i = 0; i < 4; ++i) {
      for (int j = 0; j < 4; ++j) {
        EXPECT_NEAR(p(i, j), c.expected(i, j), tol)
            << "trial " << trial << " kind " << trial % 5 << " (" << i << ", " << j << ")";
      }
    }
    EXPECT_EQ(p, p.transpose()) << "trial " << trial;
  }
}

TEST(PositivePart, MatchesTheSpectralDefinitionForFourByFour) {
  std::mt19937_64 rng(4444);
  for (int trial = 0; trial < 5000; ++trial) {
    const Case c = RandomCase(rng, 4, trial % 9);
    const Mat4 p = PositivePart(c.h, 4);
    const double tol = 2e-8 * c.norm + (32.0 + 64.0) * kEps * c.norm;
    EXPECT_LE((p - c.expected).cwiseAbs().maxCoeff(), tol)
        << "trial " << trial << " kind " << trial % 9;
  }
}

// Only the leading n x n block is read and written; a definite block is
// returned exactly; zero stays zero.
TEST(PositivePart, ReadsAndWritesTheLeadingBlockOnly) {
  Mat4 h = Mat4::Constant(7.0);
  h.topLeftCorner<2, 2>() << 2.0, 1.0, 1.0, 3.0;
  Mat4 expected = Mat4::Zero();
  expected.topLeftCorner<2, 2>() = h.topLeftCorner<2, 2>();
  EXPECT_EQ(PositivePart(h, 2), expected);
  EXPECT_EQ(PositivePart(Mat4::Zero(), 2), Mat4::Zero());
  EXPECT_EQ(PositivePart(Mat4::Zero(), 4), Mat4::Zero());
  // Hand-worked: [[1, 2], [2, 1]] has eigenvalues 3, -1 with v = (1, 1)/sqrt 2:
  // [h]_+ = 3/2 [[1, 1], [1, 1]].
  Mat4 g = Mat4::Zero();
  g.topLeftCorner<2, 2>() << 1.0, 2.0, 2.0, 1.0;
  const Mat4 p = PositivePart(g, 2);
  for (int i = 0; i < 2; ++i) {
    for (int j = 0; j < 2; ++j) EXPECT_NEAR(p(i, j), 1.5, 4.0 * kEps);
  }
  EXPECT_EQ(p.bottomRows<2>(), Mat4::Zero().bottomRows<2>());
}

}  // namespace
}  // namespace bisac
