#include "core/motion.h"

#include <cmath>

namespace bisac {

MotionModel::MotionModel(const Scenario& s) {
  g_.setIdentity();
  g_(0, 2) = s.slot_s;
  g_(1, 3) = s.slot_s;
  const Eigen::Vector4d q_diag(s.process_var_x_m2, s.process_var_y_m2,
                               s.process_var_vx_m2ps2, s.process_var_vy_m2ps2);
  q_ = q_diag.asDiagonal();
  q_sqrt_ = q_diag.cwiseSqrt();
  const double heading_rad = s.target_heading_deg * M_PI / 180.0;
  x1_ << s.target_start_m, s.target_speed_mps * std::cos(heading_rad),
      s.target_speed_mps * std::sin(heading_rad);
  m1_ = Eigen::Vector4d(s.init_var_pos_m2, s.init_var_pos_m2,
                        s.init_var_vel_m2ps2, s.init_var_vel_m2ps2)
            .asDiagonal();
}

State MotionModel::Propagate(const State& x_prev,
                             const Eigen::Vector4d& z) const {
  return g_ * x_prev + q_sqrt_.cwiseProduct(z);
}

}  // namespace bisac
