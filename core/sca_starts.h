// Starts of Algorithm 1 and the basin check between runs (SPEC section 5).
//
// q^0 = the previous positions. A singular or near-singular q^0 (objective
// +inf, or |grad log f| L > 1e6: the 1/cross^2 barrier of a UAV over u_hat
// or of a collinear geometry, which a majorizer escapes only by a constant
// factor per iteration) is replaced by the best of 12 nearby points
// (LeaveSingularStart). After the run from q^0, the proximal scheme checks
// for a better basin by objective evaluations alone (a few ns each, no
// subproblem): deterministic samples of the feasible set (rings of the
// mobility discs) are scored, and a restart is paid for only from a sample
// that beats the run's result, or, when that run stopped at k_max without
// converging, from the best samples. With the slot's screen model (A = 0)
// one UAV's samples are first scored together by CrbModel::CrbOneMoving
// (one division each); only those its slightly looser bar lets pass are
// decided by the exact objective, so the starts are those of the exact
// check.
#ifndef BISAC_CORE_SCA_STARTS_H_
#define BISAC_CORE_SCA_STARTS_H_

#include <vector>

#include "core/sca_slot.h"

namespace bisac {

// True at a singular or near-singular point (see above).
bool NearSingular(double f, const Vec4& J_f_x);

// The best of 12 nearby points of *q (0.001, 0.01, 0.1 L along and across
// the line of sight), repaired onto the enforced constraints; false (and *q
// unchanged) when none has a finite, lower objective.
bool LeaveSingularStart(const ScaSlot& slot, UavPair* q);

// Up to max_starts restart points, best objective first (see above).
std::vector<UavPair> RestartCandidates(const ScaSlot& slot, const UavPair& incumbent,
                                       double incumbent_f, bool incumbent_converged,
                                       double rel_tolerance, int max_starts);

}  // namespace bisac

#endif  // BISAC_CORE_SCA_STARTS_H_
