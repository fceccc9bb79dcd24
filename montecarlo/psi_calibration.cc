#include "montecarlo/psi_calibration.h"

#include <cmath>
#include <limits>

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
class FixedPointStep {
 public:
  double Next(double psi, double q) {
    const double g = q - psi;
    (g > 0.0 ? below_ : above_) = psi;  // the latest psi with q above / below it
    if (!bisect_ && !std::isnan(g2_) && (g > 0.0) != (g1_ > 0.0) && (g1_ > 0.0) != (g2_ > 0.0) &&
        std::abs(g) >= std::abs(g2_)) {
      bisect_ = true;
    }
    g2_ = g1_;
    g1_ = g;
    if (!bisect_) return q;
    return 0.5 * (below_ + above_);
  }

 private:
  static constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
  bool bisect_ = false;
  double g1_ = kNaN, g2_ = kNaN;  // g of the previous two iterations
  double below_ = kNaN;           // q(below_) > below_
  double above_ = kNaN;           // q(above_) < above_
};

struct CalibrationTrial {
  std::vector<double> ratio;  // |dh| / |M[n|n-1]|_F, slots 2..N
  int covered = 0;            // slots with |dh| <= eps
};

}  // namespace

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
  return true;
}

nlohmann::json PsiCalibration::ToJson() const {
  nlohmann::json its = nlohmann::json::array();
  for (const PsiIteration& it : iterations) {
    its.push_back({{"psi_in", it.psi_in},
                   {"quantile", it.quantile},
                   {"coverage", it.coverage},
                   {"coverage_se", it.coverage_se}});
  }
  return {{"psi", psi},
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

  const SchemeConfig scheme{"maneuverable"};
  double psi = scenario.psi;
  FixedPointStep step;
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
    result.iterations.push_back(it);
    result.psi = psi;
    result.coverage = it.coverage;
    result.coverage_se = it.coverage_se;
    if (std::abs(it.quantile - psi) < opt.rel_tolerance * psi) {
      result.converged = true;
      break;
    }
    if (!std::isfinite(it.quantile)) break;  // ratio out of the histogram range
    psi = step.Next(psi, it.quantile);
  }
  *out = std::move(result);
  return RunStatus::kOk;
}

}  // namespace bisac
