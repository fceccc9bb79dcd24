// Tests of the communication channel (SPEC section 2; erratum E1, E3): the
// LoS probability in both angle conventions, the gain, the channel vector, the
// MRT beamformer and the SNR, against values worked by hand.
#include "core/channel.h"

#include <algorithm>
#include <cmath>
#include <complex>
#include <limits>
#include <random>
#include <thread>

#include <gtest/gtest.h>

#include "core/geometry.h"
#include "core/scenario.h"
#include "random_channel_scenario.h"

namespace bisac {
namespace {

constexpr double kRel = 1e-12;  // hand values below carry >= 13 digits

Scenario LetterScenario() {
  Scenario s;
  s.los_angle = LosAngle::kLetter;
  return s;
}

TEST(ChannelLos, HandValuesBothConventions) {
  // Default start: u = (100, 100), q1 = (140, 100), H1 = 50 m:
  //   horizontal 40 m, d1 = sqrt(40^2 + 50^2) = sqrt(4100) = 64.0312 m.
  // Elevation (default): theta = asin(50 / 64.0312) = atan(50 / 40)
  //   = 51.34019174590991 deg.
  //   P = 1 / (1 + 25 exp(-0.112 (51.3401917 - 25)))
  //     = 1 / (1 + 25 exp(-2.95010148)) = 1 / (1 + 25 * 0.0523343950)
  //     = 1 / 2.30835988 = 0.433208015.
  // Letter: theta = acos(50 / 64.0312) = 90 - 51.3401917 = 38.65980825 deg.
  //   P = 1 / (1 + 25 exp(-0.112 * 13.65980825)) = 1 / (1 + 25 exp(-1.52989852))
  //     = 1 / (1 + 25 * 0.216557642) = 1 / 6.41394104 = 0.155910382.
  const double d1 = std::sqrt(4100.0);
  const ChannelModel elevation{Scenario{}};
  const ChannelModel letter{LetterScenario()};
  EXPECT_NEAR(elevation.LosAngleDeg(d1), 51.34019174590991, 1e-12);
  EXPECT_NEAR(letter.LosAngleDeg(d1), 38.65980825409009, 1e-12);
  EXPECT_NEAR(elevation.LosProbability(d1), 0.43320801519580504, kRel);
  EXPECT_NEAR(letter.LosProbability(d1), 0.1559103824206534, kRel);

  // At theta = e1 = 25 deg the S-curve is 1 / (1 + e1) = 1/26 exactly:
  //   elevation 25 deg at d = H / sin(25 deg), letter at d = H / cos(25 deg).
  const double rad25 = 25.0 * M_PI / 180.0;
  EXPECT_NEAR(elevation.LosProbability(50.0 / std::sin(rad25)), 1.0 / 26.0, kRel);
  EXPECT_NEAR(letter.LosProbability(50.0 / std::cos(rad25)), 1.0 / 26.0, kRel);

  // Directly overhead (d = H): elevation 90 deg:
  //   1 / (1 + 25 exp(-0.112 * 65)) = 1 / (1 + 25 exp(-7.28))
  //   = 1 / (1 + 25 * 6.8926e-4) = 0.983062193;
  // letter 0 deg: 1 / (1 + 25 exp(0.112 * 25)) = 1 / (1 + 25 e^2.8)
  //   = 1 / (1 + 25 * 16.44465) = 0.00242650028.
  EXPECT_NEAR(elevation.LosAngleDeg(50.0), 90.0, 1e-12);
  EXPECT_NEAR(letter.LosAngleDeg(50.0), 0.0, 1e-12);
  EXPECT_NEAR(elevation.LosProbability(50.0), 0.9830621932057603, kRel);
  EXPECT_NEAR(letter.LosProbability(50.0), 0.002426500279650093, kRel);

  // Far away the elevation tends to 0 deg and the letter's angle to 90 deg.
  EXPECT_LT(elevation.LosProbability(1e5), 0.0025);
  EXPECT_GT(letter.LosProbability(1e5), 0.98);
}

TEST(ChannelGain, HandValueAtDefaultStartGeometry) {
  // beta_d = beta0 (P + (1 - P) eps_NLoS) = 1e-6 (0.2 + 0.8 P)
  //   = 1e-6 (0.2 + 0.8 * 0.433208015) = 5.46566412e-7.
  // d1^-alpha = 4100^(-2.76 / 2) = exp(-1.38 ln 4100) = exp(-1.38 * 8.31874225)
  //   = exp(-11.4798643) = 1.03361375e-5.
  // |h|^2 = 5.46566412e-7 * 1.03361375e-5 = 5.64938558e-12.
  // SNR = Pt |h|^2 / sigma_c^2 = 10 W * 5.64938558e-12 / 1e-14 W = 5649.38558,
  //   10 log10(5649.38558) = 37.5200122 dB.
  // Letter: 1e-6 (0.2 + 0.8 * 0.155910382) * 1.03361375e-5 = 3.35643642e-12.
  const double d1 = std::sqrt(4100.0);
  const ChannelModel ch{Scenario{}};
  EXPECT_NEAR(ch.BetaD(d1), 5.46566412156644e-07, kRel * 5.5e-7);
  EXPECT_NEAR(ch.Gain(d1), 5.6493855848562975e-12, kRel * 5.65e-12);
  EXPECT_NEAR(ch.SnrPerfect(ch.Gain(d1)), 5649.385584856297, kRel * 5650);
  EXPECT_NEAR(ToDb(ch.SnrPerfect(ch.Gain(d1))), 37.52001217444872, 1e-11);
  EXPECT_NEAR(ch.tx_power_w(), 10.0, 1e-14);
  EXPECT_NEAR(ch.comm_noise_w(), 1e-14, 1e-28);
  const ChannelModel letter{LetterScenario()};
  EXPECT_NEAR(letter.Gain(d1), 3.35643641788005e-12, kRel * 3.4e-12);
}

TEST(ChannelGain, ElevationGainDecreasesWithDistance) {
  // With los_angle = elevation both beta_d (P falls as the elevation falls)
  // and d^-alpha decrease in d (SPEC section 4: the robust set is a disc).
  const ChannelModel ch{Scenario{}};
  double prev = ch.Gain(50.0);
  for (double d = 50.1; d < 5000.0; d *= 1.002) {
    const double g = ch.Gain(d);
    ASSERT_LT(g, prev) << "d = " << d;
    prev = g;
  }
}

TEST(ChannelGain, LogSlopeMatchesCentralDifferencesAndGainIsBitIdentical) {
  // GainAndLogSlope must return exactly Gain(d1) (the robust-SNR root finder
  // judges feasibility by it) and the analytic slope s = d ln|h|^2 / d ln d1.
  // Reference: the five-point central difference of ln Gain in x = ln d1
  // with step h = 1e-4 min(1, delta), delta = ln(d1 / H1) the distance from
  // overhead in x. Over random scenarios (RandomChannelScenario) and d1 in
  // (1.001 H1, 1e3 H1): truncation h^4 |s^(5)| / 30, where s^(5) is at most
  // ~(e2 180/pi)^5 |s| ~ 3e7 |s| from the S-curve and ~30 |s| delta^-5 near
  // overhead (s ~ C / sqrt(delta) there, asin' at 1), both < 1e-8 |s|;
  // rounding 1.5 ulp(ln Gain) / h ~ 1.5 * 4e-15 / 1e-7 = 6e-8. Budget: 1e-6
  // relative plus 1e-7 absolute (worst seen: 1.4 % of it). Both conventions.
  std::mt19937_64 rng(20261215);
  std::uniform_real_distribution<double> u01(0.0, 1.0);
  int checked = 0;
  for (int trial = 0; trial < 2000; ++trial) {
    Scenario s = RandomChannelScenario(rng);
    s.los_angle = trial % 2 == 0 ? LosAngle::kElevation : LosAngle::kLetter;
    const ChannelModel ch(s);
    const double d = s.altitude1_m * (1.001 + 1e3 * std::pow(u01(rng), 3.0));
    double slope = 0.0;
    const double g = ch.GainAndLogSlope(d, &slope);
    ASSERT_EQ(g, ch.Gain(d)) << "trial " << trial << ", d = " << d;
    const double h = 1e-4 * std::min(1.0, std::log(d / s.altitude1_m));
    auto ln_gain = [&](double k) { return std::log(ch.Gain(d * std::exp(k * h))); };
    const double fd =
        (8.0 * (ln_gain(1) - ln_gain(-1)) - (ln_gain(2) - ln_gain(-2))) / (12.0 * h);
    EXPECT_NEAR(slope, fd, 1e-6 * std::abs(fd) + 1e-7) << "trial " << trial << ", d = " << d;
    ++checked;
  }
  EXPECT_EQ(checked, 2000);
  // Overhead: the elevation slope is -inf (asin' is infinite at 1), the gain finite.
  double slope = 0.0;
  const ChannelModel ch{Scenario{}};
  EXPECT_EQ(ch.GainAndLogSlope(50.0, &slope), ch.Gain(50.0));
  EXPECT_EQ(slope, -std::numeric_limits<double>::infinity());
}

TEST(ChannelModel, LinearConstantsDoNotDependOnTheModelsBuiltBefore) {
  // The dB -> linear conversions are memoized per thread (the last scenario):
  // a model must hold DbmToWatt / DbToLinear of its own scenario, exactly,
  // whatever was built before it, on this thread or another.
  Scenario a, b;
  b.tx_power_dbm = 33.0;
  b.comm_noise_dbm = -105.0;
  b.beta0_db = -55.0;
  const ChannelModel first(a);
  const ChannelModel other(b);
  const ChannelModel again(a);
  EXPECT_EQ(other.tx_power_w(), DbmToWatt(33.0));
  EXPECT_EQ(other.comm_noise_w(), DbmToWatt(-105.0));
  EXPECT_EQ(again.tx_power_w(), DbmToWatt(a.tx_power_dbm));
  EXPECT_EQ(again.comm_noise_w(), DbmToWatt(a.comm_noise_dbm));
  // beta0 through the gain: Gain(d) = beta0 (P + (1 - P) eps_NLoS) d^-alpha,
  // and the two scenarios differ only in beta0 among the gain's constants.
  const double d = 123.0;
  EXPECT_EQ(again.Gain(d), first.Gain(d));
  EXPECT_NEAR(other.Gain(d) / first.Gain(d), DbToLinear(5.0), 1e-15 * DbToLinear(5.0));
  double gain_on_thread = 0.0;
  std::thread([&] {
    const ChannelModel warm(b);
    gain_on_thread = ChannelModel(a).Gain(d) + 0.0 * warm.Gain(d);
  }).join();
  EXPECT_EQ(gain_on_thread, first.Gain(d));
  // Signed zero and NaN keys: -0 dB converts like 0 dB; a NaN never matches.
  Scenario z = a;
  z.beta0_db = 0.0;
  Scenario nz = a;
  nz.beta0_db = -0.0;
  EXPECT_EQ(ChannelModel(z).Gain(d), ChannelModel(nz).Gain(d));
  Scenario bad = a;
  bad.tx_power_dbm = std::nan("");
  EXPECT_TRUE(std::isnan(ChannelModel(bad).tx_power_w()));
  EXPECT_EQ(ChannelModel(a).tx_power_w(), DbmToWatt(a.tx_power_dbm));
}

TEST(ChannelVector, NormIsGainAndSteeringHasUnitNorm) {
  // |h|^2 = beta_d d1^-alpha and a(theta)_k = exp(j pi k cos theta) / sqrt(Nt)
  // with cos theta = H1 / d1: |a| = 1 and h_k / h_0 = exp(j pi k H1 / d1).
  const ChannelModel ch{Scenario{}};
  std::mt19937_64 rng(5);
  std::uniform_real_distribution<double> pos(0.0, 400.0);
  for (int trial = 0; trial < 200; ++trial) {
    const Vec2 u(pos(rng), pos(rng)), q1(pos(rng), pos(rng));
    const double d1 = SlantRange(q1, u, 50.0);
    const CVec h = ch.Vector(u, q1);
    ASSERT_EQ(h.size(), 16);
    const double gain = ch.Gain(d1);
    EXPECT_NEAR(h.squaredNorm(), gain, 1e-14 * gain);
    const CVec a = h / std::sqrt(gain);
    EXPECT_NEAR(a.norm(), 1.0, 1e-14);
    for (int k = 0; k < 16; ++k) {
      EXPECT_NEAR(std::abs(a[k]), 0.25, 1e-14);  // 1 / sqrt(16)
      const std::complex<double> expected = std::polar(0.25, M_PI * k * 50.0 / d1);
      EXPECT_NEAR(std::abs(a[k] - expected), 0.0, 1e-13) << "k = " << k;
    }
  }
}

TEST(ChannelBeamformer, UnitNormAndPerfectSnr) {
  const ChannelModel ch{Scenario{}};
  std::mt19937_64 rng(6);
  std::uniform_real_distribution<double> pos(0.0, 400.0);
  std::normal_distribution<double> n01;
  for (int trial = 0; trial < 200; ++trial) {
    const Vec2 u(pos(rng), pos(rng)), q1(pos(rng), pos(rng));
    const CVec h = ch.Vector(u, q1);
    const CVec f = Beamformer(h);
    EXPECT_NEAR(f.norm(), 1.0, 1e-14);
    // f = h / |h|: the SNR is the perfect-prediction one Pt |h|^2 / sigma^2.
    const double perfect = ch.SnrPerfect(ch.Gain(SlantRange(q1, u, 50.0)));
    EXPECT_NEAR(ch.Snr(h, f), perfect, 1e-13 * perfect);
    // Any other unit beamformer gives no more (Cauchy-Schwarz) ...
    CVec g(16);
    for (int k = 0; k < 16; ++k) g[k] = {n01(rng), n01(rng)};
    g /= g.norm();
    EXPECT_LE(ch.Snr(h, g), perfect * (1 + 1e-13));
    // ... and one orthogonal to h gives zero.
    CVec g_perp = g - f * f.dot(g);
    g_perp /= g_perp.norm();
    EXPECT_NEAR(ch.Snr(h, g_perp), 0.0, 1e-12 * perfect);
  }
  // The zero channel gets the first basis vector.
  const CVec f0 = Beamformer(CVec::Zero(16));
  EXPECT_EQ(f0[0], std::complex<double>(1.0, 0.0));
  EXPECT_EQ(f0.tail(15).norm(), 0.0);
}

TEST(ChannelSnr, DefinitionWithGivenBeamformer) {
  // gamma = Pt |h^H f|^2 / sigma_c^2. With h = (1, j) * 1e-6 and f = (1, 0):
  // h^H f = 1e-6, |.|^2 = 1e-12, gamma = 10 * 1e-12 / 1e-14 = 1000.
  const ChannelModel ch{Scenario{}};
  CVec h(2), f(2);
  h << std::complex<double>(1e-6, 0), std::complex<double>(0, 1e-6);
  f << 1.0, 0.0;
  EXPECT_NEAR(ch.Snr(h, f), 1000.0, 1e-10);
  // f = (0, 1): h^H f = conj(j 1e-6) = -j 1e-6, |.|^2 = 1e-12.
  f << 0.0, 1.0;
  EXPECT_NEAR(ch.Snr(h, f), 1000.0, 1e-10);
  // f = (1, 1)/sqrt 2: h^H f = 1e-6 (1 - j)/sqrt 2, |.|^2 = 1e-12.
  f << M_SQRT1_2, M_SQRT1_2;
  EXPECT_NEAR(ch.Snr(h, f), 1000.0, 1e-10);
  // f = (1, j)/sqrt 2 = h/|h|: h^H f = 1e-6 (1 + 1) / sqrt 2, |.|^2 = 2e-12.
  f << std::complex<double>(M_SQRT1_2, 0), std::complex<double>(0, M_SQRT1_2);
  EXPECT_NEAR(ch.Snr(h, f), 2000.0, 1e-10);
}

TEST(ChannelToDb, Values) {
  EXPECT_DOUBLE_EQ(ToDb(100.0), 20.0);
  EXPECT_DOUBLE_EQ(ToDb(1.0), 0.0);
  EXPECT_DOUBLE_EQ(ToDb(1e-3), -30.0);
  EXPECT_EQ(ToDb(0.0), -std::numeric_limits<double>::infinity());
  EXPECT_DOUBLE_EQ(DbmToWatt(40.0), 10.0);
  EXPECT_NEAR(DbmToWatt(-110.0), 1e-14, 1e-29);
  EXPECT_NEAR(DbToLinear(-60.0), 1e-6, 1e-21);
}

}  // namespace
}  // namespace bisac
