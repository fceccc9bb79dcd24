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

double CrbModel::Crb(const Vec2& u, const UavPair& q, Vec2* J_crb_q1,
                     Vec2* J_crb_q2) const {
  const Vec2 r1 = u - q.q1;
  const Vec2 r2 = u - q.q2;
  const double rho1_sq = r1.squaredNorm();
  const double rho2_sq = r2.squaredNorm();
  const double d1_sq = rho1_sq + h1_sq_;
  const double d2_sq = rho2_sq + h2_sq_;
  const double w1 = kappa_ / (d1_sq * d1_sq * d1_sq);
  const double w2 = kappa_ / (d2_sq * d2_sq * d2_sq);
  const double cross = r1.x() * r2.y() - r1.y() * r2.x();  // r1 x r2 [m^2]
  // S = Pa + Pb, D = Pa Pb - Pc^2 = w1 w2 cross^2 (Cauchy-Binet).
  const double s = w1 * rho1_sq + w2 * rho2_sq;
  const double det = w1 * w2 * cross * cross;
  if (!(det > 0.0) || !std::isfinite(det)) {
    const double nan = std::numeric_limits<double>::quiet_NaN();
    if (J_crb_q1 != nullptr) J_crb_q1->setConstant(nan);
    if (J_crb_q2 != nullptr) J_crb_q2->setConstant(nan);
    return std::numeric_limits<double>::infinity();
  }
  const double crb = s / det;
  if (J_crb_q1 != nullptr || J_crb_q2 != nullptr) {
    // dw_m/dq_m = 6 w_m r_m / d_m^2 (d(d^-6) = -6 d^-8 (d d^2 / 2), dd^2/dq = -2r),
    // drho_m^2/dq_m = -2 r_m, dcross/dq1 = (-r2y, r2x), dcross/dq2 = (r1y, -r1x).
    // dCRB = (dS - CRB dD) / D with dD = D (dw_m / w_m + 2 dcross / cross).
    const Vec2 dw1 = (6.0 * w1 / d1_sq) * r1;
    const Vec2 dw2 = (6.0 * w2 / d2_sq) * r2;
    if (J_crb_q1 != nullptr) {
      const Vec2 ds = dw1 * rho1_sq - 2.0 * w1 * r1;
      const Vec2 dcross(-r2.y(), r2.x());
      const Vec2 ddet = det * (dw1 / w1 + (2.0 / cross) * dcross);
      *J_crb_q1 = (ds - crb * ddet) / det;
    }
    if (J_crb_q2 != nullptr) {
      const Vec2 ds = dw2 * rho2_sq - 2.0 * w2 * r2;
      const Vec2 dcross(r1.y(), -r1.x());
      const Vec2 ddet = det * (dw2 / w2 + (2.0 / cross) * dcross);
      *J_crb_q2 = (ds - crb * ddet) / det;
    }
  }
  return crb;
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

LegDerivatives Leg(const Vec2& r, double d_sq, double kappa) {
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
  if (a.isZero(0.0)) return Crb(u, q, J_crb_q1, J_crb_q2);
  Vec4 j;
  const bool want = J_crb_q1 != nullptr || J_crb_q2 != nullptr;
  const double f = PcrbHessian(u, q, a, want ? &j : nullptr, nullptr);
  if (J_crb_q1 != nullptr) *J_crb_q1 = j.head<2>();
  if (J_crb_q2 != nullptr) *J_crb_q2 = j.tail<2>();
  return f;
}

double CrbModel::PcrbHessian(const Vec2& u, const UavPair& q, const Mat2& a,
                             Vec4* J_crb_q, Mat4* H_crb_q) const {
  const Vec2 r[2] = {u - q.q1, u - q.q2};
  const double d_sq[2] = {r[0].squaredNorm() + h1_sq_, r[1].squaredNorm() + h2_sq_};
  const LegDerivatives leg[2] = {Leg(r[0], d_sq[0], kappa_), Leg(r[1], d_sq[1], kappa_)};
  // det(A + P) as a sum of non-negative terms (see crb.h).
  const double w1 = kappa_ / (d_sq[0] * d_sq[0] * d_sq[0]);
  const double w2 = kappa_ / (d_sq[1] * d_sq[1] * d_sq[1]);
  const double cross = r[0].x() * r[1].y() - r[0].y() * r[1].x();
  Mat2 adj_a;
  adj_a << a(1, 1), -a(0, 1), -a(1, 0), a(0, 0);
  const double det = (a(0, 0) * a(1, 1) - a(0, 1) * a(1, 0)) + w1 * w2 * cross * cross +
                     w1 * r[0].dot(adj_a * r[0]) + w2 * r[1].dot(adj_a * r[1]);
  const Mat2 j = a + leg[0].p + leg[1].p;
  const double nan = std::numeric_limits<double>::quiet_NaN();
  if (!(det > 0.0) || !std::isfinite(det)) {
    if (J_crb_q != nullptr) J_crb_q->setConstant(nan);
    if (H_crb_q != nullptr) H_crb_q->setConstant(nan);
    return std::numeric_limits<double>::infinity();
  }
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
    std::array<Mat2, 4> c2p, cp;
    for (int i = 0; i < 4; ++i) {
      c2p[i] = c2 * *pi[i];
      cp[i] = c * *pi[i];
    }
    for (int i = 0; i < 4; ++i) {
      for (int k = i; k < 4; ++k) {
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
