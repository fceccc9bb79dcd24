// Streaming, mergeable statistics for the Monte Carlo runner (issue 4).
//
// Every accumulator here is a value type with Add (one sample) and Merge (a
// partial from another set of samples). Results are a pure function of the
// sequence of Add/Merge calls, so a campaign that adds samples in trial order
// and merges block partials in block order gets bit-identical results for any
// thread count. Memory does not depend on the number of samples.
#ifndef BISAC_MONTECARLO_STATISTICS_H_
#define BISAC_MONTECARLO_STATISTICS_H_

#include <algorithm>
#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

namespace bisac {

// Count, mean and sum of squared deviations (Welford's update; Chan et al.'s
// pairwise merge). Non-finite samples do not enter the moments: they are
// counted apart, and Mean() is +inf / -inf when only +inf / -inf occurred,
// NaN when NaN or both infinities occurred (so one singular CRB shows as an
// infinite mean instead of corrupting the running moments into NaN).
class RunningMean {
 public:
  void Add(double x);
  void Merge(const RunningMean& other);

  std::uint64_t count() const { return n_ + n_pos_inf_ + n_neg_inf_ + n_nan_; }
  std::uint64_t finite_count() const { return n_; }
  // NaN when count() == 0.
  double Mean() const;
  // Unbiased sample variance of the finite samples; NaN when fewer than 2.
  double Variance() const;
  // Standard error of the mean, sqrt(Variance / n); NaN when fewer than 2
  // samples or when non-finite samples occurred.
  double StandardError() const;

  // Exact binary form for shard files (issue 7): appends to *out; Decode
  // reads it back from the front of *in (false when malformed). A decoded
  // value merges exactly as the encoded one.
  void Encode(std::string* out) const;
  bool Decode(std::string_view* in);

 private:
  std::uint64_t n_ = 0;  // finite samples
  double mean_ = 0.0;
  double m2_ = 0.0;
  std::uint64_t n_pos_inf_ = 0;
  std::uint64_t n_neg_inf_ = 0;
  std::uint64_t n_nan_ = 0;
};

// A fixed-bin histogram: exact, mergeable (counts add), memory bounded by the
// layout. Bins are uniform in x (linear) or in log10 x (logarithmic) over
// [lo, hi); samples below lo (or <= 0 on a log layout) go to an underflow
// count, samples >= hi to an overflow count, NaN to a NaN count.
//
// Storage (issue 11, throughput): while few bins are occupied the counts are
// kept sparse, as the occupied bins in ascending order; past min(bins() / 16,
// 256) occupied bins they become one dense array. The two forms hold
// the same counts and give the same results bit for bit; the sparse one makes
// a fresh histogram free (no allocation) and a merge cost what it holds. A
// runner's block partial (64 trials) fills at most 64 bins of a slot's
// thousands, so creating and merging one per block is cheap.
class Histogram {
 public:
  enum class Scale { kLinear, kLog10 };

  // Linear: bins of `width` over [lo, hi). Log10: bins of `width` decades over
  // [lo, hi) with lo > 0. The bin count is round((hi - lo) / width) (in
  // decades for log), and hi is adjusted to lo + bins * width.
  Histogram(Scale scale, double lo, double hi, double width);
  static Histogram Linear(double lo, double hi, double width) {
    return Histogram(Scale::kLinear, lo, hi, width);
  }
  static Histogram Log10(double lo, double hi, double width_decades) {
    return Histogram(Scale::kLog10, lo, hi, width_decades);
  }

  void Add(double x);
  // Adds the counts of `other`, which must have the same layout.
  void Merge(const Histogram& other);
  bool SameLayout(const Histogram& other) const;

  // Samples counted, NaN excluded.
  std::uint64_t count() const { return total_; }

  // The p-quantile as the order statistic x_(k), k = max(1, ceil(p n)) of the
  // n non-NaN samples, resolved to the centre of its bin (the midpoint; the
  // geometric midpoint for log bins), so it is within half a bin of the
  // sample order statistic. -inf (linear) or 0 (log) when x_(k) is in the
  // underflow, +inf when in the overflow; NaN when empty.
  double Quantile(double p) const;

  // Number of samples whose bin centre exceeds `threshold` plus the
  // overflow: the count of samples above the threshold, exact up to the
  // samples in the one bin that contains the threshold (the underflow never
  // counts; use thresholds inside the range).
  std::uint64_t CountAbove(double threshold) const;

  Scale scale() const { return scale_; }
  double lo() const { return lo_; }
  double hi() const { return hi_; }
  // Bin width (in x for linear, in decades of x for log).
  double width() const { return width_; }
  int bins() const { return bins_; }
  // A one-line description of the layout for output headers and meta files.
  std::string Describe() const;

  // Exact sparse binary form for shard files (issue 7): the bin count, then
  // (index delta, count) of the non-empty bins, then the under/overflow, NaN
  // and total counts. Decode requires *this to have the same bin count.
  void Encode(std::string* out) const;
  bool Decode(std::string_view* in);

 private:
  // Sparse while at most min(bins / kDenseDivisor, kMaxSparseBins) bins are
  // occupied (the cap bounds the cost of an insertion into the sorted list).
  static constexpr int kDenseDivisor = 16;
  static constexpr int kMaxSparseBins = 256;
  struct Bin {
    std::uint32_t index;
    std::uint64_t count;
  };
  double Centre(int bin) const;
  bool dense() const { return !counts_.empty(); }
  std::size_t SparseLimit() const {
    return static_cast<std::size_t>(std::min(bins_ / kDenseDivisor, kMaxSparseBins));
  }
  void AddToBin(std::uint32_t bin, std::uint64_t count);
  void Densify();
  // Calls f(index, count) for the occupied bins, ascending (descending when
  // `descending`) until f returns false.
  template <class F>
  void ForEachOccupied(bool descending, F&& f) const;
  Scale scale_;
  double lo_;
  double hi_;
  double width_;
  double origin_;  // lo (linear) or log10(lo) (log)
  int bins_ = 0;
  std::vector<Bin> sparse_;            // sparse form: occupied bins, ascending
  std::vector<std::uint64_t> counts_;  // dense form (bins_ counts); empty while sparse
  std::uint64_t underflow_ = 0;
  std::uint64_t overflow_ = 0;
  std::uint64_t nan_ = 0;
  std::uint64_t total_ = 0;  // including under/overflow, excluding NaN
};

// The standard normal quantile Phi^-1(p), p in (0, 1) (Wichura's algorithm
// AS 241, PPND16: relative accuracy about 1e-16). NaN outside (0, 1).
double NormalQuantile(double p);

// The chi-square quantile with k degrees of freedom, by the Wilson-Hilferty
// cube-root approximation chi2_p(k) ~ k (1 - 2/(9k) + z_p sqrt(2/(9k)))^3 with
// z_p = NormalQuantile(p). Its relative error falls off like 1/k; for k = 400
// it is below 1e-4 (chi2inv(0.975, 400) = 457.305, chi2inv(0.025, 400) =
// 346.482; these are what an exact computation gives). NaN for k <= 0 or p
// outside (0, 1).
double ChiSquareQuantile(double p, double k);

// The two-sided 95 % interval of the average NEES of `samples` independent
// samples of a consistent filter with state dimension `dim`: the sum is
// chi-square with dim * samples degrees of freedom, so the average lies in
// [chi2_0.025(dim n), chi2_0.975(dim n)] / n with probability 0.95.
struct Interval {
  double lo;
  double hi;
};
Interval NeesInterval95(double samples, int dim = 4);

}  // namespace bisac

#endif  // BISAC_MONTECARLO_STATISTICS_H_
