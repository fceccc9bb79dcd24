// The small campaigns the shard and MPI suites split (issue 7): one process,
// N shards and K ranks must write the same summary of each.
#ifndef BISAC_TESTS_CLUSTER_CAMPAIGNS_H_
#define BISAC_TESTS_CLUSTER_CAMPAIGNS_H_

#include <string>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

namespace bisac::testing {

// 300 trials: four full blocks of 64 and a short one (44), two points, every
// scheme; short episodes keep it fast.
inline constexpr const char* kClusterCampaign = R"(name = "sharded"
trials = 300
seed = 5
psi = 3.5e-7
schemes = ["static", "semi_dynamic_f1", "semi_dynamic_f2", "maneuverable", "non_robust"]
[scenario]
num_slots = 6
[sweep]
snr_threshold_db = ["off", 35]
)";

// psi = "calibrate" (issue 12: psi at every point; at 38 dB the robust
// constraint binds and the point's psi differs from the 25 dB one) and
// per-trial rows: every shard or rank calibrates the same psi at each point.
inline constexpr const char* kClusterCalibrated = R"(name = "calibrated"
trials = 150
seed = 9
psi = "calibrate"
calibration_trials = 30
schemes = ["static", "maneuverable", "non_robust"]
per_trial = true
[scenario]
num_slots = 5
[sweep]
snr_threshold_db = [25, 38]
)";

// A campaign text with psi = "calibrate" made psi = "calibrate_once" (one
// psi, on the base scenario), under the name NAME_once.
inline std::string CalibrateOnceVariant(std::string text) {
  const std::string from = "psi = \"calibrate\"", name = "name = \"";
  text.replace(text.find(from), from.size(), "psi = \"calibrate_once\"");
  text.insert(text.find('"', text.find(name) + name.size()), "_once");
  return text;
}

// meta.json of two runs of one campaign give every point the same psi and
// calibration record (issue 12: psi per point).
inline void ExpectSamePointPsi(const nlohmann::json& want, const nlohmann::json& got) {
  ASSERT_EQ(got["points"].size(), want["points"].size());
  for (std::size_t k = 0; k < want["points"].size(); ++k) {
    EXPECT_EQ(got["points"][k]["psi"], want["points"][k]["psi"]) << "point " << k;
    EXPECT_EQ(got["points"][k]["calibration"], want["points"][k]["calibration"]) << "point " << k;
  }
}

}  // namespace bisac::testing

#endif  // BISAC_TESTS_CLUSTER_CAMPAIGNS_H_
