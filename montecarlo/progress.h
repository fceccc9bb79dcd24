// Progress of a Monte Carlo run on stderr: trials done in the current stage
// (a sweep point, a calibration iteration), their rate, the overall share and
// the ETA. The ETA counts episodes (trial x scheme), so stages with different
// numbers of schemes weigh right. Printed only when enabled (the commands
// enable it when stderr is a terminal and --quiet is not given); TrialDone is
// safe to call from any thread.
#ifndef BISAC_MONTECARLO_PROGRESS_H_
#define BISAC_MONTECARLO_PROGRESS_H_

#include <atomic>
#include <chrono>
#include <cstdint>
#include <mutex>
#include <string>

namespace bisac {

class ProgressMeter {
 public:
  // `total_episodes`: the planned work.
  ProgressMeter(bool enabled, std::uint64_t total_episodes);
  ~ProgressMeter();

  // Starts a stage of `trials` trials, labelled `stage`.
  void SetStage(const std::string& stage, std::uint64_t trials);
  // One trial of the stage finished; it ran `episodes` episodes. Prints at
  // most every 0.25 s.
  void TrialDone(std::uint64_t episodes);
  // Adds to the planned work (a calibration iteration that was not planned).
  void AddTotal(std::uint64_t episodes);
  // Clears the progress line.
  void Finish();

  bool enabled() const { return enabled_; }

 private:
  void Print();
  bool enabled_;
  std::atomic<std::uint64_t> done_{0};   // episodes
  std::atomic<std::uint64_t> total_;     // episodes
  std::atomic<std::uint64_t> stage_done_{0};  // trials
  std::uint64_t stage_total_ = 0;
  std::string stage_;
  std::mutex mu_;
  std::chrono::steady_clock::time_point start_;
  std::chrono::steady_clock::time_point stage_start_;
  std::chrono::steady_clock::time_point last_print_;
  bool printed_ = false;
};

// True when file descriptor 2 is a terminal.
bool StderrIsTerminal();

}  // namespace bisac

#endif  // BISAC_MONTECARLO_PROGRESS_H_
