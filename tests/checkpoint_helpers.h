// Helpers of the checkpoint and resume suites (issue 15): the campaigns, the
// outputs compared to the byte (timing aside), and environment hooks.
#ifndef BISAC_TESTS_CHECKPOINT_HELPERS_H_
#define BISAC_TESTS_CHECKPOINT_HELPERS_H_

#include <cstdlib>
#include <filesystem>
#include <map>
#include <regex>
#include <string>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "bisac_process.h"
#include "cluster_campaigns.h"

namespace bisac::testing {

// 640 trials = 10 blocks per point, two points, two schemes, short episodes:
// about a second on two cores, twenty blocks to stop between.
inline const char* const kResumable = R"(name = "resumable"
trials = 640
seed = 11
psi = 3e-7
schemes = ["static", "maneuverable"]
[scenario]
num_slots = 5
[sweep]
snr_threshold_db = ["off", 25]
)";

// The same with psi = "calibrate" (a small calibration at each of two points
// whose psi differ: the robust constraint binds at 38 dB) and per-trial rows.
inline const char* const kResumableCalibrated = R"(name = "resumable_cal"
trials = 192
seed = 5
psi = "calibrate"
calibration_trials = 24
per_trial = true
schemes = ["maneuverable"]
[scenario]
num_slots = 5
[sweep]
snr_threshold_db = [25, 38]
)";

inline const char* const kCheckpointName = "checkpoint.bisackpt";

// What must be identical between an uninterrupted and a resumed run:
// summary.csv and trials.csv to the byte, trajectories.csv without its
// wall-time column, meta.json without its timing fields (and `threads`
// when asked: it records the last process's thread count).
struct Outputs {
  std::string summary, trajectories, trials, meta;
};

inline std::string MetaWithoutTiming(const std::string& text, bool drop_threads) {
  nlohmann::json j = nlohmann::json::parse(text);
  j.erase("wall_time_s");
  j.erase("calibration_wall_time_s");
  if (drop_threads) j.erase("threads");
  for (nlohmann::json& p : j["points"]) p.erase("wall_s");
  return j.dump(1);
}

inline Outputs ReadOutputs(const std::string& dir, bool drop_threads) {
  Outputs o;
  o.summary = ReadText(dir + "/summary.csv");
  o.trajectories = DropColumn(ReadText(dir + "/trajectories.csv"), "solve_us");
  if (std::filesystem::exists(dir + "/trials.csv")) o.trials = ReadText(dir + "/trials.csv");
  o.meta = MetaWithoutTiming(ReadText(dir + "/meta.json"), drop_threads);
  return o;
}

inline void ExpectSameOutputs(const Outputs& want, const Outputs& got) {
  ASSERT_FALSE(want.summary.empty());
  EXPECT_EQ(got.summary, want.summary) << "summary.csv differs";
  EXPECT_EQ(got.trajectories, want.trajectories) << "trajectories.csv differs";
  EXPECT_EQ(got.trials, want.trials) << "trials.csv differs";
  EXPECT_EQ(got.meta, want.meta) << "meta.json differs (timing aside)";
}

// Every file of a folder with its content.
inline std::map<std::string, std::string> FolderSnapshot(const std::string& dir) {
  std::map<std::string, std::string> m;
  if (!std::filesystem::exists(dir)) return m;
  for (const auto& e : std::filesystem::directory_iterator(dir)) {
    m[e.path().filename().string()] = ReadText(e.path().string());
  }
  return m;
}

inline bool HasTemporaryFiles(const std::string& dir) {
  if (!std::filesystem::exists(dir)) return false;
  for (const auto& e : std::filesystem::directory_iterator(dir)) {
    if (e.path().filename().string().find(".tmp.") != std::string::npos) return true;
  }
  return false;
}

// "recovered N of M trials" on stderr: N, or -1 when absent.
inline long long RecoveredTrials(const std::string& err) {
  std::smatch m;
  if (!std::regex_search(err, m, std::regex("recovered ([0-9]+) of ([0-9]+) trials"))) return -1;
  return std::stoll(m[1].str());
}

// Sets an environment variable for the children spawned in its scope.
class ScopedEnv {
 public:
  ScopedEnv(const char* name, const std::string& value) : name_(name) {
    ::setenv(name, value.c_str(), 1);
  }
  ~ScopedEnv() { ::unsetenv(name_); }
  ScopedEnv(const ScopedEnv&) = delete;
  ScopedEnv& operator=(const ScopedEnv&) = delete;

 private:
  const char* name_;
};

// `bisac ARGS` with the test hook of montecarlo/checkpoint.h: SIGKILL inside
// its `write`-th checkpoint write.
inline RunResult KilledInCheckpointWrite(int write, const std::vector<std::string>& args,
                                         const std::string& scratch) {
  ScopedEnv hook("BISAC_TEST_KILL_IN_CHECKPOINT", std::to_string(write));
  return RunBisac(args, scratch);
}

}  // namespace bisac::testing

#endif  // BISAC_TESTS_CHECKPOINT_HELPERS_H_
