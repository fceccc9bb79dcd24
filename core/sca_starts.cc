#include "core/sca_starts.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <utility>

#include "core/least_violation_plan.h"

namespace bisac {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

Vec2& Pos(UavPair& q, int m) { return m == 0 ? q.q1 : q.q2; }

// The basin samples within a mobility disc, in units of its radius L: the
// center, 12 points on the rim (at 1 - 1e-6) and 6 at half radius;
// computed once (no trigonometry per slot).
constexpr int kNumRingSamples = 19;
const std::array<Vec2, kNumRingSamples>& UnitRingOffsets() {
  static const std::array<Vec2, kNumRingSamples> offsets = [] {
    std::array<Vec2, kNumRingSamples> o;
    o[0] = Vec2::Zero();
    for (int i = 0; i < 12; ++i) {
      const double a = 2.0 * M_PI * i / 12.0;
      o[1 + i] = (1.0 - 1e-6) * Vec2(std::cos(a), std::sin(a));
    }
    for (int i = 0; i < 6; ++i) {
      const double a = 2.0 * M_PI * (i + 0.5) / 6.0;
      o[13 + i] = 0.5 * Vec2(std::cos(a), std::sin(a));
    }
    return o;
  }();
  return offsets;
}

}  // namespace

bool NearSingular(double f, const Vec4& J_f_x) {
  if (!std::isfinite(f) || !(f > 0.0) || !J_f_x.allFinite()) return true;
  return J_f_x.norm() > 1e6 * f;
}

bool LeaveSingularStart(const ScaSlot& slot, UavPair* q) {
  const SlotEvaluator& ev = slot.evaluator();
  const Vec2 u = ev.problem().u_hat;
  const double f0 = ev.Crb(*q);
  UavPair best = *q;
  double best_f = std::isfinite(f0) ? f0 : kInf;
  bool found = false;
  for (double s : {1e-3, 1e-2, 1e-1}) {
    for (int variant = 0; variant < 4; ++variant) {
      UavPair t = *q;
      for (int m = 0; m < 2; ++m) {
        if (!slot.plan().free[m]) continue;
        const Vec2 toward = UnitOr(u - Pos(t, m), Vec2(1.0, 0.0));
        const Vec2 perp(-toward.y(), toward.x());
        const Vec2 dirs[4] = {perp, -perp, toward, -toward};
        Pos(t, m) += s * slot.step_m() * dirs[(variant + m) % 4];
      }
      slot.Repair(&t);
      Vec2 j1, j2;
      const double f = ev.Crb(t, &j1, &j2);
      if (std::isfinite(f) && j1.allFinite() && j2.allFinite() && f < best_f) {
        best = t;
        best_f = f;
        found = true;
      }
    }
  }
  if (found) *q = best;
  return found;
}

std::vector<UavPair> RestartCandidates(const ScaSlot& slot, const UavPair& incumbent,
                                       double incumbent_f, bool incumbent_converged,
                                       double rel_tolerance, int max_starts) {
  const double step = slot.step_m();
  const SlotPlan& plan = slot.plan();
  const double bar = incumbent_converged ? incumbent_f * (1.0 - rel_tolerance) : kInf;
  // The basin check, one UAV at a time: each free UAV on its ring samples
  // (around its previous position) with the other at the incumbent; the
  // objective first (cheap), the repair only for a sample that qualifies.
  // On the stack: this runs at every slot, and most slots keep no sample.
  std::array<std::pair<double, UavPair>, 2 * kNumRingSamples> scored;
  int num_scored = 0;
  for (int m = 0; m < 2; ++m) {
    if (!plan.free[m]) continue;
    for (const Vec2& unit : UnitRingOffsets()) {
      UavPair q = incumbent;
      (m == 0 ? q.q1 : q.q2) = slot.previous(m) + step * unit;
      const double f = slot.evaluator().Crb(q);
      if (!(f < bar) || !std::isfinite(f)) continue;
      double f_repaired = f;  // a feasible sample is kept as it is
      if (!slot.EnforcedFeasible(q)) {
        if (!slot.Repair(&q)) continue;
        f_repaired = slot.evaluator().Crb(q);
        if (!std::isfinite(f_repaired) || !(f_repaired < bar)) continue;
      }
      scored[num_scored++] = {f_repaired, q};
    }
  }
  std::sort(scored.begin(), scored.begin() + num_scored,
            [](const auto& a, const auto& b) { return a.first < b.first; });
  std::vector<UavPair> out;  // no allocation unless a start is kept
  // Skip starts close to the incumbent or to an accepted start: they lie in
  // a basin already explored.
  auto far = [&slot](const UavPair& a, const UavPair& b) {
    return (a.q1 - b.q1).norm() + (a.q2 - b.q2).norm() > 0.3 * slot.step_m();
  };
  for (int k = 0; k < num_scored; ++k) {
    if (static_cast<int>(out.size()) >= max_starts) break;
    const UavPair& q = scored[k].second;
    if (incumbent_converged && !far(q, incumbent)) continue;
    bool distinct = true;
    for (const UavPair& o : out) distinct = distinct && far(q, o);
    if (distinct) out.push_back(q);
  }
  return out;
}

}  // namespace bisac
