// Fixed-point calibration of the channel-error scale psi (SPEC section 3).
//
// psi is the p-quantile of r = |dh| / |M[n|n-1]|_F over the slots n >= 2 of
// closed-loop episodes of the maneuverable scheme. The episodes depend on psi
// (eps = psi |M|_F shapes the robust SNR constraint, hence the trajectories),
// so the calibration iterates:
//
//   run `trials` episodes with psi_k; q_k = p-quantile of r over their slots;
//   stop when |q_k - psi_k| < tol psi_k (tol = 1 %): the result is psi_k, the
//   value the episodes were run with; otherwise psi_{k+1} = q_k. Where the
//   robust constraint binds (gamma_c >= 35 dB by default) the map can slope
//   at -1 or steeper and the plain iteration can fall into a 2-cycle that
//   never meets the tolerance (measured: 2.24e-7 <-> 3.83e-7 at 40 dB, 12
//   slots, 100 trials). When g = q - psi has changed sign twice in a row
//   without shrinking (|g_k| >= |g_{k-2}|), the latest psi with g > 0 and
//   the latest with g < 0 bracket the fixed point, and from then on psi_{k+1}
//   is the midpoint of the bracket, narrowed to the half whose ends still
//   straddle it (bisection). A plain iteration that converges monotonically
//   or with contracting oscillations is followed step for step (the base
//   scenario, 25 dB; 35, 38 and 40 dB of the paper campaign). The fixed point
//   need not be unique where the constraint binds (at 40 dB the paper
//   scenario has one near 2.76e-7 and one near 3.56e-7): the search returns
//   the one it reaches from the scenario's psi.
//
// The reported coverage is P(|dh| <= eps) on the slots of the final run (eps
// = psi_k |M|_F as the episodes used it), with its standard error clustered by
// trial (the unit is the trial's fraction of covered slots: slots within a
// trial are correlated). Every iteration uses the same (seed, trial) streams
// (common random numbers), so the iteration is a deterministic map.
//
// The quantile comes from a fixed-bin histogram of log10 r (bins of 0.0005
// decade, a relative resolution of 0.06 % at the bin centre), not a sort.
//
// Coverage with stated confidence (SPEC section 3): with options.confidence
// = c the map's value is not the p-quantile but the smallest psi whose
// coverage on the run's slots has the one-sided lower bound
// c_hat(psi) - z_c se(psi) >= p (SmallestConfidentPsi; z_c the normal
// c-quantile, se over trials). The fixed point is searched as above, and
// converges only when, besides the 1 % rule, the coverage at the map's value
// and at psi_k differ by at most kConfidenceGapFraction z_c se on the run's
// slots. Why: near the fixed point the coverage moves by 0.0021 per 1 % of
// psi (measured at 25 dB, seed 102, 500 trials: psi 3.2828e-7 covers 0.9500,
// 3.3286e-7 covers 0.9530), against a margin z_c se of 0.0030 at 500 trials
// x 29 slots and 0.0015 at 2000: the 1 % rule alone would let the returned
// psi's bound sit 0.7 (500 trials) or 1.4 (2000) margins below p; the gap
// rule holds it within 0.1 margin (1.5e-4 at 2000 trials). The search
// bisects from the first sign change of q - psi on (FixedPointStep), so the
// tight rule costs a few iterations, not tens.
#ifndef BISAC_MONTECARLO_PSI_CALIBRATION_H_
#define BISAC_MONTECARLO_PSI_CALIBRATION_H_

#include <atomic>
#include <cstdint>
#include <limits>
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "core/scenario.h"
#include "montecarlo/progress.h"
#include "montecarlo/run_status.h"

namespace bisac {

struct PsiCalibrationOptions {
  std::uint64_t trials = 200;
  double p = 0.95;              // the quantile (also the scenario's confidence_p)
  std::uint64_t seed = 1;
  int threads = 2;
  int max_iterations = 20;
  double rel_tolerance = 0.01;  // stop when psi changes by less than 1 %
  // Confidence c in (0, 1) of the coverage's lower bound (SPEC section 3,
  // "Coverage with stated confidence"); unset: the p-quantile (the letter).
  std::optional<double> confidence;
  const std::atomic<int>* stop = nullptr;  // interrupt flag (may be null)
  ProgressMeter* progress = nullptr;       // may be null
  std::string progress_label;              // prefixes the progress stage ("point 2/7 ...")

  bool IsValid(std::string* why) const;
};

struct PsiIteration {
  double psi_in = 0.0;       // psi the episodes ran with
  double quantile = 0.0;     // p-quantile of |dh| / |M|_F on their slots
  double coverage = 0.0;     // P(|dh| <= psi_in |M|_F)
  double coverage_se = 0.0;  // clustered by trial
  // With a confidence: the map's value (SmallestConfidentPsi on these slots),
  // c_hat - z_c se at psi_in, and c_hat(target) - c_hat(psi_in); NaN without.
  double target = std::numeric_limits<double>::quiet_NaN();
  double coverage_lower_bound = std::numeric_limits<double>::quiet_NaN();
  double coverage_gap = std::numeric_limits<double>::quiet_NaN();
};

struct PsiCalibration {
  double psi = 0.0;          // the calibrated psi (psi_in of the last iteration)
  bool converged = false;    // the last iteration changed psi by < tolerance
  double coverage = 0.0;     // of the last iteration
  double coverage_se = 0.0;
  double p = 0.0;
  std::uint64_t trials = 0;
  std::uint64_t slots = 0;   // slots per iteration (trials x (N - 1))
  std::uint64_t seed = 0;
  double rel_tolerance = 0.0;
  std::string histogram;     // the bin layout of the ratio histogram
  std::vector<PsiIteration> iterations;
  // With a confidence (written to JSON only then): c, z_c and the last
  // iteration's c_hat - z_c se at psi.
  std::optional<double> confidence;
  double z = std::numeric_limits<double>::quiet_NaN();
  double coverage_lower_bound = std::numeric_limits<double>::quiet_NaN();

  nlohmann::json ToJson() const;
  // The inverse of ToJson (doubles round-trip exactly through JSON); false
  // with *why when a field is missing or of the wrong type.
  static bool FromJson(const nlohmann::json& j, PsiCalibration* out, std::string* why);
};

// The convergence test's coverage slack with a confidence, as a fraction of
// the margin z_c se (see the header comment).
inline constexpr double kConfidenceGapFraction = 0.1;

// Coverage of psi over trials: each trial's fraction of ratios <= psi is one
// observation; *se (may be null) its standard error over trials.
double TrialCoverage(const std::vector<std::vector<double>>& trial_ratios, double psi,
                     double* se = nullptr);

// The smallest psi (one of the ratios, nudged up by 1e-12 relative so that
// |dh| <= psi |M|_F holds for it in floating point) with TrialCoverage(psi)
// - z se(psi) >= p; *bound (may be null) that lower bound. Needs >= 2 trials
// (else NaN). Always exists: at the largest ratio every trial covers all.
double SmallestConfidentPsi(const std::vector<std::vector<double>>& trial_ratios, double p,
                            double z, double* bound = nullptr);

// Calibrates psi for `scenario` (its psi is the starting value; its
// channel_error_bound must be psi). kInvalid sets *why; kInterrupted (through
// options.stop) leaves *out incomplete.
RunStatus CalibratePsi(const Scenario& scenario, const PsiCalibrationOptions& options,
                       PsiCalibration* out, std::string* why = nullptr);

}  // namespace bisac

#endif  // BISAC_MONTECARLO_PSI_CALIBRATION_H_
