// `static` (SPEC section 6): q_m[n] = q_m[1] for every n, no optimization.
// Feasibility is the robust SNR closed form at the held UAV-1 (SPEC section
// 4), the same test as at slot 1; mobility holds trivially and the start's
// separation is the scenario's.
#include <cmath>
#include <optional>

#include "core/builtin_planners.h"
#include "core/channel.h"
#include "core/robust_snr.h"

namespace bisac {
namespace {

class StaticPlanner : public Planner {
 public:
  explicit StaticPlanner(const Scenario& s) : channel_(s) {}

  UavPair Plan(const PlannerContext& c, PlannerSummary* summary) const override {
    const Scenario& s = *c.scenario;
    summary->iterations = 0;
    summary->solve_time_us = 0.0;
    summary->feasible = true;
    if (s.snr_threshold_db) {
      const SnrRequirement req = MakeSnrRequirement(channel_, *s.snr_threshold_db);
      const double h_hat_norm = channel_.Vector(c.u_hat, c.previous.q1).norm();
      summary->feasible = RobustSnrClosedForm(h_hat_norm, c.eps, req);
    }
    if (!summary->feasible) {
      SlotProblem p = MakeSlotProblem(c, /*move_uav2=*/false);
      p.move_uav1 = false;
      const SlotEvaluator eval(s, p);
      const SlotViolations v = eval.Violations(c.previous);
      summary->unmet = v.Worst() == SlotConstraint::kNone ? SlotConstraint::kSnr : v.Worst();
      summary->max_violation_m = v.MaxViolation_m();
    }
    return c.previous;
  }

 private:
  ChannelModel channel_;
};

}  // namespace

std::unique_ptr<Planner> MakeStaticPlanner(const Scenario& s) {
  return std::make_unique<StaticPlanner>(s);
}

}  // namespace bisac
