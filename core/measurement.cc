#include "core/measurement.h"

namespace bisac {

DelayMeasurement::DelayMeasurement(const Scenario& s)
    : altitude1_m_(s.altitude1_m),
      altitude2_m_(s.altitude2_m),
      c_(s.speed_of_light_mps) {
  const double pt_w = DbmToWatt(s.tx_power_dbm);
  const double sigma_r2_w = DbmToWatt(s.radar_noise_dbm);
  const double denom = s.matched_filter_gain * pt_w * s.num_tx_antennas *
                       s.num_rx_antennas * s.reflection_power;
  delay_var_per_d4_ = s.a_tau * s.a_tau * sigma_r2_w / denom;
  kappa_ = 1.0 / (c_ * c_ * delay_var_per_d4_);
}

Meas DelayMeasurement::Ranges_m(const State& x, const UavPair& q,
                                MeasJacobian* J_y_x) const {
  const Vec2 u = PositionOf(x);
  const Vec2 r1 = u - q.q1;
  const Vec2 r2 = u - q.q2;
  const double d1 = std::sqrt(r1.squaredNorm() + altitude1_m_ * altitude1_m_);
  const double d2 = std::sqrt(r2.squaredNorm() + altitude2_m_ * altitude2_m_);
  if (J_y_x != nullptr) {
    J_y_x->setZero();
    J_y_x->block<1, 2>(0, 0) = r1.transpose() / d1;
    J_y_x->block<1, 2>(1, 0) = r2.transpose() / d2;
  }
  return Meas(d1, d2);
}

Meas DelayMeasurement::Delays_s(const State& x, const UavPair& q,
                                MeasJacobian* J_y_x) const {
  const Meas rho = Ranges_m(x, q, J_y_x);
  if (J_y_x != nullptr) *J_y_x /= c_;
  return rho / c_;
}

Eigen::Matrix2d DelayMeasurement::RangeCov_m2(const Vec2& u,
                                              const UavPair& q) const {
  Eigen::Matrix2d r = Eigen::Matrix2d::Zero();
  r(0, 0) = RangeNoiseVar_m2(SlantRange(q.q1, u, altitude1_m_));
  r(1, 1) = RangeNoiseVar_m2(SlantRange(q.q2, u, altitude2_m_));
  return r;
}

}  // namespace bisac
