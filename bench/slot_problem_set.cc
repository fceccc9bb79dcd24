#include "bench/slot_problem_set.h"

#include <cmath>
#include <sstream>

#include "core/channel.h"
#include "core/measurement.h"
#include "core/planner.h"
#include "core/planner_registry.h"
#include "core/robust_snr.h"

namespace bisac::bench {

DrawSpec DrawSpec::PeerDefault() {
  DrawSpec d;
  d.sources = {
      {SchemeConfig{"semi_dynamic_f1"}, {0}},
      {SchemeConfig{"semi_dynamic_f2"}, {1}},
      {SchemeConfig{"maneuverable"}, {0, 1}},
  };
  return d;
}

DrawSpec DrawSpec::Micro() {
  DrawSpec d;
  d.sources = {
      {SchemeConfig{"semi_dynamic_f1"}, {0}},
      {SchemeConfig{"maneuverable"}, {0}},
  };
  return d;
}

std::string GammaLabel(const std::optional<double>& gamma_db) {
  if (!gamma_db) return "off";
  std::ostringstream os;
  os << *gamma_db;
  return os.str();
}

std::vector<DrawnProblem> DrawSlotProblems(const Scenario& base,
                                           const DrawSpec& spec) {
  std::vector<DrawnProblem> out;
  for (const auto& gamma : spec.gammas_db) {
    Scenario s = base;
    s.snr_threshold_db = gamma;
    for (const auto& src : spec.sources) {
      const Episode episode(s, src.scheme);
      for (const std::uint64_t trial : src.trials) {
        const std::vector<SlotRecord> rec = episode.Run(spec.seed, trial);
        for (std::size_t i = 1; i < rec.size(); ++i) {
          DrawnProblem d;
          PlannerContext context;
          context.slot = rec[i].slot;
          context.u_hat = PositionOf(rec[i].x_pred);
          context.m_pred = rec[i].m_pred;
          context.eps = rec[i].eps;
          context.previous = rec[i - 1].q;
          context.scenario = &s;
          // A planner holding UAV-2 at a named placement moves UAV-1 only.
          const PlannerInfo* info = FindPlanner(src.scheme.planner);
          d.problem = MakeSlotProblem(context, info == nullptr || info->fixed == "none");
          d.scheme = src.scheme.Label();
          d.gamma = GammaLabel(gamma);
          d.seed = spec.seed;
          d.trial = trial;
          d.slot = rec[i].slot;
          d.episode_q = rec[i].q;
          out.push_back(std::move(d));
        }
      }
    }
  }
  return out;
}

nlohmann::json ToJson(const Scenario& s, const std::vector<DrawnProblem>& problems) {
  using nlohmann::json;
  const ChannelModel channel(s);
  const DelayMeasurement meas(s);
  json j;
  j["format"] = "bisac slot problems v1";
  j["scenario"] = {
      {"altitude1_m", s.altitude1_m},
      {"altitude2_m", s.altitude2_m},
      {"kappa_per_m2", meas.kappa()},  // range variance = d^4 / kappa
      {"num_tx_antennas", s.num_tx_antennas},
      {"tx_power_w", channel.tx_power_w()},
      {"comm_noise_w", channel.comm_noise_w()},
      {"beta0", DbToLinear(s.beta0_db)},
      {"path_loss_exponent", s.path_loss_exponent},
      {"nlos_factor", s.nlos_factor},
      {"los_e1", s.los_e1},
      {"los_e2", s.los_e2},
      {"los_angle", std::string(ToString(s.los_angle))},
      {"sca_max_iterations", s.sca_max_iterations},
      {"sca_rel_tolerance", s.sca_rel_tolerance},
      {"psi", s.psi},
  };
  json arr = json::array();
  for (std::size_t i = 0; i < problems.size(); ++i) {
    const DrawnProblem& d = problems[i];
    const SlotProblem& p = d.problem;
    json e;
    e["index"] = i;
    e["scheme"] = d.scheme;
    e["gamma"] = d.gamma;
    e["seed"] = d.seed;
    e["trial"] = d.trial;
    e["slot"] = d.slot;
    e["u_hat"] = {p.u_hat.x(), p.u_hat.y()};
    e["p1"] = {p.previous.q1.x(), p.previous.q1.y()};
    e["p2"] = {p.previous.q2.x(), p.previous.q2.y()};
    e["move_uav1"] = p.move_uav1;
    e["move_uav2"] = p.move_uav2;
    e["eps"] = p.eps;
    e["max_step_m"] = p.max_step_m;
    e["min_separation_m"] = p.min_separation_m;
    if (p.snr_threshold_db) {
      e["gamma_c_db"] = *p.snr_threshold_db;
      const SnrRequirement req = MakeSnrRequirement(channel, *p.snr_threshold_db);
      const RobustDisc disc = ComputeRobustDisc(channel, s.los_angle, p.eps, req);
      e["required_worst_gain"] = req.RequiredWorstGain();  // t = gamma_c sigma^2 / Pt
      e["snr_disc"] = {{"is_disc", disc.is_disc},
                       {"reachable", disc.reachable},
                       {"r_max_m", std::isfinite(disc.r_max_m) ? json(disc.r_max_m)
                                                               : json("inf")}};
    } else {
      e["gamma_c_db"] = nullptr;
    }
    arr.push_back(std::move(e));
  }
  j["problems"] = std::move(arr);
  return j;
}

}  // namespace bisac::bench
