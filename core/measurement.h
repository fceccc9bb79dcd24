// Time-delay measurement of the target (SPEC section 2; the letter's eq. 7-8
// and 10, errata E2 and E9): per-leg delays tau_m = d_m / c with noise variance
// sigma_tau,m^2 = a_tau^2 sigma_r^2 d_m^4 / (G Pt Nt Nr |xi|^2).
//
// The filter works in range units rho_m = c tau_m [m] (SPEC section 2 allows
// it): the same model scaled by c, which keeps every quantity near 1e-2..1e2
// instead of spanning 16 orders of magnitude.
#ifndef BISAC_CORE_MEASUREMENT_H_
#define BISAC_CORE_MEASUREMENT_H_

#include <Eigen/Core>

#include "core/geometry.h"
#include "core/scenario.h"

namespace bisac {

using Meas = Eigen::Vector2d;              // (tau1, tau2) [s] or (rho1, rho2) [m]
using MeasJacobian = Eigen::Matrix<double, 2, 4>;

// The two UAV positions of a slot.
struct UavPair {
  Vec2 q1;  // UAV-1 (transmitter) [m]
  Vec2 q2;  // UAV-2 (receiver) [m]
};

class DelayMeasurement {
 public:
  explicit DelayMeasurement(const Scenario& s);

  // sigma_tau,m^2 [s^2] at slant range d_m (eq. 8 with E2: |xi|^2).
  double DelayNoiseVar_s2(double d_m) const {
    const double d2 = d_m * d_m;
    return d2 * d2 * delay_var_per_d4_;
  }
  // c^2 sigma_tau,m^2 [m^2] = d_m^4 / kappa.
  double RangeNoiseVar_m2(double d_m) const {
    const double d2 = d_m * d_m;
    return d2 * d2 / kappa_;
  }

  // e(x) = (d1/c, d2/c) [s] (eq. 8). With J_y_x, the Jacobian E of eq. 10:
  // row m = ((x - x_m)/(c d_m), (y - y_m)/(c d_m), 0, 0).
  Meas Delays_s(const State& x, const UavPair& q, MeasJacobian* J_y_x = nullptr) const;

  // c e(x) = (d1, d2) [m], Jacobian row m = ((x - x_m)/d_m, (y - y_m)/d_m, 0, 0).
  Meas Ranges_m(const State& x, const UavPair& q, MeasJacobian* J_y_x = nullptr) const;

  // R in range units, diag(c^2 sigma_tau,1^2, c^2 sigma_tau,2^2) [m^2], at the
  // target position u.
  Eigen::Matrix2d RangeCov_m2(const Vec2& u, const UavPair& q) const;

  // kappa = G Pt Nt Nr |xi|^2 / (c^2 a_tau^2 sigma_r^2) [1/m^2]: the range
  // variance is d^4 / kappa.
  double kappa() const { return kappa_; }
  double altitude_m(int m) const { return m == 0 ? altitude1_m_ : altitude2_m_; }
  double speed_of_light_mps() const { return c_; }

 private:
  double altitude1_m_;
  double altitude2_m_;
  double c_;
  double delay_var_per_d4_;  // a_tau^2 sigma_r^2 / (G Pt Nt Nr |xi|^2)
  double kappa_;
};

}  // namespace bisac

#endif  // BISAC_CORE_MEASUREMENT_H_
