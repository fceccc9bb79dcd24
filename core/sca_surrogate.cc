#include "core/sca_surrogate.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include "core/sca_dense.h"

namespace bisac {
namespace {

// Eigendecomposition of a symmetric n x n block (n <= 4) by cyclic Jacobi
// rotations: a = V diag(lambda) V^T. Hand-written rather than Eigen's
// SelfAdjointEigenSolver, whose instantiation dominated this file's build
// (268 s, 1.5 GB with the sanitizer flags); for n <= 4 it converges in a few
// sweeps to rounding.
// N is fixed (4: the 2 x 2 case has its closed form, PositivePart2) so every
// loop unrolls and the matrix stays in registers (the rotation loops
// explicitly: GCC left them rolled, and unrolled they cost 24 % fewer
// instructions per positive part in the SCA).
template <int N>
void SymmetricEigenN(Mat4 a, Vec4* lambda, Mat4* v) {
  constexpr int n = N;
  v->setIdentity();
  for (int sweep = 0; sweep < 30; ++sweep) {
    double off = 0.0, diag = 0.0;
    for (int p = 0; p < n; ++p) {
      diag += a(p, p) * a(p, p);
      for (int q = p + 1; q < n; ++q) off += a(p, q) * a(p, q);
    }
    if (!(off > 1e-16 * diag)) break;
#pragma GCC unroll 4
    for (int p = 0; p < n; ++p) {
#pragma GCC unroll 4
      for (int q = p + 1; q < n; ++q) {
        if (a(p, q) == 0.0) continue;
        // The rotation annihilating a(p, q) (Golub & Van Loan, Alg. 8.4.1),
        // applied to the symmetric a by its closed-form update (only rows
        // and columns p, q change; a(p, q) becomes 0).
        const double apq = a(p, q);
        const double theta = (a(q, q) - a(p, p)) / (2.0 * apq);
        const double t = (theta >= 0.0 ? 1.0 : -1.0) /
                         (std::abs(theta) + std::sqrt(theta * theta + 1.0));
        const double c = 1.0 / std::sqrt(t * t + 1.0), s = t * c;
        a(p, p) -= t * apq;
        a(q, q) += t * apq;
        a(p, q) = a(q, p) = 0.0;
        for (int k = 0; k < n; ++k) {
          if (k == p || k == q) continue;
          const double akp = a(k, p), akq = a(k, q);
          a(k, p) = a(p, k) = c * akp - s * akq;
          a(k, q) = a(q, k) = s * akp + c * akq;
        }
        for (int k = 0; k < n; ++k) {
          const double vkp = (*v)(k, p), vkq = (*v)(k, q);
          (*v)(k, p) = c * vkp - s * vkq;
          (*v)(k, q) = s * vkp + c * vkq;
        }
      }
    }
  }
  lambda->setZero();
  for (int p = 0; p < n; ++p) (*lambda)[p] = a(p, p);
}

// True when the leading n x n block of h is positive definite (a Cholesky
// factorization succeeds): the common case near a minimum.
bool PositiveDefinite(const Mat4& h, int n) {
  double l[kScaMaxVars][kScaMaxVars];  // written before read
  return CholeskyLower(h, n, l);
}

// [h]_+ of a symmetric 2 x 2 block in closed form: eigenvalues
// lambda_pm = m +- sqrt(((a - c) / 2)^2 + b^2), m = (a + c) / 2, the smaller
// in magnitude as det / (the larger) (no cancellation). With lambda_- < 0 <
// lambda_+, [h]_+ = lambda_+ v v^T and v v^T = (h - lambda_- I) / (lambda_+ -
// lambda_-) (Cayley-Hamilton), so no eigenvector is formed.
Mat4 PositivePart2(const Mat4& h) {
  Mat4 out = Mat4::Zero();
  const double a = h(0, 0), b = h(0, 1), c = h(1, 1);
  const double det = a * c - b * b;
  if (a > 0.0 && det > 0.0) {  // positive definite: h itself
    out.topLeftCorner<2, 2>() = h.topLeftCorner<2, 2>();
    return out;
  }
  const double m = 0.5 * (a + c);
  const double rad = std::hypot(0.5 * (a - c), b);
  if (!(rad > 0.0)) {  // a multiple of I (a = c <= 0 here, b = 0): [h]_+ = 0
    return out;
  }
  double hi, lo;
  if (m >= 0.0) {
    hi = m + rad;
    lo = det / hi;
  } else {
    lo = m - rad;
    hi = det / lo;
  }
  if (!(hi > 0.0)) return out;  // negative semi-definite
  if (!(lo < 0.0)) {            // PSD with a zero eigenvalue: h itself
    out.topLeftCorner<2, 2>() = h.topLeftCorner<2, 2>();
    return out;
  }
  const double k = hi / (hi - lo);
  out(0, 0) = k * (a - lo);
  out(1, 1) = k * (c - lo);
  out(0, 1) = out(1, 0) = k * b;
  return out;
}

// h - s I = L D L^T (L unit lower triangular, D diagonal) for the symmetric
// 4 x 4 h, without pivoting: ~40 flops, then ~30 per solve. Stable where
// h - s I is positive definite (the shift below the spectrum) and where it
// is nearly so (a Rayleigh-quotient shift next to the smallest eigenvalue:
// one pivot ~0, which is what inverse iteration wants); elsewhere a bad
// factor can only spoil (lambda, v), and the caller's residual and
// definiteness checks catch that. False on a zero or non-finite pivot.
class ShiftedLdlt {
 public:
  bool Factor(const Mat4& h, double s) {
#pragma GCC unroll 4
    for (int j = 0; j < 4; ++j) {
      double dj = h(j, j) - s;
#pragma GCC unroll 4
      for (int k = 0; k < j; ++k) dj -= l_[j][k] * l_[j][k] * d_[k];
      if (!(std::abs(dj) > 0.0) || !std::isfinite(dj)) return false;
      d_[j] = dj;
#pragma GCC unroll 4
      for (int i = j + 1; i < 4; ++i) {
        double v = h(i, j);
#pragma GCC unroll 4
        for (int k = 0; k < j; ++k) v -= l_[i][k] * l_[j][k] * d_[k];
        l_[i][j] = v / dj;
      }
    }
    return true;
  }
  // y = (h - s I)^-1 x.
  Vec4 Solve(const Vec4& x) const {
    double z[4];
#pragma GCC unroll 4
    for (int i = 0; i < 4; ++i) {
      double v = x[i];
#pragma GCC unroll 4
      for (int k = 0; k < i; ++k) v -= l_[i][k] * z[k];
      z[i] = v;
    }
#pragma GCC unroll 4
    for (int i = 0; i < 4; ++i) z[i] /= d_[i];
#pragma GCC unroll 4
    for (int i = 3; i >= 0; --i) {
#pragma GCC unroll 4
      for (int k = i + 1; k < 4; ++k) z[i] -= l_[k][i] * z[k];
    }
    return Vec4(z[0], z[1], z[2], z[3]);
  }

 private:
  double l_[4][4];  // strictly lower part used
  double d_[4];
};

// The characteristic polynomial p(x) = det(x I - a) = x^4 - c1 x^3 + c2 x^2
// - c3 x + c4 of a symmetric 4 x 4 a with entries O(1) (c_k: the sums of the
// principal k x k minors; c4 = det a). All its roots are real.
struct CharPoly4 {
  double c1 = 0.0, c2 = 0.0, c3 = 0.0, c4 = 0.0;

  explicit CharPoly4(const Mat4& a) {
    // 2 x 2 minors (rows r0, r1; columns k0, k1).
    auto minor = [&a](int r0, int r1, int k0, int k1) {
      return a(r0, k0) * a(r1, k1) - a(r0, k1) * a(r1, k0);
    };
    c1 = a(0, 0) + a(1, 1) + a(2, 2) + a(3, 3);
    c2 = minor(0, 1, 0, 1) + minor(0, 2, 0, 2) + minor(0, 3, 0, 3) + minor(1, 2, 1, 2) +
         minor(1, 3, 1, 3) + minor(2, 3, 2, 3);
    auto minor3 = [&](int i, int j, int k) {  // principal minor on {i, j, k}
      return a(i, i) * minor(j, k, j, k) - a(i, j) * minor(j, k, i, k) +
             a(i, k) * minor(j, k, i, j);
    };
    c3 = minor3(0, 1, 2) + minor3(0, 1, 3) + minor3(0, 2, 3) + minor3(1, 2, 3);
    // det a by the Laplace expansion along rows (0, 1).
    c4 = minor(0, 1, 0, 1) * minor(2, 3, 2, 3) - minor(0, 1, 0, 2) * minor(2, 3, 1, 3) +
         minor(0, 1, 0, 3) * minor(2, 3, 1, 2) + minor(0, 1, 1, 2) * minor(2, 3, 0, 3) -
         minor(0, 1, 1, 3) * minor(2, 3, 0, 2) + minor(0, 1, 2, 3) * minor(2, 3, 0, 1);
  }

  // The largest root below 0 when p(0) = c4 < 0 (an odd number of negative
  // eigenvalues), by Laguerre's method from x = 0 moving down: for a
  // polynomial with real roots only, its iterates fall monotonically to the
  // nearest root below, cubically near it (the classical property of
  // Laguerre's method on real-rooted polynomials): 2-4 steps (2.8 on the
  // peer problems). In the form multiplied through by
  // p (one square root and one division a step):
  //   x -= n p / (p' - sqrt((n-1) ((n-1) p'^2 - n p p''))),  n = 4, p < 0.
  // Only an estimate: the caller refines the eigenpair and checks it.
  double LargestNegativeRoot() const {
    double x = 0.0;
    for (int it = 0; it < 12; ++it) {
      const double p = (((x - c1) * x + c2) * x - c3) * x + c4;
      if (!(p < 0.0)) break;  // at the root to rounding (or past it)
      const double dp = ((4.0 * x - 3.0 * c1) * x + 2.0 * c2) * x - c3;
      const double ddp = (12.0 * x - 6.0 * c1) * x + 2.0 * c2;
      const double denom = dp - std::sqrt(std::max(3.0 * (3.0 * dp * dp - 4.0 * p * ddp), 0.0));
      if (!(denom < 0.0)) break;
      const double step = 4.0 * p / denom;  // > 0
      x -= step;
      if (!(step > 1e-15 * (std::abs(x) + 1e-300))) break;
    }
    return x;
  }

  // True when, mu being a root of p (to rounding), the other three roots are
  // certainly positive: the deflated cubic p(x) / (x - mu) = x^3 + b2 x^2 +
  // b1 x + b0 (synthetic division) has only real roots, so by Descartes'
  // rule they are all positive exactly when its coefficients alternate in
  // sign: b2 < 0 < b1, b0 < 0. Each is required beyond 1e-10 (in the units
  // of the entries, O(1)); the rounding of c_k and of the division is
  // ~1e-13, so a smallest positive eigenvalue product below ~1e-10 is left
  // to the caller's factorization test.
  bool OtherRootsPositive(double mu) const {
    constexpr double kMargin = 1e-10;
    const double b2 = mu - c1;
    const double b1 = c2 + mu * b2;
    const double b0 = mu * b1 - c3;
    return b2 < -kMargin && b1 > kMargin && b0 < -kMargin;
  }
};

// Rayleigh-quotient iteration on the symmetric 4 x 4 h from the unit vector
// *x, at most 6 steps, until |h x - lambda x| <= target; false when that is
// not reached.
bool RayleighQuotientIteration(const Mat4& h, double target, Vec4* x, double* lambda) {
  ShiftedLdlt ldlt;
  const double target_sq = target * target;
  Vec4 hx = h * *x;
  *lambda = x->dot(hx);
  double residual_sq = (hx - *lambda * *x).squaredNorm();
  for (int it = 0; it < 6 && !(residual_sq <= target_sq); ++it) {
    if (!ldlt.Factor(h, *lambda)) break;  // lambda an eigenvalue to rounding
    const Vec4 y = ldlt.Solve(*x);
    if (!y.allFinite()) break;
    *x = y / y.norm();
    hx = h * *x;
    *lambda = x->dot(hx);
    residual_sq = (hx - *lambda * *x).squaredNorm();
  }
  return residual_sq <= target_sq;
}

// [h]_+ = h - lambda v v^T when h (4 x 4) has exactly one negative
// eigenvalue lambda, unit eigenvector v: the common indefinite case of the
// CRB Hessian. cp is the characteristic polynomial of h / scale (scale =
// max|h_ij|) with det < 0. lambda is first estimated as its largest negative
// root (Laguerre), v by one inverse-iteration solve at that estimate (one
// LDL^T), then Rayleigh-quotient iteration to a residual |h v - lambda v| <=
// 16 eps scale (usually met already). Accepted only when lambda < 0 and the
// other three eigenvalues are certified positive: by the signs of the
// deflated polynomial (CharPoly4::OtherRootsPositive), or, where those are
// too close to 0 to tell, by a Cholesky factorization of h + 2 |lambda| v v^T.
// The gap from lambda to them is then >= |lambda|, so [h]_+ is off by at most
// ~2 |h v - lambda v|, however the estimate was found. False (the caller
// falls back to Jacobi) otherwise.
bool PositivePartOneNegative(const Mat4& h, double scale, const CharPoly4& cp, Mat4* out) {
  const double estimate = scale * cp.LargestNegativeRoot();
  ShiftedLdlt ldlt;
  if (!ldlt.Factor(h, estimate) && !ldlt.Factor(h, estimate - 1e-12 * scale)) return false;
  const Vec4 y = ldlt.Solve(Vec4::Constant(0.5));
  if (!y.allFinite() || !(y.squaredNorm() > 0.0)) return false;
  Vec4 x = y / y.norm();
  const double target = 16.0 * std::numeric_limits<double>::epsilon() * scale;
  double lambda = 0.0;
  if (!RayleighQuotientIteration(h, target, &x, &lambda) || !(lambda < 0.0)) return false;
  // x x^T is exactly symmetric, so out is whenever h is.
  const Mat4 vv = x * x.transpose();
  if (!cp.OtherRootsPositive(lambda / scale) && !PositiveDefinite(h - 2.0 * lambda * vv, 4)) {
    return false;
  }
  *out = h - lambda * vv;
  return true;
}

}  // namespace

Mat4 PositivePart(const Mat4& h, int n) {
  if (n == 2) return PositivePart2(h);
  Mat4 out = Mat4::Zero();
  if (n != 4) return out;  // n = 2 or 4 only (sca_surrogate.h)
  auto copy_block = [&] {
    for (int i = 0; i < n; ++i) {
      for (int j = 0; j < n; ++j) out(i, j) = h(i, j);
    }
    return out;
  };
  // Gershgorin's lower bound of the spectrum above 0: positive definite.
  // Otherwise the sign of det h (the characteristic polynomial's constant
  // term) sorts the cases: < 0, an odd number of negative eigenvalues (one:
  // the common indefinite case, PositivePartOneNegative); >= 0, positive
  // definite (a Cholesky factorization confirms it) or an even number of
  // negative ones. Jacobi for whatever remains.
  double lower = std::numeric_limits<double>::infinity(), scale = 0.0;
  for (int i = 0; i < 4; ++i) {
    double radius = 0.0;
    for (int k = 0; k < 4; ++k) {
      if (k != i) radius += std::abs(h(i, k));
      scale = std::max(scale, std::abs(h(i, k)));
    }
    lower = std::min(lower, h(i, i) - radius);
  }
  if (lower > 0.0) return copy_block();
  if (scale > 0.0 && std::isfinite(scale)) {
    const CharPoly4 cp(h * (1.0 / scale));  // one division, not 16
    if (cp.c4 < 0.0) {
      if (PositivePartOneNegative(h, scale, cp, &out)) return out;
    } else if (PositiveDefinite(h, n)) {
      return copy_block();
    }
  }
  Vec4 lambda;
  Mat4 v;
  SymmetricEigenN<4>(h, &lambda, &v);
  // Smallest eigenvalue by a plain loop: GCC 12 warns (-Warray-bounds, a false
  // positive) on Eigen's vectorized minCoeff over a dynamic head of a Vec4.
  double lambda_min = lambda[0];
  for (int k = 1; k < n; ++k) lambda_min = std::min(lambda_min, lambda[k]);
  if (lambda_min >= 0.0) return copy_block();  // already PSD: h itself
  // sum_k lambda_k+ v_k v_k^T by plain loops: no dynamic-size temporaries.
  for (int k = 0; k < n; ++k) {
    if (lambda[k] <= 0.0) continue;
    for (int i = 0; i < n; ++i) {
      for (int j = 0; j < n; ++j) out(i, j) += lambda[k] * v(i, k) * v(j, k);
    }
  }
  return out;
}

void SetSurrogate(const Vec4& g, const Mat4& hess_plus, double tau, ConvexSubproblem* sp) {
  // Fixed-size operations only (the dynamic n x n blocks cost ~5x).
  const int n = sp->num_vars;
  sp->g = g;
  sp->b = hess_plus;
  if (n < kScaMaxVars) {
    for (int i = 0; i < kScaMaxVars; ++i) {
      for (int k = 0; k < kScaMaxVars; ++k) {
        if (i >= n || k >= n) sp->b(i, k) = 0.0;
      }
    }
  }
  for (int i = 0; i < n; ++i) sp->b(i, i) += tau;
}

}  // namespace bisac
