// Communication channel from UAV-1 to the target (SPEC section 2, the letter's
// section II-A, eq. 5-6, 16): probabilistic LoS gain, ULA steering vector,
// MRT beamformer toward the predicted channel, and SNR.
#ifndef BISAC_CORE_CHANNEL_H_
#define BISAC_CORE_CHANNEL_H_

#include <cmath>

#include <Eigen/Core>

#include "core/geometry.h"
#include "core/scenario.h"

namespace bisac {

using CVec = Eigen::VectorXcd;  // complex vector of Nt entries

// A const value type holding the channel constants of a scenario in linear
// units. Cheap to copy.
class ChannelModel {
 public:
  explicit ChannelModel(const Scenario& s);

  // The angle fed to the S-curve, in degrees, from the slant range d1:
  // elevation (180/pi) asin(H1/d1), or with los_angle = letter (180/pi)
  // acos(H1/d1) (erratum E1).
  double LosAngleDeg(double d1_m) const;

  // P(LoS) = 1 / (1 + e1 exp(-e2 (theta - e1))), theta = LosAngleDeg(d1).
  double LosProbability(double d1_m) const;

  // beta_d = beta0 (P + (1 - P) eps_NLoS) (linear).
  double BetaD(double d1_m) const;

  // |h|^2 = beta_d(d1) d1^-alpha (linear power gain).
  double Gain(double d1_m) const;

  // The same gain (bit-identical to Gain(d1)) and its log-log slope
  // d ln|h|^2 / d ln d1 = -alpha + (1 - eps_NLoS) (dP/d ln d1) / (P + (1 - P) eps_NLoS),
  // dP/d ln d1 = e1 e2 E P^2 dtheta/d ln d1 (E = exp(-e2 (theta - e1))),
  // dtheta/d ln d1 = -/+ (180/pi) (H1/d1) / sqrt(1 - (H1/d1)^2) for the
  // elevation / letter angle: -inf (elevation) or +inf (letter) at d1 = H1.
  // The transcendentals are shared with the gain (one asin, exp, pow).
  double GainAndLogSlope(double d1_m, double* dlog_gain_dlog_d) const;

  // h = sqrt(beta_d d1^-alpha) a(theta1), a(theta)_k = exp(j pi k cos theta)
  // / sqrt(Nt), k = 0..Nt-1, cos theta1 = H1/d1 (theta1 from the vertical
  // array axis).
  CVec Vector(const Vec2& u, const Vec2& q1) const;

  // SNR (eq. 6) gamma = Pt |h^H f|^2 / sigma_c^2, linear.
  double Snr(const CVec& h, const CVec& f) const;

  // SNR with f = h/|h| (perfect prediction): Pt |h|^2 / sigma_c^2, linear.
  double SnrPerfect(double gain) const { return tx_power_w_ * gain / comm_noise_w_; }

  double tx_power_w() const { return tx_power_w_; }
  double comm_noise_w() const { return comm_noise_w_; }
  double altitude1_m() const { return altitude1_m_; }
  // UAV-1's slant range d1 = sqrt(r^2 + H1^2) [m] at horizontal distance r_m
  // from the target (SlantRange, geometry.h, from the distance alone).
  double SlantRange1_m(double r_m) const {
    return std::sqrt(r_m * r_m + altitude1_m_ * altitude1_m_);
  }
  int num_tx_antennas() const { return num_tx_antennas_; }
  double path_loss_exponent() const { return alpha_; }
  LosAngle los_angle() const { return los_angle_; }
  // True when the gain falls at least as fast as d1^-alpha, Gain(a) / Gain(b)
  // >= (b / a)^alpha for H1 <= a <= b: with los_angle = elevation the LoS
  // probability P decreases in d1 and eps_NLoS <= 1, so beta_d does too.
  bool DecaysAtLeastAsPowerLaw() const { return los_angle_ == LosAngle::kElevation; }

  // Same constants (the gain and SNR are then the same functions).
  bool operator==(const ChannelModel&) const = default;

 private:
  double altitude1_m_;
  int num_tx_antennas_;
  double tx_power_w_;
  double comm_noise_w_;
  double beta0_;
  double alpha_;
  double nlos_;
  double e1_;
  double e2_;
  LosAngle los_angle_;
};

// Unit-norm MRT beamformer toward the predicted channel, f = h_hat / |h_hat|
// (erratum E3). A zero channel gives the first basis vector.
CVec Beamformer(const CVec& h_hat);

// 10 log10(x); -inf for x = 0.
double ToDb(double linear);

}  // namespace bisac

#endif  // BISAC_CORE_CHANNEL_H_
