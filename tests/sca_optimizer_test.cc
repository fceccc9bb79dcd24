// The SCA slot optimizer (core/sca_optimizer.h) and the slot problem's
// constraint evaluation (core/slot_problem.h), certified against the
// independent reference solver (core/reference_solver.h).
#include "core/sca_optimizer.h"

#include <algorithm>
#include <chrono>
#include <charconv>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <limits>
#include <random>
#include <string>
#include <vector>

#include <Eigen/LU>
#include <gtest/gtest.h>

#include "core/channel.h"
#include "core/crb.h"
#include "core/episode.h"
#include "core/planner.h"
#include "core/reference_solver.h"
#include "core/robust_snr.h"
#include "core/sca_planar.h"
#include "core/sca_subproblem.h"
#include "core/scenario.h"
#include "core/slot_problem.h"

namespace bisac {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();
constexpr double kTol = 1e-9;  // the contract's relative feasibility tolerance

// Deterministic uniform numbers (std::mt19937_64 is specified bit-exactly;
// the distributions of <random> are not, so they are not used).
class Rng {
 public:
  explicit Rng(uint64_t seed) : gen_(seed) {}
  double Uniform(double lo, double hi) {
    return lo + (hi - lo) * static_cast<double>(gen_() >> 11) * 0x1.0p-53;
  }
  int Index(int n) { return static_cast<int>(gen_() % static_cast<uint64_t>(n)); }

 private:
  std::mt19937_64 gen_;
};

double Ratio(double a, double b) { return a / b - 1.0; }

// The ORIGINAL constraints, checked here from first principles (not through
// SlotEvaluator): mobility, separation, and the robust-SNR disc.
::testing::AssertionResult MeetsOriginalConstraints(const Scenario& s,
                                                    const SlotProblem& p,
                                                    const UavPair& q) {
  if (!q.q1.allFinite() || !q.q2.allFinite()) {
    return ::testing::AssertionFailure() << "non-finite point";
  }
  const double step1 = (q.q1 - p.previous.q1).norm();
  const double step2 = (q.q2 - p.previous.q2).norm();
  if (p.move_uav1 ? step1 > p.max_step_m * (1 + kTol) : step1 != 0.0) {
    return ::testing::AssertionFailure() << "UAV-1 step " << step1;
  }
  if (p.move_uav2 ? step2 > p.max_step_m * (1 + kTol) : step2 != 0.0) {
    return ::testing::AssertionFailure() << "UAV-2 step " << step2;
  }
  const double sep = (q.q1 - q.q2).norm();
  if (sep < p.min_separation_m * (1 - kTol)) {
    return ::testing::AssertionFailure() << "separation " << sep;
  }
  if (p.snr_threshold_db) {
    const ChannelModel ch(s);
    const RobustDisc disc = ComputeRobustDisc(
        ch, s.los_angle, p.eps, MakeSnrRequirement(ch, *p.snr_threshold_db));
    const double r = (q.q1 - p.u_hat).norm();
    if (!disc.reachable || r > disc.r_max_m * (1 + kTol)) {
      return ::testing::AssertionFailure()
             << "SNR: |q1 - u| = " << r << " > r_max = " << disc.r_max_m;
    }
  }
  return ::testing::AssertionSuccess();
}

// |h| at UAV-1's previous position.
double ChannelNormAt(const Scenario& s, const Vec2& q1, const Vec2& u) {
  return std::sqrt(ChannelModel(s).Gain(SlantRange(q1, u, s.altitude1_m)));
}

// eps giving the robust-SNR disc radius r_max = r [m] at threshold gamma_db.
double EpsForRadius(const Scenario& s, double gamma_db, double r) {
  const ChannelModel ch(s);
  const double t = DbToLinear(gamma_db) * ch.comm_noise_w() / ch.tx_power_w();
  const double h1 = s.altitude1_m;
  return std::sqrt(ch.Gain(std::sqrt(r * r + h1 * h1))) - std::sqrt(t);
}

double RMax(const Scenario& s, const SlotProblem& p) {
  const ChannelModel ch(s);
  return ComputeRobustDisc(ch, s.los_angle, p.eps,
                           MakeSnrRequirement(ch, *p.snr_threshold_db))
      .r_max_m;
}

// A random slot: u_hat in the scenario's region, previous positions around
// it (separated by at least d_min, as a previous slot leaves them), eps in
// [0, 0.5 |h(p1)|], gamma_c in {off, 20, 25, 30} dB, UAV-2 movable in half of
// the instances. Every 40th instance starts at a singular geometry (UAV-1
// over u_hat, or UAV-1 and UAV-2 collinear with u_hat).
SlotProblem RandomSlot(const Scenario& s, Rng& rng, int index) {
  SlotProblem p;
  p.u_hat = Vec2(rng.Uniform(40.0, 300.0), rng.Uniform(40.0, 300.0));
  const double a1 = rng.Uniform(0.0, 2.0 * M_PI);
  p.previous.q1 = p.u_hat + rng.Uniform(0.0, 110.0) * Vec2(std::cos(a1), std::sin(a1));
  do {
    const double a2 = rng.Uniform(0.0, 2.0 * M_PI);
    p.previous.q2 = p.u_hat + rng.Uniform(0.0, 200.0) * Vec2(std::cos(a2), std::sin(a2));
  } while ((p.previous.q2 - p.previous.q1).norm() < s.min_separation_m);
  if (index % 40 == 7) p.previous.q1 = p.u_hat;
  if (index % 40 == 27) {
    const Vec2 d = (p.previous.q2 - p.u_hat).normalized();
    p.previous.q1 = p.u_hat - rng.Uniform(10.0, 80.0) * d;  // collinear with u, q2
  }
  p.move_uav1 = true;
  p.move_uav2 = index % 2 == 0;
  const double gammas[] = {0.0, 20.0, 25.0, 30.0};
  const int g = rng.Index(4);
  if (g == 0) {
    p.snr_threshold_db.reset();
  } else {
    p.snr_threshold_db = gammas[g];
  }
  p.eps = rng.Uniform(0.0, 0.5) * ChannelNormAt(s, p.previous.q1, p.u_hat);
  p.max_step_m = s.max_speed_mps * s.slot_s;
  p.min_separation_m = s.min_separation_m;
  return p;
}

std::string Describe(const SlotProblem& p) {
  char buf[512];
  std::snprintf(buf, sizeof(buf),
                "u_hat (%.17g, %.17g), p1 (%.17g, %.17g), p2 (%.17g, %.17g), "
                "move2 %d, gamma %s, eps %.17g",
                p.u_hat.x(), p.u_hat.y(), p.previous.q1.x(), p.previous.q1.y(),
                p.previous.q2.x(), p.previous.q2.y(), p.move_uav2 ? 1 : 0,
                p.snr_threshold_db ? std::to_string(*p.snr_threshold_db).c_str() : "off",
                p.eps);
  return buf;
}

struct Case {
  SlotProblem problem;
  ReferenceResult reference;
  UavPair proximal, letter;
  ScaSummary proximal_summary, letter_summary;
  double proximal_time_us = 0.0;  // wall time of the proximal Solve
};

struct CaseSet {
  std::vector<Case> cases;
  int generated = 0;
  int infeasible = 0;  // rejected: the reference finds no feasible point
};

// The seeded instance set, solved once and shared by the tests below.
const CaseSet& Cases() {
  static const CaseSet set = [] {
    CaseSet out;
    const Scenario s;
    Rng rng(20240611);
    const ReferenceSolver reference(s);
    ScaOptions prox = ScaOptions::FromScenario(s);
    // Every instance is feasible (the reference finds a point) and the SCA is
    // compared with the reference on the original problem: least_violation
    // enforces it wherever it can be met, while the default relaxed_threshold
    // relaxes slots met with less than its margin to spare (2 of the 400).
    prox.infeasible.policy = InfeasiblePolicy::kLeastViolation;
    ScaOptions letter = prox;
    letter.surrogate = ScaSurrogate::kLetter;
    const ScaOptimizer sca_prox(s, prox), sca_letter(s, letter);
    constexpr int kWanted = 400;
    while (static_cast<int>(out.cases.size()) < kWanted && out.generated < 4 * kWanted) {
      Case c;
      c.problem = RandomSlot(s, rng, out.generated++);
      c.reference = reference.Solve(c.problem);
      if (!c.reference.found) {
        ++out.infeasible;
        continue;
      }
      const auto t0 = std::chrono::steady_clock::now();
      c.proximal = sca_prox.Solve(c.problem, &c.proximal_summary);
      c.proximal_time_us =
          std::chrono::duration<double, std::micro>(std::chrono::steady_clock::now() - t0).count();
      c.letter = sca_letter.Solve(c.problem, &c.letter_summary);
      out.cases.push_back(std::move(c));
    }
    return out;
  }();
  return set;
}

double Quantile(std::vector<double> v, double q) {
  if (v.empty()) return std::numeric_limits<double>::quiet_NaN();
  std::sort(v.begin(), v.end());
  return v[static_cast<size_t>(q * (v.size() - 1) + 0.5)];
}

TEST(ScaOptimizer, ProximalMatchesReferenceOnRandomInstances) {
  const Scenario s;
  const CaseSet& set = Cases();
  ASSERT_GE(set.cases.size(), 300u);
  std::vector<double> gaps, letter_gaps, iters, times, ref_times;
  int one_uav = 0, restarts_won = 0, infeasible_starts = 0, letter_infeasible = 0;
  double worst = -kInf;
  int worst_index = -1;
  for (size_t i = 0; i < set.cases.size(); ++i) {
    const Case& c = set.cases[i];
    SCOPED_TRACE("instance " + std::to_string(i) + ": " + Describe(c.problem));
    EXPECT_TRUE(c.proximal_summary.feasible) << c.proximal_summary.Message();
    EXPECT_TRUE(MeetsOriginalConstraints(s, c.problem, c.proximal));
    EXPECT_NE(c.proximal_summary.termination, ScaTermination::kInfeasible);
    const double gap = Ratio(c.proximal_summary.crb_m2, c.reference.crb_m2);
    EXPECT_LE(gap, 1e-3) << c.proximal_summary.Message();
    EXPECT_DOUBLE_EQ(c.proximal_summary.crb_m2,
                     CrbModel(s).Crb(c.problem.u_hat, c.proximal));
    if (gap > worst) {
      worst = gap;
      worst_index = static_cast<int>(i);
    }
    gaps.push_back(gap);
    if (c.letter_summary.feasible) {
      letter_gaps.push_back(Ratio(c.letter_summary.crb_m2, c.reference.crb_m2));
      EXPECT_TRUE(MeetsOriginalConstraints(s, c.problem, c.letter));
    } else {
      ++letter_infeasible;
    }
    iters.push_back(c.proximal_summary.iterations);
    times.push_back(c.proximal_time_us);
    ref_times.push_back(c.reference.solve_time_us);
    one_uav += c.problem.move_uav2 ? 0 : 1;
    restarts_won += c.proximal_summary.best_start > 0 ? 1 : 0;
    infeasible_starts += c.proximal_summary.first_feasible_iterate != 0 ? 1 : 0;
  }
  std::printf(
      "[sca vs reference] %zu feasible instances (%d 1-UAV) of %d generated "
      "(%d rejected: no feasible point); %d start from an infeasible q^0\n",
      set.cases.size(), one_uav, set.generated, set.infeasible, infeasible_starts);
  std::printf(
      "[proximal] gap to reference: worst %+.3e (instance %d), median %+.3e, "
      "min %+.3e; restarts improved %d instances\n",
      worst, worst_index, Quantile(gaps, 0.5), Quantile(gaps, 0.0), restarts_won);
  std::vector<std::pair<double, int>> order;
  for (size_t i = 0; i < gaps.size(); ++i) order.push_back({gaps[i], static_cast<int>(i)});
  std::sort(order.rbegin(), order.rend());
  std::printf("[proximal] gap p90 %+.3e, p99 %+.3e; %d instances above 1e-4, %d above 1e-5\n",
              Quantile(gaps, 0.9), Quantile(gaps, 0.99),
              static_cast<int>(std::count_if(gaps.begin(), gaps.end(), [](double g) { return g > 1e-4; })),
              static_cast<int>(std::count_if(gaps.begin(), gaps.end(), [](double g) { return g > 1e-5; })));
  for (int k = 0; k < 5 && k < static_cast<int>(order.size()); ++k) {
    const Case& c = set.cases[order[k].second];
    std::printf("  largest gap #%d: %+.3e instance %d: %s; %s\n", k + 1, order[k].first,
                order[k].second, Describe(c.problem).c_str(), c.proximal_summary.Message().c_str());
  }
  std::printf(
      "[proximal] SCA iterations (run from q^0): median %.0f, p90 %.0f, max %.0f; "
      "solve time per slot: median %.0f us, p90 %.0f us, max %.0f us "
      "(reference: median %.0f us)\n",
      Quantile(iters, 0.5), Quantile(iters, 0.9), Quantile(iters, 1.0),
      Quantile(times, 0.5), Quantile(times, 0.9), Quantile(times, 1.0),
      Quantile(ref_times, 0.5));
  long long solves = 0, failures = 0, rejections = 0, total_starts = 0;
  size_t slowest = 0;
  for (size_t i = 0; i < set.cases.size(); ++i) {
    const ScaSummary& sum = set.cases[i].proximal_summary;
    solves += sum.subproblem_solves;
    failures += sum.subproblem_failures;
    rejections += sum.majorization_rejections;
    total_starts += sum.starts;
    if (set.cases[i].proximal_time_us > set.cases[slowest].proximal_time_us) slowest = i;
  }
  std::printf(
      "[proximal] KKT solves %lld (%.1f per slot), not converged %lld; "
      "majorization rejections %lld; SCA runs %lld (%.2f per slot)\n",
      solves, static_cast<double>(solves) / set.cases.size(), failures, rejections,
      total_starts, static_cast<double>(total_starts) / set.cases.size());
  std::printf("  slowest slot: instance %zu, %.0f us: %s (%d solves)\n", slowest,
              set.cases[slowest].proximal_time_us,
              set.cases[slowest].proximal_summary.Message().c_str(),
              set.cases[slowest].proximal_summary.subproblem_solves);
  std::vector<double> letter_iters;
  long long letter_failures = 0;
  int letter_converged = 0;
  for (const Case& c : set.cases) {
    letter_iters.push_back(c.letter_summary.iterations);
    letter_failures += c.letter_summary.subproblem_failures;
    letter_converged += c.letter_summary.termination == ScaTermination::kConverged ? 1 : 0;
  }
  std::printf(
      "[letter] gap to reference (not asserted): median %+.3e, p90 %+.3e, "
      "worst %+.3e; %d results infeasible; %d of %zu converged (else k_max), "
      "iterations median %.0f; KKT solves not converged %lld\n",
      Quantile(letter_gaps, 0.5), Quantile(letter_gaps, 0.9),
      Quantile(letter_gaps, 1.0), letter_infeasible, letter_converged, set.cases.size(),
      Quantile(letter_iters, 0.5), letter_failures);
}

TEST(ScaOptimizer, ProximalHistoryNeverIncreasesAfterFeasibility) {
  const CaseSet& set = Cases();
  int infeasible_start = 0, raised_by_restoration = 0, checked_steps = 0;
  for (size_t i = 0; i < set.cases.size(); ++i) {
    const auto& hist = set.cases[i].proximal_summary.crb_history_m2;
    const int ff = set.cases[i].proximal_summary.first_feasible_iterate;
    if (ff > 0) {
      ++infeasible_start;
      for (int k = 1; k <= ff && k < static_cast<int>(hist.size()); ++k) {
        raised_by_restoration += hist[k] > hist[k - 1] ? 1 : 0;
      }
    }
    if (ff >= 0) checked_steps += static_cast<int>(hist.size()) - 1 - ff;
  }
  std::printf("[proximal] %d accepted steps from feasible iterates checked; %d instances "
              "start infeasible, of which %d restoration steps raised the CRB\n",
              checked_steps, infeasible_start, raised_by_restoration);
  for (size_t i = 0; i < set.cases.size(); ++i) {
    const ScaSummary& sum = set.cases[i].proximal_summary;
    SCOPED_TRACE("instance " + std::to_string(i) + ": " + Describe(set.cases[i].problem) +
                 "; " + sum.Message());
    const auto& h = sum.crb_history_m2;
    ASSERT_EQ(h.size(), static_cast<size_t>(sum.iterations) + 1);
    ASSERT_GE(sum.first_feasible_iterate, 0);
    // Guaranteed by the majorization from the first feasible iterate on;
    // the restoration steps from an infeasible q^0 are checked too (they
    // happen not to raise the CRB on this set).
    for (size_t k = 1; k < h.size(); ++k) {
      EXPECT_LE(h[k], h[k - 1]) << "iterate " << k;
    }
    for (double v : h) EXPECT_FALSE(std::isnan(v));
  }
}

TEST(ScaOptimizer, LetterSurrogateHistoryAndFeasibility) {
  const CaseSet& set = Cases();
  int increases = 0;
  for (size_t i = 0; i < set.cases.size(); ++i) {
    const ScaSummary& sum = set.cases[i].letter_summary;
    ASSERT_EQ(sum.crb_history_m2.size(), static_cast<size_t>(sum.iterations) + 1);
    for (size_t k = 1; k < sum.crb_history_m2.size(); ++k) {
      increases += sum.crb_history_m2[k] > sum.crb_history_m2[k - 1] ? 1 : 0;
    }
  }
  std::printf("[letter] CRB increases between iterates (no majorization): %d\n",
              increases);
}

// --- Constructed instances ---

SlotProblem BaseSlot() {
  SlotProblem p;
  p.u_hat = Vec2(0.0, 0.0);
  p.max_step_m = 10.0;
  p.min_separation_m = 40.0;
  return p;
}

TEST(ScaOptimizer, SnrDiscOutOfReachGivesLeastViolationPoint) {
  const Scenario s;
  for (bool move2 : {false, true}) {
    SCOPED_TRACE(move2 ? "2 UAVs" : "1 UAV");
    SlotProblem p = BaseSlot();
    p.snr_threshold_db = 30.0;
    p.eps = 1e-7;
    const double r_max = RMax(s, p);
    p.previous = {Vec2(r_max + 30.0, 0.0), Vec2(0.0, 150.0)};
    p.move_uav2 = move2;
    ScaSummary sum;
    const UavPair q = ScaOptimizer(s, ScaOptions::FromScenario(s)).Solve(p, &sum);
    EXPECT_FALSE(sum.feasible);
    EXPECT_EQ(sum.termination, ScaTermination::kInfeasible);
    EXPECT_EQ(sum.unmet, SlotConstraint::kSnr);
    // UAV-1 flies max_step straight toward u_hat.
    EXPECT_NEAR((q.q1 - Vec2(r_max + 20.0, 0.0)).norm(), 0.0, 1e-9);
    EXPECT_NEAR(sum.max_violation_m, 20.0, 1e-9);
    // It is the point of least violation over UAV-1's mobility disc.
    double least = kInf;
    for (int i = 0; i < 2000; ++i) {
      const double a = 2.0 * M_PI * i / 2000;
      for (double rr : {2.5, 5.0, 7.5, 10.0}) {
        const Vec2 q1 = p.previous.q1 + rr * Vec2(std::cos(a), std::sin(a));
        least = std::min(least, std::max(0.0, q1.norm() - r_max));
      }
    }
    EXPECT_LE(sum.max_violation_m, least + 1e-9);
    EXPECT_GE((q.q1 - q.q2).norm(), p.min_separation_m);
    EXPECT_LE((q.q2 - p.previous.q2).norm(), p.max_step_m * (1 + kTol));
    if (!move2) {
      EXPECT_EQ(q.q2, p.previous.q2);
    }
    EXPECT_TRUE(std::isfinite(sum.crb_m2));
  }
}

TEST(ScaOptimizer, UnreachableSnrFliesTowardTarget) {
  const Scenario s;
  SlotProblem p = BaseSlot();
  p.snr_threshold_db = 80.0;  // not met even above the target
  p.previous = {Vec2(60.0, 0.0), Vec2(0.0, 100.0)};
  ScaSummary sum;
  const UavPair q = ScaOptimizer(s, ScaOptions::FromScenario(s)).Solve(p, &sum);
  EXPECT_FALSE(sum.feasible);
  EXPECT_EQ(sum.unmet, SlotConstraint::kSnr);
  EXPECT_NEAR((q.q1 - Vec2(50.0, 0.0)).norm(), 0.0, 1e-9);
  EXPECT_TRUE(q.q2.allFinite());
}

TEST(ScaOptimizer, SnrAndSeparationConflictKeepsSeparation) {
  // least_violation's point (the brute force below); relaxed_threshold's is
  // in infeasible_policy_test.
  Scenario s;
  s.infeasible_policy = InfeasiblePolicy::kLeastViolation;
  // UAV-2 held 5 m from u_hat; the SNR disc (r_max = 20 m) lies within d_min
  // of it, so every SNR-feasible q1 would collide.
  SlotProblem p = BaseSlot();
  p.snr_threshold_db = 25.0;
  p.eps = EpsForRadius(s, 25.0, 20.0);
  const double r_max = RMax(s, p);
  ASSERT_NEAR(r_max, 20.0, 1e-6);
  p.previous = {Vec2(-45.0, 10.0), Vec2(5.0, 0.0)};
  p.move_uav2 = false;
  ScaSummary sum;
  const UavPair q = ScaOptimizer(s, ScaOptions::FromScenario(s)).Solve(p, &sum);
  EXPECT_FALSE(sum.feasible);
  EXPECT_EQ(sum.unmet, SlotConstraint::kSnr);
  EXPECT_GE((q.q1 - q.q2).norm(), p.min_separation_m * (1 - kTol));
  EXPECT_LE((q.q1 - p.previous.q1).norm(), p.max_step_m * (1 + kTol));
  // Least SNR violation among the separation-keeping points of the disc.
  double least = kInf;
  for (int i = 0; i <= 400; ++i) {
    for (int j = 0; j <= 400; ++j) {
      const Vec2 q1 = p.previous.q1 + Vec2(-10.0 + 0.05 * i, -10.0 + 0.05 * j);
      if ((q1 - p.previous.q1).norm() > p.max_step_m) continue;
      if ((q1 - p.previous.q2).norm() < p.min_separation_m) continue;
      least = std::min(least, q1.norm() - r_max);
    }
  }
  EXPECT_NEAR(sum.max_violation_m, (q.q1.norm() - r_max), 1e-9);
  EXPECT_LE(sum.max_violation_m, least + 1e-9);
  EXPECT_GE(sum.max_violation_m, least - 0.1);
}

TEST(ScaOptimizer, SeparationOutOfReachFliesApart) {
  const Scenario s;
  SlotProblem p = BaseSlot();
  p.snr_threshold_db.reset();
  p.u_hat = Vec2(0.0, 60.0);
  p.previous = {Vec2(0.0, 0.0), Vec2(15.0, 0.0)};  // 15 + 2 * 10 < 40
  ScaSummary sum;
  const UavPair q = ScaOptimizer(s, ScaOptions::FromScenario(s)).Solve(p, &sum);
  EXPECT_FALSE(sum.feasible);
  EXPECT_EQ(sum.termination, ScaTermination::kInfeasible);
  EXPECT_EQ(sum.unmet, SlotConstraint::kSeparation);
  EXPECT_NEAR((q.q1 - Vec2(-10.0, 0.0)).norm(), 0.0, 1e-12);
  EXPECT_NEAR((q.q2 - Vec2(25.0, 0.0)).norm(), 0.0, 1e-12);
  EXPECT_NEAR(sum.max_violation_m, 5.0, 1e-12);
}

TEST(ScaOptimizer, StartOnSeparationBoundaryIsHandled) {
  const Scenario s;
  for (bool move2 : {false, true}) {
    SlotProblem p = BaseSlot();
    p.u_hat = Vec2(100.0, 100.0);
    p.previous = {Vec2(130.0, 110.0), Vec2(130.0, 150.0)};  // exactly d_min apart
    p.move_uav2 = move2;
    p.snr_threshold_db = 25.0;
    p.eps = 0.0;
    ScaSummary sum;
    const UavPair q = ScaOptimizer(s, ScaOptions::FromScenario(s)).Solve(p, &sum);
    EXPECT_TRUE(sum.feasible) << sum.Message();
    EXPECT_TRUE(MeetsOriginalConstraints(s, p, q));
    EXPECT_EQ(sum.first_feasible_iterate, 0);
    EXPECT_LE(sum.crb_m2, sum.crb_history_m2.front());
    const ReferenceResult ref = ReferenceSolver(s).Solve(p);
    ASSERT_TRUE(ref.found);
    EXPECT_LE(Ratio(sum.crb_m2, ref.crb_m2), 1e-3);
  }
}

TEST(ScaOptimizer, StartOnSnrDiscBoundaryIsHandled) {
  const Scenario s;
  for (bool move2 : {false, true}) {
    SlotProblem p = BaseSlot();
    p.u_hat = Vec2(100.0, 100.0);
    p.snr_threshold_db = 30.0;
    p.eps = EpsForRadius(s, 30.0, 45.0);
    const double r_max = RMax(s, p);
    p.previous = {p.u_hat + r_max * Vec2(0.6, 0.8), Vec2(40.0, 180.0)};
    p.move_uav2 = move2;
    ScaSummary sum;
    const UavPair q = ScaOptimizer(s, ScaOptions::FromScenario(s)).Solve(p, &sum);
    EXPECT_TRUE(sum.feasible) << sum.Message();
    EXPECT_TRUE(MeetsOriginalConstraints(s, p, q));
    const ReferenceResult ref = ReferenceSolver(s).Solve(p);
    ASSERT_TRUE(ref.found);
    EXPECT_LE(Ratio(sum.crb_m2, ref.crb_m2), 1e-3);
  }
}

TEST(ScaOptimizer, SingularStartsAreLeft) {
  const Scenario s;
  const ScaOptimizer sca(s, ScaOptions::FromScenario(s));
  // UAV-1 directly over u_hat; then u_hat, UAV-1, UAV-2 collinear.
  for (int variant = 0; variant < 2; ++variant) {
    SlotProblem p = BaseSlot();
    p.u_hat = Vec2(100.0, 100.0);
    p.previous = variant == 0 ? UavPair{Vec2(100.0, 100.0), Vec2(100.0, 180.0)}
                              : UavPair{Vec2(100.0, 60.0), Vec2(100.0, 180.0)};
    p.snr_threshold_db = 25.0;
    ScaSummary sum;
    const UavPair q = sca.Solve(p, &sum);
    EXPECT_EQ(sum.crb_history_m2.front(), kInf);
    EXPECT_TRUE(sum.feasible) << sum.Message();
    EXPECT_TRUE(std::isfinite(sum.crb_m2));
    EXPECT_TRUE(MeetsOriginalConstraints(s, p, q));
  }
}

TEST(ScaOptimizer, HeldUavsAndDegenerateInputsNeverThrowOrNaN) {
  const Scenario s;
  const ScaOptimizer sca(s, ScaOptions::FromScenario(s));
  SlotProblem p = BaseSlot();
  p.u_hat = Vec2(100.0, 100.0);
  p.previous = {Vec2(140.0, 100.0), Vec2(120.0, 200.0)};
  // Nothing moves.
  p.move_uav1 = p.move_uav2 = false;
  ScaSummary sum;
  UavPair q = sca.Solve(p, &sum);
  EXPECT_EQ(q.q1, p.previous.q1);
  EXPECT_EQ(q.q2, p.previous.q2);
  EXPECT_TRUE(sum.feasible);
  EXPECT_EQ(sum.crb_history_m2.size(), 1u);
  // Only UAV-2 moves.
  p.move_uav2 = true;
  q = sca.Solve(p, &sum);
  EXPECT_EQ(q.q1, p.previous.q1);
  EXPECT_TRUE(sum.feasible);
  EXPECT_LE(sum.crb_m2, sum.crb_history_m2.front());
  // Zero step, zero separation, huge eps, both UAVs at one point.
  SlotProblem d = BaseSlot();
  d.max_step_m = 0.0;
  q = sca.Solve(d, &sum);
  EXPECT_TRUE(q.q1.allFinite() && q.q2.allFinite());
  d = BaseSlot();
  d.min_separation_m = 0.0;
  d.snr_threshold_db = 25.0;
  d.eps = 1.0;  // SNR out of reach everywhere
  d.previous = {Vec2(5.0, 5.0), Vec2(5.0, 5.0)};
  q = sca.Solve(d, &sum);
  EXPECT_TRUE(q.q1.allFinite() && q.q2.allFinite());
  EXPECT_FALSE(sum.feasible);
  // Far away, huge coordinates.
  d = BaseSlot();
  d.previous = {Vec2(1e7, 0.0), Vec2(0.0, 1e7)};
  d.snr_threshold_db.reset();
  q = sca.Solve(d, &sum);
  EXPECT_TRUE(q.q1.allFinite() && q.q2.allFinite());
  EXPECT_TRUE(sum.feasible) << sum.Message();
}

TEST(ScaOptimizer, InvalidProblemIsReportedNotThrown) {
  const Scenario s;
  const ScaOptimizer sca(s, ScaOptions::FromScenario(s));
  SlotProblem p = BaseSlot();
  p.previous = {Vec2(140.0, 100.0), Vec2(120.0, 200.0)};
  p.u_hat = Vec2(std::nan(""), 0.0);
  ScaSummary sum;
  UavPair q = sca.Solve(p, &sum);
  EXPECT_EQ(sum.termination, ScaTermination::kInvalidInput);
  EXPECT_FALSE(sum.feasible);
  EXPECT_NE(sum.Message().find("u_hat"), std::string::npos) << sum.Message();
  EXPECT_EQ(q.q1, p.previous.q1);
  p = BaseSlot();
  p.eps = -1.0;
  q = sca.Solve(p, &sum);
  EXPECT_EQ(sum.termination, ScaTermination::kInvalidInput);
  EXPECT_NE(sum.Message().find("eps"), std::string::npos) << sum.Message();
  p = BaseSlot();
  p.previous.q2 = Vec2(kInf, 0.0);
  q = sca.Solve(p, &sum);
  EXPECT_TRUE(q.q1.allFinite() && q.q2.allFinite());
  EXPECT_EQ(sum.termination, ScaTermination::kInvalidInput);
  ScaOptions bad;
  bad.max_iterations = 0;
  p = BaseSlot();
  q = ScaOptimizer(s, bad).Solve(p, &sum);
  EXPECT_EQ(sum.termination, ScaTermination::kInvalidInput);
  EXPECT_NE(sum.Message().find("max_iterations"), std::string::npos) << sum.Message();
}

TEST(ScaOptions, IsValidRejectsBadOptionsNamingTheField) {
  std::string why;
  EXPECT_TRUE(ScaOptions().IsValid(&why));
  ScaOptions o;
  o.max_iterations = 0;
  EXPECT_FALSE(o.IsValid(&why));
  EXPECT_NE(why.find("max_iterations"), std::string::npos) << why;
  o = ScaOptions();
  for (double tol : {0.0, -1e-4, 1.0, std::nan(""), kInf}) {
    o.rel_tolerance = tol;
    EXPECT_FALSE(o.IsValid(&why));
    EXPECT_NE(why.find("rel_tolerance"), std::string::npos) << why;
  }
  o = ScaOptions();
  o.surrogate = static_cast<ScaSurrogate>(7);
  EXPECT_FALSE(o.IsValid(&why));
  EXPECT_NE(why.find("surrogate"), std::string::npos) << why;
  o = ScaOptions();
  o.max_restarts = -1;
  EXPECT_FALSE(o.IsValid(&why));
  EXPECT_NE(why.find("max_restarts"), std::string::npos) << why;
  EXPECT_FALSE(o.IsValid(nullptr));
}

TEST(ScaOptions, FromScenarioCopiesTheScaFields) {
  Scenario s;
  s.sca_max_iterations = 7;
  s.sca_rel_tolerance = 3e-5;
  s.sca_surrogate = ScaSurrogate::kLetter;
  const ScaOptions o = ScaOptions::FromScenario(s);
  EXPECT_EQ(o.max_iterations, 7);
  EXPECT_EQ(o.rel_tolerance, 3e-5);
  EXPECT_EQ(o.surrogate, ScaSurrogate::kLetter);
}

TEST(ScaOptimizer, ToStringNamesEveryValue) {
  EXPECT_EQ(ToString(ScaTermination::kConverged), "converged");
  EXPECT_EQ(ToString(ScaTermination::kMaxIterations), "max_iterations");
  EXPECT_EQ(ToString(ScaTermination::kInfeasible), "infeasible");
  EXPECT_EQ(ToString(ScaTermination::kInvalidInput), "invalid_input");
  EXPECT_EQ(ToString(SlotConstraint::kNone), "none");
  EXPECT_EQ(ToString(SlotConstraint::kMobility1), "mobility1");
  EXPECT_EQ(ToString(SlotConstraint::kMobility2), "mobility2");
  EXPECT_EQ(ToString(SlotConstraint::kSeparation), "separation");
  EXPECT_EQ(ToString(SlotConstraint::kSnr), "snr");
}

TEST(ScaOptimizer, ConvergesOnLetterScenarioSlotAndAtHighReflectionPower) {
  // The letter's first slot, and the same with |xi|^2 = 1 (CRB ~1e6 times
  // smaller): the normalized objective makes the iteration behave the same.
  for (double xi2 : {1e-6, 1.0}) {
    Scenario s;
    s.reflection_power = xi2;
    SlotProblem p;
    p.u_hat = s.target_start_m + s.slot_s * s.target_speed_mps * Vec2(M_SQRT1_2, M_SQRT1_2);
    p.previous = {s.uav1_start_m, s.uav2_start_m};
    p.snr_threshold_db = 25.0;
    p.eps = 3e-7;
    p.max_step_m = s.max_speed_mps * s.slot_s;
    p.min_separation_m = s.min_separation_m;
    ScaSummary sum;
    const UavPair q = ScaOptimizer(s, ScaOptions::FromScenario(s)).Solve(p, &sum);
    EXPECT_TRUE(sum.feasible);
    EXPECT_EQ(sum.termination, ScaTermination::kConverged) << sum.Message();
    EXPECT_TRUE(MeetsOriginalConstraints(s, p, q));
    const ReferenceResult ref = ReferenceSolver(s).Solve(p);
    EXPECT_LE(Ratio(sum.crb_m2, ref.crb_m2), 1e-3);
    std::printf("|xi|^2 = %g: %s\n", xi2, sum.Message().c_str());
  }
}

// --- SlotEvaluator ---

TEST(SlotEvaluator, ViolationsOfTheOriginalConstraints) {
  const Scenario s;
  SlotProblem p = BaseSlot();
  p.previous = {Vec2(30.0, 0.0), Vec2(-30.0, 0.0)};
  p.snr_threshold_db = 25.0;
  p.eps = EpsForRadius(s, 25.0, 35.0);
  const SlotEvaluator ev(s, p);
  ASSERT_TRUE(ev.disc().is_disc);
  EXPECT_NEAR(ev.disc().r_max_m, 35.0, 1e-6);
  // UAV-1 13 m out (3 m too far), UAV-2 5 m (fine), 68 m apart (fine),
  // 43 m from u_hat (8 m outside the SNR disc).
  UavPair q2{Vec2(43.0, 0.0), Vec2(-25.0, 0.0)};
  SlotViolations v = ev.Violations(q2);
  EXPECT_NEAR(v.mobility1_m, 3.0, 1e-12);
  EXPECT_NEAR(v.mobility2_m, 0.0, 1e-12);
  EXPECT_NEAR(v.separation_m, 0.0, 1e-12);
  EXPECT_NEAR(v.snr_m, 43.0 - ev.disc().r_max_m, 1e-9);
  EXPECT_FALSE(v.snr_met);
  EXPECT_LT(v.snr_margin_db, 0.0);
  EXPECT_EQ(v.Worst(), SlotConstraint::kSnr);
  EXPECT_FALSE(ev.IsFeasible(q2));
  q2.q1 = Vec2(35.0, 0.0);
  q2.q2 = Vec2(0.0, 0.0);  // 35 m apart: 5 m short; UAV-2 30 m out: 20 too far
  v = ev.Violations(q2);
  EXPECT_NEAR(v.separation_m, 5.0, 1e-12);
  EXPECT_NEAR(v.mobility2_m, 20.0, 1e-12);
  EXPECT_EQ(v.Worst(), SlotConstraint::kMobility2);
  // A feasible point, and the relative tolerance on each boundary.
  q2 = {Vec2(30.0, 10.0), Vec2(-30.0, 0.0)};
  EXPECT_TRUE(ev.IsFeasible(q2));
  EXPECT_EQ(ev.Violations(q2).Worst(), SlotConstraint::kNone);
  EXPECT_GT(ev.Violations(q2).snr_margin_db, 0.0);
  q2.q1 = Vec2(30.0, 10.0 * (1.0 + 0.5e-9));
  EXPECT_TRUE(ev.IsFeasible(q2));
  q2.q1 = Vec2(30.0, 10.0 * (1.0 + 2e-9));
  EXPECT_FALSE(ev.IsFeasible(q2));
  // Held UAV must stay exactly.
  SlotProblem held = p;
  held.move_uav2 = false;
  const SlotEvaluator ev2(s, held);
  EXPECT_NEAR(ev2.Violations({Vec2(30.0, 0.0), Vec2(-29.0, 0.0)}).mobility2_m, 1.0, 1e-12);
  // CRB objective at u_hat.
  EXPECT_DOUBLE_EQ(ev.Crb(p.previous), CrbModel(s).Crb(p.u_hat, p.previous));
}

TEST(SlotEvaluator, SnrOffAndUnreachable) {
  const Scenario s;
  SlotProblem p = BaseSlot();
  p.previous = {Vec2(30.0, 0.0), Vec2(-30.0, 0.0)};
  p.snr_threshold_db.reset();
  const SlotEvaluator off(s, p);
  EXPECT_FALSE(off.snr_on());
  EXPECT_TRUE(off.Violations({Vec2(1e5, 0.0), Vec2(-30.0, 0.0)}).snr_met);
  p.snr_threshold_db = 90.0;
  const SlotEvaluator unreachable(s, p);
  EXPECT_FALSE(unreachable.disc().reachable);
  EXPECT_TRUE(unreachable.snr_intervals_m().empty());
  const SlotViolations v = unreachable.Violations(p.previous);
  EXPECT_FALSE(v.snr_met);
  EXPECT_NEAR(v.snr_m, 30.0, 1e-12);
  EXPECT_FALSE(unreachable.IsFeasible(p.previous));
}

TEST(SlotEvaluator, NonDiscSetAgreesWithTheGainCondition) {
  // With the letter's acos angle and a small path-loss exponent the gain
  // rises with distance first (the LoS probability grows faster than the
  // path loss): the robust set is an annulus, not a disc.
  Scenario s;
  s.los_angle = LosAngle::kLetter;
  s.path_loss_exponent = 1.0;
  const ChannelModel ch(s);
  SlotProblem p = BaseSlot();
  p.snr_threshold_db = 25.0;
  // Required |h| = the gain at 60 m horizontal distance, so 60 m is feasible.
  const double h1 = s.altitude1_m;
  const double t = DbToLinear(25.0) * ch.comm_noise_w() / ch.tx_power_w();
  p.eps = std::sqrt(ch.Gain(std::sqrt(60.0 * 60.0 + h1 * h1))) * 0.999 - std::sqrt(t);
  ASSERT_GT(p.eps, 0.0);
  const SlotEvaluator ev(s, p);
  ASSERT_TRUE(ev.snr_on());
  ASSERT_FALSE(ev.disc().is_disc);
  ASSERT_FALSE(ev.snr_intervals_m().empty());
  EXPECT_GT(ev.snr_intervals_m().front().first, 0.0);
  for (double r = 0.0; r < 2000.0; r += 0.37) {
    const bool in = ev.SnrDistanceViolation_m(r) == 0.0;
    const bool gain_ok = ev.ChannelNorm(r) >= ev.required_channel_norm();
    // Away from interval ends the two descriptions agree.
    bool near_edge = false;
    for (const auto& [lo, hi] : ev.snr_intervals_m()) {
      near_edge = near_edge || std::abs(r - lo) < 1e-6 || std::abs(r - hi) < 1e-6;
    }
    if (!near_edge) {
      EXPECT_EQ(in, gain_ok) << "r = " << r;
    }
  }
  // The SCA meets the gain condition there too.
  p.previous = {Vec2(58.0, 0.0), Vec2(-20.0, 70.0)};
  ScaSummary sum;
  const UavPair q = ScaOptimizer(s, ScaOptions::FromScenario(s)).Solve(p, &sum);
  EXPECT_TRUE(sum.feasible) << sum.Message();
  EXPECT_TRUE(SlotEvaluator(s, p).IsFeasible(q));
  EXPECT_GE(SlotEvaluator(s, p).ChannelNorm((q.q1 - p.u_hat).norm()),
            ev.required_channel_norm() * (1.0 - kTol));
  const ReferenceResult ref = ReferenceSolver(s).Solve(p);
  ASSERT_TRUE(ref.found);
  EXPECT_LE(Ratio(sum.crb_m2, ref.crb_m2), 1e-3);
}

TEST(SlotProblem, IsValidNamesTheField) {
  std::string why;
  SlotProblem p;
  EXPECT_TRUE(IsValid(p, &why));
  p.max_step_m = -1.0;
  EXPECT_FALSE(IsValid(p, &why));
  EXPECT_NE(why.find("max_step_m"), std::string::npos) << why;
  p = SlotProblem();
  p.min_separation_m = std::nan("");
  EXPECT_FALSE(IsValid(p, &why));
  EXPECT_NE(why.find("min_separation_m"), std::string::npos) << why;
  p = SlotProblem();
  p.snr_threshold_db = kInf;
  EXPECT_FALSE(IsValid(p, &why));
  EXPECT_NE(why.find("snr_threshold_db"), std::string::npos) << why;
}


TEST(SlotProblem, IsValidChecksThePriorInformation) {
  std::string why;
  SlotProblem p;
  p.prior_information << 0.5, 0.1, 0.1, 0.2;
  EXPECT_TRUE(IsValid(p, &why)) << why;
  const struct {
    Mat2 a;
    const char* rule;
  } bad[] = {
      {(Mat2() << std::nan(""), 0, 0, 1).finished(), "finite"},
      {(Mat2() << 1, 0.5, 0.2, 1).finished(), "symmetric"},
      {(Mat2() << -1, 0, 0, 1).finished(), "positive semi-definite"},
      {(Mat2() << 1, 2, 2, 1).finished(), "positive semi-definite"},
  };
  for (const auto& b : bad) {
    p.prior_information = b.a;
    EXPECT_FALSE(IsValid(p, &why));
    EXPECT_NE(why.find("prior_information"), std::string::npos) << why;
    EXPECT_NE(why.find(b.rule), std::string::npos) << why;
  }
}

// The prior-aware objective trace((A + P)^-1) (SPEC section 5, `pcrb`): on
// seeded instances with A = (M_pos)^-1 from plausible prediction covariances
// (position variances 0.5-20 m^2, correlation within +-0.8), the SCA is
// feasible and within 0.1 % of the reference solver, which evaluates the same
// objective (CrbModel::Pcrb) by exhaustive search; and its reported value is
// the objective at its point.
TEST(ScaOptimizer, PriorAwareObjectiveMatchesReference) {
  const Scenario s;
  Rng rng(777001);
  const ReferenceSolver reference(s);
  const ScaOptimizer sca(s, ScaOptions::FromScenario(s));
  const CrbModel crb(s);
  int solved = 0;
  double worst = -kInf;
  for (int i = 0; solved < 120 && i < 400; ++i) {
    SlotProblem p = RandomSlot(s, rng, i);
    const double vx = rng.Uniform(0.5, 20.0), vy = rng.Uniform(0.5, 20.0);
    const double rho = rng.Uniform(-0.8, 0.8);
    Mat2 m;
    m << vx, rho * std::sqrt(vx * vy), rho * std::sqrt(vx * vy), vy;
    p.prior_information = m.inverse();
    p.prior_information(1, 0) = p.prior_information(0, 1);  // exactly symmetric
    const ReferenceResult ref = reference.Solve(p);
    if (!ref.found) continue;
    ++solved;
    SCOPED_TRACE("instance " + std::to_string(i) + ": " + Describe(p));
    ScaSummary sum;
    const UavPair q = sca.Solve(p, &sum);
    EXPECT_TRUE(sum.feasible) << sum.Message();
    EXPECT_TRUE(MeetsOriginalConstraints(s, p, q));
    EXPECT_EQ(sum.crb_m2, crb.Pcrb(p.u_hat, q, p.prior_information));
    EXPECT_LT(sum.crb_m2, crb.Crb(p.u_hat, q));  // the prior adds information
    const double gap = Ratio(sum.crb_m2, ref.crb_m2);
    EXPECT_LE(gap, 1e-3) << sum.Message();
    worst = std::max(worst, gap);
  }
  EXPECT_GE(solved, 100);
  std::printf("[pcrb] %d instances, worst gap to reference %+.3e\n", solved, worst);
}

// Newton's last resort, TinySolver from the warm start (sca_subproblem.cc),
// forced and counted. Forced: subproblems with a vanishing curvature (B =
// 1e-9 I, the letter surrogate's limit tau -> 0) on both UAVs, both mobility
// discs and a coupling half-plane (the linearized separation) violated by
// the unconstrained step: the KKT system is nearly degenerate and the
// undamped Newton steps stall from its starts. Counted: SolveSubproblem's
// *fallbacks is 0 or 1 per call and > 0 over these 400 problems (measured: 18,
// 11 of them solved by TinySolver); with TinySolver as the solver it stays 0.
// ScaRun adds the count to ScaSummary::subproblem_fallbacks and
// sca_planner.cc copies it to the slot's PlannerSummary::fallbacks (no slot of
// seeded letter-surrogate episodes tried needed it: 0 in 44 slots, so the
// slot path is not asserted here).
TEST(ScaSubproblem, NewtonFallbackIsForcedAndCounted) {
  Rng rng(777);
  int forced = 0, solved_after = 0;
  for (int trial = 0; trial < 400; ++trial) {
    ConvexSubproblem sp;
    sp.num_vars = 4;
    sp.b = 1e-9 * Mat4::Identity();
    for (int i = 0; i < 4; ++i) {
      sp.x_k[i] = rng.Uniform(-0.5, 0.5);
      sp.g[i] = rng.Uniform(-1.0, 1.0);
    }
    for (int m = 0; m < 2; ++m) sp.discs[sp.num_discs++] = ScaledDisc{m, Vec2::Zero(), 1.0};
    Vec4 a;
    for (int i = 0; i < 4; ++i) a[i] = rng.Uniform(-1.0, 1.0);
    sp.halfplanes[sp.num_halfplanes++] = ScaledHalfplane{a.normalized(), rng.Uniform(-0.3, 0.3)};
    int solves = 0, fallbacks = 0, tiny_fallbacks = 0;
    const SubproblemSolution sol =
        SolveSubproblem(sp, KktVector::Zero(), SubproblemSolver::kNewton, &solves, &fallbacks);
    SolveSubproblem(sp, KktVector::Zero(), SubproblemSolver::kCeresTinySolver, &solves,
                    &tiny_fallbacks);
    ASSERT_TRUE(fallbacks == 0 || fallbacks == 1) << trial;
    EXPECT_EQ(tiny_fallbacks, 0) << trial;  // TinySolver has no fallback
    forced += fallbacks;
    if (fallbacks == 1 && sol.ok) ++solved_after;
  }
  std::printf("[fallback] %d of 400 near-linear subproblems fell back to TinySolver, %d solved\n",
              forced, solved_after);
  EXPECT_GT(forced, 0);
}

// The convex subproblem (eq. 36) with the mobility discs only, solved by
// SolveSubproblem (its closed-form candidates, then Newton or TinySolver)
// against an independent reference: projected gradient on the model
// g^T d + 1/2 d^T B d over the product of the unit discs (the projection is
// exact block by block). B has condition number <= 10 by construction, so
// with step 1/L the iterate error contracts by at least 1 - mu/L = 0.9 per
// step: 3000 steps leave 0.9^3000 |x0 - x*| (< 1e-130), i.e. rounding only
// (~1e-15). The solvers stop at a KKT residual of 1e-9 in units scaled by
// |g| + |B| (and Newton goes on to 1e-13), so the budget on x is
// cond * 1e-9 = 1e-8; asserted 1e-8. Which discs bind is counted so the test
// cannot pass without exercising the single-disc closed form and the
// iterative solver (both discs binding).
TEST(ScaSubproblem, MobilityDiscsMatchProjectedGradient) {
  Rng rng(20261215);
  int one_binding = 0, two_binding = 0, none_binding = 0;
  for (int trial = 0; trial < 300; ++trial) {
    ConvexSubproblem sp;
    sp.num_vars = rng.Index(2) == 0 ? 2 : 4;
    const int nv = sp.num_vars;
    // B = Q diag(lambda) Q^T, lambda in [1, 10], Q from a Gram-Schmidt of
    // random vectors.
    Mat4 q = Mat4::Zero();
    for (int c = 0; c < nv; ++c) {
      Vec4 v = Vec4::Zero();
      for (int i = 0; i < nv; ++i) v[i] = rng.Uniform(-1.0, 1.0);
      for (int k = 0; k < c; ++k) v -= v.dot(q.col(k)) * q.col(k);
      q.col(c) = v.normalized();
    }
    Mat4 b = Mat4::Zero();
    for (int c = 0; c < nv; ++c) b += rng.Uniform(1.0, 10.0) * q.col(c) * q.col(c).transpose();
    sp.b = b;
    for (int i = 0; i < nv; ++i) {
      sp.x_k[i] = rng.Uniform(-0.6, 0.6);
      sp.g[i] = rng.Uniform(-15.0, 15.0);
    }
    for (int m = 0; m < nv / 2; ++m) sp.discs[sp.num_discs++] = ScaledDisc{m, Vec2::Zero(), 1.0};
    int solves = 0;
    const SubproblemSolution newton =
        SolveSubproblem(sp, KktVector::Zero(), SubproblemSolver::kNewton, &solves);
    const SubproblemSolution ceres =
        SolveSubproblem(sp, KktVector::Zero(), SubproblemSolver::kCeresTinySolver, &solves);
    // Reference: projected gradient, step 1/10 (lambda_max <= 10).
    Vec4 x = sp.x_k;
    for (int it = 0; it < 3000; ++it) {
      x.head(nv) -= 0.1 * (sp.g + sp.b * (x - sp.x_k)).head(nv);
      for (int m = 0; m < nv / 2; ++m) {
        const double r = x.segment<2>(2 * m).norm();
        if (r > 1.0) x.segment<2>(2 * m) /= r;
      }
    }
    int binding = 0;
    for (int m = 0; m < nv / 2; ++m) binding += x.segment<2>(2 * m).norm() > 1.0 - 1e-9 ? 1 : 0;
    (binding == 0 ? none_binding : binding == 1 ? one_binding : two_binding) += 1;
    ASSERT_TRUE(newton.ok) << "trial " << trial;
    ASSERT_TRUE(ceres.ok) << "trial " << trial;
    EXPECT_LE((newton.x - x).norm(), 1e-8) << "trial " << trial << ", binding " << binding;
    EXPECT_LE((ceres.x - x).norm(), 1e-8) << "trial " << trial << ", binding " << binding;
  }
  std::printf("[subproblem] 300 problems: %d with no disc binding, %d with one, %d with two\n",
              none_binding, one_binding, two_binding);
  EXPECT_GE(one_binding, 30);
  EXPECT_GE(two_binding, 10);
  EXPECT_GE(none_binding, 10);
}

// One UAV free (num_vars = 2): the mobility unit disc, a second disc that
// cuts it (the robust-SNR disc of UAV-1: a lens where both bind) and, in
// half the problems, a half-plane (the linearized separation), against a
// brute force over the feasible set: every constraint's boundary sampled at
// 20000 points (circles by angle, lines over [-3, 3]), the feasible samples
// and the unconstrained minimizer when feasible, the best model value kept.
// The solver's point must be feasible (1e-9) and its model value no worse
// than the best sample's (to 1e-9 relative to the model's scale): a wrong
// vertex, face or multiplier sign loses more than the sampling does (the
// samples are 3e-4 apart, so the brute force's value is within ~1e-7 of the
// optimum). Where the optimum is a vertex (two constraints binding) the
// closed forms of sca_planar.h give it; counted so that they are exercised.
TEST(ScaSubproblem, OneUavLensAndFacesMatchABruteForce) {
  Rng rng(20261221);
  int vertices = 0, faces = 0, interior = 0, closed_form = 0;
  for (int trial = 0; trial < 400; ++trial) {
    ConvexSubproblem sp;
    sp.num_vars = 2;
    const double th = rng.Uniform(0.0, M_PI), l0 = rng.Uniform(1.0, 10.0), l1 = rng.Uniform(1.0, 10.0);
    const Vec2 e0(std::cos(th), std::sin(th)), e1(-std::sin(th), std::cos(th));
    sp.b.topLeftCorner<2, 2>() = l0 * e0 * e0.transpose() + l1 * e1 * e1.transpose();
    sp.x_k.head<2>() = Vec2(rng.Uniform(-0.5, 0.5), rng.Uniform(-0.5, 0.5));
    sp.g.head<2>() = Vec2(rng.Uniform(-20.0, 20.0), rng.Uniform(-20.0, 20.0));
    sp.discs[sp.num_discs++] = ScaledDisc{0, Vec2::Zero(), 1.0};
    // A second circle through the unit disc: center 0.5-2.5 away, radius
    // such that the two boundaries cross.
    const double ca = rng.Uniform(0.0, 2.0 * M_PI), cd = rng.Uniform(0.5, 2.5);
    const double rho = rng.Uniform(std::max(cd - 0.9, 0.2), cd + 0.9);
    sp.discs[sp.num_discs++] = ScaledDisc{0, cd * Vec2(std::cos(ca), std::sin(ca)), rho};
    if (trial % 2 == 1) {
      const double ha = rng.Uniform(0.0, 2.0 * M_PI);
      ScaledHalfplane h;
      h.a.head<2>() = Vec2(std::cos(ha), std::sin(ha));
      h.b = rng.Uniform(-0.8, 0.3);
      sp.halfplanes[sp.num_halfplanes++] = h;
    }
    auto model = [&](const Vec2& x) {
      const Vec2 d = x - sp.x_k.head<2>();
      return sp.g.head<2>().dot(d) + 0.5 * d.dot(sp.b.topLeftCorner<2, 2>() * d);
    };
    auto feasible = [&](const Vec2& x, double tol) {
      Vec4 x4 = sp.x_k;
      x4.head<2>() = x;
      for (int j = 0; j < sp.NumConstraints(); ++j) {
        Vec4 grad;
        double curvature;
        int block;
        if (sp.Slack(j, x4, &grad, &curvature, &block) < -tol) return false;
      }
      return true;
    };
    double best = std::numeric_limits<double>::infinity();
    const Vec2 x_u = sp.x_k.head<2>() - sp.b.topLeftCorner<2, 2>().inverse() * sp.g.head<2>();
    if (feasible(x_u, 0.0)) best = model(x_u);
    bool any = false;
    for (int j = 0; j < sp.NumConstraints(); ++j) {
      for (int k = 0; k < 20000; ++k) {
        Vec2 x;
        if (j < sp.num_discs) {
          const double a = 2.0 * M_PI * k / 20000.0;
          x = sp.discs[j].center + sp.discs[j].radius * Vec2(std::cos(a), std::sin(a));
        } else {
          const Vec2 n = sp.halfplanes[0].a.head<2>(), t(-n.y(), n.x());
          x = sp.halfplanes[0].b * n + (-3.0 + 6.0 * k / 20000.0) * t;
        }
        if (!feasible(x, 1e-12)) continue;
        any = true;
        best = std::min(best, model(x));
      }
    }
    if (!any && !std::isfinite(best)) continue;  // an empty feasible set
    int solves = 0;
    const SubproblemSolution sol =
        SolveSubproblem(sp, KktVector::Zero(), SubproblemSolver::kNewton, &solves);
    ASSERT_TRUE(sol.ok) << "trial " << trial;
    const Vec2 x = sol.x.head<2>();
    EXPECT_TRUE(feasible(x, 1e-9)) << "trial " << trial;
    const double scale = 1.0 + std::abs(best);
    EXPECT_LE(model(x), best + 1e-9 * scale) << "trial " << trial;
    int binding = 0, binding_line = 0;
    for (int j = 0; j < sp.NumConstraints(); ++j) {
      if (!(sol.v[kScaMaxVars + j] > 0.0)) continue;
      ++binding;
      binding_line += j >= sp.num_discs ? 1 : 0;
    }
    (binding >= 2 ? vertices : binding == 1 ? faces : interior) += 1;
    if (binding >= 2 || binding_line == 1) {
      // A vertex or a half-plane's face: one of the closed forms is the point.
      KktVector candidates[kMaxPlanarCandidates];
      Vec4 x_u4 = sp.x_k;
      x_u4.head<2>() = x_u;
      const int n = PlanarCandidates(sp, x_u4, candidates);
      double nearest = std::numeric_limits<double>::infinity();
      for (int i = 0; i < n; ++i) nearest = std::min(nearest, (candidates[i].head<2>() - x).norm());
      EXPECT_LE(nearest, 1e-9) << "trial " << trial << ", " << binding << " binding";
      ++closed_form;
    }
  }
  std::printf("[subproblem] one UAV: %d vertices, %d faces, %d interior; %d by sca_planar.h\n",
              vertices, faces, interior, closed_form);
  EXPECT_GE(vertices, 40);
  EXPECT_GE(faces, 40);
  EXPECT_GE(closed_form, 100);
}

// --- The summary: reused across slots, and its log line ---

// The log line of a summary, from its fields, with the library's
// std::to_chars(..., scientific, 6) for the numbers (the reference
// ScaSummary::Message's faster formatter must reproduce).
std::string ExpectedLine(const ScaSummary& sum, const std::string& surrogate) {
  auto sci = [](double v) {
    char buf[64];
    const auto r = std::to_chars(buf, buf + sizeof buf, v, std::chars_format::scientific, 6);
    return std::string(buf, r.ptr);
  };
  std::string line = "sca " + surrogate + ": " + std::string(ToString(sum.termination)) +
                     " after " + std::to_string(sum.iterations) + " iterations";
  if (!sum.crb_history_m2.empty()) {
    line += ", CRB " + sci(sum.crb_history_m2.front()) + " -> " + sci(sum.crb_m2) + " m^2";
  }
  if (!sum.feasible) {
    line += ", unmet " + std::string(ToString(sum.unmet)) + " by " + sci(sum.max_violation_m) +
            " m";
  }
  if (sum.starts > 1) line += ", " + std::to_string(sum.starts) + " starts";
  return line;
}

// Random slots around the origin: SNR disc of random radius (some out of
// reach), one or two UAVs moving, some invalid (eps < 0).
SlotProblem RandomSummarySlot(const Scenario& s, Rng* rng) {
  SlotProblem p = BaseSlot();
  p.move_uav2 = rng->Uniform(0.0, 1.0) < 0.5;
  const double r_max = rng->Uniform(20.0, 120.0);
  p.snr_threshold_db = 25.0;
  p.eps = EpsForRadius(s, 25.0, r_max);
  const double a = rng->Uniform(0.0, 2.0 * M_PI);
  p.previous.q1 = rng->Uniform(0.3, 1.4) * r_max * Vec2(std::cos(a), std::sin(a));
  p.previous.q2 = p.previous.q1 + rng->Uniform(30.0, 150.0) * Vec2(std::sin(a), -std::cos(a));
  if (rng->Uniform(0.0, 1.0) < 0.05) p.eps = -1.0;
  return p;
}

TEST(ScaSummary, ReusedSummaryEqualsAFreshOne) {
  // Solve resets every field of the summary it is given (the history keeps
  // its capacity only): a summary that held other slots, longer histories,
  // infeasible and invalid ones among them, reads as a fresh one.
  const Scenario s;
  const ScaOptimizer sca(s, ScaOptions::FromScenario(s));
  Rng rng(99);
  ScaSummary reused;
  int infeasible = 0, invalid = 0;
  for (int i = 0; i < 300; ++i) {
    const SlotProblem p = RandomSummarySlot(s, &rng);
    ScaSummary fresh;
    const UavPair q_fresh = sca.Solve(p, &fresh);
    const UavPair q_reused = sca.Solve(p, &reused);
    ASSERT_TRUE(q_fresh.q1 == q_reused.q1 && q_fresh.q2 == q_reused.q2) << "slot " << i;
    EXPECT_EQ(reused.iterations, fresh.iterations);
    EXPECT_EQ(reused.crb_history_m2, fresh.crb_history_m2);
    EXPECT_EQ(reused.termination, fresh.termination);
    EXPECT_EQ(reused.feasible, fresh.feasible);
    EXPECT_EQ(reused.unmet, fresh.unmet);
    EXPECT_EQ(reused.max_violation_m, fresh.max_violation_m);
    EXPECT_EQ(reused.crb_m2, fresh.crb_m2);
    EXPECT_EQ(reused.first_feasible_iterate, fresh.first_feasible_iterate);
    EXPECT_EQ(reused.subproblem_solves, fresh.subproblem_solves);
    EXPECT_EQ(reused.subproblem_failures, fresh.subproblem_failures);
    EXPECT_EQ(reused.majorization_rejections, fresh.majorization_rejections);
    EXPECT_EQ(reused.starts, fresh.starts);
    EXPECT_EQ(reused.best_start, fresh.best_start);
    EXPECT_EQ(reused.surrogate, fresh.surrogate);
    EXPECT_EQ(reused.input_error, fresh.input_error);
    EXPECT_EQ(reused.Message(), fresh.Message());
    infeasible += fresh.termination == ScaTermination::kInfeasible;
    invalid += fresh.termination == ScaTermination::kInvalidInput;
  }
  EXPECT_GT(infeasible, 10);
  EXPECT_GT(invalid, 5);
}

TEST(ScaSummary, MessageIsTheLogLineOfItsFields) {
  // Both surrogates; converged, infeasible and multi-start slots; and the
  // invalid input's reason.
  const Scenario s;
  int infeasible = 0, multi_start = 0, checked = 0;
  for (ScaSurrogate surrogate : {ScaSurrogate::kProximal, ScaSurrogate::kLetter}) {
    ScaOptions opt = ScaOptions::FromScenario(s);
    opt.surrogate = surrogate;
    const ScaOptimizer sca(s, opt);
    const std::string name(ToString(surrogate));
    Rng rng(5);
    for (int i = 0; i < 200; ++i) {
      const SlotProblem p = RandomSummarySlot(s, &rng);
      ScaSummary sum;
      sca.Solve(p, &sum);
      if (sum.termination == ScaTermination::kInvalidInput) {
        EXPECT_EQ(sum.Message(), sum.input_error);
        EXPECT_EQ(sum.Message().rfind("invalid input: eps = -1: ", 0), 0u) << sum.Message();
        continue;
      }
      EXPECT_EQ(sum.Message(), ExpectedLine(sum, name));
      infeasible += !sum.feasible;
      multi_start += sum.starts > 1;
      ++checked;
    }
  }
  std::printf("[message] %d lines, %d infeasible, %d with restarts\n", checked, infeasible,
              multi_start);
  EXPECT_GT(infeasible, 10);
  EXPECT_GT(multi_start, 0);
}

}  // namespace
}  // namespace bisac
