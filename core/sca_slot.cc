#include "core/sca_slot.h"

#include <cmath>
#include <limits>

#include "core/least_violation_plan.h"

namespace bisac {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();
// The repair places a point this far (relative) inside a violated constraint.
constexpr double kRepairMargin = 1e-13;

Vec2& Pos(UavPair& q, int m) { return m == 0 ? q.q1 : q.q2; }
const Vec2& Pos(const UavPair& q, int m) { return m == 0 ? q.q1 : q.q2; }

}  // namespace

ScaSlot::ScaSlot(const SlotEvaluator& evaluator, const SlotPlan& plan,
                 const CrbModel* screen_model)
    : ev_(evaluator), plan_(plan), screen_model_(screen_model) {
  const SlotProblem& p = evaluator.problem();
  step_ = p.max_step_m;
  dmin_ = p.min_separation_m;
  scale_ = step_;
  u_ = p.u_hat;
  p_ = {p.previous.q1, p.previous.q2};
  int b = 0;
  for (int m = 0; m < 2; ++m) block_[m] = plan_.free[m] ? b++ : -1;
  num_vars_ = 2 * b;
}

Vec4 ScaSlot::ToScaled(const UavPair& q) const {
  Vec4 x = Vec4::Zero();
  for (int m = 0; m < 2; ++m) {
    if (block_[m] >= 0) x.segment<2>(2 * block_[m]) = (Pos(q, m) - p_[m]) / scale_;
  }
  return x;
}

UavPair ScaSlot::ToPair(const Vec4& x) const {
  UavPair q = plan_.fixed;
  for (int m = 0; m < 2; ++m) {
    if (block_[m] >= 0) Pos(q, m) = p_[m] + scale_ * x.segment<2>(2 * block_[m]);
  }
  return q;
}

double ScaSlot::Objective(const UavPair& q, Vec4* J_f_x, Mat4* H_f_x) const {
  Vec4 j;
  Mat4 h;
  double f;
  if (J_f_x == nullptr && H_f_x == nullptr) return ev_.Crb(q);  // value only
  if (H_f_x == nullptr) {
    Vec2 j1, j2;
    f = ev_.Crb(q, &j1, &j2);
    j << j1, j2;
  } else {
    f = ev_.CrbHessian(q, &j, &h, plan_.free);  // a held UAV's blocks are not needed
  }
  if (block_[0] == 0 && block_[1] == 1) {  // both UAVs free: x's blocks are q's
    if (J_f_x != nullptr) *J_f_x = j * scale_;
    if (H_f_x != nullptr) *H_f_x = h * (scale_ * scale_);
    return f;
  }
  if (J_f_x != nullptr) J_f_x->setZero();
  if (H_f_x != nullptr) H_f_x->setZero();
  for (int m = 0; m < 2; ++m) {
    if (block_[m] < 0) continue;
    if (J_f_x != nullptr) J_f_x->segment<2>(2 * block_[m]) = j.segment<2>(2 * m) * scale_;
    if (H_f_x == nullptr) continue;
    for (int n = 0; n < 2; ++n) {
      if (block_[n] < 0) continue;
      H_f_x->block<2, 2>(2 * block_[m], 2 * block_[n]) =
          h.block<2, 2>(2 * m, 2 * n) * (scale_ * scale_);
    }
  }
  return f;
}

bool ScaSlot::EnforcedFeasible(const UavPair& q, double tol) const {
  if (!q.q1.allFinite() || !q.q2.allFinite()) return false;
  for (int m = 0; m < 2; ++m) {
    if (plan_.free[m] && (Pos(q, m) - p_[m]).norm() > step_ * (1.0 + tol)) return false;
  }
  if (plan_.enforce_separation && (q.q1 - q.q2).norm() < dmin_ * (1.0 - tol)) return false;
  if (plan_.enforce_snr) {
    const double r = (q.q1 - u_).norm();
    if (ev_.disc().is_disc) {
      if (!(r <= ev_.disc().r_max_m * (1.0 + tol))) return false;
    } else if (ev_.SnrDistanceViolation_m(r) > tol * std::max(r, 1.0)) {
      return false;
    }
  }
  return true;
}

bool ScaSlot::RepairSnr(UavPair* q) const {
  if (!plan_.enforce_snr || !plan_.free[0]) return false;
  const Vec2 e = q->q1 - u_;
  const double r = e.norm();
  if (ev_.disc().is_disc) {
    const double r_max = ev_.disc().r_max_m;
    if (!(r > r_max)) return false;
    q->q1 = u_ + r_max * (1.0 - kRepairMargin) * UnitOr(e, Vec2(1.0, 0.0));
    return true;
  }
  if (!(ev_.SnrDistanceViolation_m(r) > 0.0)) return false;
  double target = r, best = kInf;
  for (const auto& [lo, hi] : ev_.snr_intervals_m()) {
    if (r < lo && lo - r < best) { best = lo - r; target = lo * (1.0 + kRepairMargin); }
    if (r > hi && r - hi < best) { best = r - hi; target = hi * (1.0 - kRepairMargin); }
  }
  q->q1 = u_ + target * UnitOr(e, Vec2(1.0, 0.0));
  return true;
}

bool ScaSlot::RepairSeparation(UavPair* q) const {
  if (!plan_.enforce_separation) return false;
  const Vec2 e = q->q1 - q->q2;
  const double d = e.norm();
  if (!(d < dmin_)) return false;
  const Vec2 n = UnitOr(e, UnitOr(p_[0] - p_[1], Vec2(1.0, 0.0)));
  const double push = dmin_ * (1.0 + kRepairMargin) - d;
  if (plan_.free[0] && plan_.free[1]) {
    q->q1 += 0.5 * push * n;
    q->q2 -= 0.5 * push * n;
  } else if (plan_.free[0]) {
    q->q1 += push * n;
  } else if (plan_.free[1]) {
    q->q2 -= push * n;
  }
  return true;
}

bool ScaSlot::Repair(UavPair* q) const {
  // Meeting every enforced constraint exactly is what a first round of the
  // repairs below would find (each acts only on a strict violation): then
  // nothing to do (the common case, one test instead of a round and a test).
  if (EnforcedFeasible(*q, 0.0)) return true;
  for (int round = 0; round < 30; ++round) {
    bool changed = false;
    for (int m = 0; m < 2; ++m) {
      if (!plan_.free[m]) continue;
      Vec2& qm = Pos(*q, m);
      const Vec2 e = qm - p_[m];
      if (e.norm() > step_) {
        qm = p_[m] + step_ * (1.0 - kRepairMargin) * UnitOr(e, Vec2(1.0, 0.0));
        changed = true;
      }
    }
    changed = RepairSnr(q) || changed;
    changed = RepairSeparation(q) || changed;
    if (!changed) break;
  }
  return EnforcedFeasible(*q, kScaAcceptRelTol);
}

ConvexSubproblem ScaSlot::Linearize(const UavPair& q_k) const {
  ConvexSubproblem sp;
  sp.num_vars = num_vars_;
  sp.x_k = ToScaled(q_k);
  for (int m = 0; m < 2; ++m) {
    if (block_[m] >= 0) sp.discs[sp.num_discs++] = ScaledDisc{block_[m], Vec2::Zero(), 1.0};
  }
  AddSnrConstraints(q_k, &sp);
  AddSeparation(q_k, &sp);
  return sp;
}

// SPEC section 4: the robust-SNR disc exactly; when the feasible distances
// are not one disc, the interval containing (or nearest to) r^k, its outer
// circle exactly and its inner circle linearized.
void ScaSlot::AddSnrConstraints(const UavPair& q_k, ConvexSubproblem* sp) const {
  if (!plan_.enforce_snr || block_[0] < 0) return;
  const Vec2 c = (u_ - p_[0]) / scale_;
  if (ev_.disc().is_disc) {
    if (std::isfinite(ev_.disc().r_max_m)) {
      sp->discs[sp->num_discs++] = ScaledDisc{block_[0], c, ev_.disc().r_max_m / scale_};
    }
    return;
  }
  const double r = (q_k.q1 - u_).norm();
  double lo = 0.0, hi = kInf, best = kInf;
  for (const auto& [a, b] : ev_.snr_intervals_m()) {
    const double dist = r < a ? a - r : (r > b ? r - b : 0.0);
    if (dist < best) { best = dist; lo = a; hi = b; }
  }
  if (std::isfinite(hi)) sp->discs[sp->num_discs++] = ScaledDisc{block_[0], c, hi / scale_};
  if (lo > 0.0) {
    // n^T (q1 - u) >= lo, n = (q1^k - u)/|q1^k - u|: inside r >= lo.
    const Vec2 n = UnitOr(q_k.q1 - u_, UnitOr(p_[0] - u_, Vec2(1.0, 0.0)));
    ScaledHalfplane h;
    h.a.segment<2>(2 * block_[0]) = n;  // already unit
    h.b = (lo - n.dot(p_[0] - u_)) / scale_;
    sp->halfplanes[sp->num_halfplanes++] = h;
  }
}

// eq. 35: 2 D^T (q1 - q2) - |D|^2 >= d_min^2, D = q1^k - q2^k, i.e.
// n^T (q1 - q2) >= beta = (|D|^2 + d_min^2) / (2 |D|), n = D / |D|.
void ScaSlot::AddSeparation(const UavPair& q_k, ConvexSubproblem* sp) const {
  if (!plan_.enforce_separation || (block_[0] < 0 && block_[1] < 0)) return;
  const Vec2 dk = q_k.q1 - q_k.q2;
  const double dn = dk.norm();
  // UnitOr(dk, ...) with dk's norm at hand; the fallback only when needed.
  const Vec2 n = dn > 0.0 && std::isfinite(dn)
                     ? Vec2(dk / dn)
                     : UnitOr(dk, UnitOr(p_[0] - p_[1], Vec2(1.0, 0.0)));
  const double beta =
      dn > 1e-9 * std::max(dmin_, 1.0) ? (dn * dn + dmin_ * dmin_) / (2.0 * dn) : dmin_;
  ScaledHalfplane h;
  Vec2 const_part = Vec2::Zero();  // the held UAV's contribution
  if (block_[0] >= 0) {
    h.a.segment<2>(2 * block_[0]) = scale_ * n;
    const_part += p_[0];
  } else {
    const_part += plan_.fixed.q1;
  }
  if (block_[1] >= 0) {
    h.a.segment<2>(2 * block_[1]) = -scale_ * n;
    const_part -= p_[1];
  } else {
    const_part -= plan_.fixed.q2;
  }
  const double an = h.a.norm();
  h.a /= an;
  h.b = (beta - n.dot(const_part)) / an;
  sp->halfplanes[sp->num_halfplanes++] = h;
}

}  // namespace bisac
