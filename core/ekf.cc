#include "core/ekf.h"

#include <limits>

#include <Eigen/Cholesky>
#include <Eigen/LU>

#include "core/covariance_floor.h"

namespace bisac {

Ekf::Ekf(const Scenario& s)
    : motion_(s),
      measurement_(s),
      tracker_(s.tracker),
      iekf_iterations_(s.tracker == Tracker::kIekf ? s.iekf_iterations : 1),
      iekf_step_tol_m_(s.iekf_step_tol_m) {}

Belief Ekf::Predict(const Belief& posterior) const {
  const Cov4& g = motion_.G();
  Belief b;
  b.mean = g * posterior.mean;                                  // eq. 11
  b.cov = g * posterior.cov * g.transpose() + motion_.Q();      // eq. 12
  b.cov = 0.5 * (b.cov + b.cov.transpose()).eval();
  RepairCovariance(&b.cov);
  return b;
}

Belief Ekf::Update(const Belief& prediction, const Meas& y_m, const UavPair& q,
                   EkfUpdateSummary* summary) const {
  const State& x_pred = prediction.mean;
  const Cov4& m_pred = prediction.cov;
  // R at the predicted state (SPEC section 2).
  const Eigen::Matrix2d r = measurement_.RangeCov_m2(PositionOf(x_pred), q);

  State x_i = x_pred;
  Eigen::Matrix<double, 4, 2> k = Eigen::Matrix<double, 4, 2>::Zero();
  MeasJacobian e = MeasJacobian::Zero();
  int iterations = 0;
  double step = 0.0;
  Meas innovation0 = Meas::Zero();
  Eigen::Matrix2d s0 = Eigen::Matrix2d::Zero();
  for (int i = 0; i < iekf_iterations_; ++i) {
    const Meas y_hat = measurement_.Ranges_m(x_i, q, &e);  // eq. 10 (x c)
    Eigen::Matrix2d s = e * m_pred * e.transpose() + r;
    FloorInnovationCovariance(&s);
    k = m_pred * e.transpose() * s.inverse();                // eq. 13
    // Gauss-Newton iterate; for i = 0 (x_i = x_pred) this is eq. 14.
    const Meas innovation = y_m - y_hat - e * (x_pred - x_i);
    if (i == 0) {
      innovation0 = innovation;
      s0 = s;
    }
    const State x_next = x_pred + k * innovation;
    step = (x_next - x_i).norm();
    x_i = x_next;
    ++iterations;
    if (step < iekf_step_tol_m_) break;
  }
  // The covariance uses the linearization that produced the final iterate.
  // eq. 15 in Joseph form.
  const Cov4 i_ke = Cov4::Identity() - k * e;
  Belief b;
  b.mean = x_i;
  b.cov = i_ke * m_pred * i_ke.transpose() + k * r * k.transpose();
  b.cov = 0.5 * (b.cov + b.cov.transpose()).eval();
  const bool repaired = RepairCovariance(&b.cov);
  if (summary != nullptr) {
    summary->covariance_repaired = repaired;
    summary->iterations = iterations;
    summary->last_step_m = step;
    summary->innovation_m = innovation0;
    summary->innovation_cov_m2 = s0;
  }
  return b;
}

double Nees(const State& truth, const Belief& belief) {
  const State err = truth - belief.mean;
  // |L^-1 e|^2 with M = L L^T: non-negative by construction (an LDLT solve of
  // a matrix with condition near 1/eps can come out negative).
  const Eigen::LLT<Cov4> llt(belief.cov);
  if (llt.info() != Eigen::Success) return std::numeric_limits<double>::quiet_NaN();
  return llt.matrixL().solve(err).squaredNorm();
}

}  // namespace bisac
