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

}  // namespace bisac

#endif  // BISAC_CORE_SCA_DENSE_H_
