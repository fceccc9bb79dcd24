#include "core/planner.h"

namespace bisac {

SlotProblem MakeSlotProblem(const PlannerContext& context, bool move_uav2) {
  const Scenario& s = *context.scenario;
  SlotProblem p;
  p.u_hat = context.u_hat;
  p.previous = context.previous;
  p.move_uav1 = true;
  p.move_uav2 = move_uav2;
  p.eps = context.eps;
  p.snr_threshold_db = s.snr_threshold_db;
  p.max_step_m = s.max_speed_mps * s.slot_s;
  p.min_separation_m = s.min_separation_m;
  p.prior_information = PriorInformation(s, context.m_pred);
  return p;
}

Mat2 InverseOfPositionBlock(const Cov4& m_pred) {
  return InverseOfPositionCov(m_pred.topLeftCorner<2, 2>());
}

Mat2 InverseOfPositionCov(const Mat2& m_pos) {
  const double a = m_pos(0, 0), d = m_pos(1, 1);
  const double b = 0.5 * (m_pos(0, 1) + m_pos(1, 0));
  const double det = a * d - b * b;
  Mat2 inv = Mat2::Zero();
  if (!(det > 0.0) || !(a > 0.0) || !std::isfinite(det)) return inv;
  inv << d / det, -b / det, -b / det, a / det;  // the 2x2 adjugate over det
  return inv;
}

Mat2 PriorInformation(const Scenario& s, const Cov4& m_pred) {
  return s.objective == Objective::kPcrb ? InverseOfPositionBlock(m_pred) : Mat2::Zero();
}

double PriorAwareCrb(const Fim2& fim, const Mat2& prior_information) {
  const Mat2& a = prior_information;
  return CrbOfFim({fim.pa + a(0, 0), fim.pb + a(1, 1), fim.pc + 0.5 * (a(0, 1) + a(1, 0))});
}

double ObjectiveValue(const Scenario& s, const CrbModel& crb, const Vec2& u_hat,
                      const Cov4& m_pred, const UavPair& q) {
  if (s.objective == Objective::kCrb) return crb.Crb(u_hat, q);
  return PriorAwareCrb(crb.Fim(u_hat, q), InverseOfPositionBlock(m_pred));
}

}  // namespace bisac
