#include "core/sca_dense.h"

#include <cmath>
#include <utility>

namespace bisac {

bool SolveDense(double (*a)[kScaKktSize + 1], int n, double* x) {
  for (int c = 0; c < n; ++c) {
    int piv = c;
    for (int i = c + 1; i < n; ++i) {
      if (std::abs(a[i][c]) > std::abs(a[piv][c])) piv = i;
    }
    if (!(std::abs(a[piv][c]) > 0.0)) return false;
    if (piv != c) std::swap(a[piv], a[c]);
    for (int i = c + 1; i < n; ++i) {
      const double m = a[i][c] / a[c][c];
      if (m == 0.0) continue;
      for (int k = c; k <= n; ++k) a[i][k] -= m * a[c][k];
    }
  }
  for (int i = n - 1; i >= 0; --i) {
    double v = a[i][n];
    for (int k = i + 1; k < n; ++k) v -= a[i][k] * x[k];
    x[i] = v / a[i][i];
  }
  return true;
}

namespace {

// The factorization of CholeskyLower for a fixed N: every loop unrolls and
// the factor stays in registers (the runtime-n loops cost ~2x the
// instructions). The same operations in the same order for every N.
template <int N>
bool CholeskyLowerN(const Mat4& a, double (*l)[kScaMaxVars]) {
#pragma GCC unroll 4
  for (int j = 0; j < N; ++j) {
    double d = a(j, j);
#pragma GCC unroll 4
    for (int k = 0; k < j; ++k) d -= l[j][k] * l[j][k];
    if (!(d > 0.0)) return false;
    l[j][j] = std::sqrt(d);
#pragma GCC unroll 4
    for (int i = j + 1; i < N; ++i) {
      double v = a(i, j);
#pragma GCC unroll 4
      for (int k = 0; k < j; ++k) v -= l[i][k] * l[j][k];
      l[i][j] = v / l[j][j];
    }
  }
  return true;
}

}  // namespace

bool CholeskyLower(const Mat4& a, int n, double (*l)[kScaMaxVars]) {
  switch (n) {
    case 1: return CholeskyLowerN<1>(a, l);
    case 2: return CholeskyLowerN<2>(a, l);
    case 3: return CholeskyLowerN<3>(a, l);
    case 4: return CholeskyLowerN<4>(a, l);
    default: return n == 0;
  }
}

}  // namespace bisac
