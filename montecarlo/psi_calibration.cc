#include "montecarlo/psi_calibration.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <utility>

#include <fmt/format.h>

#include "core/episode.h"
#include "montecarlo/statistics.h"
#include "montecarlo/trial_blocks.h"

namespace bisac {
namespace {

Histogram RatioHistogram() { return Histogram::Log10(1e-16, 1.0, 0.0005); }

// The next psi of the fixed-point search for q(psi) = psi (SPEC section 3):
// psi <- q(psi), the plain iteration, until it oscillates without
// contracting: g = q - psi changed sign twice in a row and |g_k| >= |g_{k-2}|
// (a 2-cycle, or a growing oscillation, which the plain iteration repeats for
// ever: measured where the robust constraint binds and q slopes at -1 or
// steeper). From then on the latest psi with g > 0 and the latest with g < 0
// bracket the fixed point and the search bisects the bracket. A plain
// iteration that converges monotonically, or whose oscillation contracts, is
// followed step for step.
//
// With a confidence the search bisects from the first sign change of g on:
// its stopping rule is tight (a coverage gap of 0.1 z_c se), which a slowly
// contracting oscillation meets only after many iterations (measured at 38
// dB, 2000 trials: the gap shrank by ~0.85 per iteration, 20 iterations left
// it at 2.8e-4 against 1.5e-4), while bisection halves the bracket each time.
class FixedPointStep {
 public:
  explicit FixedPointStep(bool bisect_on_first_sign_change = false)
      : eager_(bisect_on_first_sign_change) {}

  double Next(double psi, double q) {
    const double g = q - psi;
    (g > 0.0 ? below_ : above_) = psi;  // the latest psi with q above / below it
    if (!bisect_ && !std::isnan(g2_) && (g > 0.0) != (g1_ > 0.0) && (g1_ > 0.0) != (g2_ > 0.0) &&
        std::abs(g) >= std::abs(g2_)) {
      bisect_ = true;
    }
    if (eager_ && !std::isnan(below_) && !std::isnan(above_)) bisect_ = true;
    g2_ = g1_;
    g1_ = g;
    if (!bisect_) return q;
    return 0.5 * (below_ + above_);
  }

 private:
  static constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
  bool eager_ = false;
  bool bisect_ = false;
  double g1_ = kNaN, g2_ = kNaN;  // g of the previous two iterations
  double below_ = kNaN;           // q(below_) > below_
  double above_ = kNaN;           // q(above_) < above_
};

struct CalibrationTrial {
  std::vector<double> ratio;  // |dh| / |M[n|n-1]|_F, slots 2..N
  int covered = 0;            // slots with |dh| <= eps
};

// Mean and standard error over trials of the fractions k_t / n_t, from the
// sums of the fractions and of their squares (T >= 2).
double MeanAndSe(double sum, double sum2, double trials, double* se) {
  const double mean = sum / trials;
  const double var = std::max(0.0, (sum2 - sum * mean) / (trials - 1.0));
  *se = std::sqrt(var / trials);
  return mean;
}

// With a confidence: the map's value, the bound at psi_in and the coverage
// gap between the two on the run's slots (SPEC section 3).
void ConfidenceStep(const std::vector<std::vector<double>>& ratios, double p, double z,
                    PsiIteration* it) {
  double se = 0.0;
  it->target = SmallestConfidentPsi(ratios, p, z);
  const double at_psi = TrialCoverage(ratios, it->psi_in, &se);
  it->coverage_lower_bound = at_psi - z * se;
  it->coverage_gap = TrialCoverage(ratios, it->target) - at_psi;
}

}  // namespace

double TrialCoverage(const std::vector<std::vector<double>>& trial_ratios, double psi,
                     double* se) {
  double sum = 0.0, sum2 = 0.0;
  for (const std::vector<double>& t : trial_ratios) {
    const auto covered = std::count_if(t.begin(), t.end(), [&](double r) { return r <= psi; });
    const double f = t.empty() ? 0.0 : static_cast<double>(covered) / static_cast<double>(t.size());
    sum += f;
    sum2 += f * f;
  }
  const double n = static_cast<double>(trial_ratios.size());
  double s = std::numeric_limits<double>::quiet_NaN();
  const double mean = n >= 2.0 ? MeanAndSe(sum, sum2, n, &s) : (n == 1.0 ? sum : s);
  if (se != nullptr) *se = s;
  return mean;
}

double SmallestConfidentPsi(const std::vector<std::vector<double>>& trial_ratios, double p,
                            double z, double* bound) {
  const double nan = std::numeric_limits<double>::quiet_NaN();
  if (bound != nullptr) *bound = nan;
  if (trial_ratios.size() < 2) return nan;
  // Every ratio with its trial, ascending: raising psi past a ratio adds
  // 1 / n_t to its trial's fraction f_t; keep sum f and sum f^2 in step.
  std::vector<std::pair<double, std::size_t>> order;
  for (std::size_t t = 0; t < trial_ratios.size(); ++t) {
    for (double r : trial_ratios[t]) order.emplace_back(r, t);
  }
  std::sort(order.begin(), order.end());
  std::vector<double> f(trial_ratios.size(), 0.0);
  const double trials = static_cast<double>(trial_ratios.size());
  double sum = 0.0, sum2 = 0.0;
  for (std::size_t k = 0; k < order.size(); ++k) {
    const std::size_t t = order[k].second;
    const double next = f[t] + 1.0 / static_cast<double>(trial_ratios[t].size());
    sum += next - f[t];
    sum2 += next * next - f[t] * f[t];
    f[t] = next;
    if (k + 1 < order.size() && order[k + 1].first == order[k].first) continue;  // ties together
    double se = 0.0;
    const double lower = MeanAndSe(sum, sum2, trials, &se) - z * se;
    if (lower >= p) {
      if (bound != nullptr) *bound = lower;
      return order[k].first * (1.0 + 1e-12);
    }
  }
  return nan;  // only when no trial has a slot
}

bool PsiCalibrationOptions::IsValid(std::string* why) const {
  auto fail = [&](const std::string& m) {
    if (why != nullptr) *why = m;
    return false;
  };
  if (trials < 1) return fail("trials = 0: must be an integer >= 1");
  if (!(p > 0.0 && p < 1.0)) return fail(fmt::format("p = {}: must lie in (0, 1)", p));
  if (threads < 1) return fail(fmt::format("threads = {}: must be >= 1", threads));
  if (max_iterations < 1) return fail("max_iterations must be >= 1");
  if (!(rel_tolerance > 0.0)) return fail("rel_tolerance must be > 0");
  if (confidence && !(*confidence > 0.0 && *confidence < 1.0)) {
    return fail(fmt::format("confidence = {}: must lie in (0, 1)", *confidence));
  }
  if (confidence && trials < 2) {
    return fail("trials = 1: the confidence's standard error over trials needs >= 2");
  }
  return true;
}

nlohmann::json PsiCalibration::ToJson() const {
  nlohmann::json its = nlohmann::json::array();
  for (const PsiIteration& it : iterations) {
    its.push_back({{"psi_in", it.psi_in},
                   {"quantile", it.quantile},
                   {"coverage", it.coverage},
                   {"coverage_se", it.coverage_se}});
    if (confidence) {
      its.back()["target"] = it.target;
      its.back()["coverage_lower_bound"] = it.coverage_lower_bound;
      its.back()["coverage_gap"] = it.coverage_gap;
    }
  }
  nlohmann::json j = {{"psi", psi},
          {"converged", converged},
          {"coverage", coverage},
          {"coverage_se", coverage_se},
          {"coverage_se_clustering", "by trial"},
          {"p", p},
          {"scheme", "maneuverable"},
          {"trials", trials},
          {"slots_per_iteration", slots},
          {"seed", seed},
          {"rel_tolerance", rel_tolerance},
          {"update", "psi <- quantile; once quantile - psi has changed sign twice in a row "
                     "without shrinking (a 2-cycle), bisection of the bracket it spans"},
          {"quantile_histogram", histogram},
          {"iterations", its}};
  if (confidence) {
    j["confidence"] = *confidence;
    j["z"] = z;
    j["coverage_lower_bound"] = coverage_lower_bound;
    j["rule"] = fmt::format("psi <- the smallest psi with coverage - z se >= p on the run's slots "
                            "(se over trials); converged when psi changes by < rel_tolerance and "
                            "the coverage at the two differs by <= {} z se", kConfidenceGapFraction);
  }
  return j;
}

bool PsiCalibration::FromJson(const nlohmann::json& j, PsiCalibration* out, std::string* why) {
  // A non-finite double is written as null (JSON has no NaN): read it back as NaN.
  auto num = [](const nlohmann::json& o, const char* key) {
    const nlohmann::json& v = o.at(key);
    return v.is_null() ? std::numeric_limits<double>::quiet_NaN() : v.get<double>();
  };
  try {
    PsiCalibration c;
    c.psi = num(j, "psi");
    c.converged = j.at("converged").get<bool>();
    c.coverage = num(j, "coverage");
    c.coverage_se = num(j, "coverage_se");
    c.p = num(j, "p");
    c.trials = j.at("trials").get<std::uint64_t>();
    c.slots = j.at("slots_per_iteration").get<std::uint64_t>();
    c.seed = j.at("seed").get<std::uint64_t>();
    c.rel_tolerance = num(j, "rel_tolerance");
    c.histogram = j.at("quantile_histogram").get<std::string>();
    for (const nlohmann::json& it : j.at("iterations")) {
      c.iterations.push_back(
          {num(it, "psi_in"), num(it, "quantile"), num(it, "coverage"), num(it, "coverage_se")});
      if (j.contains("confidence")) {
        c.iterations.back().target = num(it, "target");
        c.iterations.back().coverage_lower_bound = num(it, "coverage_lower_bound");
        c.iterations.back().coverage_gap = num(it, "coverage_gap");
      }
    }
    if (j.contains("confidence")) {
      c.confidence = num(j, "confidence");
      c.z = num(j, "z");
      c.coverage_lower_bound = num(j, "coverage_lower_bound");
    }
    *out = std::move(c);
    return true;
  } catch (const nlohmann::json::exception& e) {
    if (why != nullptr) *why = std::string("calibration record: ") + e.what();
    return false;
  }
}

RunStatus CalibratePsi(const Scenario& scenario_in, const PsiCalibrationOptions& opt,
                       PsiCalibration* out, std::string* why) {
  if (!opt.IsValid(why)) return RunStatus::kInvalid;
  Scenario scenario = scenario_in;
  scenario.confidence_p = opt.p;
  std::string inner;
  if (!scenario.IsValid(&inner)) {
    if (why != nullptr) *why = "scenario: " + inner;
    return RunStatus::kInvalid;
  }
  if (scenario.channel_error_bound != ChannelErrorBound::kPsi) {
    if (why != nullptr) *why = "channel_error_bound = per_slot: psi is not used, nothing to calibrate";
    return RunStatus::kInvalid;
  }
  PsiCalibration result;
  result.p = opt.p;
  result.trials = opt.trials;
  result.seed = opt.seed;
  result.rel_tolerance = opt.rel_tolerance;
  result.slots = opt.trials * static_cast<std::uint64_t>(scenario.num_slots - 1);
  result.histogram = RatioHistogram().Describe();
  result.confidence = opt.confidence;
  const double z = opt.confidence ? NormalQuantile(*opt.confidence) : 0.0;
  if (opt.confidence) result.z = z;

  const SchemeConfig scheme{"maneuverable"};
  double psi = scenario.psi;
  FixedPointStep step(opt.confidence.has_value());
  for (int k = 0; k < opt.max_iterations; ++k) {
    scenario.psi = psi;
    const Episode episode(scenario, scheme);
    if (opt.progress != nullptr) {
      opt.progress->SetStage(fmt::format("calibrate-psi {}{}iteration {} (psi {:.6g})",
                                         opt.progress_label, opt.progress_label.empty() ? "" : " ",
                                         k + 1, psi),
                             opt.trials);
      if (k > 0) opt.progress->AddTotal(opt.trials);
    }
    Histogram hist = RatioHistogram();
    RunningMean coverage;
    std::vector<std::vector<double>> ratios;  // per trial, with a confidence
    const bool done = RunTrialBlocks<CalibrationTrial>(
        opt.trials, 1, opt.threads, opt.stop, opt.progress,
        [&](std::uint64_t trial, int) {
          const std::vector<SlotRecord> rec = episode.Run(opt.seed, trial);
          CalibrationTrial t;
          t.ratio.reserve(rec.size());
          for (const SlotRecord& r : rec) {
            if (r.slot < 2) continue;
            t.ratio.push_back(r.dh_norm / r.m_pred.norm());
            if (r.dh_norm <= r.eps) ++t.covered;
          }
          return t;
        },
        [&](std::uint64_t, std::uint64_t, const std::vector<CalibrationTrial>& block) {
          for (const CalibrationTrial& t : block) {
            for (double r : t.ratio) hist.Add(r);
            if (opt.confidence) ratios.push_back(t.ratio);
            coverage.Add(t.ratio.empty() ? 0.0
                                         : static_cast<double>(t.covered) /
                                               static_cast<double>(t.ratio.size()));
          }
        });
    if (!done) return RunStatus::kInterrupted;
    PsiIteration it;
    it.psi_in = psi;
    it.quantile = hist.Quantile(opt.p);
    it.coverage = coverage.Mean();
    it.coverage_se = coverage.StandardError();
    if (opt.confidence) ConfidenceStep(ratios, opt.p, z, &it);
    // The map's value: the p-quantile, or with a confidence the smallest psi
    // whose coverage's lower bound reaches p.
    const double target = opt.confidence ? it.target : it.quantile;
    result.iterations.push_back(it);
    result.psi = psi;
    result.coverage = it.coverage;
    result.coverage_se = it.coverage_se;
    result.coverage_lower_bound = it.coverage_lower_bound;
    const bool tight = !opt.confidence || std::abs(it.coverage_gap) <=
                                              kConfidenceGapFraction * z * it.coverage_se;
    if (std::abs(target - psi) < opt.rel_tolerance * psi && tight) {
      result.converged = true;
      break;
    }
    if (!std::isfinite(target)) break;  // ratio out of the histogram range
    psi = step.Next(psi, target);
  }
  *out = std::move(result);
  return RunStatus::kOk;
}

}  // namespace bisac
