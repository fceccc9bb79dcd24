#include "core/channel.h"

#include <cmath>
#include <complex>
#include <limits>

namespace bisac {

namespace {

// The linear constants of the last scenario seen by this thread: a model is
// built at every slot (SlotEvaluator) and the three pow calls were a tenth of
// its set-up. A pure memo (the values are those of DbmToWatt / DbToLinear),
// so results do not depend on which thread built what before.
struct LinearConstants {
  double tx_power_dbm = 0.0, comm_noise_dbm = 0.0, beta0_db = 0.0;
  double tx_power_w = DbmToWatt(0.0), comm_noise_w = DbmToWatt(0.0), beta0 = DbToLinear(0.0);
};

const LinearConstants& LinearConstantsOf(const Scenario& s) {
  thread_local LinearConstants last;
  if (!(last.tx_power_dbm == s.tx_power_dbm && last.comm_noise_dbm == s.comm_noise_dbm &&
        last.beta0_db == s.beta0_db)) {
    last = {s.tx_power_dbm, s.comm_noise_dbm, s.beta0_db, DbmToWatt(s.tx_power_dbm),
            DbmToWatt(s.comm_noise_dbm), DbToLinear(s.beta0_db)};
  }
  return last;
}

}  // namespace

ChannelModel::ChannelModel(const Scenario& s)
    : altitude1_m_(s.altitude1_m),
      num_tx_antennas_(s.num_tx_antennas),
      alpha_(s.path_loss_exponent),
      nlos_(s.nlos_factor),
      e1_(s.los_e1),
      e2_(s.los_e2),
      los_angle_(s.los_angle) {
  const LinearConstants& c = LinearConstantsOf(s);
  tx_power_w_ = c.tx_power_w;
  comm_noise_w_ = c.comm_noise_w;
  beta0_ = c.beta0;
}

double ChannelModel::LosAngleDeg(double d1_m) const {
  // H1/d1 <= 1 always; clamp against rounding.
  const double ratio = std::min(1.0, altitude1_m_ / d1_m);
  const double rad =
      los_angle_ == LosAngle::kElevation ? std::asin(ratio) : std::acos(ratio);
  return rad * (180.0 / M_PI);
}

double ChannelModel::LosProbability(double d1_m) const {
  const double theta = LosAngleDeg(d1_m);
  return 1.0 / (1.0 + e1_ * std::exp(-e2_ * (theta - e1_)));
}

double ChannelModel::BetaD(double d1_m) const {
  const double p = LosProbability(d1_m);
  return beta0_ * (p + (1.0 - p) * nlos_);
}

double ChannelModel::Gain(double d1_m) const {
  return BetaD(d1_m) * std::pow(d1_m, -alpha_);
}

double ChannelModel::GainAndLogSlope(double d1_m, double* dlog_gain_dlog_d) const {
  // The same operations, in the same order, as LosAngleDeg, LosProbability,
  // BetaD and Gain, so that the gain is bit-identical to Gain(d1_m).
  const double ratio = std::min(1.0, altitude1_m_ / d1_m);
  const bool elevation = los_angle_ == LosAngle::kElevation;
  const double rad = elevation ? std::asin(ratio) : std::acos(ratio);
  const double theta = rad * (180.0 / M_PI);
  const double e = std::exp(-e2_ * (theta - e1_));
  const double p = 1.0 / (1.0 + e1_ * e);
  const double mix = p + (1.0 - p) * nlos_;
  const double gain = beta0_ * mix * std::pow(d1_m, -alpha_);
  const double dtheta_dlogd =
      (elevation ? -180.0 / M_PI : 180.0 / M_PI) * ratio / std::sqrt(1.0 - ratio * ratio);
  const double dp_dlogd = e1_ * e2_ * e * p * p * dtheta_dlogd;
  *dlog_gain_dlog_d = -alpha_ + (1.0 - nlos_) * dp_dlogd / mix;
  return gain;
}

CVec ChannelModel::Vector(const Vec2& u, const Vec2& q1) const {
  const double d1 = SlantRange(q1, u, altitude1_m_);
  const double amplitude = std::sqrt(Gain(d1) / num_tx_antennas_);
  const double cos_theta = altitude1_m_ / d1;
  CVec h(num_tx_antennas_);
  for (int k = 0; k < num_tx_antennas_; ++k) {
    h[k] = std::polar(amplitude, M_PI * k * cos_theta);
  }
  return h;
}

double ChannelModel::Snr(const CVec& h, const CVec& f) const {
  return tx_power_w_ * std::norm(h.dot(f)) / comm_noise_w_;  // h.dot(f) = h^H f
}

CVec Beamformer(const CVec& h_hat) {
  const double n = h_hat.norm();
  if (n > 0.0) return h_hat / n;
  CVec f = CVec::Zero(h_hat.size());
  if (f.size() > 0) f[0] = 1.0;
  return f;
}

double ToDb(double linear) {
  if (linear <= 0.0) return -std::numeric_limits<double>::infinity();
  return 10.0 * std::log10(linear);
}

}  // namespace bisac
