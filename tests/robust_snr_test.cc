// Tests of the robust SNR constraint (SPEC section 4; eq. 18, 29-34; E4):
// the S-procedure LMI against the closed form (including cases 1e-6 relative
// from the boundary on both sides), the worst-case SNR against brute force,
// and the feasible disc of UAV-1 positions.
#include "core/robust_snr.h"

#include <algorithm>
#include <cmath>
#include <complex>
#include <limits>
#include <random>

#include <gtest/gtest.h>

#include "core/channel.h"
#include "core/scenario.h"
#include "random_channel_scenario.h"

namespace bisac {
namespace {

CVec RandomDirection(std::mt19937_64& rng, int n) {
  std::normal_distribution<double> n01;
  CVec v(n);
  for (int k = 0; k < n; ++k) v[k] = {n01(rng), n01(rng)};
  return v / v.norm();
}

// A robust requirement for the disc's property tests: gamma_c uniform in
// [-20, 60] dB, then eps uniform in [0, 3 sqrt(t)].
struct DrawnRequirement {
  SnrRequirement req;
  double eps = 0.0;
};
DrawnRequirement DrawRequirement(const ChannelModel& ch, std::mt19937_64& rng) {
  std::uniform_real_distribution<double> u01(0.0, 1.0);
  DrawnRequirement out;
  out.req = MakeSnrRequirement(ch, -20.0 + 80.0 * u01(rng));
  out.eps = 3.0 * std::sqrt(out.req.RequiredWorstGain()) * u01(rng);
  return out;
}

TEST(RobustSnrRequirement, HandValue) {
  // t = gamma_c sigma_c^2 / Pt; gamma_c = 25 dB = 10^2.5 = 316.227766,
  // sigma_c^2 = 1e-14 W, Pt = 10 W: t = 316.227766e-15 = 3.16227766e-13.
  const ChannelModel ch{Scenario{}};
  const SnrRequirement req = MakeSnrRequirement(ch, 25.0);
  EXPECT_NEAR(req.gamma_c, 316.22776601683796, 1e-10);
  EXPECT_NEAR(req.RequiredWorstGain(), 3.1622776601683796e-13, 1e-25);
}

TEST(RobustSnrLmi, AgreesWithClosedFormOn1000CasesIncludingTheBoundary) {
  // Cases: gamma_c uniform in [0, 40] dB with the default Pt and sigma_c^2
  // (sqrt(t) in [3.2e-8, 3.2e-6]); eps / sqrt(t) log-uniform in [1e-3, 1e3]
  // (every 50th case eps = 0, the non-robust ablation); h_hat of length
  // Nt = 16 with a random direction and phase. The norm |h_hat| is
  //   case % 4 == 0: (eps + sqrt t)(1 + 1e-6)  just feasible,
  //   case % 4 == 1: (eps + sqrt t)(1 - 1e-6)  just infeasible,
  //   otherwise     (eps + sqrt t) * 10^U, U uniform in [-1, 1].
  // At the boundary the margin of the LMI (its best smallest eigenvalue in
  // the congruence-scaled form) is about (|h|-eps)^2 - t over s^2, i.e.
  // 2e-6 sqrt(t) / (eps + sqrt(t)) >= 2e-9 relative, far above the solver's
  // tolerance 1e-13 and the eigenvalue rounding (~1e-16 times the matrix norm
  // ~ mu* = |h|/eps - 1 <= 1e3), so no case may disagree.
  const ChannelModel ch{Scenario{}};
  std::mt19937_64 rng(31337);
  std::uniform_real_distribution<double> u01(0.0, 1.0);
  int feasible_count = 0, boundary_cases = 0;
  for (int i = 0; i < 1000; ++i) {
    const double gamma_db = 40.0 * u01(rng);
    const SnrRequirement req = MakeSnrRequirement(ch, gamma_db);
    const double sqrt_t = std::sqrt(req.RequiredWorstGain());
    const double eps = (i % 50 == 7) ? 0.0 : sqrt_t * std::pow(10.0, -3.0 + 6.0 * u01(rng));
    const double edge = eps + sqrt_t;
    double norm;
    bool expected;
    if (i % 4 == 0) {
      norm = edge * (1.0 + 1e-6);
      expected = true;
      ++boundary_cases;
    } else if (i % 4 == 1) {
      norm = edge * (1.0 - 1e-6);
      expected = false;
      ++boundary_cases;
    } else {
      const double e = -1.0 + 2.0 * u01(rng);
      norm = edge * std::pow(10.0, e);
      expected = e >= 0.0;
    }
    const std::complex<double> phase = std::polar(1.0, 2.0 * M_PI * u01(rng));
    const CVec h_hat = norm * phase * RandomDirection(rng, 16);
    const bool closed = RobustSnrClosedForm(h_hat.norm(), eps, req);
    EXPECT_EQ(closed, expected) << "case " << i;
    const LmiResult lmi = RobustSnrLmi(h_hat, eps, req);
    EXPECT_EQ(lmi.feasible, closed)
        << "case " << i << ": |h| = " << h_hat.norm() << ", eps = " << eps
        << ", sqrt(t) = " << sqrt_t << ", min eig " << lmi.min_eigenvalue << ", mu " << lmi.mu;
    if (lmi.feasible) {
      ++feasible_count;
      EXPECT_GE(lmi.mu, 0.0);
    }
  }
  EXPECT_EQ(boundary_cases, 500);
  // Both outcomes occur in quantity (the test is not one-sided).
  EXPECT_GT(feasible_count, 300);
  EXPECT_LT(feasible_count, 700);
}

TEST(RobustSnrLmi, ZeroEpsIsDecidedByTheGainAlone) {
  // eps = 0 (the non-robust ablation): the requirement is |h_hat|^2 >= t, and
  // the LMI's supremum over mu is only approached as mu -> infinity, where the
  // eigenvalue rounding (~eps_machine * mu) must not pass for a positive
  // eigenvalue. Hand cases with t = 1e-12 (sqrt t = 1e-6): |h_hat| = 2e-7,
  // 9.9e-7, 0.999999e-6 must fail; 1.000001e-6, 1.01e-6, 5e-6 must pass.
  SnrRequirement req;
  req.gamma_c = 1e2;
  req.pt_w = 10.0;
  req.noise_w = 1e-13;  // t = 1e2 * 1e-13 / 10 = 1e-12
  ASSERT_NEAR(req.RequiredWorstGain(), 1e-12, 1e-27);
  std::mt19937_64 rng(4);
  for (double norm : {2e-7, 9.9e-7, 0.999999e-6}) {
    const CVec h = norm * RandomDirection(rng, 16);
    EXPECT_FALSE(RobustSnrLmi(h, 0.0, req).feasible) << norm;
    EXPECT_FALSE(RobustSnrClosedForm(norm, 0.0, req)) << norm;
  }
  for (double norm : {1.000001e-6, 1.01e-6, 5e-6}) {
    const CVec h = norm * RandomDirection(rng, 16);
    EXPECT_TRUE(RobustSnrLmi(h, 0.0, req).feasible) << norm;
    EXPECT_TRUE(RobustSnrClosedForm(norm, 0.0, req)) << norm;
  }
}

TEST(RobustSnrWorstCase, MatchesBruteForceOverTheErrorSphere) {
  // Brute force: dh = eps (a f + b g), |a|^2 + |b|^2 = 1, f = h_hat/|h_hat|,
  // g a random unit vector orthogonal to f; a = r e^{j phi} on a polar grid,
  // r = k/K (K = 400), phi = 2 pi l / L (L = 720), plus 2000 fully random dh on
  // the sphere. Since (h_hat + dh)^H f = |h_hat| + eps conj(a) (f^H g = 0), the
  // minimum over the sphere is (max(|h_hat| - eps, 0))^2:
  //  * if eps <= |h_hat| it is attained at a = -1 (r = 1, phi = pi), a grid
  //    point, so the brute minimum equals the formula to rounding (1e-12 rel);
  //  * otherwise it is 0 at r = |h_hat|/eps, and the nearest grid radius is
  //    within 1/(2K) with phi = pi exact, so | |h_hat| - eps r | <= eps/(2K):
  //    brute SNR <= Pt (eps / (2K))^2 / sigma^2 above the formula's 0.
  // Every sample is >= the formula (it is the minimum).
  const double pt = 10.0, noise = 1e-14;
  std::mt19937_64 rng(8);
  std::uniform_real_distribution<double> u01(0.0, 1.0);
  constexpr int kK = 400, kL = 720;
  for (int trial = 0; trial < 40; ++trial) {
    const double norm = 1e-6 * std::pow(10.0, u01(rng));
    const double eps = norm * std::pow(10.0, -1.5 + 2.0 * u01(rng));  // both sides of |h|
    const CVec h_hat = norm * std::polar(1.0, 6.28 * u01(rng)) * RandomDirection(rng, 16);
    const CVec f = Beamformer(h_hat);
    CVec g = RandomDirection(rng, 16);
    g -= f * f.dot(g);
    g /= g.norm();
    auto snr = [&](const CVec& dh) {
      return pt * std::norm((h_hat + dh).dot(f)) / noise;
    };
    const double formula = WorstCaseSnr(norm, eps, pt, noise);
    const double a_minus = std::max(norm - eps, 0.0);
    EXPECT_NEAR(formula, pt * a_minus * a_minus / noise, 1e-13 * pt * norm * norm / noise);
    double brute = std::numeric_limits<double>::infinity();
    for (int k = 0; k <= kK; ++k) {
      const double r = static_cast<double>(k) / kK;
      const double b = std::sqrt(std::max(1.0 - r * r, 0.0));
      for (int l = 0; l < kL; ++l) {
        const std::complex<double> a = std::polar(r, 2.0 * M_PI * l / kL);
        brute = std::min(brute, snr(eps * (a * f + b * g)));
      }
    }
    const double scale = pt * norm * norm / noise;
    for (int i = 0; i < 2000; ++i) {
      const double sample = snr(eps * RandomDirection(rng, 16));
      EXPECT_GE(sample, formula - 1e-12 * scale) << "trial " << trial;
      brute = std::min(brute, sample);
    }
    EXPECT_GE(brute, formula - 1e-12 * scale) << "trial " << trial;
    if (eps <= norm) {
      EXPECT_NEAR(brute, formula, 1e-12 * scale) << "trial " << trial;
    } else {
      EXPECT_EQ(formula, 0.0);
      const double grid = pt * std::pow(eps / (2.0 * kK), 2) / noise;
      EXPECT_LE(brute, grid + 1e-12 * scale) << "trial " << trial;
    }
  }
}

TEST(RobustSnrDisc, GainAtDmaxEqualsRequiredGain) {
  // Elevation convention: the gain is strictly decreasing, r_max is found by
  // bisection that keeps a feasible lower end and stops at hi - lo <= 1e-13 hi,
  // so Gain(d_max) >= required and Gain(d_max (1 + 1e-13)) < required. The
  // relative gain error is then <= |d ln g / d ln d| * 1e-13, with
  //   d ln g / d ln d = -alpha + (d ln beta_d / dP)(dP / dtheta)(dtheta / d ln d)
  //   = -alpha - [0.8 / (0.2 + 0.8 P)] e2 P (1 - P) (180/pi) tan(theta),
  // whose bracket is at most 249 over theta in (0, 90) deg (maximized on a
  // 0.01 deg grid; it peaks near overhead where tan(theta) grows faster than
  // P(1 - P) falls), so |slope| <= 2.76 + 249 < 300: tolerance 3e-11 relative.
  // The set is exactly [H1, d_max]: feasible just inside, infeasible outside.
  const ChannelModel ch{Scenario{}};
  int checked = 0;
  for (double gamma_db : {0.0, 10.0, 20.0, 25.0, 30.0, 35.0, 38.0}) {
    for (double eps : {0.0, 1e-8, 1e-7, 3e-7, 1e-6}) {
      const SnrRequirement req = MakeSnrRequirement(ch, gamma_db);
      const RobustDisc disc = ComputeRobustDisc(ch, LosAngle::kElevation, eps, req);
      const double a = eps + std::sqrt(req.RequiredWorstGain());
      EXPECT_NEAR(disc.required_gain, a * a, 1e-15 * a * a);
      EXPECT_TRUE(disc.is_disc);
      if (!(ch.Gain(50.0) >= a * a)) {
        EXPECT_FALSE(disc.reachable) << gamma_db << " dB, eps " << eps;
        continue;
      }
      ASSERT_TRUE(disc.reachable) << gamma_db << " dB, eps " << eps;
      ASSERT_TRUE(std::isfinite(disc.d_max_m));
      ++checked;
      EXPECT_GE(ch.Gain(disc.d_max_m), disc.required_gain) << gamma_db << " dB, eps " << eps;
      EXPECT_NEAR(ch.Gain(disc.d_max_m), disc.required_gain, 3e-11 * disc.required_gain)
          << gamma_db << " dB, eps " << eps;
      EXPECT_NEAR(disc.r_max_m, std::sqrt(disc.d_max_m * disc.d_max_m - 2500.0),
                  1e-9 * disc.d_max_m);
      EXPECT_TRUE(RobustSnrClosedForm(std::sqrt(ch.Gain(disc.d_max_m * (1 - 1e-9))), eps, req));
      EXPECT_FALSE(RobustSnrClosedForm(std::sqrt(ch.Gain(disc.d_max_m * (1 + 1e-9))), eps, req));
    }
  }
  EXPECT_GE(checked, 20);
  // No requirement at all: unbounded.
  SnrRequirement none = MakeSnrRequirement(ch, 0.0);
  none.gamma_c = 0.0;
  const RobustDisc free_disc = ComputeRobustDisc(ch, LosAngle::kElevation, 0.0, none);
  EXPECT_TRUE(free_disc.reachable);
  EXPECT_EQ(free_disc.r_max_m, std::numeric_limits<double>::infinity());
  // Out of reach: even overhead (d = H1) the gain is below the requirement.
  const SnrRequirement far = MakeSnrRequirement(ch, 60.0);
  EXPECT_FALSE(ComputeRobustDisc(ch, LosAngle::kElevation, 0.0, far).reachable);
}

TEST(RobustSnrDisc, NewtonBoundaryMatchesBisectionOnRandomScenarios) {
  // The elevation disc is found by safeguarded Newton steps in ln d that close
  // the bracket of the contract: Gain(d_max) >= required (the feasible end)
  // and an infeasible point within 1e-13 of it, so Gain(d_max / (1 - 1e-13))
  // < required (the gain decreases). Independent reference: plain bisection
  // on [H1, 2^k H1] to the same stop (hi - lo <= 1e-13 hi, feasible end).
  // Both ends lie within one bracket width of the true boundary d*, so
  // |d_max - d_ref| <= 2e-13 d*. Random scenarios (RandomChannelScenario),
  // gamma_c in [-20, 60] dB, eps in [0, 3 sqrt(t)];
  // about a third come out unreachable (Gain(H1) below the requirement),
  // which must then be reported.
  std::mt19937_64 rng(4242);
  int reachable = 0, unreachable = 0;
  for (int trial = 0; trial < 3000; ++trial) {
    Scenario s = RandomChannelScenario(rng);
    const ChannelModel ch(s);
    const auto [req, eps] = DrawRequirement(ch, rng);
    const RobustDisc disc = ComputeRobustDisc(ch, LosAngle::kElevation, eps, req);
    const double need = disc.required_gain;
    const double h1 = s.altitude1_m;
    ASSERT_TRUE(disc.is_disc);
    if (!(ch.Gain(h1) >= need)) {
      EXPECT_FALSE(disc.reachable) << "trial " << trial;
      ++unreachable;
      continue;
    }
    ASSERT_TRUE(disc.reachable) << "trial " << trial;
    double lo = h1, hi = 2.0 * h1;
    while (ch.Gain(hi) >= need) hi *= 2.0;
    while (hi - lo > 1e-13 * hi) {
      const double mid = 0.5 * (lo + hi);
      (ch.Gain(mid) >= need ? lo : hi) = mid;
    }
    ASSERT_GE(ch.Gain(disc.d_max_m), need) << "trial " << trial;
    EXPECT_LT(ch.Gain(disc.d_max_m / (1.0 - 1e-13)), need) << "trial " << trial;
    EXPECT_NEAR(disc.d_max_m, lo, 2e-13 * lo) << "trial " << trial;
    EXPECT_EQ(disc.r_max_m, std::sqrt(std::max(disc.d_max_m * disc.d_max_m - h1 * h1, 0.0)));
    ++reachable;
  }
  EXPECT_GE(reachable, 1000);
  EXPECT_GE(unreachable, 300);
}

TEST(RobustSnrDisc, WithinReachTruncatesExactlyWhereTheWholeReachMeetsTheConstraint) {
  // ComputeRobustDiscWithin (the optimizer's disc) against ComputeRobustDisc
  // and the exact gain: truncated <=> Gain(d_t) >= required at the
  // truncation r_t = r_reach (1 + kReachMargin), d_t = sqrt(r_t^2 + H1^2)
  // (the gain decreases: then every reachable distance meets it); truncated,
  // r_max = r_t (the set's true boundary lies beyond, to its 1e-13 bracket);
  // otherwise every field bit-identical to the full disc. The reaches are
  // drawn around the full disc's radius, a third of them within 1e-6
  // relative of it (inside the inverse table's node bracket, where the exact
  // gain decides); random scenarios and requirements as above.
  std::mt19937_64 rng(777);
  std::uniform_real_distribution<double> u01(0.0, 1.0);
  int truncated = 0, full = 0, near_truncated = 0, near_full = 0;
  for (int trial = 0; trial < 3000; ++trial) {
    Scenario s = RandomChannelScenario(rng);
    const ChannelModel ch(s);
    const auto [req, eps] = DrawRequirement(ch, rng);
    const RobustDisc disc = ComputeRobustDisc(ch, LosAngle::kElevation, eps, req);
    const bool near = trial % 3 == 0;
    const double scale = std::isfinite(disc.r_max_m) && disc.r_max_m > 0.0 ? disc.r_max_m : 50.0;
    const double r_reach = near ? scale * (1.0 + 2e-6 * (u01(rng) - 0.5)) - kReachMargin * scale
                                : scale * (0.3 + 1.4 * u01(rng));
    const RobustDisc within =
        ComputeRobustDiscWithin(ch, LosAngle::kElevation, eps, req, r_reach);
    const double h1 = s.altitude1_m;
    const double r_t = r_reach * (1.0 + kReachMargin);
    const double d_t = std::sqrt(r_t * r_t + h1 * h1);
    const bool holds = disc.reachable && ch.Gain(d_t) >= disc.required_gain;
    ASSERT_EQ(within.truncated, holds)
        << "trial " << trial << " r_reach " << r_reach << " r_max " << disc.r_max_m;
    EXPECT_EQ(within.required_gain, disc.required_gain);
    EXPECT_EQ(within.reachable, disc.reachable);
    EXPECT_TRUE(within.is_disc);
    if (within.truncated) {
      EXPECT_EQ(within.r_max_m, r_t);
      EXPECT_EQ(within.d_max_m, d_t);
      EXPECT_GE(disc.d_max_m, d_t * (1.0 - 2e-13)) << "trial " << trial;
      ++(near ? near_truncated : truncated);
    } else {
      EXPECT_EQ(within.r_max_m, disc.r_max_m) << "trial " << trial;
      EXPECT_EQ(within.d_max_m, disc.d_max_m) << "trial " << trial;
      if (disc.reachable) ++(near ? near_full : full);
    }
  }
  EXPECT_GE(truncated, 300);
  EXPECT_GE(full, 300);
  EXPECT_GE(near_truncated, 100);
  EXPECT_GE(near_full, 100);
}

TEST(RobustSnrDisc, WithinReachLeavesTheLetterConventionWhole) {
  // Not a decreasing gain (los_angle = letter): never truncated, the disc of
  // ComputeRobustDisc whatever the reach.
  const Scenario s;
  const ChannelModel ch(s);
  for (double gamma_db : {10.0, 25.0, 40.0}) {
    const SnrRequirement req = MakeSnrRequirement(ch, gamma_db);
    const RobustDisc disc = ComputeRobustDisc(ch, LosAngle::kLetter, 0.0, req);
    for (double r_reach : {0.0, 5.0, 50.0, 500.0}) {
      const RobustDisc within = ComputeRobustDiscWithin(ch, LosAngle::kLetter, 0.0, req, r_reach);
      EXPECT_FALSE(within.truncated);
      EXPECT_EQ(within.is_disc, disc.is_disc);
      EXPECT_EQ(within.reachable, disc.reachable);
      EXPECT_EQ(within.r_max_m, disc.r_max_m);
      EXPECT_EQ(within.d_max_m, disc.d_max_m);
    }
  }
}

TEST(RobustSnrDisc, LetterConventionIsDiscConsistentWithAScan) {
  // With los_angle = letter, beta_d rises with d (the angle from the vertical
  // grows, P rises from 0.0024 overhead towards 1), so the gain need not be
  // monotone. Its log-slope is -alpha + [0.8 e2 P (1 - P) / (0.2 + 0.8 P)]
  // (180/pi) cot(theta); the bracket term peaks at ~2.6 near theta = 40 deg,
  // just below alpha = 2.76 (only a ~0.01 m bump at d ~ H remains, invisible on
  // any grid), so with the default alpha the set is a disc. With alpha = 2.0 the
  // SNR Pt |h|^2 / sigma^2 is 49.07 dB at d = H, dips to 48.78 dB at d = 56.6 m
  // and peaks at 49.32 dB at d = 77.6 m (worked on a 4000-point log grid):
  // gamma_c in (48.78, 49.32) dB gives a disc with a hole or an annulus,
  // below a disc, above out of reach. Scan gamma_c over 40..50 dB in 0.05 dB
  // steps. Independent check on a finer log grid of d (20000 points in
  // [H1, 1e4 H1]): is_disc must be true exactly when every scanned point below
  // d_max is feasible, and no scanned point above d_max (1e-6 relative margin
  // for the bisection) may be feasible. The gain at d_max: same bisection stop
  // as above; for theta = acos(H/d) the bracket of the log-slope has
  // 1/tan(theta) instead of tan(theta) and is at most 353 (same grid), so
  // |slope| < 360 and the tolerance is 3.6e-11 relative.
  Scenario s;
  s.los_angle = LosAngle::kLetter;
  s.path_loss_exponent = 2.0;
  const ChannelModel ch(s);
  int discs = 0, annuli = 0, unreachable = 0;
  for (int step = 0; step <= 200; ++step) {
    const double gamma_db = 40.0 + 0.05 * step;
    const SnrRequirement req = MakeSnrRequirement(ch, gamma_db);
    const RobustDisc disc = ComputeRobustDisc(ch, LosAngle::kLetter, 0.0, req);
    auto feasible = [&](double d) { return ch.Gain(d) >= disc.required_gain; };
    bool any = false, gap_below = false, feasible_above = false;
    constexpr int kScan = 20000;
    for (int i = 0; i < kScan; ++i) {
      const double d = 50.0 * std::pow(1e4, static_cast<double>(i) / (kScan - 1));
      if (feasible(d)) any = true;
      if (disc.reachable && d < disc.d_max_m * (1 - 1e-6) && !feasible(d)) gap_below = true;
      if (disc.reachable && d > disc.d_max_m * (1 + 1e-6) && feasible(d)) feasible_above = true;
    }
    EXPECT_EQ(disc.reachable, any) << gamma_db << " dB";
    if (!disc.reachable) {
      ++unreachable;
      continue;
    }
    EXPECT_FALSE(feasible_above) << gamma_db << " dB";
    EXPECT_EQ(disc.is_disc, !gap_below) << gamma_db << " dB, d_max " << disc.d_max_m;
    EXPECT_GE(ch.Gain(disc.d_max_m), disc.required_gain) << gamma_db << " dB";
    EXPECT_NEAR(ch.Gain(disc.d_max_m), disc.required_gain, 3.6e-11 * disc.required_gain)
        << gamma_db << " dB";
    (disc.is_disc ? discs : annuli)++;
  }
  // The scan covers both shapes and the unreachable case.
  EXPECT_GT(discs, 0);
  EXPECT_GT(annuli, 0);
  EXPECT_GT(unreachable, 0);
}

}  // namespace
}  // namespace bisac
