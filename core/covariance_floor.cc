#include "core/covariance_floor.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>


namespace bisac {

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

}  // namespace

// See core/covariance_floor.h.
bool FloorInnovationCovariance(Eigen::Matrix2d* s) {
  const double a = (*s)(0, 0), c = (*s)(1, 1), b = 0.5 * ((*s)(0, 1) + (*s)(1, 0));
  const double mid = 0.5 * (a + c), rad = std::hypot(0.5 * (a - c), b);
  const double lambda_max = mid + rad, lambda_min = mid - rad;  // closed form, 2 x 2
  if (!std::isfinite(lambda_max) || lambda_min >= kCovarianceFloor * lambda_max) return false;
  *s = Eigen::Matrix2d{{a, b}, {b, c}};
  FloorEigenvalues(s);
  return true;
}

// See core/covariance_floor.h.
bool RepairCovariance(Cov4* m) {
  // Non-finite: nothing to repair from; the caller's checks see it.
  if (!m->allFinite() || Eigen::LLT<Cov4>(*m).info() == Eigen::Success) return false;
  FloorEigenvalues(m);
  return true;
}

}  // namespace bisac
