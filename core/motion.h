// Target motion (SPEC section 2; the letter's eq. 1-4, 8-9): constant velocity
// with additive white Gaussian process noise, x[n] = G x[n-1] + w[n],
// w ~ N(0, Q), Q = diag(sigma_x^2, sigma_y^2, sigma_vx^2, sigma_vy^2) (E6).
#ifndef BISAC_CORE_MOTION_H_
#define BISAC_CORE_MOTION_H_

#include "core/geometry.h"
#include "core/scenario.h"

namespace bisac {

class MotionModel {
 public:
  explicit MotionModel(const Scenario& s);

  // eq. 9: G = [[1,0,dT,0],[0,1,0,dT],[0,0,1,0],[0,0,0,1]].
  const Cov4& G() const { return g_; }
  // Q = diag(sigma_x^2, sigma_y^2, sigma_vx^2, sigma_vy^2).
  const Cov4& Q() const { return q_; }

  // x[1]: u[1] and v[1] = speed (cos heading, sin heading).
  State InitialState() const { return x1_; }
  // M[1] = diag(init_var_pos, init_var_pos, init_var_vel, init_var_vel).
  Cov4 InitialCov() const { return m1_; }

  // eq. 1-4: x[n] = G x[n-1] + sqrt(Q) z with z ~ N(0, I) given by the caller.
  State Propagate(const State& x_prev, const Eigen::Vector4d& z) const;

 private:
  Cov4 g_;
  Cov4 q_;
  Eigen::Vector4d q_sqrt_;
  State x1_;
  Cov4 m1_;
};

}  // namespace bisac

#endif  // BISAC_CORE_MOTION_H_
