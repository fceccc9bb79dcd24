#include "montecarlo/episode_command.h"

#include <algorithm>
#include <cmath>

#include <fmt/format.h>

#include "core/planner_registry.h"

namespace bisac {

bool ParseSchemeArgs(const std::string& scheme_text, const std::string& fixed_text,
                     SchemeConfig* scheme, std::string* why) {
  if (fixed_text != "f1" && fixed_text != "f2") {
    *why = "--fixed = '" + fixed_text + "': must be f1 or f2";
    return false;
  }
  // `--scheme semi_dynamic --fixed f1` names the planner semi_dynamic_f1.
  scheme->planner = scheme_text == "semi_dynamic" ? scheme_text + "_" + fixed_text : scheme_text;
  if (FindPlanner(scheme->planner) == nullptr) {
    *why = "--scheme = '" + scheme_text + "': must be semi_dynamic or one of " +
           fmt::format("{}", fmt::join(PlannerNames(), ", "));
    return false;
  }
  return true;
}

std::string EpisodeCsvHeader() {
  return "slot,t_s,x_m,y_m,vx_mps,vy_mps,xpred_m,ypred_m,mpred_fro,xhat_m,"
         "yhat_m,vxhat_mps,vyhat_mps,q1x_m,q1y_m,q2x_m,q2y_m,crb_pred_m2,"
         "crb_true_m2,snr_db,snr_worst_db,eps,dh_norm,sca_iters,feasible,"
         "solve_us,nees,h_hat_norm,unmet_constraint,violation_m,mpp_xx_m2,"
         "mpp_xy_m2,mpp_yy_m2,objective_value\n";
}

std::string EpisodeCsv(const std::vector<SlotRecord>& slots) {
  std::string out = EpisodeCsvHeader();
  for (const SlotRecord& r : slots) {
    fmt::format_to(
        std::back_inserter(out),
        "{},{:.17g},{:.17g},{:.17g},{:.17g},{:.17g},{:.17g},{:.17g},{:.17g},"
        "{:.17g},{:.17g},{:.17g},{:.17g},{:.17g},{:.17g},{:.17g},{:.17g},"
        "{:.17g},{:.17g},{:.17g},{:.17g},{:.17g},{:.17g},{},{},{:.3f},{:.17g},"
        "{:.17g},{},{:.17g},{:.17g},{:.17g},{:.17g},{:.17g}\n",
        r.slot, r.t_s, r.x_true[0], r.x_true[1], r.x_true[2], r.x_true[3],
        r.x_pred[0], r.x_pred[1], r.m_pred.norm(), r.x_hat[0], r.x_hat[1],
        r.x_hat[2], r.x_hat[3], r.q.q1.x(), r.q.q1.y(), r.q.q2.x(), r.q.q2.y(),
        r.crb_pred_m2, r.crb_true_m2, r.snr_db, r.snr_worst_db, r.eps,
        r.dh_norm, r.sca_iters, r.feasible ? 1 : 0, r.solve_us, r.nees,
        r.h_hat_norm, ToString(r.unmet), r.violation_m, r.m_pred(0, 0),
        r.m_pred(0, 1), r.m_pred(1, 1), r.objective_value);
  }
  return out;
}

std::string EpisodeSummaryText(const SchemeConfig& scheme,
                               const std::vector<SlotRecord>& slots) {
  double crb_sum = 0.0, err2_sum = 0.0, iters = 0.0, us = 0.0;
  double snr_min = INFINITY;
  int infeasible = 0, n = 0;
  for (const SlotRecord& r : slots) {
    if (r.slot < 2) continue;
    ++n;
    crb_sum += r.crb_true_m2;
    err2_sum += (PositionOf(r.x_true) - PositionOf(r.x_hat)).squaredNorm();
    iters += r.sca_iters;
    us += r.solve_us;
    snr_min = std::min(snr_min, r.snr_db);
    if (!r.feasible) ++infeasible;
  }
  const double k = std::max(n, 1);
  return fmt::format(
      "{}: slots 2..{}: mean CRB(u) {:.6g} m^2, position RMSE {:.4g} m, "
      "min SNR {:.2f} dB, mean SCA iterations {:.2f}, mean solve {:.1f} us, "
      "infeasible slots {}\n",
      scheme.Label(), slots.empty() ? 0 : slots.back().slot, crb_sum / k,
      std::sqrt(err2_sum / k), snr_min, iters / k, us / k, infeasible);
}

std::string ConvergenceCsv(const Scenario& base, const std::vector<double>& pt_dbm,
                           int slot, std::uint64_t seed, std::uint64_t trial) {
  std::string out = "tx_power_dbm,iteration,crb_m2\n";
  for (double pt : pt_dbm) {
    Scenario s = base;
    s.tx_power_dbm = pt;
    s.num_slots = std::max(slot, 2);
    EpisodeOptions options;
    options.keep_crb_history = true;
    const Episode episode(s, SchemeConfig{"maneuverable"}, options);
    const std::vector<SlotRecord> slots = episode.Run(seed, trial);
    const std::vector<double>& history = slots[slot - 1].crb_history_m2;
    for (std::size_t k = 0; k < history.size(); ++k) {
      fmt::format_to(std::back_inserter(out), "{:.17g},{},{:.17g}\n", pt, k, history[k]);
    }
  }
  return out;
}

}  // namespace bisac
