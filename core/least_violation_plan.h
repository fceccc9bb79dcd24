// The infeasibility policy `least_violation` (SPEC section 5): a closed-form
// analysis, before Algorithm 1 starts, of whether the slot's constraints can
// all be met, and what is optimized when they cannot.
//
// Priorities: mobility (physical, always met), then separation (safety),
// then SNR (service).
//  * If even the largest reachable separation |p1 - p2| + 2 Vmax dT is below
//    d_min, both UAVs fly apart at full step (the unique least-violation
//    point); nothing is optimized.
//  * If separation can be met but not the SNR constraint, UAV-1 is held at
//    the point of least SNR violation among those that keep separation
//    possible (closed form: the nearest point to u_hat of the mobility disc
//    minus the exclusion disc around p2 of radius d_min - Vmax dT) and
//    UAV-2 is optimized by SCA.
//  * Otherwise every movable UAV is optimized with every constraint enforced.
#ifndef BISAC_CORE_LEAST_VIOLATION_PLAN_H_
#define BISAC_CORE_LEAST_VIOLATION_PLAN_H_

#include "core/slot_plan.h"
#include "core/slot_problem.h"

namespace bisac {

SlotPlan LeastViolationPlan(const SlotEvaluator& evaluator);

// The horizontal distance to u_hat [m] at which UAV-1 reaches the largest
// |h_hat| over the set LeastViolationPlan searches (its mobility disc minus
// the exclusion disc around UAV-2 that keeps separation possible): the
// nearest reachable distance when the feasible set is a disc (|h_hat|(d)
// decreasing), else the better of the nearest and the farthest.
double BestReachableDistance_m(const SlotEvaluator& evaluator);

// v / |v|, else fallback / |fallback|, else (1, 0).
Vec2 UnitOr(const Vec2& v, const Vec2& fallback);

}  // namespace bisac

#endif  // BISAC_CORE_LEAST_VIOLATION_PLAN_H_
