// The small campaigns the shard and MPI suites split (issue 7): one process,
// N shards and K ranks must write the same summary of each.
#ifndef BISAC_TESTS_CLUSTER_CAMPAIGNS_H_
#define BISAC_TESTS_CLUSTER_CAMPAIGNS_H_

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

// The same with psi = "calibrate_once" (one psi, on the base scenario).
inline constexpr const char* kClusterCalibratedOnce = R"(name = "calibrated_once"
trials = 150
seed = 9
psi = "calibrate_once"
calibration_trials = 30
schemes = ["static", "maneuverable", "non_robust"]
per_trial = true
[scenario]
num_slots = 5
[sweep]
snr_threshold_db = [25, 38]
)";

}  // namespace bisac::testing

#endif  // BISAC_TESTS_CLUSTER_CAMPAIGNS_H_
