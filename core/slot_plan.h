// What the SCA optimizes at a slot (SPEC section 5, "Infeasibility policy"):
// which UAVs move, where the held ones stay, which original constraints the
// iterations enforce, and a point meeting all of those. An infeasibility
// policy (least_violation_plan.h) decides it before Algorithm 1 starts.
#ifndef BISAC_CORE_SLOT_PLAN_H_
#define BISAC_CORE_SLOT_PLAN_H_

#include <array>
#include <limits>

#include "core/measurement.h"

namespace bisac {

struct SlotPlan {
  std::array<bool, 2> free{false, false};  // optimized by SCA (UAV-1, UAV-2)
  UavPair fixed;                 // positions of the UAVs that are held [m]
  bool enforce_separation = false;
  bool enforce_snr = false;
  bool has_constructive = false;
  UavPair constructive;          // a point meeting every enforced constraint [m]
  // The robust SNR constraint cannot be met: UAV-1 is held at the point of
  // least SNR violation, fixed.q1 (what infeasible_policy.h may relax).
  bool snr_held = false;
  // With the SNR constraint enforced (enforce_snr): the horizontal distance
  // to u_hat at which UAV-1 reaches the largest |h_hat| this slot
  // (BestReachableDistance_m, least_violation_plan.h), which the relaxed
  // policy reads; NaN where not computed [m].
  double best_snr_distance_m = std::numeric_limits<double>::quiet_NaN();

  int NumFree() const { return (free[0] ? 1 : 0) + (free[1] ? 1 : 0); }
};

}  // namespace bisac

#endif  // BISAC_CORE_SLOT_PLAN_H_
