// The surrogate of one SCA step (SPEC section 5; the letter's eq. 28 and
// erratum E5): in the scaled coordinates of sca_slot.h and the objective
// normalized at the iterate, F(x) = f(q(x)) / f(q^k), the model
//
//   F(x^k + d) ~ 1 + g^T d + 1/2 d^T B d,    g = grad F(x^k),
//
//   letter    B = tau I with a vanishing tau (the first-order expansion of
//             eq. 28 alone; tau only breaks ties and keeps the KKT regular)
//   proximal  B = [nabla^2 F(x^k)]_+ + tau I    (curvature kHessian, default)
//             B = tau I                         (curvature kIdentity)
//
// [H]_+ is the positive part of the exact Hessian (crb.h, closed form):
// its eigendecomposition with negative eigenvalues set to 0, so the model
// lies above the second-order expansion. tau is raised until the model
// majorizes F at the new point (Majorized), so every accepted step lowers
// the objective; near a local minimum tau falls and the step is Newton's.
#ifndef BISAC_CORE_SCA_SURROGATE_H_
#define BISAC_CORE_SCA_SURROGATE_H_

#include "core/crb.h"
#include "core/sca_subproblem.h"

namespace bisac {

// The curvature of the proximal surrogate.
enum class ScaCurvature {
  kHessian,   // [nabla^2 F]_+ + tau I: a Newton-type SCA (default)
  kIdentity,  // tau I: first-order, the SPEC's proximal term alone
};

// The positive part of the symmetric h restricted to its leading n x n block
// (n = 2: closed form; n = 4: Gershgorin or Cholesky test, the one-negative
// deflation when det h < 0, else cyclic Jacobi); zero elsewhere (and all
// zero for any other n).
Mat4 PositivePart(const Mat4& h, int n);

// Sets sp->g and sp->b: gradient g and curvature hess_plus + tau I on the
// first sp->num_vars coordinates.
void SetSurrogate(const Vec4& g, const Mat4& hess_plus, double tau, ConvexSubproblem* sp);

// The majorization test at x^k + d: F(x^k + d) <= 1 + g^T d + 1/2 d^T B d
// (to 1e-15), with f_ratio = F(x^k + d) and model_change = sp.ModelChange(d)
// (ConvexSubproblem: g^T d + 1/2 d^T B d).
inline bool Majorized(double model_change, double f_ratio) {
  return f_ratio <= 1.0 + model_change + 1e-15;
}

}  // namespace bisac

#endif  // BISAC_CORE_SCA_SURROGATE_H_
