#include "montecarlo/statistics.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

#include <fmt/format.h>

#include "montecarlo/byte_codec.h"

namespace bisac {
namespace {
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
constexpr double kInf = std::numeric_limits<double>::infinity();
}  // namespace

// --- RunningMean ---

void RunningMean::Add(double x) {
  if (std::isnan(x)) {
    ++n_nan_;
    return;
  }
  if (std::isinf(x)) {
    if (x > 0) ++n_pos_inf_; else ++n_neg_inf_;
    return;
  }
  ++n_;
  const double delta = x - mean_;
  mean_ += delta / static_cast<double>(n_);
  m2_ += delta * (x - mean_);
}

void RunningMean::Merge(const RunningMean& o) {
  n_pos_inf_ += o.n_pos_inf_;
  n_neg_inf_ += o.n_neg_inf_;
  n_nan_ += o.n_nan_;
  if (o.n_ == 0) return;
  if (n_ == 0) {
    n_ = o.n_;
    mean_ = o.mean_;
    m2_ = o.m2_;
    return;
  }
  const double na = static_cast<double>(n_);
  const double nb = static_cast<double>(o.n_);
  const double n = na + nb;
  const double delta = o.mean_ - mean_;
  mean_ += delta * (nb / n);
  m2_ += o.m2_ + delta * delta * (na * nb / n);
  n_ += o.n_;
}

double RunningMean::Mean() const {
  if (count() == 0) return kNaN;
  if (n_nan_ > 0 || (n_pos_inf_ > 0 && n_neg_inf_ > 0)) return kNaN;
  if (n_pos_inf_ > 0) return kInf;
  if (n_neg_inf_ > 0) return -kInf;
  return mean_;
}

double RunningMean::Variance() const {
  if (n_ < 2) return kNaN;
  return m2_ / static_cast<double>(n_ - 1);
}

double RunningMean::StandardError() const {
  if (n_ < 2 || n_ != count()) return kNaN;
  return std::sqrt(Variance() / static_cast<double>(n_));
}

void RunningMean::Encode(std::string* out) const {
  codec::PutVarint(out, n_);
  if (n_ > 0) {
    codec::PutDouble(out, mean_);
    codec::PutDouble(out, m2_);
  }
  codec::PutVarint(out, n_pos_inf_);
  codec::PutVarint(out, n_neg_inf_);
  codec::PutVarint(out, n_nan_);
}

bool RunningMean::Decode(std::string_view* in) {
  RunningMean r;
  if (!codec::GetVarint(in, &r.n_)) return false;
  if (r.n_ > 0 && !(codec::GetDouble(in, &r.mean_) && codec::GetDouble(in, &r.m2_))) return false;
  if (!codec::GetVarint(in, &r.n_pos_inf_) || !codec::GetVarint(in, &r.n_neg_inf_) ||
      !codec::GetVarint(in, &r.n_nan_)) {
    return false;
  }
  *this = r;
  return true;
}

// --- Histogram ---

Histogram::Histogram(Scale scale, double lo, double hi, double width)
    : scale_(scale), lo_(lo), hi_(hi), width_(width) {
  const bool log = scale == Scale::kLog10;
  if (!(width > 0.0) || !(hi > lo) || (log && !(lo > 0.0)) ||
      !std::isfinite(lo) || !std::isfinite(hi)) {
    throw std::invalid_argument("Histogram: bad layout");
  }
  origin_ = log ? std::log10(lo) : lo;
  const double span = log ? std::log10(hi) - origin_ : hi - lo;
  const long bins = std::lround(span / width);
  if (bins < 1 || bins > 10'000'000) {
    throw std::invalid_argument("Histogram: bad bin count");
  }
  bins_ = static_cast<int>(bins);
  hi_ = log ? std::pow(10.0, origin_ + bins * width) : lo + bins * width;
}

void Histogram::AddToBin(std::uint32_t bin, std::uint64_t count) {
  if (dense()) {
    counts_[bin] += count;
    return;
  }
  const auto it = std::lower_bound(sparse_.begin(), sparse_.end(), bin,
                                   [](const Bin& b, std::uint32_t i) { return b.index < i; });
  if (it != sparse_.end() && it->index == bin) {
    it->count += count;
    return;
  }
  sparse_.insert(it, Bin{bin, count});
  if (sparse_.size() > SparseLimit()) Densify();
}

void Histogram::Densify() {
  if (dense()) return;
  counts_.assign(static_cast<std::size_t>(bins_), 0);
  for (const Bin& b : sparse_) counts_[b.index] = b.count;
  sparse_.clear();
  sparse_.shrink_to_fit();
}

template <class F>
void Histogram::ForEachOccupied(bool descending, F&& f) const {
  if (dense()) {
    const std::size_t n = counts_.size();
    for (std::size_t k = 0; k < n; ++k) {
      const std::size_t i = descending ? n - 1 - k : k;
      if (counts_[i] != 0 && !f(i, counts_[i])) return;
    }
    return;
  }
  const std::size_t n = sparse_.size();
  for (std::size_t k = 0; k < n; ++k) {
    const Bin& b = sparse_[descending ? n - 1 - k : k];
    if (!f(static_cast<std::size_t>(b.index), b.count)) return;
  }
}

void Histogram::Add(double x) {
  if (std::isnan(x)) {
    ++nan_;
    return;
  }
  ++total_;
  double t;
  if (scale_ == Scale::kLog10) {
    if (!(x > 0.0)) {
      ++underflow_;
      return;
    }
    t = (std::log10(x) - origin_) / width_;
  } else {
    t = (x - origin_) / width_;
  }
  if (!(t >= 0.0)) {  // also -inf
    ++underflow_;
    return;
  }
  if (!(t < static_cast<double>(bins_))) {  // also +inf
    ++overflow_;
    return;
  }
  const auto bin = static_cast<std::size_t>(t);
  AddToBin(static_cast<std::uint32_t>(std::min(bin, static_cast<std::size_t>(bins_ - 1))), 1);
}

bool Histogram::SameLayout(const Histogram& o) const {
  return scale_ == o.scale_ && origin_ == o.origin_ && width_ == o.width_ &&
         bins_ == o.bins_;
}

void Histogram::Merge(const Histogram& o) {
  if (!SameLayout(o)) throw std::invalid_argument("Histogram::Merge: layouts differ");
  if (o.dense()) {
    Densify();
    for (std::size_t i = 0; i < counts_.size(); ++i) counts_[i] += o.counts_[i];
  } else if (dense()) {
    for (const Bin& b : o.sparse_) counts_[b.index] += b.count;
  } else if (!o.sparse_.empty()) {
    // Both sparse: merge the two ascending lists.
    std::vector<Bin> merged;
    merged.reserve(sparse_.size() + o.sparse_.size());
    auto a = sparse_.begin();
    auto b = o.sparse_.begin();
    while (a != sparse_.end() || b != o.sparse_.end()) {
      if (b == o.sparse_.end() || (a != sparse_.end() && a->index < b->index)) {
        merged.push_back(*a++);
      } else if (a == sparse_.end() || b->index < a->index) {
        merged.push_back(*b++);
      } else {
        merged.push_back(Bin{a->index, a->count + b->count});
        ++a;
        ++b;
      }
    }
    sparse_ = std::move(merged);
    if (sparse_.size() > SparseLimit()) Densify();
  }
  underflow_ += o.underflow_;
  overflow_ += o.overflow_;
  nan_ += o.nan_;
  total_ += o.total_;
}

double Histogram::Centre(int bin) const {
  const double c = origin_ + (bin + 0.5) * width_;
  return scale_ == Scale::kLog10 ? std::pow(10.0, c) : c;
}

double Histogram::Quantile(double p) const {
  if (total_ == 0 || !(p >= 0.0 && p <= 1.0)) return kNaN;
  const double n = static_cast<double>(total_);
  const std::uint64_t k = std::max<std::uint64_t>(
      1, static_cast<std::uint64_t>(std::ceil(p * n)));
  std::uint64_t cum = underflow_;
  if (cum >= k) return scale_ == Scale::kLog10 ? 0.0 : -kInf;
  double out = kInf;
  ForEachOccupied(false, [&](std::size_t i, std::uint64_t c) {
    cum += c;
    if (cum < k) return true;
    out = Centre(static_cast<int>(i));
    return false;
  });
  return out;
}

std::uint64_t Histogram::CountAbove(double threshold) const {
  if (std::isnan(threshold)) return 0;
  // Bin centres rise with the bin: the bins above the threshold are a top
  // run, summed from the top down to the first centre at or below it.
  std::uint64_t c = overflow_;
  ForEachOccupied(true, [&](std::size_t i, std::uint64_t count) {
    if (!(Centre(static_cast<int>(i)) > threshold)) return false;
    c += count;
    return true;
  });
  return c;
}

std::string Histogram::Describe() const {
  if (scale_ == Scale::kLog10) {
    return fmt::format("{} log10 bins of {} decades over [{:g}, {:g})", bins_,
                       width_, lo_, hi_);
  }
  return fmt::format("{} linear bins of {} over [{:g}, {:g})", bins_, width_,
                     lo_, hi_);
}

void Histogram::Encode(std::string* out) const {
  codec::PutVarint(out, static_cast<std::uint64_t>(bins_));
  std::uint64_t nonzero = 0;
  ForEachOccupied(false, [&](std::size_t, std::uint64_t) { return ++nonzero, true; });
  codec::PutVarint(out, nonzero);
  std::size_t last = 0;
  ForEachOccupied(false, [&](std::size_t i, std::uint64_t c) {
    codec::PutVarint(out, i - last);
    codec::PutVarint(out, c);
    last = i;
    return true;
  });
  codec::PutVarint(out, underflow_);
  codec::PutVarint(out, overflow_);
  codec::PutVarint(out, nan_);
  codec::PutVarint(out, total_);
}

bool Histogram::Decode(std::string_view* in) {
  std::uint64_t bins = 0, nonzero = 0;
  if (!codec::GetVarint(in, &bins) || bins != static_cast<std::uint64_t>(bins_)) return false;
  if (!codec::GetVarint(in, &nonzero) || nonzero > bins) return false;
  std::vector<Bin> occupied;
  occupied.reserve(static_cast<std::size_t>(nonzero));
  std::uint64_t index = 0, sum = 0;
  for (std::uint64_t k = 0; k < nonzero; ++k) {
    std::uint64_t delta = 0, c = 0;
    if (!codec::GetVarint(in, &delta) || !codec::GetVarint(in, &c)) return false;
    if ((k > 0 && delta == 0) || c == 0) return false;
    index += delta;
    if (index >= bins) return false;
    occupied.push_back(Bin{static_cast<std::uint32_t>(index), c});
    sum += c;
  }
  std::uint64_t under = 0, over = 0, nan = 0, total = 0;
  if (!codec::GetVarint(in, &under) || !codec::GetVarint(in, &over) ||
      !codec::GetVarint(in, &nan) || !codec::GetVarint(in, &total)) {
    return false;
  }
  if (total != sum + under + over) return false;
  counts_.clear();
  sparse_ = std::move(occupied);
  if (sparse_.size() > SparseLimit()) Densify();
  underflow_ = under;
  overflow_ = over;
  nan_ = nan;
  total_ = total;
  return true;
}

// --- Quantiles ---

double NormalQuantile(double p) {
  if (!(p > 0.0 && p < 1.0)) return kNaN;
  // Wichura, "Algorithm AS 241: The percentage points of the normal
  // distribution", Applied Statistics 37 (1988), PPND16.
  const double q = p - 0.5;
  if (std::abs(q) <= 0.425) {
    const double r = 0.180625 - q * q;
    const double num =
        (((((((2.5090809287301226727e+3 * r + 3.3430575583588128105e+4) * r +
              6.7265770927008700853e+4) * r + 4.5921953931549871457e+4) * r +
            1.3731693765509461125e+4) * r + 1.9715909503065514427e+3) * r +
          1.3314166789178437745e+2) * r + 3.3871328727963666080e+0);
    const double den =
        (((((((5.2264952788528545610e+3 * r + 2.8729085735721942674e+4) * r +
              3.9307895800092710610e+4) * r + 2.1213794301586595867e+4) * r +
            5.3941960214247511077e+3) * r + 6.8718700749205790830e+2) * r +
          4.2313330701600911252e+1) * r + 1.0);
    return q * num / den;
  }
  double r = q < 0.0 ? p : 1.0 - p;
  r = std::sqrt(-std::log(r));
  double val;
  if (r <= 5.0) {
    r -= 1.6;
    const double num =
        (((((((7.74545014278341407640e-4 * r + 2.27238449892691845833e-2) * r +
              2.41780725177450611770e-1) * r + 1.27045825245236838258e+0) * r +
            3.64784832476320460504e+0) * r + 5.76949722146069140550e+0) * r +
          4.63033784615654529590e+0) * r + 1.42343711074968357734e+0);
    const double den =
        (((((((1.05075007164441684324e-9 * r + 5.47593808499534494600e-4) * r +
              1.51986665636164571966e-2) * r + 1.48103976427480074590e-1) * r +
            6.89767334985100004550e-1) * r + 1.67638483018380384940e+0) * r +
          2.05319162663775882187e+0) * r + 1.0);
    val = num / den;
  } else {
    r -= 5.0;
    const double num =
        (((((((2.01033439929228813265e-7 * r + 2.71155556874348757815e-5) * r +
              1.24266094738807843860e-3) * r + 2.65321895265761230930e-2) * r +
            2.96560571828504891230e-1) * r + 1.78482653991729133580e+0) * r +
          5.46378491116411436990e+0) * r + 6.65790464350110377720e+0);
    const double den =
        (((((((2.04426310338993978564e-15 * r + 1.42151175831644588870e-7) * r +
              1.84631831751005468180e-5) * r + 7.86869131145613259100e-4) * r +
            1.48753612908506148525e-2) * r + 1.36929880922735805310e-1) * r +
          5.99832206555887937690e-1) * r + 1.0);
    val = num / den;
  }
  return q < 0.0 ? -val : val;
}

double ChiSquareQuantile(double p, double k) {
  if (!(k > 0.0) || !(p > 0.0 && p < 1.0)) return kNaN;
  const double z = NormalQuantile(p);
  const double a = 2.0 / (9.0 * k);
  const double c = 1.0 - a + z * std::sqrt(a);
  // For very small k and p the cube root's base can go negative: the
  // approximation breaks down there; clamp at 0 (a chi-square is >= 0).
  return c <= 0.0 ? 0.0 : k * c * c * c;
}

Interval NeesInterval95(double samples, int dim) {
  if (!(samples > 0.0)) return {kNaN, kNaN};
  const double k = dim * samples;
  return {ChiSquareQuantile(0.025, k) / samples, ChiSquareQuantile(0.975, k) / samples};
}

}  // namespace bisac
