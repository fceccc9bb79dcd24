#include "core/crb.h"

#include <array>
#include <cmath>
#include <limits>

namespace bisac {

CrbModel::CrbModel(const Scenario& s)
    : h1_sq_(s.altitude1_m * s.altitude1_m),
      h2_sq_(s.altitude2_m * s.altitude2_m),
      kappa_(DelayMeasurement(s).kappa()) {}

double CrbModel::Weight(int m, const Vec2& r) const {
  const double d2 = r.squaredNorm() + (m == 0 ? h1_sq_ : h2_sq_);
  return kappa_ / (d2 * d2 * d2);
}

Fim2 CrbModel::Fim(const Vec2& u, const UavPair& q) const {
  const Vec2 r1 = u - q.q1;
  const Vec2 r2 = u - q.q2;
  const double w1 = Weight(0, r1);
  const double w2 = Weight(1, r2);
  Fim2 f;
  f.pa = w1 * r1.x() * r1.x() + w2 * r2.x() * r2.x();
  f.pb = w1 * r1.y() * r1.y() + w2 * r2.y() * r2.y();
  f.pc = w1 * r1.x() * r1.y() + w2 * r2.x() * r2.y();
  return f;
}

namespace {

// The scalars of CRB = S / D at (u; q1, q2) (eq. 19-22; D in its
// Cauchy-Binet form w1 w2 (r1 x r2)^2, see crb.h).
struct CrbTerms {
  Vec2 r1, r2;               // u - q_m [m]
  double rho1_sq, rho2_sq;   // |r_m|^2 [m^2]
  double d1_sq, d2_sq;       // |r_m|^2 + h_m^2 [m^2]
  double w1, w2;             // kappa / d_m^6 [1/m^4]
  double cross;              // r1 x r2 [m^2]
  double s, det;             // S = Pa + Pb [1/m^2], D = Pa Pb - Pc^2 [1/m^4]
};

CrbTerms Terms(const Vec2& u, const UavPair& q, double h1_sq, double h2_sq, double kappa) {
  CrbTerms t;
  t.r1 = u - q.q1;
  t.r2 = u - q.q2;
  t.rho1_sq = t.r1.squaredNorm();
  t.rho2_sq = t.r2.squaredNorm();
  t.d1_sq = t.rho1_sq + h1_sq;
  t.d2_sq = t.rho2_sq + h2_sq;
  t.w1 = kappa / (t.d1_sq * t.d1_sq * t.d1_sq);
  t.w2 = kappa / (t.d2_sq * t.d2_sq * t.d2_sq);
  t.cross = t.r1.x() * t.r2.y() - t.r1.y() * t.r2.x();
  t.s = t.w1 * t.rho1_sq + t.w2 * t.rho2_sq;
  t.det = t.w1 * t.w2 * t.cross * t.cross;
  return t;
}

bool Singular(const CrbTerms& t) { return !(t.det > 0.0) || !std::isfinite(t.det); }

// Where the objective is unbounded: every requested derivative NaN, +infinity.
template <typename... Out>
double Unbounded(Out*... out) {
  const double nan = std::numeric_limits<double>::quiet_NaN();
  ((out != nullptr ? void(out->setConstant(nan)) : void()), ...);
  return std::numeric_limits<double>::infinity();
}

// dCRB/dq_m of CRB = S / D (eq. 28's gradient):
// dw_m/dq_m = 6 w_m r_m / d_m^2 (d(d^-6) = -6 d^-8 (d d^2 / 2), dd^2/dq = -2r),
// drho_m^2/dq_m = -2 r_m, dcross/dq1 = (-r2y, r2x), dcross/dq2 = (r1y, -r1x).
// dCRB = (dS - CRB dD) / D with dD = D (dw_m / w_m + 2 dcross / cross).
// Always inlined: a call would spill CrbTerms to memory on Crb's value path.
[[gnu::always_inline]] inline void CrbGradient(const CrbTerms& t, double crb, Vec2* J_crb_q1, Vec2* J_crb_q2) {
  if (J_crb_q1 != nullptr) {
    const Vec2 dw1 = (6.0 * t.w1 / t.d1_sq) * t.r1;
    const Vec2 ds = dw1 * t.rho1_sq - 2.0 * t.w1 * t.r1;
    const Vec2 dcross(-t.r2.y(), t.r2.x());
    const Vec2 ddet = t.det * (dw1 / t.w1 + (2.0 / t.cross) * dcross);
    *J_crb_q1 = (ds - crb * ddet) / t.det;
  }
  if (J_crb_q2 != nullptr) {
    const Vec2 dw2 = (6.0 * t.w2 / t.d2_sq) * t.r2;
    const Vec2 ds = dw2 * t.rho2_sq - 2.0 * t.w2 * t.r2;
    const Vec2 dcross(t.r1.y(), -t.r1.x());
    const Vec2 ddet = t.det * (dw2 / t.w2 + (2.0 / t.cross) * dcross);
    *J_crb_q2 = (ds - crb * ddet) / t.det;
  }
}

// The Hessian of CRB = N / (kappa c^2) (crb.h), N = a D2^3 + b D1^3 with
// a = rho1^2, b = rho2^2, D_m = d_m^2. In r = u - q (the Hessian in q is the
// same: each block's two sign flips cancel):
//   dN/dr1 = 2 alpha1 r1, alpha1 = D2^3 + 3 b D1^2;  dN/dr2 = 2 alpha2 r2,
//   alpha2 = D1^3 + 3 a D2^2;  d^2N/dr1^2 = 2 alpha1 I + 24 b D1 r1 r1^T,
//   d^2N/dr2^2 = 2 alpha2 I + 24 a D2 r2 r2^T,
//   d^2N/dr1 dr2 = 12 (D1^2 + D2^2) r1 r2^T;
//   dc/dr1 = (r2y, -r2x), dc/dr2 = (-r1y, r1x), d^2c/dr1 dr2 = [0 1; -1 0].
// Blocks (m, n) are filled for free UAVs m, n only.
void CrbHessianRatio(const CrbTerms& t, double crb, std::array<bool, 2> free, Mat4* H) {
  const double a = t.rho1_sq, b = t.rho2_sq, D1 = t.d1_sq, D2 = t.d2_sq;
  const double D1_2 = D1 * D1, D2_2 = D2 * D2;
  const double inv_n = 1.0 / (a * D2_2 * D2 + b * D1_2 * D1);
  const double alpha[2] = {D2_2 * D2 + 3.0 * b * D1_2, D1_2 * D1 + 3.0 * a * D2_2};
  const double curv[2] = {24.0 * b * D1 * inv_n, 24.0 * a * D2 * inv_n};
  const Vec2* r[2] = {&t.r1, &t.r2};
  const double inv_c = 1.0 / t.cross;
  std::array<Vec2, 2> v, e, g;  // nabla N / N, nabla c / c, v - 2 e (per UAV)
  for (int m = 0; m < 2; ++m) v[m] = (2.0 * alpha[m] * inv_n) * *r[m];
  e[0] = inv_c * Vec2(t.r2.y(), -t.r2.x());
  e[1] = inv_c * Vec2(-t.r1.y(), t.r1.x());
  for (int m = 0; m < 2; ++m) g[m] = v[m] - 2.0 * e[m];
  // blk(i, j) = g_i g_j - v_i v_j + 2 e_i e_j + (nabla^2 N / N)_ij, the upper
  // triangle of a diagonal block mirrored (exactly symmetric).
  auto entry = [&](int m, int n, int i, int j) {
    return g[m][i] * g[n][j] - v[m][i] * v[n][j] + 2.0 * (e[m][i] * e[n][j]);
  };
  H->setZero();
  for (int m = 0; m < 2; ++m) {
    if (!free[m]) continue;
    const Vec2& rm = *r[m];
    const double diag = 2.0 * alpha[m] * inv_n;
    const int o = 2 * m;
    (*H)(o, o) = crb * (entry(m, m, 0, 0) + curv[m] * rm.x() * rm.x() + diag);
    (*H)(o + 1, o + 1) = crb * (entry(m, m, 1, 1) + curv[m] * rm.y() * rm.y() + diag);
    (*H)(o, o + 1) = (*H)(o + 1, o) = crb * (entry(m, m, 0, 1) + curv[m] * rm.x() * rm.y());
  }
  if (free[0] && free[1]) {
    const double cross_curv = 12.0 * (D1_2 + D2_2) * inv_n;
    for (int i = 0; i < 2; ++i) {
      for (int j = 0; j < 2; ++j) {
        // d^2c/dr1_i dr2_j / c: +1 at (x, y), -1 at (y, x).
        const double c2 = i == j ? 0.0 : (i == 0 ? 2.0 * inv_c : -2.0 * inv_c);
        (*H)(i, 2 + j) = (*H)(2 + j, i) =
            crb * (entry(0, 1, i, j) + cross_curv * t.r1[i] * t.r2[j] - c2);
      }
    }
  }
}

// CRB = S / D and its gradient (CrbModel::Crb); always inlined, so that
// Pcrb's A = 0 path (the SCA's and the starts' most frequent call) costs
// no more than Crb itself.
[[gnu::always_inline]] inline double CrbAt(const CrbTerms& t, Vec2* J_crb_q1,
                                           Vec2* J_crb_q2) {
  if (Singular(t)) return Unbounded(J_crb_q1, J_crb_q2);
  const double crb = t.s / t.det;
  if (J_crb_q1 != nullptr || J_crb_q2 != nullptr) CrbGradient(t, crb, J_crb_q1, J_crb_q2);
  return crb;
}

}  // namespace

double CrbModel::Crb(const Vec2& u, const UavPair& q, Vec2* J_crb_q1,
                     Vec2* J_crb_q2) const {
  return CrbAt(Terms(u, q, h1_sq_, h2_sq_, kappa_), J_crb_q1, J_crb_q2);
}

void CrbModel::CrbOneMoving(const Vec2& u, int moving, const Vec2& q_fixed,
                            std::span<const double> x, std::span<const double> y,
                            std::span<double> crb_out) const {
  // N = rho1^2 d2^6 + rho2^2 d1^6 is symmetric in the legs and c^2 does not
  // depend on the order of r1 x r2 (the negation is exact), so the moving leg
  // is written as leg 1 here whichever UAV it is.
  const Vec2 rf = u - q_fixed;
  const double rho_f = rf.squaredNorm();
  const double d_f = rho_f + (moving == 0 ? h2_sq_ : h1_sq_);
  const double d6_f = d_f * d_f * d_f;
  const double h_sq = moving == 0 ? h1_sq_ : h2_sq_;
  const double ux = u.x(), uy = u.y(), fx = rf.x(), fy = rf.y(), kappa = kappa_;
  const double* __restrict px = x.data();
  const double* __restrict py = y.data();
  double* __restrict out = crb_out.data();
  const std::size_t n = crb_out.size();
  for (std::size_t k = 0; k < n; ++k) {
    const double rx = ux - px[k], ry = uy - py[k];
    const double rho = rx * rx + ry * ry;
    const double d = rho + h_sq;
    const double c = rx * fy - ry * fx;
    out[k] = (rho * d6_f + rho_f * (d * d * d)) / (kappa * (c * c));
  }
}

namespace {

// One leg's share of the FIM and its derivatives w.r.t. that UAV's position
// (SPEC section 2): P_m = w r r^T, r = u - q_m, w = kappa / d^6.
//   dw/dq = phi r, phi = 6 w / d^2;  dphi/dq = 8 phi r / d^2;  dr/dq = -I.
//   P_a  = dP/dq_a  = phi r_a r r^T - w (e_a r^T + r e_a^T)
//   P_ab = phi [(8 r_a r_b / d^2 - delta_ab) r r^T - r_a (e_b r^T + r e_b^T)
//               - r_b (e_a r^T + r e_a^T)] + w (e_a e_b^T + e_b e_a^T)
struct LegDerivatives {
  Mat2 p;                  // w r r^T
  std::array<Mat2, 2> d;   // P_a, a = x, y
  std::array<Mat2, 3> dd;  // P_xx, P_xy, P_yy
};

// The second derivatives dd only when `second` (a held UAV needs none).
LegDerivatives Leg(const Vec2& r, double d_sq, double kappa, bool second) {
  const double w = kappa / (d_sq * d_sq * d_sq);
  const double phi = 6.0 * w / d_sq;
  const Mat2 rr = r * r.transpose();
  auto sym = [&r](int a) {  // e_a r^T + r e_a^T
    Mat2 s = Mat2::Zero();
    s.row(a) += r.transpose();
    s.col(a) += r;
    return s;
  };
  LegDerivatives leg;
  leg.p = w * rr;
  for (int a = 0; a < 2; ++a) leg.d[a] = phi * r[a] * rr - w * sym(a);
  if (!second) return leg;
  int k = 0;
  for (int a = 0; a < 2; ++a) {
    for (int b = a; b < 2; ++b) {
      const double delta = a == b ? 1.0 : 0.0;
      Mat2 eab = Mat2::Zero();
      eab(a, b) += 1.0;
      eab(b, a) += 1.0;
      leg.dd[k++] = phi * ((8.0 * r[a] * r[b] / d_sq - delta) * rr - r[a] * sym(b) -
                           r[b] * sym(a)) +
                    w * eab;
    }
  }
  return leg;
}

}  // namespace

double CrbModel::Pcrb(const Vec2& u, const UavPair& q, const Mat2& a, Vec2* J_crb_q1,
                      Vec2* J_crb_q2) const {
  if (a.isZero(0.0)) return CrbAt(Terms(u, q, h1_sq_, h2_sq_, kappa_), J_crb_q1, J_crb_q2);
  Vec4 j;
  const bool want = J_crb_q1 != nullptr || J_crb_q2 != nullptr;
  const double f = PcrbHessianTraces(u, q, a, want ? &j : nullptr, nullptr);
  if (J_crb_q1 != nullptr) *J_crb_q1 = j.head<2>();
  if (J_crb_q2 != nullptr) *J_crb_q2 = j.tail<2>();
  return f;
}

double CrbModel::PcrbHessian(const Vec2& u, const UavPair& q, const Mat2& a,
                             Vec4* J_crb_q, Mat4* H_crb_q, std::array<bool, 2> free) const {
  if (!a.isZero(0.0)) return PcrbHessianTraces(u, q, a, J_crb_q, H_crb_q, free);
  const CrbTerms t = Terms(u, q, h1_sq_, h2_sq_, kappa_);
  if (Singular(t)) return Unbounded(J_crb_q, H_crb_q);
  const double crb = t.s / t.det;
  if (J_crb_q != nullptr) {
    Vec2 j1, j2;
    CrbGradient(t, crb, &j1, &j2);
    *J_crb_q << j1, j2;
  }
  if (H_crb_q != nullptr) CrbHessianRatio(t, crb, free, H_crb_q);
  return crb;
}

double CrbModel::PcrbHessianTraces(const Vec2& u, const UavPair& q, const Mat2& a,
                                   Vec4* J_crb_q, Mat4* H_crb_q,
                                   std::array<bool, 2> free) const {
  const Vec2 r[2] = {u - q.q1, u - q.q2};
  const double d_sq[2] = {r[0].squaredNorm() + h1_sq_, r[1].squaredNorm() + h2_sq_};
  const bool second[2] = {H_crb_q != nullptr && free[0], H_crb_q != nullptr && free[1]};
  const LegDerivatives leg[2] = {Leg(r[0], d_sq[0], kappa_, second[0]),
                                 Leg(r[1], d_sq[1], kappa_, second[1])};
  // det(A + P) as a sum of non-negative terms (see crb.h).
  const double w1 = kappa_ / (d_sq[0] * d_sq[0] * d_sq[0]);
  const double w2 = kappa_ / (d_sq[1] * d_sq[1] * d_sq[1]);
  const double cross = r[0].x() * r[1].y() - r[0].y() * r[1].x();
  Mat2 adj_a;
  adj_a << a(1, 1), -a(0, 1), -a(1, 0), a(0, 0);
  const double det = (a(0, 0) * a(1, 1) - a(0, 1) * a(1, 0)) + w1 * w2 * cross * cross +
                     w1 * r[0].dot(adj_a * r[0]) + w2 * r[1].dot(adj_a * r[1]);
  const Mat2 j = a + leg[0].p + leg[1].p;
  if (!(det > 0.0) || !std::isfinite(det)) return Unbounded(J_crb_q, H_crb_q);
  Mat2 c;  // (A + P)^-1 = adj(A + P) / det
  c << j(1, 1), -j(0, 1), -j(1, 0), j(0, 0);
  c /= det;
  const double f = j.trace() / det;
  if (J_crb_q == nullptr && H_crb_q == nullptr) return f;
  const Mat2 c2 = c * c;
  std::array<const Mat2*, 4> pi = {&leg[0].d[0], &leg[0].d[1], &leg[1].d[0], &leg[1].d[1]};
  if (J_crb_q != nullptr) {
    for (int i = 0; i < 4; ++i) (*J_crb_q)[i] = -(c2 * *pi[i]).trace();
  }
  if (H_crb_q != nullptr) {
    H_crb_q->setZero();
    std::array<Mat2, 4> c2p, cp;
    for (int i = 0; i < 4; ++i) {
      if (!free[i / 2]) continue;
      c2p[i] = c2 * *pi[i];
      cp[i] = c * *pi[i];
    }
    for (int i = 0; i < 4; ++i) {
      if (!free[i / 2]) continue;
      for (int k = i; k < 4; ++k) {
        if (!free[k / 2]) continue;
        double h = 2.0 * (c2p[i] * cp[k]).trace();
        if (i / 2 == k / 2) {  // the same UAV: the second derivative of its leg
          const int m = i / 2, ai = i % 2, ak = k % 2;
          h -= (c2 * leg[m].dd[ai + ak]).trace();
        }
        (*H_crb_q)(i, k) = h;
        (*H_crb_q)(k, i) = h;
      }
    }
  }
  return f;
}

double CrbOfFim(const Fim2& fim) {
  const double det = fim.pa * fim.pb - fim.pc * fim.pc;
  if (!(det > 0.0)) return std::numeric_limits<double>::infinity();
  return (fim.pa + fim.pb) / det;
}

}  // namespace bisac
