// Posterior Cramer-Rao bound of the target track (Tichavsky, Muravchik,
// Nehorai, IEEE TSP 1998) for the linear-Gaussian motion of SPEC section 2 and
// the per-leg range measurement:
//
//   J[1] = M[1]^-1
//   J[n] = (Q + G J[n-1]^-1 G^T)^-1 + E[E^T R^-1 E]_n          (n >= 2)
//   PCRB_pos[n] = trace of the position block of J[n]^-1        [m^2]
//
// In range units the position block of E^T R^-1 E is exactly the FIM of eq.
// 19-22 at the true state and the slot's UAV positions (SlotRecord::fim_true)
// and its velocity blocks are zero; the expectation is the average over
// Monte Carlo trials (each trial's own UAV positions, which in closed loop
// depend on the trial's measurements: the usual "adaptive-sensor" PCRB).
#ifndef BISAC_MONTECARLO_PCRB_H_
#define BISAC_MONTECARLO_PCRB_H_

#include <vector>

#include "core/crb.h"
#include "core/geometry.h"

namespace bisac {

// mean_fim[i] is E[FIM] at slot n = i + 1; mean_fim[0] (slot 1, no
// measurement) is ignored. Returns PCRB_pos[n] for n = 1..mean_fim.size().
// A non-finite mean FIM entry, or a singular prior (m1 = 0 with a singular
// Q), makes that slot and every later one NaN.
//
// m1 = M[1] is the J[1] = M[1]^-1 (a random start x[1] ~ N(x_hat[1],
// M[1])). m1 = 0 is the bound for a known start (the simulation's x_hat[1] is
// the true x[1], so its early-slot errors come from Q alone): J[2] = Q^-1 + F.
std::vector<double> PcrbPosition(const Cov4& g, const Cov4& q, const Cov4& m1,
                                 const std::vector<Fim2>& mean_fim);

}  // namespace bisac

#endif  // BISAC_MONTECARLO_PCRB_H_
