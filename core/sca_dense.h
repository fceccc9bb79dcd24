// Dense solves of the SCA's tiny systems (at most 9 unknowns), shared by the
// subproblem (sca_subproblem.cc) and the surrogate's curvature
// (sca_surrogate.cc). Hand-written for the fixed tiny sizes: no Eigen
// LU/Cholesky instantiation to build (the former cost of those files).
#ifndef BISAC_CORE_SCA_DENSE_H_
#define BISAC_CORE_SCA_DENSE_H_

#include "core/sca_subproblem.h"

namespace bisac {

// Solves a x = rhs for the n x n matrix a (n <= 9, row-major, rhs in column
// n) by Gaussian elimination with partial pivoting, in place. False when a
// is singular.
bool SolveDense(double (*a)[kScaKktSize + 1], int n, double* x);

// The lower Cholesky factor l (a = l l^T) of the leading n x n block of the
// symmetric a (n <= 4; only its lower triangle is read), ~n^3/6 flops. False
// when that block is not positive definite; l is then incomplete.
bool CholeskyLower(const Mat4& a, int n, double (*l)[kScaMaxVars]);

// (l l^T)^-1 rhs on the first N coordinates (forward then back
// substitution with CholeskyLower's factor, N <= 4); 0 beyond them. Inline
// and at a fixed size: it runs in every subproblem.
template <int N>
inline Vec4 CholeskySolve(const double (*l)[kScaMaxVars], const Vec4& rhs) {
  static_assert(N >= 1 && N <= kScaMaxVars);
  double z[kScaMaxVars];
#pragma GCC unroll 4
  for (int j = 0; j < N; ++j) {  // L z = rhs
    double v = rhs[j];
#pragma GCC unroll 4
    for (int k = 0; k < j; ++k) v -= l[j][k] * z[k];
    z[j] = v / l[j][j];
  }
#pragma GCC unroll 4
  for (int i = N - 1; i >= 0; --i) {  // L^T y = z
    double v = z[i];
#pragma GCC unroll 4
    for (int k = i + 1; k < N; ++k) v -= l[k][i] * z[k];
    z[i] = v / l[i][i];
  }
  for (int i = N; i < kScaMaxVars; ++i) z[i] = 0.0;
  return Vec4(z[0], z[1], z[2], z[3]);
}

}  // namespace bisac

#endif  // BISAC_CORE_SCA_DENSE_H_
