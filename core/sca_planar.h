// The one-UAV subproblem (num_vars = 2, every constraint on block 0) in
// closed form at its faces and vertices (sca_subproblem.h): where one
// half-plane binds, or two constraints bind together (two circles, a circle
// and a line, two lines), the minimizer is a point of that set, and the
// multipliers follow from stationarity,
//
//   g + B (x - x^k) = sum_j y_j grad s_j(x)        (a 2 x 2 system at a vertex)
//
// The subproblem is strictly convex, so exactly one of these candidates (or
// the unconstrained minimizer, or a single disc's closed form, which
// SolveSubproblem tries first) is its KKT point; the caller scores each by
// the KKT residual. Replaces the semismooth Newton solve where the robust-SNR
// disc and the mobility disc of UAV-1 bind together (the lens of two
// circles), which dominated the subproblem's cost at gamma_c >= 35 dB.
#ifndef BISAC_CORE_SCA_PLANAR_H_
#define BISAC_CORE_SCA_PLANAR_H_

#include "core/sca_subproblem.h"

namespace bisac {

// The most candidates PlanarCandidates writes: one per half-plane (2) and
// two per pair of constraints (5 constraints: 10 pairs).
inline constexpr int kMaxPlanarCandidates = 2 + 2 * 10;

// Writes to out[0..n) the candidate KKT points (x, y) of a subproblem with
// num_vars = 2: each half-plane alone binding (x = x_u + y B^-1 a, x_u the
// unconstrained minimizer), then each pair binding at each of its
// intersection points, with y >= 0 from stationarity; candidates with a
// negative multiplier or a non-finite entry are left out. Returns n (0 for
// num_vars != 2).
int PlanarCandidates(const ConvexSubproblem& p, const Vec4& x_u, KktVector* out);

}  // namespace bisac

#endif  // BISAC_CORE_SCA_PLANAR_H_
