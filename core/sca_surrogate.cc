#include "core/sca_surrogate.h"

#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>

namespace bisac {

Mat4 PositivePart(const Mat4& h, int n) {
  Mat4 out = Mat4::Zero();
  // Positive definite already (the common case near a minimum): h itself,
  // without an eigendecomposition.
  if (n == 4 && h.llt().info() == Eigen::Success) return h;
  if (n == 2 && h.topLeftCorner<2, 2>().llt().info() == Eigen::Success) {
    out.topLeftCorner<2, 2>() = h.topLeftCorner<2, 2>();
    return out;
  }
  if (n == 2) {
    const Eigen::SelfAdjointEigenSolver<Mat2> es(h.topLeftCorner<2, 2>());
    const Vec2 lambda = es.eigenvalues().cwiseMax(0.0);
    out.topLeftCorner<2, 2>() = es.eigenvectors() * lambda.asDiagonal() *
                                es.eigenvectors().transpose();
  } else if (n == 4) {
    const Eigen::SelfAdjointEigenSolver<Mat4> es(h);
    const Vec4 lambda = es.eigenvalues().cwiseMax(0.0);
    out = es.eigenvectors() * lambda.asDiagonal() * es.eigenvectors().transpose();
  }
  return out;
}

void SetSurrogate(const Vec4& g, const Mat4& hess_plus, double tau, ConvexSubproblem* sp) {
  const int n = sp->num_vars;
  sp->g = g;
  sp->b.setZero();
  sp->b.topLeftCorner(n, n) = hess_plus.topLeftCorner(n, n);
  sp->b.topLeftCorner(n, n).diagonal().array() += tau;
}

}  // namespace bisac
