// The covariance a K-slot plan would leave the tracker with (SPEC section 6,
// "lookahead"): the filter's own recursion with the information the planned
// positions bring, without measurement draws,
//
//   M+(k) = (M-(k)^-1 + E^T R^-1 E)^-1,   M-(k+1) = G M+(k) G^T + Q,   M-(0) = M[n|n-1],
//
// E and R at u_hat[n+k] (the position part of G^k x_hat[n|n-1]) and q[n+k].
// The delay measures position only, so E^T R^-1 E = blkdiag(P_k, 0), P_k the
// FIM of eq. 19-22 at u_hat[n+k] (range units: w_m = kappa / d_m^6), and the
// update is evaluated in its Woodbury form
//
//   M+ = M- - B (I + P C)^-1 P B^T,   B = M-[:, pos],  C = M-_pos,
//
// (a 2x2 inverse; P may be singular). The objective is
//   J(q) = sum_k trace(M+(k)_pos)   [m^2],
// with its gradient by the adjoint of the recursion (T_k = I + M-(k) H_k)^-1,
// dM+ = T dM- T^T, S = blkdiag(I2, 0)):
//   Abar_{K-1} = S,   Abar_{k-1} = S + G^T T_k^T Abar_k T_k G,
//   dJ/dP_k = W_k = -(M+(k) Abar_k M+(k))_pos,
//   dJ/dq_m[k] = -(2 w W r - 6 w (r^T W r) r / d^2),   r = u_hat[k] - q_m[k],  w = kappa / d^6.
#ifndef BISAC_CORE_HORIZON_COVARIANCE_H_
#define BISAC_CORE_HORIZON_COVARIANCE_H_

#include <span>
#include <vector>

#include "core/crb.h"
#include "core/geometry.h"
#include "core/measurement.h"
#include "core/motion.h"
#include "core/scenario.h"

namespace bisac {

// The recursion's values along one plan (index k = 0..K-1).
struct HorizonCovariances {
  std::vector<Cov4> prior;      // M-(k)
  std::vector<Cov4> posterior;  // M+(k)
  double objective_m2 = 0.0;    // sum_k trace(M+(k)_pos)
};

class HorizonCovariance {
 public:
  // The scenario's G, Q and FIM (eq. 19-22); u_hat[k], k = 0..K-1, and M-(0).
  HorizonCovariance(const Scenario& s, std::vector<Vec2> u_hat, const Cov4& m_prior0);

  int num_steps() const { return static_cast<int>(u_hat_.size()); }
  const std::vector<Vec2>& u_hat() const { return u_hat_; }

  // J(q) [m^2] for q[k], k = 0..K-1 (plan.size() == K). With gradient (not
  // null), dJ/dq[k] [m^2/m] (resized to K); with out, every M-(k), M+(k).
  // +inf (gradient NaN) where a covariance leaves the doubles.
  double Objective(std::span<const UavPair> plan, std::vector<UavPair>* gradient = nullptr,
                   HorizonCovariances* out = nullptr) const;

  // M-(k) along the plan's first k steps, k = 0..K-1 (what eps_k reads).
  std::vector<Cov4> Priors(std::span<const UavPair> plan) const;

  // The FIM entries P_k at u_hat[k] and positions q (eq. 20-22).
  Fim2 Fim(int k, const UavPair& q) const { return crb_.Fim(u_hat_[k], q); }

 private:
  CrbModel crb_;
  MotionModel motion_;
  double kappa_;
  double h_sq_[2];
  std::vector<Vec2> u_hat_;
  Cov4 m_prior0_;
};

// u_hat[n+k] = the position part of G^k x_hat[n|n-1], k = 0..K-1.
std::vector<Vec2> PredictPositions(const Scenario& s, const State& x_pred, int num_steps);

}  // namespace bisac

#endif  // BISAC_CORE_HORIZON_COVARIANCE_H_
