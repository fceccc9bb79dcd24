// A user's planner, in one file, against an installed bisac (docs/extending.md,
// "Add your own planner"): `toward_target`, its registration, and a main that
// is the whole `bisac` command line. Built by this folder's CMakeLists.txt
// (find_package(bisac), links bisac::cli), the program accepts every
// subcommand and scheme of `bisac`, plus `toward_target`:
//
//   bisac_toward_target episode --scheme toward_target --trace t.csv
//   bisac_toward_target run campaign.toml   # schemes = ["toward_target", "maneuverable"]
//
// Each UAV flies straight toward the predicted target and stops on the circle
// of horizontal radius H_m about it (a slant angle of 45 degrees), at most
// Vmax dT per slot; UAV-1 stays inside the robust SNR disc when it is on its
// way in. It is deliberately naive: it shows the interface, not a good policy.
// Everything it needs is public: PlannerContext in, q[n] and a PlannerSummary
// out; SlotEvaluator checks the slot's original constraints (SPEC section 5)
// so the trace is honest.
#include <algorithm>
#include <memory>

#include <bisac/core/planner.h>
#include <bisac/core/planner_registry.h>
#include <bisac/core/slot_problem.h>
#include <bisac/montecarlo/cli/command_line.h>

namespace {

class TowardTargetPlanner : public bisac::Planner {
 public:
  bisac::UavPair Plan(const bisac::PlannerContext& c,
                      bisac::PlannerSummary* summary) const override {
    const bisac::Scenario& s = *c.scenario;
    const double step_m = s.max_speed_mps * s.slot_s;  // Vmax dT
    auto approach = [&](const bisac::Vec2& p, double radius_m) {
      const bisac::Vec2 d = c.u_hat - p;
      const double gap_m = d.norm() - radius_m;  // > 0: still outside the circle
      if (d.norm() == 0.0 || gap_m <= 0.0) return p;
      return bisac::Vec2(p + std::min(step_m, gap_m) / d.norm() * d);
    };
    const bisac::UavPair q{approach(c.previous.q1, s.altitude1_m),
                           approach(c.previous.q2, s.altitude2_m)};
    // Report what the slot's original constraints say about q.
    const bisac::SlotEvaluator eval(s, bisac::MakeSlotProblem(c, /*move_uav2=*/true));
    const bisac::SlotViolations v = eval.Violations(q);
    summary->feasible = eval.IsFeasible(q);
    summary->unmet = summary->feasible ? bisac::SlotConstraint::kNone : v.Worst();
    summary->max_violation_m = v.MaxViolation_m();
    return q;
  }
};

std::unique_ptr<bisac::Planner> MakeTowardTarget(const bisac::Scenario&) {
  return std::make_unique<TowardTargetPlanner>();
}

}  // namespace

// The registration line: the name campaigns and `--scheme` use. It runs at
// static initialization, before main, because this file is part of the
// executable itself.
BISAC_REGISTER_PLANNER(toward_target, "fly toward u_hat, stop at radius H", MakeTowardTarget);

// The whole `bisac` command line, which now knows toward_target too.
int main(int argc, char** argv) { return bisac::RunCommandLine(argc, argv); }
