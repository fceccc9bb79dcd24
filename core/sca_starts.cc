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
constexpr double kEps = std::numeric_limits<double>::epsilon();

Vec2& Pos(UavPair& q, int m) { return m == 0 ? q.q1 : q.q2; }

// The basin samples within a mobility disc, in units of its radius L: the
// center, 12 points on the rim (at 1 - 1e-6) and 6 at half radius;
// computed once (no trigonometry per slot), as coordinate arrays (the
// screen's loops run over them).
constexpr int kNumRingSamples = 19;
struct RingOffsets {
  std::array<double, kNumRingSamples> x, y;
};
const RingOffsets& UnitRingOffsets() {
  static const RingOffsets offsets = [] {
    RingOffsets o;
    o.x[0] = o.y[0] = 0.0;
    for (int i = 0; i < 12; ++i) {
      const double a = 2.0 * M_PI * i / 12.0;
      o.x[1 + i] = (1.0 - 1e-6) * std::cos(a);
      o.y[1 + i] = (1.0 - 1e-6) * std::sin(a);
    }
    for (int i = 0; i < 6; ++i) {
      const double a = 2.0 * M_PI * (i + 0.5) / 6.0;
      o.x[13 + i] = 0.5 * std::cos(a);
      o.y[13 + i] = 0.5 * std::sin(a);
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

namespace {

// The screen's bar: a sample whose CrbOneMoving value is finite and at
// least bar (1 + kScreenMargin) cannot have an exact objective below bar:
// CrbOneMoving agrees with SlotEvaluator::Crb to <= 64 eps relative
// (crb_test.cc, CrbOneMoving.*); 1e-12 leaves a factor of 70 to spare.
constexpr double kScreenMargin = 1e-12;

// The ring samples of UAV m (around its previous position) and, at index
// kNumRingSamples, UAV m's incumbent position (the screen's own check);
// f[k]: the screen's value of each.
struct RingSamples {
  static constexpr int kSize = kNumRingSamples + 1;
  std::array<double, kSize> x, y, f;
};

RingSamples SamplesOf(const ScaSlot& slot, int m, const UavPair& incumbent) {
  RingSamples s;
  const RingOffsets& unit = UnitRingOffsets();
  const Vec2& p = slot.previous(m);
  const double step = slot.step_m();
  for (int k = 0; k < kNumRingSamples; ++k) {
    s.x[k] = p.x() + step * unit.x[k];  // = p + step * unit, bit for bit
    s.y[k] = p.y() + step * unit.y[k];
  }
  const Vec2& own = m == 0 ? incumbent.q1 : incumbent.q2;
  s.x[kNumRingSamples] = own.x();
  s.y[kNumRingSamples] = own.y();
  return s;
}

// Fills s->f with the CrbOneMoving values of UAV m's samples (the other
// UAV at the incumbent); false, leaving every sample to the exact
// objective, when the slot has no screen model, the objective has prior
// information, or the model does not reproduce the incumbent's objective
// (a model of another scenario).
bool Screen(const ScaSlot& slot, int m, const UavPair& incumbent, double incumbent_f,
            RingSamples* s) {
  const CrbModel* model = slot.screen_model();
  const SlotProblem& p = slot.evaluator().problem();
  if (model == nullptr || !p.prior_information.isZero(0.0)) return false;
  model->CrbOneMoving(p.u_hat, m, m == 0 ? incumbent.q2 : incumbent.q1, s->x, s->y, s->f);
  const double at_incumbent = s->f[kNumRingSamples];
  return std::abs(at_incumbent - incumbent_f) <= 64.0 * kEps * incumbent_f;
}

// False only when the screen value f rules a sample out (finite, >= bar).
bool MayPass(double f, double screen_bar) { return !(f >= screen_bar && f < kInf); }

}  // namespace

std::vector<UavPair> RestartCandidates(const ScaSlot& slot, const UavPair& incumbent,
                                       double incumbent_f, bool incumbent_converged,
                                       double rel_tolerance, int max_starts) {
  const SlotPlan& plan = slot.plan();
  const double bar = incumbent_converged ? incumbent_f * (1.0 - rel_tolerance) : kInf;
  // The basin check, one UAV at a time: each free UAV on its ring samples
  // (around its previous position) with the other at the incumbent. When
  // the bar is finite all samples are screened at once (CrbOneMoving); only
  // those the screen's looser bar lets pass are decided by the exact
  // objective, so the samples kept are exactly those the exact objective
  // alone would keep. The repair only for a sample that qualifies. On the
  // stack: this runs at every slot, and most slots keep no sample.
  struct Scored {
    double f;
    UavPair q;
  };
  std::array<Scored, 2 * kNumRingSamples> scored;  // uninitialized: no stores
  int num_scored = 0;
  // Looser for bar > 0 (bar <= 0 keeps no sample either way: f > 0).
  const double screen_bar = bar * (1.0 + kScreenMargin);
  for (int m = 0; m < 2; ++m) {
    if (!plan.free[m]) continue;
    RingSamples s = SamplesOf(slot, m, incumbent);
    const bool screened = std::isfinite(bar) && Screen(slot, m, incumbent, incumbent_f, &s);
    for (int k = 0; k < kNumRingSamples; ++k) {
      if (screened && !MayPass(s.f[k], screen_bar)) continue;
      UavPair q = incumbent;
      (m == 0 ? q.q1 : q.q2) = Vec2(s.x[k], s.y[k]);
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
            [](const auto& a, const auto& b) { return a.f < b.f; });
  std::vector<UavPair> out;  // no allocation unless a start is kept
  // Skip starts close to the incumbent or to an accepted start: they lie in
  // a basin already explored.
  auto far = [&slot](const UavPair& a, const UavPair& b) {
    return (a.q1 - b.q1).norm() + (a.q2 - b.q2).norm() > 0.3 * slot.step_m();
  };
  for (int k = 0; k < num_scored; ++k) {
    if (static_cast<int>(out.size()) >= max_starts) break;
    const UavPair& q = scored[k].q;
    if (incumbent_converged && !far(q, incumbent)) continue;
    bool distinct = true;
    for (const UavPair& o : out) distinct = distinct && far(q, o);
    if (distinct) out.push_back(q);
  }
  return out;
}

}  // namespace bisac
