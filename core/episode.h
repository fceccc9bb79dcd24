// One episode of Algorithm 1 (the letter's section III; SPEC sections 2-6):
// for n = 2..N predict the target (eq. 11-12), bound the channel error
// (section 3), let the scheme's planner choose q[n] (section 6, "Planners";
// core/planner.h), draw the delay measurement at the true state and the
// chosen positions, and update the tracker.
//
// Common random numbers: the process noise of slot n and the standard-normal
// measurement draws of slot n come from RandomStream(seed, trial) with fixed
// counters, whatever the scheme, so schemes are scored on the same draws.
#ifndef BISAC_CORE_EPISODE_H_
#define BISAC_CORE_EPISODE_H_

#include <cstdint>
#include <memory>
#include <vector>

#include "core/channel.h"
#include "core/crb.h"
#include "core/ekf.h"
#include "core/geometry.h"
#include "core/measurement.h"
#include "core/planner.h"
#include "core/sca_optimizer.h"
#include "core/scenario.h"
#include "core/scheme.h"

namespace bisac {

// Everything one slot produces. Slot 1 is the start (no measurement).
struct SlotRecord {
  int slot = 1;               // n, 1-based
  double t_s = 0.0;           // (n - 1) dT [s]
  State x_true = State::Zero();     // x[n]
  State x_pred = State::Zero();     // x_hat[n|n-1] (slot 1: x_hat[1])
  Cov4 m_pred = Cov4::Zero();       // M[n|n-1] (slot 1: M[1])
  State x_hat = State::Zero();      // x_hat[n]
  Cov4 m_post = Cov4::Zero();       // M[n]
  UavPair q{Vec2::Zero(), Vec2::Zero()};  // q_m[n]
  double crb_pred_m2 = 0.0;   // CRB at u_hat[n|n-1] for q[n] (eq. 24)
  double crb_true_m2 = 0.0;   // CRB at the true u[n] for q[n] (eq. 19)
  Fim2 fim_true;              // FIM at the true u[n] (the PCRB's E[E^T R^-1 E])
  double snr_db = 0.0;        // on the true channel, f = h_hat/|h_hat| [dB]
  double snr_worst_db = 0.0;  // robust lower bound Pt (|h_hat| - eps)^2 / sigma_c^2 [dB]
  double eps = 0.0;           // channel-error bound used
  double dh_norm = 0.0;       // true |dh| = |h - h_hat|
  double h_hat_norm = 0.0;    // |h_hat|
  int sca_iters = 0;          // the planner's iterations (PlannerSummary)
  int fallbacks = 0;          // the planner's fallbacks (PlannerSummary)
  bool feasible = true;       // the slot's original constraints were all met
  SlotConstraint unmet = SlotConstraint::kNone;  // the one missed most, if any
  double violation_m = 0.0;   // by how much [m] (SlotViolations)
  double solve_us = 0.0;      // planner wall time [us]
  // The scenario's objective at u_hat[n|n-1] and q[n] (SPEC section 5,
  // "Objective"; ObjectiveValue in core/planner.h) [m^2]: crb_pred_m2 for
  // `crb`, trace(((M[n|n-1]_pos)^-1 + P)^-1) for `pcrb`.
  double objective_value = 0.0;
  double nees = 0.0;          // (x - x_hat)^T M^-1 (x - x_hat), slot >= 2
  std::vector<double> crb_history_m2;  // SCA iterates (only when asked)
};

struct EpisodeOptions {
  bool keep_crb_history = false;  // fill SlotRecord::crb_history_m2
};

class Episode {
 public:
  // The planner registered as scheme.planner (core/planner_registry.h);
  // throws std::invalid_argument for a name that is not registered (the
  // command line and the campaign parser check names first).
  Episode(const Scenario& scenario, const SchemeConfig& scheme,
          const EpisodeOptions& options = {});
  // A planner not in the registry; `label` names it in scheme().
  Episode(const Scenario& scenario, std::shared_ptr<const Planner> planner,
          const std::string& label, const EpisodeOptions& options = {});

  // Runs slots 1..N for trial `trial` of campaign seed `seed`.
  std::vector<SlotRecord> Run(std::uint64_t seed, std::uint64_t trial) const;

  // The truth trajectory x[1..N] of (seed, trial): identical for every scheme.
  std::vector<State> Truth(std::uint64_t seed, std::uint64_t trial) const;

  const Scenario& scenario() const { return scenario_; }
  const SchemeConfig& scheme() const { return scheme_; }
  const Planner& planner() const { return *planner_; }

 private:
  Scenario scenario_;
  SchemeConfig scheme_;
  EpisodeOptions options_;
  ChannelModel channel_;
  CrbModel crb_;
  Ekf ekf_;
  std::shared_ptr<const Planner> planner_;
};

}  // namespace bisac

#endif  // BISAC_CORE_EPISODE_H_
