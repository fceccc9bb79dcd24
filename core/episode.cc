#include "core/episode.h"

#include <cmath>
#include <stdexcept>
#include <string>
#include <utility>

#include "core/channel_error.h"
#include "core/planner_registry.h"
#include "core/random.h"
#include "core/robust_snr.h"
#include "core/slot_problem.h"

namespace bisac {
namespace {

std::shared_ptr<const Planner> Registered(const std::string& name, const Scenario& s) {
  std::string why;
  std::shared_ptr<const Planner> planner = CreatePlanner(name, s, &why);
  if (planner == nullptr) throw std::invalid_argument(why);
  return planner;
}

}  // namespace

Episode::Episode(const Scenario& scenario, const SchemeConfig& scheme,
                 const EpisodeOptions& options)
    : Episode(scenario, Registered(scheme.planner, scenario), scheme.planner, options) {}

Episode::Episode(const Scenario& scenario, std::shared_ptr<const Planner> planner,
                 const std::string& label, const EpisodeOptions& options)
    : scenario_(scenario),
      scheme_{label},
      options_(options),
      channel_(scenario),
      crb_(scenario),
      ekf_(scenario),
      planner_(std::move(planner)) {
  if (planner_ == nullptr) throw std::invalid_argument("Episode: planner '" + label + "' is null");
}

std::vector<State> Episode::Truth(std::uint64_t seed,
                                  std::uint64_t trial) const {
  const RandomStream stream(seed, trial);
  const MotionModel& motion = ekf_.motion();
  std::vector<State> x(scenario_.num_slots);
  x[0] = motion.InitialState();
  for (int n = 2; n <= scenario_.num_slots; ++n) {
    // eq. 1-4 with w[n] = sqrt(Q) z, z from the slot's process-noise counter.
    x[n - 1] = motion.Propagate(
        x[n - 2], stream.Normals4(RandomPurpose::kProcessNoise, n));
  }
  return x;
}

std::vector<SlotRecord> Episode::Run(std::uint64_t seed,
                                     std::uint64_t trial) const {
  const Scenario& s = scenario_;
  const RandomStream stream(seed, trial);
  const std::vector<State> truth = Truth(seed, trial);
  const DelayMeasurement& meas = ekf_.measurement();
  const bool robust = planner_->robust();
  std::optional<SnrRequirement> req;
  if (s.snr_threshold_db) req = MakeSnrRequirement(channel_, *s.snr_threshold_db);

  // Slot 1: the start.
  UavPair q = planner_->Start(s);
  Belief post{ekf_.motion().InitialState(), ekf_.motion().InitialCov()};

  std::vector<SlotRecord> out;
  out.reserve(s.num_slots);
  PlannerMemory memory;  // what the planner carries between this run's slots

  auto finish = [&](SlotRecord* r, const Belief& pred) {
    const Vec2 u = PositionOf(r->x_true);
    const Vec2 u_hat = PositionOf(pred.mean);
    r->q = q;
    r->x_pred = pred.mean;
    r->m_pred = pred.cov;
    r->x_hat = post.mean;
    r->m_post = post.cov;
    r->crb_pred_m2 = crb_.Crb(u_hat, q);
    r->objective_value = ObjectiveValue(s, crb_, u_hat, pred.cov, q);
    r->crb_true_m2 = crb_.Crb(u, q);
    r->fim_true = crb_.Fim(u, q);
    // eq. 16-18: h_hat from the prediction, f = h_hat/|h_hat| (E3).
    const CVec h_hat = channel_.Vector(u_hat, q.q1);
    const CVec h = channel_.Vector(u, q.q1);
    r->h_hat_norm = h_hat.norm();
    r->dh_norm = (h - h_hat).norm();
    r->snr_db = ToDb(channel_.Snr(h, Beamformer(h_hat)));
    r->snr_worst_db = ToDb(WorstCaseSnr(r->h_hat_norm, r->eps,
                                        channel_.tx_power_w(),
                                        channel_.comm_noise_w()));
  };

  {
    SlotRecord r;
    r.slot = 1;
    r.t_s = 0.0;
    r.x_true = truth[0];
    r.eps = 0.0;
    finish(&r, post);
    r.feasible = !req || RobustSnrClosedForm(r.h_hat_norm, r.eps, *req);
    out.push_back(std::move(r));
  }

  for (int n = 2; n <= s.num_slots; ++n) {
    SlotRecord r;
    r.slot = n;
    r.t_s = (n - 1) * s.slot_s;
    r.x_true = truth[n - 1];
    const Belief pred = ekf_.Predict(post);  // eq. 11-12
    const Vec2 u_hat = PositionOf(pred.mean);

    // SPEC section 3: the channel-error bound for this slot.
    if (!robust) {
      r.eps = 0.0;
    } else if (s.channel_error_bound == ChannelErrorBound::kPsi) {
      r.eps = EpsFromPsi(s.psi, pred.cov);
    } else {
      r.eps = EpsPerSlot(channel_, u_hat, pred.cov.topLeftCorner<2, 2>(), q.q1,
                         s.confidence_p, stream, static_cast<std::uint64_t>(n));
    }

    // SPEC section 6: the planner chooses q[n].
    PlannerContext context;
    context.slot = n;
    context.u_hat = u_hat;
    context.m_pred = pred.cov;
    context.eps = r.eps;
    context.previous = q;
    context.scenario = &s;
    context.trial = trial;
    context.x_pred = pred.mean;
    context.memory = &memory;
    PlannerSummary summary;
    q = planner_->Plan(context, &summary);
    r.sca_iters = summary.iterations;
    r.fallbacks = summary.fallbacks;
    r.solve_us = summary.solve_time_us;
    r.feasible = summary.feasible;
    r.unmet = summary.unmet;
    r.violation_m = summary.max_violation_m;
    if (options_.keep_crb_history) r.crb_history_m2 = std::move(summary.crb_history_m2);

    // eq. 8: delays at the true state and the chosen positions; noise at the
    // true ranges (range units: rho = d + sqrt(c^2 sigma_tau^2) z).
    const Eigen::Vector4d z = stream.Normals4(RandomPurpose::kMeasurementNoise, n);
    const Meas rho_true = meas.Ranges_m(r.x_true, q);
    const Eigen::Matrix2d r_true = meas.RangeCov_m2(PositionOf(r.x_true), q);
    const Meas y(rho_true[0] + std::sqrt(r_true(0, 0)) * z[0],
                 rho_true[1] + std::sqrt(r_true(1, 1)) * z[1]);
    post = ekf_.Update(pred, y, q);  // eq. 13-15
    finish(&r, pred);
    r.nees = Nees(r.x_true, post);
    out.push_back(std::move(r));
  }
  return out;
}

}  // namespace bisac
