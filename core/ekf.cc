#include "core/ekf.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>
#include <Eigen/LU>

namespace bisac {

Ekf::Ekf(const Scenario& s)
    : motion_(s),
      measurement_(s),
      tracker_(s.tracker),
      iekf_iterations_(s.tracker == Tracker::kIekf ? s.iekf_iterations : 1),
      iekf_step_tol_m_(s.iekf_step_tol_m) {}

namespace {

// Floors the eigenvalues of the symmetric *m at kCovarianceFloor * max(lambda_max, 0)
// (DBL_MIN if that is 0) and rebuilds it symmetric.
template <int N>
void FloorEigenvalues(Eigen::Matrix<double, N, N>* m) {
  using Matrix = Eigen::Matrix<double, N, N>;
  const Eigen::SelfAdjointEigenSolver<Matrix> eig(*m);
  double floor = kCovarianceFloor * std::max(eig.eigenvalues().maxCoeff(), 0.0);
  if (!(floor > 0.0)) floor = std::numeric_limits<double>::min();
  const Eigen::Matrix<double, N, 1> lambda = eig.eigenvalues().cwiseMax(floor);
  *m = eig.eigenvectors() * lambda.asDiagonal() * eig.eigenvectors().transpose();
  *m = 0.5 * (*m + m->transpose()).eval();
}

// The innovation covariance S = E M E^T + R of a slot whose two delay
// gradients are (nearly) parallel -- UAVs and target on one line -- is a
// rank-one matrix plus R; when R is below rounding level of that (huge SNRs
// at the edges of the allowed range), S^-1 amplifies rounding noise into a
// non-finite gain. S's eigenvalues are therefore floored at kCovarianceFloor
// * lambda_max(S) whenever it is that ill-conditioned (chosen; issue 6). A
// well-conditioned S -- every slot of the default scenario -- is untouched.
bool FloorInnovationCovariance(Eigen::Matrix2d* s) {
  const double a = (*s)(0, 0), c = (*s)(1, 1), b = 0.5 * ((*s)(0, 1) + (*s)(1, 0));
  const double mid = 0.5 * (a + c), rad = std::hypot(0.5 * (a - c), b);
  const double lambda_max = mid + rad, lambda_min = mid - rad;  // closed form, 2 x 2
  if (!std::isfinite(lambda_max) || lambda_min >= kCovarianceFloor * lambda_max) return false;
  *s = Eigen::Matrix2d{{a, b}, {b, c}};
  FloorEigenvalues(s);
  return true;
}

}  // namespace

bool RepairCovariance(Cov4* m) {
  // Non-finite: nothing to repair from; the caller's checks see it.
  if (!m->allFinite() || Eigen::LLT<Cov4>(*m).info() == Eigen::Success) return false;
  FloorEigenvalues(m);
  return true;
}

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
