// The tracker registry (core/tracker_registry.h) and docs/extending.md's
// example tracker (examples/tracker/sequential_ekf_tracker.cc, linked into
// this test as an object, the way a user's executable links it): names,
// errors, the scenario field `tracker` reading the registry, and the example
// equal to the Kalman filter for a measurement linear in the state.
#include "core/tracker_registry.h"

#include <cmath>
#include <iostream>
#include <memory>
#include <string>
#include <vector>

#include <Eigen/Dense>
#include <gtest/gtest.h>
#include <toml++/toml.h>

#include "core/episode.h"
#include "core/scenario.h"
#include "montecarlo/scenario_file.h"

namespace bisac {
namespace {

using Mat24 = Eigen::Matrix<double, 2, 4>;

TEST(TrackerRegistry, ListsTheBuiltInsThenTheRegisteredExample) {
  const std::vector<std::string> names = TrackerNames();
  ASSERT_EQ(names.size(), 4u);
  EXPECT_EQ(names[0], "ekf");
  EXPECT_EQ(names[1], "iekf");
  EXPECT_EQ(names[2], "ukf");
  EXPECT_EQ(names[3], "sequential_ekf");  // BISAC_REGISTER_TRACKER in the example file
  EXPECT_EQ(TrackerNamesText(), "\"ekf\", \"iekf\", \"ukf\" or \"sequential_ekf\"");
}

TEST(TrackerRegistry, RejectsBadNamesDuplicatesAndMissingFactories) {
  std::string why;
  const TrackerFactory f = [](const Scenario& s) { return CreateTracker("ekf", s); };
  EXPECT_FALSE(RegisterTracker({"Bad-Name", "x", f}, &why));
  EXPECT_EQ(why, "tracker name 'Bad-Name': must be non-empty, of a-z, 0-9 and _");
  EXPECT_FALSE(RegisterTracker({"ukf", "x", f}, &why));
  EXPECT_EQ(why, "tracker 'ukf' is already registered");
  EXPECT_FALSE(RegisterTracker({"no_factory", "x", nullptr}, &why));
  EXPECT_EQ(why, "tracker 'no_factory': no factory");
  EXPECT_EQ(CreateTracker("kalman", Scenario{}, &why), nullptr);
  EXPECT_EQ(why, "unknown tracker 'kalman': must be one of ekf, iekf, ukf, sequential_ekf");
  EXPECT_EQ(FindTracker("kalman"), nullptr);
}

TEST(TrackerRegistry, TheScenarioFieldReadsTheRegistry) {
  Scenario s;
  std::string why;
  const toml::table ok = toml::parse("tracker = \"sequential_ekf\"\n");
  ASSERT_TRUE(ApplyScenarioTable(ok, "t.toml", &s, &why)) << why;
  EXPECT_EQ(s.tracker, "sequential_ekf");
  EXPECT_EQ(ScenarioToJson(s)["tracker"], "sequential_ekf");
  const toml::table bad = toml::parse("tracker = \"kalman\"\n");
  EXPECT_FALSE(ApplyScenarioTable(bad, "t.toml", &s, &why));
  EXPECT_EQ(why,
            "t.toml:1: tracker = 'kalman': must be \"ekf\", \"iekf\", \"ukf\" or "
            "\"sequential_ekf\"");
  s.tracker = "kalman";  // set in code: Ekf (and so Episode) refuses it
  EXPECT_THROW(Ekf{s}, std::invalid_argument);
}

class LinearModel final : public MeasurementModel {
 public:
  LinearModel(const Mat24& a, const Eigen::Matrix2d& r) : a_(a), r_(r) {}
  Meas Predict_m(const State& x, const UavPair&, MeasJacobian* J_y_x) const override {
    if (J_y_x != nullptr) *J_y_x = a_;
    return a_ * x;
  }
  Eigen::Matrix2d NoiseCov_m2(const State&, const UavPair&) const override { return r_; }

 private:
  Mat24 a_;
  Eigen::Matrix2d r_;
};

TEST(ExampleTracker, EqualsTheKalmanFilterForALinearMeasurement) {
  // Diagonal R: two sequential scalar updates are the joint Kalman update.
  Mat24 a;
  a << 0.8, -0.6, 0.1, 0.0,  //
      0.3, 0.95, 0.0, -0.2;
  const Eigen::Matrix2d r = Eigen::Vector2d(0.09, 0.04).asDiagonal();
  const LinearModel model(a, r);
  Eigen::Matrix4d b;
  b << 1.2, 0, 0, 0, 0.4, 0.9, 0, 0, 0.3, -0.2, 0.7, 0, -0.1, 0.25, 0.15, 0.6;
  const Belief prior{State(3.0, -1.0, 0.5, 0.2), b * b.transpose()};
  const Meas y(2.5, -0.4);
  const Eigen::Matrix2d s = a * prior.cov * a.transpose() + r;
  const Eigen::Matrix<double, 4, 2> k = prior.cov * a.transpose() * s.inverse();
  const State x_kf = prior.mean + k * (y - a * prior.mean);
  const Eigen::Matrix4d m_kf = (Eigen::Matrix4d::Identity() - k * a) * prior.cov;
  const std::unique_ptr<Tracker> t = CreateTracker("sequential_ekf", Scenario{});
  ASSERT_NE(t, nullptr);
  TrackerSummary summary;
  const Belief post = t->Update(prior, y, UavPair{}, model, &summary);
  EXPECT_LT((post.mean - x_kf).cwiseAbs().maxCoeff(), 1e-12);
  EXPECT_LT((post.cov - m_kf).cwiseAbs().maxCoeff(), 1e-12);
  EXPECT_LT((summary.innovation_cov_m2 - s).cwiseAbs().maxCoeff(), 1e-12);
  EXPECT_EQ(summary.iterations, 2);
}

TEST(ExampleTracker, RunsAnEpisodeBesideTheEkf) {
  // The example by name in the paper scenario's episode (maneuverable scheme,
  // slots 2..12, 20 trials) on the same draws as the EKF: the same truth, and
  // an estimator of the same quality -- its position RMSE within 10 % of the
  // EKF's and its ANEES within 0.5 of the EKF's (both differ only by the
  // second leg's re-linearization, a few cm against the 0.2 m errors).
  Scenario s;
  s.num_slots = 12;
  const Episode ekf(s, SchemeConfig{"maneuverable"});
  s.tracker = "sequential_ekf";
  const Episode seq(s, SchemeConfig{"maneuverable"});
  double err2_ekf = 0, err2_seq = 0, nees_ekf = 0, nees_seq = 0;
  int count = 0;
  for (std::uint64_t trial = 0; trial < 20; ++trial) {
    const std::vector<SlotRecord> a = ekf.Run(1, trial), b = seq.Run(1, trial);
    ASSERT_EQ(a.size(), b.size());
    for (std::size_t n = 1; n < a.size(); ++n) {
      ASSERT_TRUE(a[n].x_true == b[n].x_true);
      err2_ekf += (a[n].x_hat - a[n].x_true).head<2>().squaredNorm();
      err2_seq += (b[n].x_hat - b[n].x_true).head<2>().squaredNorm();
      nees_ekf += a[n].nees;
      nees_seq += b[n].nees;
      ++count;
    }
  }
  std::cout << "EKF RMSE " << std::sqrt(err2_ekf / count) << " m ANEES " << nees_ekf / count
            << "; sequential_ekf RMSE " << std::sqrt(err2_seq / count) << " m ANEES "
            << nees_seq / count << "\n";
  EXPECT_NEAR(std::sqrt(err2_seq / err2_ekf), 1.0, 0.1);
  EXPECT_NEAR(nees_seq / count, nees_ekf / count, 0.5);
}

}  // namespace
}  // namespace bisac
