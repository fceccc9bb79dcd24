// Fisher information and Cramer-Rao bound of the target location (SPEC
// section 2; the letter's eq. 19-22, and eq. 24-27 at the predicted location).
//
//   P = sum_m w_m r_m r_m^T,   r_m = u - q_m,   w_m = 1 / (c^2 sigma_tau,m^2 d_m^2)
//   CRB(u; q1, q2) = trace(P^-1) = (Pa + Pb) / (Pa Pb - Pc^2)          [m^2]
//
// With c^2 sigma_tau,m^2 = d_m^4 / kappa (measurement.h), w_m = kappa / d_m^6.
// The determinant is evaluated in its Cauchy-Binet form
// Pa Pb - Pc^2 = w1 w2 (r1 x r2)^2, exact where the subtraction would cancel
// (collinear geometries). Erratum E11: the information carried by the
// distance-dependent variance (Slepian-Bangs term) is ignored, as the letter does.
//
// The prior-aware objective (SPEC section 5, "Objective", `pcrb`) adds the
// prior information A = (M[n|n-1]_pos)^-1 [1/m^2]:
//
//   f(q) = trace((A + P)^-1) = (tr A + Pa + Pb) / det(A + P)
//   det(A + P) = det A + w1 w2 (r1 x r2)^2 + sum_m w_m r_m^T adj(A) r_m
//
// a sum of terms >= 0 for A symmetric positive semi-definite (adj(A) is then
// PSD too), so no subtraction cancels; with A = 0 it is the CRB above.
// Derivatives (C = (A + P)^-1, P_i = dP/dq_i, P_ij = d^2P/dq_i dq_j):
//   df/dq_i = -tr(C^2 P_i),   d^2f/dq_i dq_j = 2 tr(C^2 P_i C P_j) - tr(C^2 P_ij).
//
// With A = 0 the CRB is a ratio of scalars (the Cauchy-Binet form above):
//   CRB = S / D = N / (kappa c^2),  N = rho1^2 d2^6 + rho2^2 d1^6,  c = r1 x r2,
// so its Hessian is that of a product, in closed form (crb.cc):
//   nabla^2 CRB = CRB [nabla^2 N / N - v v^T + g g^T + 2 e e^T - (2 / c) nabla^2 c],
//   v = nabla N / N,  e = nabla c / c,  g = v - 2 e = nabla log CRB,
// a few dozen flops against the trace formula's 4 x 4 products of 2 x 2 matrices.
#ifndef BISAC_CORE_CRB_H_
#define BISAC_CORE_CRB_H_

#include <array>
#include <span>

#include <Eigen/Core>

#include "core/geometry.h"
#include "core/measurement.h"
#include "core/scenario.h"

namespace bisac {

using Vec4 = Eigen::Vector4d;  // a pair of positions q = (q1x, q1y, q2x, q2y) [m]
using Mat4 = Eigen::Matrix4d;

// The three distinct entries of the 2x2 FIM (eq. 20-22).
struct Fim2 {
  double pa = 0.0;  // eta1^T P eta1 [1/m^2]
  double pb = 0.0;  // eta2^T P eta2 [1/m^2]
  double pc = 0.0;  // eta1^T P eta2 [1/m^2]
  Mat2 Matrix() const {
    Mat2 p;
    p << pa, pc, pc, pb;
    return p;
  }
};

class CrbModel {
 public:
  explicit CrbModel(const Scenario& s);

  // w_m = 1 / (c^2 sigma_tau,m^2 d_m^2) [1/m^4] for UAV m (0 or 1) at
  // horizontal offset r = u - q_m.
  double Weight(int m, const Vec2& r) const;

  // eq. 20-22 at target u (true or predicted).
  Fim2 Fim(const Vec2& u, const UavPair& q) const;

  // eq. 19: CRB [m^2]; +infinity where the FIM is singular (a UAV above the
  // target, or both UAVs on one line through it). With J_crb_q1 / J_crb_q2,
  // the analytic gradient with respect to each UAV position [m^2/m] (what the
  // SCA linearizes, eq. 28); both are NaN where the CRB is infinite.
  double Crb(const Vec2& u, const UavPair& q, Vec2* J_crb_q1 = nullptr,
             Vec2* J_crb_q2 = nullptr) const;

  // The prior-aware objective trace((A + P)^-1) [m^2] (SPEC section 5,
  // `pcrb`), A = prior_information [1/m^2] symmetric PSD. With A == 0 it
  // returns exactly Crb(u, q, J_crb_q1, J_crb_q2) (the same operations, so
  // bit-identical). +infinity (gradients NaN) where A + P is singular.
  double Pcrb(const Vec2& u, const UavPair& q, const Mat2& prior_information,
              Vec2* J_crb_q1 = nullptr, Vec2* J_crb_q2 = nullptr) const;

  // The same objective with its gradient J_crb_q [m^2/m] and exact Hessian
  // H_crb_q [m^2/m^2] over q = (q1x, q1y, q2x, q2y), in closed form (the
  // Newton surrogate of the SCA, eq. 28 to second order). Only the blocks of
  // the UAVs marked in `free` are computed (the others are 0: a held UAV's
  // rows and columns are not needed); the gradient is always complete. With
  // A == 0 the value and gradient are those of Crb() (bit-identical) and H
  // is the ratio form above; otherwise the trace formula (PcrbHessianTraces).
  // +infinity (J, H NaN) where A + P is singular.
  double PcrbHessian(const Vec2& u, const UavPair& q, const Mat2& prior_information,
                     Vec4* J_crb_q, Mat4* H_crb_q,
                     std::array<bool, 2> free = {true, true}) const;
  // The trace formula d^2f/dq_i dq_j = 2 tr(C^2 P_i C P_j) - tr(C^2 P_ij) for
  // any A (the general path of PcrbHessian, and the reference its A = 0
  // closed form is tested against).
  double PcrbHessianTraces(const Vec2& u, const UavPair& q, const Mat2& prior_information,
                           Vec4* J_crb_q, Mat4* H_crb_q,
                           std::array<bool, 2> free = {true, true}) const;

  // The CRB (A = 0) of n configurations sharing one UAV: UAV `moving` (0 or
  // 1) at (x[k], y[k]), the other at q_fixed, written to crb_out[k] [m^2] (the
  // basin check's screen, sca_starts.h). The fixed leg's rho^2 and d^6 once,
  // then per configuration the ratio form CRB = N / (kappa c^2) above: one
  // division, a loop the compiler vectorizes. The same r_m and cross as Crb()
  // (bit for bit), so it equals Crb() to a few rounding errors at any
  // geometry, collinear ones included (the budget is in crb_test.cc), but not
  // bit for bit; +inf where cross = 0 (NaN when both UAVs are above u).
  void CrbOneMoving(const Vec2& u, int moving, const Vec2& q_fixed, std::span<const double> x,
                    std::span<const double> y, std::span<double> crb_out) const;

  double kappa() const { return kappa_; }

 private:
  double h1_sq_;
  double h2_sq_;
  double kappa_;
};

// trace(P^-1) of a general 2x2 FIM; +infinity when det <= 0.
double CrbOfFim(const Fim2& fim);

}  // namespace bisac

#endif  // BISAC_CORE_CRB_H_
