// Progress of a Monte Carlo run on stderr: trials done in the current stage
// (a sweep point, a calibration iteration), their rate, the overall share and
// the ETA. The ETA counts episodes (trial x scheme), so stages with different
// numbers of schemes weigh right. Printed only when enabled (the commands
// enable it when stderr is a terminal and --quiet is not given); TrialDone is
// safe to call from any thread.
//
// Two forms: on a terminal, one line rewritten in place (`\r`) at most every
// 0.25 s; in log form (`--progress-every S`, for job logs that are not a
// terminal, e.g. Slurm's), a whole line ending in a newline every S seconds.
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
  // `total_episodes`: the planned work. `log_interval_s` > 0 selects the log
  // form with that interval (and enables the meter); 0 the terminal form.
  ProgressMeter(bool enabled, std::uint64_t total_episodes, double log_interval_s = 0.0);
  ~ProgressMeter();

  // Starts a stage of `trials` trials, labelled `stage`.
  void SetStage(const std::string& stage, std::uint64_t trials);
  // One trial of the stage finished; it ran `episodes` episodes. Prints at
  // most every 0.25 s (terminal form) or every log interval (log form).
  void TrialDone(std::uint64_t episodes);
  // Adds to the planned work (a calibration iteration that was not planned).
  void AddTotal(std::uint64_t episodes);
  // Clears the progress line.
  void Finish();

  bool enabled() const { return enabled_; }

 private:
  void Print();
  bool enabled_;
  double log_interval_s_;  // > 0: log form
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
