#include "core/ekf.h"

#include <limits>
#include <stdexcept>
#include <string>
#include <utility>

#include <Eigen/Cholesky>

#include "core/tracker_registry.h"

namespace bisac {
namespace {

std::shared_ptr<const Tracker> Registered(const Scenario& s) {
  std::string why;
  std::shared_ptr<const Tracker> tracker = CreateTracker(s.tracker, s, &why);
  if (tracker == nullptr) throw std::invalid_argument(why);
  return tracker;
}

}  // namespace

Ekf::Ekf(const Scenario& s) : Ekf(s, Registered(s)) {}

Ekf::Ekf(const Scenario& s, std::shared_ptr<const Tracker> tracker)
    : motion_(s), measurement_(s), model_(measurement_), tracker_(std::move(tracker)) {
  if (tracker_ == nullptr) throw std::invalid_argument("Ekf: tracker is null");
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

double Nees(const State& truth, const Belief& belief) {
  const State err = truth - belief.mean;
  // |L^-1 e|^2 with M = L L^T: non-negative by construction (an LDLT solve of
  // a matrix with condition near 1/eps can come out negative).
  const Eigen::LLT<Cov4> llt(belief.cov);
  if (llt.info() != Eigen::Success) return std::numeric_limits<double>::quiet_NaN();
  return llt.matrixL().solve(err).squaredNorm();
}

}  // namespace bisac
