#include "core/crb.h"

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

double CrbOfFim(const Fim2& fim) {
  const double det = fim.pa * fim.pb - fim.pc * fim.pc;
  if (!(det > 0.0)) return std::numeric_limits<double>::infinity();
  return (fim.pa + fim.pb) / det;
}

}  // namespace bisac
