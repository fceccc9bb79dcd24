// One slot seen by the SCA (SPEC section 5): the plan's free UAVs in scaled
// coordinates x = (q_free - p_free) / L, L = Vmax dT (so every mobility disc
// is the unit disc), the objective in those units, the constraints the plan
// enforces (checked, repaired to rounding and linearized at an iterate:
// eq. 23c exact, eq. 35, SPEC section 4).
#ifndef BISAC_CORE_SCA_SLOT_H_
#define BISAC_CORE_SCA_SLOT_H_

#include <array>

#include "core/sca_subproblem.h"
#include "core/slot_plan.h"
#include "core/slot_problem.h"

namespace bisac {

// Iterates must meet every enforced constraint to this relative tolerance
// (much tighter than the contract's kSlotFeasibilityRelTol = 1e-9).
inline constexpr double kScaAcceptRelTol = 1e-11;

class ScaSlot {
 public:
  // screen_model, when not null, is the CRB model of the scenario the
  // evaluator was built from (CrbModel(scenario), as SlotEvaluator builds its
  // own): the basin check screens its samples with CrbModel::CrbOneMoving
  // (sca_starts.h) and falls back to the evaluator's objective when the two
  // do not agree at the incumbent or the objective has prior information.
  ScaSlot(const SlotEvaluator& evaluator, const SlotPlan& plan,
          const CrbModel* screen_model = nullptr);

  const SlotEvaluator& evaluator() const { return ev_; }
  const SlotPlan& plan() const { return plan_; }
  int num_vars() const { return num_vars_; }
  double step_m() const { return step_; }
  const Vec2& previous(int m) const { return p_[m]; }
  const CrbModel* screen_model() const { return screen_model_; }

  Vec4 ToScaled(const UavPair& q) const;
  UavPair ToPair(const Vec4& x) const;

  // The objective f [m^2] (SlotEvaluator::Crb) with its gradient and, when
  // H_f_x is not null, its exact Hessian w.r.t. x [m^2] (zero rows and
  // columns for held UAVs).
  double Objective(const UavPair& q, Vec4* J_f_x, Mat4* H_f_x = nullptr) const;

  // Every constraint the plan enforces, to relative tolerance tol.
  bool EnforcedFeasible(const UavPair& q, double tol = kScaAcceptRelTol) const;
  // Cyclic radial projections onto the violated ORIGINAL constraints the plan
  // enforces (rounding-level repairs); true when *q then meets them.
  bool Repair(UavPair* q) const;
  // The subproblem's constraints at iterate q^k (objective terms not set).
  ConvexSubproblem Linearize(const UavPair& q_k) const;

 private:
  void AddSnrConstraints(const UavPair& q_k, ConvexSubproblem* sp) const;
  void AddSeparation(const UavPair& q_k, ConvexSubproblem* sp) const;
  bool RepairSnr(UavPair* q) const;
  bool RepairSeparation(UavPair* q) const;

  const SlotEvaluator& ev_;
  const SlotPlan plan_;
  const CrbModel* screen_model_ = nullptr;
  double step_ = 0.0, dmin_ = 0.0, scale_ = 1.0;
  Vec2 u_ = Vec2::Zero();
  std::array<Vec2, 2> p_{Vec2::Zero(), Vec2::Zero()};
  std::array<int, 2> block_{-1, -1};
  int num_vars_ = 0;
};

}  // namespace bisac

#endif  // BISAC_CORE_SCA_SLOT_H_
