// The streaming statistics of the Monte Carlo runner against brute force:
// moments against a two-pass computation, histogram percentiles against the
// sorted sample, quantile functions against table values, the PCRB recursion
// against hand computations.
#include "montecarlo/statistics.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <random>
#include <string>
#include <string_view>
#include <vector>

#include <Eigen/LU>
#include <gtest/gtest.h>

#include "core/motion.h"
#include "core/scenario.h"
#include "montecarlo/pcrb.h"

namespace bisac {
namespace {

std::vector<double> RandomData(int n, unsigned seed, double offset) {
  // A skewed sample far from zero (offset) to exercise cancellation.
  std::mt19937_64 gen(seed);
  std::lognormal_distribution<double> d(0.0, 1.0);
  std::vector<double> x(n);
  for (double& v : x) v = offset + d(gen);
  return x;
}

void TwoPass(const std::vector<double>& x, double* mean, double* var) {
  long double s = 0;
  for (double v : x) s += v;
  const long double m = s / x.size();
  long double ss = 0;
  for (double v : x) ss += (v - m) * (v - m);
  *mean = static_cast<double>(m);
  *var = static_cast<double>(ss / (x.size() - 1));
}

TEST(RunningMeanTest, MatchesTwoPassComputation) {
  for (double offset : {0.0, 1e6}) {
    const std::vector<double> x = RandomData(10007, 42, offset);
    RunningMean m;
    for (double v : x) m.Add(v);
    double mean, var;
    TwoPass(x, &mean, &var);
    EXPECT_EQ(m.count(), x.size());
    EXPECT_NEAR(m.Mean(), mean, 1e-12 * std::abs(mean) + 1e-14);
    // Welford keeps the variance accurate even 1e6 away from zero, where
    // sum-of-squares would lose about 12 of 16 digits.
    EXPECT_NEAR(m.Variance(), var, 1e-9 * var);
    EXPECT_NEAR(m.StandardError(), std::sqrt(var / x.size()), 1e-9 * std::sqrt(var / x.size()));
  }
}

TEST(RunningMeanTest, MergeOfPartsEqualsWhole) {
  const std::vector<double> x = RandomData(5000, 7, 3.0);
  RunningMean whole;
  for (double v : x) whole.Add(v);
  // Uneven blocks, merged in order (what the runner does).
  RunningMean merged;
  std::size_t i = 0;
  for (std::size_t block : {1u, 63u, 64u, 1000u, 2872u, 1000u}) {
    RunningMean part;
    for (std::size_t k = 0; k < block && i < x.size(); ++k) part.Add(x[i++]);
    merged.Merge(part);
  }
  ASSERT_EQ(i, x.size());
  EXPECT_EQ(merged.count(), whole.count());
  EXPECT_NEAR(merged.Mean(), whole.Mean(), 1e-13 * whole.Mean());
  EXPECT_NEAR(merged.Variance(), whole.Variance(), 1e-11 * whole.Variance());
  // Merging an empty partial changes nothing, bit for bit.
  RunningMean copy = merged;
  copy.Merge(RunningMean());
  EXPECT_EQ(copy.Mean(), merged.Mean());
  EXPECT_EQ(copy.Variance(), merged.Variance());
}

TEST(RunningMeanTest, SameSequenceSameBits) {
  const std::vector<double> x = RandomData(777, 9, 0.0);
  RunningMean a, b;
  for (double v : x) a.Add(v);
  for (double v : x) b.Add(v);
  EXPECT_EQ(a.Mean(), b.Mean());
  EXPECT_EQ(a.Variance(), b.Variance());
}

TEST(RunningMeanTest, NonFiniteSamplesAreCountedApart) {
  RunningMean m;
  EXPECT_TRUE(std::isnan(m.Mean()));
  m.Add(1.0);
  m.Add(3.0);
  EXPECT_DOUBLE_EQ(m.Mean(), 2.0);
  m.Add(std::numeric_limits<double>::infinity());
  EXPECT_EQ(m.count(), 3u);
  EXPECT_EQ(m.finite_count(), 2u);
  EXPECT_EQ(m.Mean(), std::numeric_limits<double>::infinity());
  EXPECT_TRUE(std::isnan(m.StandardError()));
  EXPECT_DOUBLE_EQ(m.Variance(), 2.0);  // of the finite samples
  m.Add(-std::numeric_limits<double>::infinity());
  EXPECT_TRUE(std::isnan(m.Mean()));
}

// The order statistic x_(k), k = max(1, ceil(p n)): what Histogram::Quantile
// resolves to its bin.
double SortedQuantile(std::vector<double> x, double p) {
  std::sort(x.begin(), x.end());
  const auto k = std::max<std::size_t>(1, static_cast<std::size_t>(std::ceil(p * x.size())));
  return x[k - 1];
}

TEST(HistogramTest, LinearQuantileWithinHalfABinOfSortedSample) {
  std::mt19937_64 gen(3);
  std::normal_distribution<double> d(30.0, 6.0);
  std::vector<double> x(20001);
  for (double& v : x) v = d(gen);
  Histogram h = Histogram::Linear(-100.0, 150.0, 0.05);
  for (double v : x) h.Add(v);
  EXPECT_EQ(h.count(), x.size());
  for (double p : {0.001, 0.05, 0.25, 0.5, 0.75, 0.95, 0.999, 1.0}) {
    EXPECT_NEAR(h.Quantile(p), SortedQuantile(x, p), 0.5 * h.width() + 1e-12) << "p = " << p;
  }
}

TEST(HistogramTest, LogQuantileWithinHalfABinOfSortedSample) {
  std::mt19937_64 gen(5);
  std::chi_squared_distribution<double> d(4.0);
  std::vector<double> x(30000);
  for (double& v : x) v = d(gen);
  Histogram h = Histogram::Log10(1e-6, 1e10, 0.01);
  for (double v : x) h.Add(v);
  for (double p : {0.01, 0.05, 0.5, 0.95, 0.99}) {
    const double ref = SortedQuantile(x, p);
    // Within half a bin in log10.
    EXPECT_NEAR(std::log10(h.Quantile(p)), std::log10(ref), 0.5 * h.width() + 1e-12) << p;
  }
}

TEST(HistogramTest, MergeEqualsHistogramOfTheUnionAndRangesAreCounted) {
  Histogram a = Histogram::Linear(0.0, 10.0, 0.5);
  Histogram b = Histogram::Linear(0.0, 10.0, 0.5);
  Histogram all = Histogram::Linear(0.0, 10.0, 0.5);
  const std::vector<double> xs = {-1.0, 0.0, 0.2, 3.3, 9.99, 10.0, 12.0,
                                  -std::numeric_limits<double>::infinity(), 5.0};
  for (std::size_t i = 0; i < xs.size(); ++i) {
    (i % 2 ? a : b).Add(xs[i]);
    all.Add(xs[i]);
  }
  all.Add(std::nan(""));
  a.Merge(b);
  EXPECT_EQ(a.count(), all.count());  // NaN excluded
  EXPECT_EQ(a.count(), xs.size());
  for (double p : {0.1, 0.3, 0.5, 0.7, 0.9, 1.0}) EXPECT_EQ(a.Quantile(p), all.Quantile(p));
  // 2 of 9 below the range: the 0.2-quantile is in the underflow.
  EXPECT_EQ(a.Quantile(0.2), -std::numeric_limits<double>::infinity());
  EXPECT_EQ(a.Quantile(1.0), std::numeric_limits<double>::infinity());
  EXPECT_THROW(a.Merge(Histogram::Linear(0.0, 10.0, 0.25)), std::invalid_argument);
}

TEST(HistogramTest, CountAboveIsExactUpToTheThresholdBin) {
  std::mt19937_64 gen(11);
  std::lognormal_distribution<double> d(-2.0, 2.0);
  std::vector<double> x(5000);
  for (double& v : x) v = d(gen);
  Histogram h = Histogram::Log10(1e-8, 1e8, 0.01);
  for (double v : x) h.Add(v);
  for (double t : {1e-3, 0.05, 1.0, 7.5, 100.0}) {
    const auto brute = std::count_if(x.begin(), x.end(), [&](double v) { return v > t; });
    // Samples within one bin (a ratio 10^0.01) of the threshold are the only
    // ones that can be misclassified.
    const auto near = std::count_if(x.begin(), x.end(), [&](double v) {
      return v > t / std::pow(10.0, 0.01) && v < t * std::pow(10.0, 0.01);
    });
    EXPECT_LE(std::abs(static_cast<long>(h.CountAbove(t)) - static_cast<long>(brute)), near)
        << "t = " << t;
  }
}

// The histogram keeps few occupied bins sparse and many dense (issue 11).
// Whatever the form, and whether filled by Add or by merging 64-sample
// partials as the runner does, every bin must hold what brute-force binning
// of the samples gives: the quantile is then exactly the centre of the bin of
// the sorted samples' order statistic, and CountAbove exactly the samples in
// bins whose centre exceeds the threshold. No tolerance: both are the same
// counts read back.
TEST(HistogramTest, SparseAndDenseFormsHoldTheBruteForceCounts) {
  const double lo = -100.0, width = 0.05;  // 5000 bins, sparse up to 256 occupied
  std::mt19937_64 gen(17);
  std::normal_distribution<double> d(30.0, 6.0);
  for (const std::size_t n : {std::size_t{40}, std::size_t{300}, std::size_t{20000}}) {
    std::vector<double> x(n);
    for (double& v : x) v = d(gen);
    Histogram whole = Histogram::Linear(lo, 150.0, width);
    Histogram merged = Histogram::Linear(lo, 150.0, width);
    for (std::size_t first = 0; first < n; first += 64) {
      Histogram part = Histogram::Linear(lo, 150.0, width);
      for (std::size_t i = first; i < std::min(n, first + 64); ++i) part.Add(x[i]);
      merged.Merge(part);
    }
    for (double v : x) whole.Add(v);
    std::string a, b;
    whole.Encode(&a);
    merged.Encode(&b);
    EXPECT_EQ(a, b) << "n = " << n;
    Histogram back = Histogram::Linear(lo, 150.0, width);
    std::string_view in(a);
    ASSERT_TRUE(back.Decode(&in));
    std::string c;
    back.Encode(&c);
    EXPECT_EQ(c, a) << "n = " << n;

    std::vector<long> bins(n);
    for (std::size_t i = 0; i < n; ++i) bins[i] = static_cast<long>((x[i] - lo) / width);
    std::sort(bins.begin(), bins.end());
    auto centre = [&](long bin) { return lo + (static_cast<double>(bin) + 0.5) * width; };
    for (double p : {0.001, 0.05, 0.5, 0.95, 1.0}) {
      const auto k = std::max<std::size_t>(1, static_cast<std::size_t>(std::ceil(p * n)));
      EXPECT_EQ(whole.Quantile(p), centre(bins[k - 1])) << "n = " << n << ", p = " << p;
      EXPECT_EQ(merged.Quantile(p), centre(bins[k - 1])) << "n = " << n << ", p = " << p;
    }
    for (double t : {10.0, 30.0, 41.02}) {
      const auto brute = std::count_if(bins.begin(), bins.end(),
                                       [&](long bin) { return centre(bin) > t; });
      EXPECT_EQ(static_cast<long>(whole.CountAbove(t)), brute) << "n = " << n << ", t = " << t;
      EXPECT_EQ(static_cast<long>(merged.CountAbove(t)), brute) << "n = " << n << ", t = " << t;
    }
  }
}

TEST(QuantileTest, NormalQuantileInvertsTheNormalCdf) {
  EXPECT_NEAR(NormalQuantile(0.975), 1.959963984540054, 1e-15);
  EXPECT_NEAR(NormalQuantile(0.95), 1.6448536269514722, 1e-15);
  EXPECT_NEAR(NormalQuantile(0.5), 0.0, 1e-16);
  EXPECT_NEAR(NormalQuantile(1e-10), -6.361340902404056, 1e-12);
  for (double p = 0.0005; p < 1.0; p += 0.0137) {
    const double z = NormalQuantile(p);
    EXPECT_NEAR(0.5 * std::erfc(-z / std::sqrt(2.0)), p, 1e-14 * std::max(p, 1e-3)) << p;
  }
  EXPECT_TRUE(std::isnan(NormalQuantile(0.0)));
  EXPECT_TRUE(std::isnan(NormalQuantile(1.0)));
}

TEST(QuantileTest, ChiSquareQuantileMatchesExactValues) {
  // Exact quantiles by numerical integration of the chi-square density (two
  // million midpoint steps, total mass 1 - 6e-13), computed for this test.
  // Note: chi2inv(0.975, 400) is 457.305 and chi2inv(0.025, 400) is 346.482
  // (not 456.0 / 345.7). Wilson-Hilferty is within 1e-4 relative for k >= 100.
  struct Case {
    double p, k, exact;
  };
  for (const Case& c : {Case{0.025, 116, 88.08366335987283}, Case{0.975, 116, 147.7002228056921},
                        Case{0.025, 400, 346.4817653633631}, Case{0.975, 400, 457.3054819674725},
                        Case{0.025, 4000, 3826.5974192388685},
                        Case{0.975, 4000, 4177.191056300979}}) {
    EXPECT_NEAR(ChiSquareQuantile(c.p, c.k), c.exact, 1e-4 * c.exact) << c.p << " " << c.k;
  }
  EXPECT_NEAR(ChiSquareQuantile(0.975, 400), 457.305, 0.005);
  EXPECT_NEAR(ChiSquareQuantile(0.025, 400), 346.482, 0.005);
  // The 95 % interval of the mean NEES of 100 samples (4 dof each).
  const Interval iv = NeesInterval95(100);
  EXPECT_NEAR(iv.lo, 3.46482, 1e-4);
  EXPECT_NEAR(iv.hi, 4.57305, 1e-4);
}

TEST(PcrbTest, DiagonalCaseByHand) {
  // G = I (dT = 0), Q = I, M[1] = I, FIM = I_2 at slots 2 and 3:
  //   J[2] = (I + I)^-1 + diag(1,1,0,0) = diag(1.5, 1.5, 0.5, 0.5)
  //     -> PCRB[2] = 2 / 1.5 = 4/3
  //   J[3] = (diag(2/3,2/3,2,2) + I)^-1 + diag(1,1,0,0) = diag(1.6,1.6,1/3,1/3)
  //     -> PCRB[3] = 2 / 1.6 = 1.25
  const Cov4 i4 = Cov4::Identity();
  Fim2 f;
  f.pa = 1.0;
  f.pb = 1.0;
  f.pc = 0.0;
  const std::vector<double> p = PcrbPosition(i4, i4, i4, {Fim2{}, f, f});
  ASSERT_EQ(p.size(), 3u);
  EXPECT_DOUBLE_EQ(p[0], 2.0);  // trace of M[1]'s position block
  EXPECT_NEAR(p[1], 4.0 / 3.0, 1e-14);
  EXPECT_NEAR(p[2], 1.25, 1e-14);
}

TEST(PcrbTest, WithoutInformationItIsThePredictionCovariance) {
  // Q = 0, FIM = 0: J[n]^-1 = G^(n-1) M[1] G^(n-1)^T; with M[1] = I the x
  // variance after k steps is 1 + (k dT)^2, so PCRB[n] = 2 (1 + (n-1)^2 dT^2).
  Scenario s;
  s.slot_s = 0.5;
  const MotionModel motion(s);
  const std::vector<double> p =
      PcrbPosition(motion.G(), Cov4::Zero(), Cov4::Identity(), std::vector<Fim2>(4));
  ASSERT_EQ(p.size(), 4u);
  EXPECT_NEAR(p[0], 2.0, 1e-13);
  EXPECT_NEAR(p[1], 2.5, 1e-13);   // k = 1
  EXPECT_NEAR(p[2], 4.0, 1e-13);   // k = 2
  EXPECT_NEAR(p[3], 6.5, 1e-12);   // k = 3
}

TEST(PcrbTest, CorrelatedFimMatchesDirectInversion) {
  // One step with a full 2x2 FIM against explicit Eigen inverses.
  Scenario s;
  const MotionModel motion(s);
  Fim2 f;
  f.pa = 3.0;
  f.pb = 2.0;
  f.pc = -1.2;
  const Cov4 m1 = motion.InitialCov();
  Cov4 j = (motion.G() * m1 * motion.G().transpose() + motion.Q()).inverse();
  j.topLeftCorner<2, 2>() += f.Matrix();
  const Cov4 p = j.inverse();
  const std::vector<double> got = PcrbPosition(motion.G(), motion.Q(), m1, {Fim2{}, f});
  EXPECT_NEAR(got[1], p(0, 0) + p(1, 1), 1e-13);
}

}  // namespace
}  // namespace bisac
