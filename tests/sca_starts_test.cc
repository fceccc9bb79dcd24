// The basin check (core/sca_starts.h, RestartCandidates): the screened check
// (CrbModel::CrbOneMoving first, the exact objective only for the samples it
// lets pass) returns exactly the starts of a brute-force reference that
// scores every ring sample by the exact objective (SlotEvaluator::Crb) -- on
// random slots and incumbents, with the bar placed exactly at a sample's
// objective and one ulp above it, with prior information (no screen), and
// with a screen model of another scenario (rejected by its own check).
#include "core/sca_starts.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <limits>
#include <random>
#include <utility>
#include <vector>

#include <gtest/gtest.h>

#include "core/channel.h"
#include "core/crb.h"
#include "core/geometry.h"
#include "core/least_violation_plan.h"
#include "core/sca_slot.h"
#include "core/scenario.h"
#include "core/slot_problem.h"

namespace bisac {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

// Uniform doubles from std::mt19937_64 (bit-exact on every platform, unlike
// the distributions of <random>).
class Rng {
 public:
  explicit Rng(uint64_t seed) : gen_(seed) {}
  double Uniform(double lo, double hi) {
    return lo + (hi - lo) * static_cast<double>(gen_() >> 11) * 0x1.0p-53;
  }

 private:
  std::mt19937_64 gen_;
};

// x moved by k ulps (toward +inf for k > 0).
double StepUlps(double x, int k) {
  for (; k > 0; --k) x = std::nextafter(x, kInf);
  for (; k < 0; ++k) x = std::nextafter(x, -kInf);
  return x;
}

Vec2 Polar(double r, double a) { return r * Vec2(std::cos(a), std::sin(a)); }

// A random slot around u_hat: previous positions up to 120 m (UAV-1) and
// 200 m (UAV-2) from it, at least d_min apart; UAV-2 held in odd instances;
// gamma_c off or 20-25 dB with eps up to a third of |h| at p1 (so that some
// samples violate the SNR disc and are repaired); prior information when
// `prior`.
SlotProblem RandomProblem(const Scenario& s, Rng& rng, int index, bool prior) {
  SlotProblem p;
  p.u_hat = Vec2(rng.Uniform(40.0, 300.0), rng.Uniform(40.0, 300.0));
  p.previous.q1 = p.u_hat + Polar(rng.Uniform(0.0, 120.0), rng.Uniform(0.0, 2.0 * M_PI));
  do {
    p.previous.q2 = p.u_hat + Polar(rng.Uniform(0.0, 200.0), rng.Uniform(0.0, 2.0 * M_PI));
  } while ((p.previous.q2 - p.previous.q1).norm() < s.min_separation_m);
  p.move_uav2 = index % 2 == 0;
  const double g = rng.Uniform(0.0, 3.0);
  if (g >= 1.0) {
    p.snr_threshold_db = g < 2.0 ? 20.0 : 25.0;
    const ChannelModel ch(s);
    p.eps = rng.Uniform(0.0, 1.0 / 3.0) *
            std::sqrt(ch.Gain(SlantRange(p.previous.q1, p.u_hat, s.altitude1_m)));
  }
  p.max_step_m = s.max_speed_mps * s.slot_s;
  p.min_separation_m = s.min_separation_m;
  if (prior) {
    const double vx = rng.Uniform(0.5, 20.0), vy = rng.Uniform(0.5, 20.0);
    const double c = rng.Uniform(-0.8, 0.8) * std::sqrt(vx * vy);
    Mat2 cov;
    cov << vx, c, c, vy;
    p.prior_information = cov.inverse();
  }
  return p;
}

// The ring samples as docs/optimizer.md describes them, in units of L: the
// center, 12 points on the rim at 1 - 1e-6 and 6 at half radius (offset by
// half a step); reconstructed here, not taken from the implementation.
std::vector<Vec2> RingOffsets() {
  std::vector<Vec2> o = {Vec2::Zero()};
  for (int i = 0; i < 12; ++i) o.push_back((1.0 - 1e-6) * Polar(1.0, 2.0 * M_PI * i / 12.0));
  for (int i = 0; i < 6; ++i) o.push_back(0.5 * Polar(1.0, 2.0 * M_PI * (i + 0.5) / 6.0));
  return o;
}

// The brute-force reference: every ring sample of every free UAV (the other
// at the incumbent) scored by the exact objective; one below the bar is kept,
// repaired onto the enforced constraints first if it violates them (and kept
// only if still below the bar); best first, skipping starts within 0.3 L (sum
// of both UAVs' distances) of the incumbent (when converged) or of a start
// already taken.
std::vector<UavPair> ReferenceStarts(const ScaSlot& slot, const UavPair& incumbent,
                                     double incumbent_f, bool converged, double rel_tolerance,
                                     int max_starts) {
  const SlotEvaluator& ev = slot.evaluator();
  const double bar = converged ? incumbent_f * (1.0 - rel_tolerance) : kInf;
  std::vector<std::pair<double, UavPair>> kept;
  for (int m = 0; m < 2; ++m) {
    if (!slot.plan().free[m]) continue;
    for (const Vec2& o : RingOffsets()) {
      UavPair q = incumbent;
      (m == 0 ? q.q1 : q.q2) = slot.previous(m) + slot.step_m() * o;
      double f = ev.Crb(q);
      if (!std::isfinite(f) || !(f < bar)) continue;
      if (!slot.EnforcedFeasible(q)) {
        if (!slot.Repair(&q)) continue;
        f = ev.Crb(q);
        if (!std::isfinite(f) || !(f < bar)) continue;
      }
      kept.push_back({f, q});
    }
  }
  std::sort(kept.begin(), kept.end(),
            [](const auto& a, const auto& b) { return a.first < b.first; });
  auto distance = [](const UavPair& a, const UavPair& b) {
    return (a.q1 - b.q1).norm() + (a.q2 - b.q2).norm();
  };
  std::vector<UavPair> out;
  for (const auto& [f, q] : kept) {
    if (static_cast<int>(out.size()) >= max_starts) break;
    if (converged && !(distance(q, incumbent) > 0.3 * slot.step_m())) continue;
    bool distinct = true;
    for (const UavPair& o : out) distinct = distinct && distance(q, o) > 0.3 * slot.step_m();
    if (distinct) out.push_back(q);
  }
  return out;
}

::testing::AssertionResult SameStarts(const std::vector<UavPair>& got,
                                      const std::vector<UavPair>& want) {
  if (got.size() != want.size()) {
    return ::testing::AssertionFailure() << got.size() << " starts, reference " << want.size();
  }
  for (size_t i = 0; i < got.size(); ++i) {
    if (got[i].q1 != want[i].q1 || got[i].q2 != want[i].q2) {
      return ::testing::AssertionFailure() << "start " << i << " differs";
    }
  }
  return ::testing::AssertionSuccess();
}

// A random incumbent: each free UAV uniformly in its mobility disc, the held
// ones where the plan holds them, repaired onto the enforced constraints.
UavPair RandomIncumbent(const ScaSlot& slot, Rng& rng) {
  Vec4 x = Vec4::Zero();
  for (int b = 0; b < slot.num_vars() / 2; ++b) {
    x.segment<2>(2 * b) = Polar(std::sqrt(rng.Uniform(0.0, 1.0)), rng.Uniform(0.0, 2.0 * M_PI));
  }
  UavPair q = slot.ToPair(x);
  slot.Repair(&q);
  return q;
}

// One random slot of the default scenario with its plan, evaluator and the
// slot with and without the screen.
struct SlotCase {
  SlotProblem problem;
  SlotEvaluator ev;
  SlotPlan plan;
  SlotCase(const Scenario& s, const SlotProblem& p)
      : problem(p), ev(s, p), plan(LeastViolationPlan(ev)) {}
};

struct Settings {
  bool converged;
  double rel_tolerance;
  int max_starts;
};

// Random slots and incumbents: the screened and the unscreened check both
// return the reference's starts, bit for bit, for converged and unconverged
// incumbents, small and large tolerances, few and all starts. Also counts
// the kept starts over all calls so the comparison is not vacuous.
TEST(RestartCandidates, ScreenedEqualsBruteForceReference) {
  const Scenario s;
  const CrbModel model(s);
  Rng rng(31337);
  const Settings settings[] = {
      {true, 1e-4, 2}, {true, 0.0, 38}, {true, 0.2, 38}, {false, 1e-4, 3}};
  int calls = 0, starts = 0;
  for (int i = 0; i < 1500; ++i) {
    const SlotCase c(s, RandomProblem(s, rng, i, false));
    if (c.plan.NumFree() == 0) continue;
    const ScaSlot screened(c.ev, c.plan, &model), plain(c.ev, c.plan);
    for (int trial = 0; trial < 3; ++trial) {
      const UavPair inc = RandomIncumbent(screened, rng);
      const double f = c.ev.Crb(inc);
      if (!std::isfinite(f)) continue;
      for (const Settings& st : settings) {
        const auto want = ReferenceStarts(plain, inc, f, st.converged, st.rel_tolerance,
                                          st.max_starts);
        EXPECT_TRUE(SameStarts(RestartCandidates(screened, inc, f, st.converged,
                                                 st.rel_tolerance, st.max_starts),
                               want))
            << "slot " << i << " trial " << trial;
        EXPECT_TRUE(SameStarts(RestartCandidates(plain, inc, f, st.converged,
                                                 st.rel_tolerance, st.max_starts),
                               want))
            << "slot " << i << " trial " << trial << " (no screen)";
        ++calls;
        starts += static_cast<int>(want.size());
      }
    }
  }
  EXPECT_GT(calls, 10000);
  EXPECT_GT(starts, calls);  // most random incumbents leave a better sample
}

// The bar exactly at a feasible sample's exact objective f_j (it must not be
// kept: f < bar fails) and one ulp above it (it must be). The incumbent's
// objective passed in is moved by at most 16 ulps so that the bar
// incumbent_f (1 - rel_tolerance) lands there; the screen's own check at the
// incumbent (64 eps) still accepts it, so the screen runs. A screen deciding
// alone against the plain bar gets some of these wrong: the test counts the
// cases where CrbOneMoving's value lies on the other side of the bar from
// f_j's, and requires some.
TEST(RestartCandidates, ScreenedEqualsReferenceWithTheBarAtASample) {
  const Scenario s;
  const CrbModel model(s);
  Rng rng(4242);
  int cases = 0, screen_on_wrong_side = 0;
  for (int i = 0; i < 1500; ++i) {
    const SlotCase c(s, RandomProblem(s, rng, i, false));
    if (c.plan.NumFree() == 0) continue;
    const ScaSlot screened(c.ev, c.plan, &model), plain(c.ev, c.plan);
    const UavPair inc = RandomIncumbent(screened, rng);
    const double f_inc = c.ev.Crb(inc);
    if (!std::isfinite(f_inc)) continue;
    const std::vector<Vec2> offsets = RingOffsets();
    for (int m = 0; m < 2; ++m) {
      if (!c.plan.free[m]) continue;
      for (const Vec2& o : offsets) {
        UavPair q = inc;
        Vec2& qm = m == 0 ? q.q1 : q.q2;
        qm = screened.previous(m) + screened.step_m() * o;
        const double f_j = c.ev.Crb(q);
        if (!(f_j < f_inc) || !screened.EnforcedFeasible(q)) continue;
        if (!((qm - (m == 0 ? inc.q1 : inc.q2)).norm() > 0.3 * screened.step_m())) continue;
        double screen_j = 0.0;
        model.CrbOneMoving(c.problem.u_hat, m, m == 0 ? inc.q2 : inc.q1, {&qm.x(), 1},
                           {&qm.y(), 1}, {&screen_j, 1});
        for (const double target : {f_j, std::nextafter(f_j, kInf)}) {
          // rel_tolerance within 2 ulps of 1 - f_j / f_inc, the incumbent's
          // objective within 16 ulps of f_inc: the first pair whose bar is
          // exactly the target.
          const double tol0 = 1.0 - f_j / f_inc;
          bool found = false;
          double f_arg = 0.0, tol = 0.0;
          for (int dt = -2; dt <= 2 && !found; ++dt) {
            for (int k = -16; k <= 16 && !found; ++k) {
              tol = StepUlps(tol0, dt);
              f_arg = StepUlps(f_inc, k);
              found = f_arg * (1.0 - tol) == target;
            }
          }
          if (!found) continue;
          ++cases;
          screen_on_wrong_side += (screen_j < target) != (f_j < target);
          const auto want = ReferenceStarts(plain, inc, f_arg, true, tol, 38);
          EXPECT_TRUE(SameStarts(RestartCandidates(screened, inc, f_arg, true, tol, 38), want))
              << "slot " << i << ", bar " << (target == f_j ? "at" : "one ulp above")
              << " a sample of UAV-" << (m + 1);
        }
      }
    }
  }
  EXPECT_GT(cases, 10000);
  EXPECT_GT(screen_on_wrong_side, 1000);
}

// No screen where it does not apply: with prior information (the screen is
// the A = 0 CRB) and with a screen model of another scenario (UAV-2 at 80 m:
// its values are wrong, and its check at the incumbent rejects it). Both
// return the reference's starts.
TEST(RestartCandidates, NoScreenWithPriorInformationOrAnotherScenariosModel) {
  const Scenario s;
  Scenario other = s;
  other.altitude2_m = 80.0;
  const CrbModel model(s), wrong(other);
  Rng rng(777);
  int starts = 0;
  for (int i = 0; i < 1000; ++i) {
    const bool prior = i % 2 == 1;
    const SlotCase c(s, RandomProblem(s, rng, i / 2, prior));
    if (c.plan.NumFree() == 0) continue;
    const ScaSlot slot(c.ev, c.plan, prior ? &model : &wrong), plain(c.ev, c.plan);
    const UavPair inc = RandomIncumbent(slot, rng);
    const double f = c.ev.Crb(inc);
    if (!std::isfinite(f)) continue;
    const auto want = ReferenceStarts(plain, inc, f, true, 1e-4, 38);
    EXPECT_TRUE(SameStarts(RestartCandidates(slot, inc, f, true, 1e-4, 38), want))
        << "slot " << i << (prior ? " (prior information)" : " (another scenario's model)");
    starts += static_cast<int>(want.size());
  }
  EXPECT_GT(starts, 5000);
}

}  // namespace
}  // namespace bisac
