#include "core/horizon_covariance.h"

#include <cmath>
#include <limits>
#include <utility>

#include <Eigen/LU>

namespace bisac {
namespace {

using Mat42 = Eigen::Matrix<double, 4, 2>;

// One measurement update in Woodbury form: M+ = M- - K~ B^T with
// K~ = B (I + P C)^-1 P (4x2); T = I - K~ S^T is dM+/dM- (M+ = T M-).
struct Update {
  Cov4 posterior;
  Mat42 gain;  // K~
};

Update MeasurementUpdate(const Cov4& prior, const Mat2& p) {
  const Mat42 b = prior.leftCols<2>();
  const Mat2 c = prior.topLeftCorner<2, 2>();
  const Mat2 s = Mat2::Identity() + p * c;
  Update u;
  u.gain = b * (s.inverse() * p);
  u.posterior = prior - u.gain * b.transpose();
  u.posterior = 0.5 * (u.posterior + u.posterior.transpose()).eval();
  return u;
}

// d/dq_m of w r^T W r (r = u - q_m, w = kappa / d^6, d^2 = |r|^2 + H^2).
Vec2 WeightedFormGradient(const Vec2& r, double h_sq, double kappa, const Mat2& w_mat) {
  const double d2 = r.squaredNorm() + h_sq;
  const double w = kappa / (d2 * d2 * d2);
  const Vec2 wr = w_mat * r;
  return -(2.0 * w * wr - 6.0 * w * r.dot(wr) / d2 * r);
}

}  // namespace

std::vector<Vec2> PredictPositions(const Scenario& s, const State& x_pred, int num_steps) {
  const MotionModel motion(s);
  std::vector<Vec2> u(num_steps);
  State x = x_pred;
  for (int k = 0; k < num_steps; ++k) {
    u[k] = PositionOf(x);
    x = motion.G() * x;
  }
  return u;
}

HorizonCovariance::HorizonCovariance(const Scenario& s, std::vector<Vec2> u_hat,
                                     const Cov4& m_prior0)
    : crb_(s),
      motion_(s),
      kappa_(crb_.kappa()),
      h_sq_{s.altitude1_m * s.altitude1_m, s.altitude2_m * s.altitude2_m},
      u_hat_(std::move(u_hat)),
      m_prior0_(m_prior0) {}

std::vector<Cov4> HorizonCovariance::Priors(std::span<const UavPair> plan) const {
  std::vector<Cov4> priors(u_hat_.size());
  Cov4 prior = m_prior0_;
  for (std::size_t k = 0; k < u_hat_.size(); ++k) {
    priors[k] = prior;
    if (k + 1 == u_hat_.size()) break;
    const Cov4 post = MeasurementUpdate(prior, crb_.Fim(u_hat_[k], plan[k]).Matrix()).posterior;
    prior = motion_.G() * post * motion_.G().transpose() + motion_.Q();
  }
  return priors;
}

double HorizonCovariance::Objective(std::span<const UavPair> plan,
                                    std::vector<UavPair>* gradient,
                                    HorizonCovariances* out) const {
  const int n = num_steps();
  const Cov4& g = motion_.G();
  std::vector<Cov4> post(n);
  std::vector<Mat42> gain(n);
  if (out != nullptr) out->prior.resize(n);
  Cov4 prior = m_prior0_;
  double j = 0.0;
  for (int k = 0; k < n; ++k) {
    if (out != nullptr) out->prior[k] = prior;
    const Update u = MeasurementUpdate(prior, crb_.Fim(u_hat_[k], plan[k]).Matrix());
    post[k] = u.posterior;
    gain[k] = u.gain;
    j += post[k](0, 0) + post[k](1, 1);
    prior = g * post[k] * g.transpose() + motion_.Q();
  }
  if (out != nullptr) {
    out->posterior = post;
    out->objective_m2 = j;
  }
  if (!std::isfinite(j)) j = std::numeric_limits<double>::infinity();
  if (gradient == nullptr) return j;
  gradient->resize(n);
  Cov4 s_sel = Cov4::Zero();
  s_sel(0, 0) = s_sel(1, 1) = 1.0;
  Cov4 abar = s_sel;
  for (int k = n - 1; k >= 0; --k) {
    const Mat2 w = -(post[k] * abar * post[k]).topLeftCorner<2, 2>();
    const Mat2 w_sym = 0.5 * (w + w.transpose());
    const Vec2& uk = u_hat_[k];
    (*gradient)[k].q1 = WeightedFormGradient(uk - plan[k].q1, h_sq_[0], kappa_, w_sym);
    (*gradient)[k].q2 = WeightedFormGradient(uk - plan[k].q2, h_sq_[1], kappa_, w_sym);
    if (k == 0) break;
    Cov4 t = Cov4::Identity();
    t.leftCols<2>() -= gain[k];
    abar = s_sel + g.transpose() * (t.transpose() * abar * t) * g;
  }
  if (!std::isfinite(j)) {
    for (UavPair& p : *gradient) p.q1 = p.q2 = Vec2::Constant(std::nan(""));
  }
  return j;
}

}  // namespace bisac
