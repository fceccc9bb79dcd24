// Tracker `iekf` (SPEC section 2, beyond the letter): the iterated EKF, which
// re-linearizes the measurement update about its current iterate
// (Gauss-Newton on the MAP cost) up to iekf_iterations times or until the
// step is below iekf_step_tol_m. It matters where the delay noise is far
// below the prediction error (|xi|^2 = 1), where the EKF's linearization
// error dominates.
#include "core/builtin_trackers.h"
#include "core/ekf_tracker.h"

namespace bisac {
namespace {

class IekfTracker final : public Tracker {
 public:
  explicit IekfTracker(const Scenario& s) {
    options_.max_iterations = s.iekf_iterations;
    options_.step_tol_m = s.iekf_step_tol_m;
  }
  Belief Update(const Belief& prediction, const Meas& y_m, const UavPair& q,
                const MeasurementModel& model, TrackerSummary* summary) const override {
    return GaussNewtonUpdate(prediction, y_m, q, model, options_, summary);
  }

 private:
  GaussNewtonOptions options_;
};

}  // namespace

std::unique_ptr<Tracker> MakeIekfTracker(const Scenario& s) {
  return std::make_unique<IekfTracker>(s);
}

}  // namespace bisac
