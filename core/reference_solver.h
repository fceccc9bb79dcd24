// A reference solver for the per-slot problem (SPEC section 5; eq. 23a-d at
// u_hat): exhaustive search of the feasible set, used by tests and
// benchmarks to certify the SCA's answers. It shares no code with the SCA
// (sca_optimizer.cc, slot_problem.cc); objective and constraints are
// evaluated here from CrbModel, ChannelModel and ComputeRobustDisc only. The
// objective is the slot's: CrbModel::Pcrb with the problem's
// prior_information (the CRB when it is zero).
//
// Method: a polar grid over each movable UAV's mobility disc (center plus
// rings i = 1..N of 8 i points: 441 points for N = 10), points on the SNR
// circle and on the separation circle (around a held partner) inside the
// disc, and, for two movable UAVs, the product of the two grids. The best
// few distinct feasible points are then refined by a shrinking local grid
// (5 points per coordinate, the step halved when no grid point improves);
// grid points violating a constraint are first projected radially onto the
// violated constraints' boundaries, so the refinement also walks along
// active boundaries that are not aligned with the grid.
#ifndef BISAC_CORE_REFERENCE_SOLVER_H_
#define BISAC_CORE_REFERENCE_SOLVER_H_

#include <limits>
#include <string>

#include "core/channel.h"
#include "core/crb.h"
#include "core/geometry.h"
#include "core/measurement.h"
#include "core/scenario.h"
#include "core/slot_problem.h"

namespace bisac {

struct ReferenceOptions {
  int coarse_rings = 10;           // N: rings of the coarse polar grid per disc
  int boundary_points = 180;       // points on each SNR / separation circle
  int num_candidates = 6;          // distinct coarse points refined
  double final_step_m = 1e-7;      // stop refining below this local grid step
  int max_refine_levels = 200;     // cap on local-grid passes per candidate
  // Feasibility tolerance of the reference (relative), stricter than the
  // contract's 1e-9 so that a certified SCA point is compared fairly.
  double rel_tolerance = 1e-12;

  bool IsValid(std::string* why) const;
};

struct ReferenceResult {
  bool found = false;  // a feasible point was found
  UavPair q{Vec2::Zero(), Vec2::Zero()};
  double crb_m2 = std::numeric_limits<double>::infinity();
  long long evaluations = 0;   // CRB evaluations
  double solve_time_us = 0.0;
};

class ReferenceSolver {
 public:
  explicit ReferenceSolver(const Scenario& scenario,
                           const ReferenceOptions& options = ReferenceOptions());

  // The best feasible point found (found = false when no sampled or repaired
  // point meets every constraint).
  ReferenceResult Solve(const SlotProblem& problem) const;

 private:
  CrbModel crb_;
  ChannelModel channel_;
  LosAngle los_angle_;
  ReferenceOptions options_;
};

}  // namespace bisac

#endif  // BISAC_CORE_REFERENCE_SOLVER_H_
