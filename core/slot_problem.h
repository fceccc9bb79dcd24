// The per-slot trajectory problem (SPEC section 5; the letter's Problem 1,
// eq. 23a-d, with erratum E8, and eq. 24-27 at the predicted location):
//
//   minimize   CRB(u_hat; q1, q2)
//   subject to |q_m - p_m| <= Vmax dT            (m = 1, 2; eq. 23c, E8)
//              |q1 - q2| >= d_min                (eq. 23d)
//              robust SNR (SPEC section 4)       (eq. 23b), unless gamma_c is off
//
// A UAV that does not move (semi-dynamic UAV-2) is held at its previous position.
#ifndef BISAC_CORE_SLOT_PROBLEM_H_
#define BISAC_CORE_SLOT_PROBLEM_H_

#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "core/channel.h"
#include "core/crb.h"
#include "core/geometry.h"
#include "core/measurement.h"
#include "core/robust_snr.h"
#include "core/scenario.h"

namespace bisac {

struct SlotProblem {
  Vec2 u_hat = Vec2::Zero();     // u_hat[n|n-1] [m]
  UavPair previous{Vec2::Zero(), Vec2::Zero()};  // p_m = q_m[n-1] [m]
  bool move_uav1 = true;         // UAV-1 is optimized
  bool move_uav2 = true;         // UAV-2 is optimized (false: held at p_2)
  double eps = 0.0;              // channel-error bound epsilon_n
  std::optional<double> snr_threshold_db;  // gamma_c [dB]; nullopt: off
  double max_step_m = 10.0;      // Vmax dT [m]
  double min_separation_m = 40.0;  // d_min [m]
  // Prior information A = (M[n|n-1]_pos)^-1 of the objective
  // trace((A + P(u_hat; q))^-1) (SPEC section 5, "Objective", `pcrb`)
  // [1/m^2]. Zero (the default) is the letter's CRB, eq. 24. Symmetric
  // positive semi-definite.
  Mat2 prior_information = Mat2::Zero();
};

// Which original constraint a point violates most.
enum class SlotConstraint { kNone, kMobility1, kMobility2, kSeparation, kSnr };
std::string_view ToString(SlotConstraint c);

// True when every field is finite and in range (max_step_m, min_separation_m,
// eps >= 0; prior_information finite, symmetric and positive semi-definite). Otherwise, when why is not null, sets it to one line naming the
// field, e.g. "eps = -1: must be >= 0".
bool IsValid(const SlotProblem& p, std::string* why);

// The relative tolerance to which a returned point must meet the original
// constraints (SPEC section 5), e.g. |q_m - p_m| <= max_step (1 + 1e-9).
inline constexpr double kSlotFeasibilityRelTol = 1e-9;

// Violations of the ORIGINAL (not linearized) constraints at a point, each in
// metres and >= 0 (0: met exactly).
struct SlotViolations {
  double mobility1_m = 0.0;   // max(0, |q1 - p1| - Vmax dT); |q1 - p1| if UAV-1 is held
  double mobility2_m = 0.0;   // the same for UAV-2
  double separation_m = 0.0;  // max(0, d_min - |q1 - q2|)
  // Distance from |q1 - u_hat| to the nearest horizontal distance meeting the
  // robust SNR constraint: max(0, |q1 - u_hat| - r_max) when the feasible set
  // is the disc; |q1 - u_hat| when no distance meets it (unreachable).
  double snr_m = 0.0;
  // The robust SNR condition itself (SPEC section 4): the disc test when the
  // set is a disc, else the gain test |h_hat| >= eps + sqrt(gamma_c sigma_c^2/Pt)
  // (both to the tolerance of Feasible()). True when gamma_c is off.
  bool snr_met = true;
  // Worst-case SNR minus gamma_c [dB] (SPEC section 4; +inf when gamma_c is off).
  double snr_margin_db = 0.0;

  // Largest of the metre violations.
  double MaxViolation_m() const;
  // The constraint with the largest violation (kSnr when only snr_met fails),
  // kNone when all are zero and snr_met.
  SlotConstraint Worst() const;
};

// The part of every slot's evaluation that depends on the scenario only: the
// CRB model (eq. 19-22), the channel (eq. 5-6), the LoS angle convention and
// the robust-SNR requirement at the scenario's gamma_c (SPEC section 4). Built
// once per scenario (ScaOptimizer holds one) and shared by the SlotEvaluators
// of its slots, so a slot pays for none of their dB -> linear conversions.
class SlotModel {
 public:
  explicit SlotModel(const Scenario& scenario);

  const CrbModel& crb() const { return crb_; }
  const ChannelModel& channel() const { return channel_; }
  LosAngle los_angle() const { return los_angle_; }
  // MakeSnrRequirement(channel(), gamma_c_db), bit-identical; at the
  // scenario's gamma_c the value computed once here.
  SnrRequirement Requirement(double gamma_c_db) const {
    return scenario_gamma_c_db_ == gamma_c_db ? scenario_req_
                                              : MakeSnrRequirement(channel_, gamma_c_db);
  }

 private:
  CrbModel crb_;
  ChannelModel channel_;
  LosAngle los_angle_;
  std::optional<double> scenario_gamma_c_db_;  // the scenario's snr_threshold_db
  SnrRequirement scenario_req_;                // at it (when on)
};

// How far a SlotEvaluator locates the boundary of the robust-SNR disc.
enum class SnrDiscExtent {
  kFull,         // always (ComputeRobustDisc)
  // Only where UAV-1 can reach it this slot (ComputeRobustDiscWithin): where
  // the constraint holds at every distance UAV-1 can reach, the disc is
  // truncated just beyond that reach (disc().truncated). ScaOptimizer's own
  // evaluators: at most one gain evaluation instead of the boundary's ~3.
  kWithinReach,
};

// Evaluates the original constraints and the CRB objective of one slot
// problem (eq. 23a-d at u_hat, eq. 24-27). Construct once per slot: it
// computes the robust-SNR disc (ComputeRobustDisc) and, when the feasible set
// is not a disc, the feasible intervals of the horizontal distance.
//
// With SnrDiscExtent::kWithinReach and a truncated disc, every result below
// is that of the truncated disc: exact at every position UAV-1 can take this
// slot (within its mobility disc, to 1e-6 relative beyond it), where the
// constraint holds; beyond that reach (a point violating mobility) snr_m is
// measured to the truncation, an overstatement.
class SlotEvaluator {
 public:
  SlotEvaluator(const Scenario& scenario, const SlotProblem& problem);
  // The same evaluator (bit-identical in every result) from the scenario's
  // shared constants: what ScaOptimizer builds at every slot (with kWithinReach).
  SlotEvaluator(const SlotModel& model, const SlotProblem& problem,
                SnrDiscExtent extent = SnrDiscExtent::kFull);

  const SlotProblem& problem() const { return problem_; }
  const ChannelModel& channel() const { return channel_; }

  // The slot objective trace((A + P(u_hat; q))^-1) [m^2], A the problem's
  // prior_information (SPEC section 5, "Objective"; A = 0: CRB(u_hat; q1, q2),
  // eq. 24-27, bit-identical to CrbModel::Crb), +inf at singular geometries,
  // with the analytic gradients (NaN where the objective is infinite).
  double Crb(const UavPair& q, Vec2* J_crb_q1 = nullptr,
             Vec2* J_crb_q2 = nullptr) const {
    return crb_.Pcrb(problem_.u_hat, q, problem_.prior_information, J_crb_q1, J_crb_q2);
  }
  // The same with its gradient and exact Hessian over q = (q1, q2)
  // (CrbModel::PcrbHessian; H only for the UAVs marked in free).
  double CrbHessian(const UavPair& q, Vec4* J_crb_q, Mat4* H_crb_q,
                    std::array<bool, 2> free = {true, true}) const {
    return crb_.PcrbHessian(problem_.u_hat, q, problem_.prior_information, J_crb_q,
                            H_crb_q, free);
  }

  SlotViolations Violations(const UavPair& q) const;
  // Violations(q) without snr_margin_db, which is left NaN (it costs a log10
  // and the channel gain): what the optimizer's summary needs at every slot.
  SlotViolations ViolationsWithoutMargin(const UavPair& q) const;

  // All original constraints met to relative tolerance rel_tol: mobility
  // |q_m - p_m| <= max_step (1 + rel_tol) (a held UAV: |q_m - p_m| <= rel_tol
  // max(1, |p_m|)), separation |q1 - q2| >= d_min (1 - rel_tol), SNR disc
  // |q1 - u_hat| <= r_max (1 + rel_tol) or gain |h_hat| >= a (1 - rel_tol).
  bool IsFeasible(const UavPair& q,
                  double rel_tol = kSlotFeasibilityRelTol) const;

  // The robust SNR constraint: whether gamma_c is on, and its disc.
  bool snr_on() const { return snr_on_; }
  const RobustDisc& disc() const { return disc_; }
  // Required |h_hat| = eps + sqrt(gamma_c sigma_c^2 / Pt) (0 when off).
  double required_channel_norm() const { return required_norm_; }
  // Horizontal distances r = |q1 - u_hat| meeting the robust constraint, as
  // sorted disjoint closed intervals [lo, hi] [m] (hi may be +inf). With the
  // disc: {[0, r_max]}; unreachable: empty; off: {[0, +inf]}. Valid while
  // the evaluator lives.
  std::span<const std::pair<double, double>> snr_intervals_m() const {
    if (!intervals_.empty()) return intervals_;
    return {&single_interval_, num_single_};
  }
  // |h_hat| at horizontal distance r from u_hat.
  double ChannelNorm(double r_m) const;

  // Distance from r to the nearest feasible horizontal distance [m]
  // (|q1 - u_hat| = r); +inf would mean none exists: returns r then.
  double SnrDistanceViolation_m(double r_m) const;

 private:
  SlotProblem problem_;
  CrbModel crb_;
  ChannelModel channel_;
  bool snr_on_ = false;
  SnrRequirement req_;
  RobustDisc disc_;
  double required_norm_ = 0.0;
  // The feasible distances: the disc's (or off's) single interval in place
  // (no heap allocation per slot), a set that is not a disc in intervals_.
  std::pair<double, double> single_interval_{0.0, 0.0};
  std::size_t num_single_ = 0;
  std::vector<std::pair<double, double>> intervals_;
};

}  // namespace bisac

#endif  // BISAC_CORE_SLOT_PROBLEM_H_
