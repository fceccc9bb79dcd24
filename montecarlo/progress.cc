#include "montecarlo/progress.h"

#include <unistd.h>

#include <cstdio>

#include <fmt/format.h>

namespace bisac {
namespace {

std::string Duration(double s) {
  if (!(s >= 0.0) || s > 1e7) return "?";
  const auto t = static_cast<long>(s + 0.5);
  if (t >= 3600) return fmt::format("{}h{:02}m{:02}s", t / 3600, (t / 60) % 60, t % 60);
  if (t >= 60) return fmt::format("{}m{:02}s", t / 60, t % 60);
  return fmt::format("{}s", t);
}

double Since(std::chrono::steady_clock::time_point t, std::chrono::steady_clock::time_point now) {
  return std::chrono::duration<double>(now - t).count();
}

}  // namespace

bool StderrIsTerminal() { return ::isatty(2) == 1; }

ProgressMeter::ProgressMeter(bool enabled, std::uint64_t total_episodes, double log_interval_s)
    : enabled_(enabled || log_interval_s > 0.0),
      log_interval_s_(log_interval_s > 0.0 ? log_interval_s : 0.0),
      total_(total_episodes),
      start_(std::chrono::steady_clock::now()),
      stage_start_(start_),
      last_print_(start_) {}

ProgressMeter::~ProgressMeter() { Finish(); }

void ProgressMeter::SetStage(const std::string& stage, std::uint64_t trials) {
  std::lock_guard<std::mutex> lock(mu_);
  stage_ = stage;
  stage_total_ = trials;
  stage_done_ = 0;
  stage_start_ = std::chrono::steady_clock::now();
}

void ProgressMeter::AddTotal(std::uint64_t episodes) { total_ += episodes; }

void ProgressMeter::TrialDone(std::uint64_t episodes) {
  done_ += episodes;
  ++stage_done_;
  if (enabled_) Print();
}

void ProgressMeter::Print() {
  std::unique_lock<std::mutex> lock(mu_, std::try_to_lock);
  if (!lock.owns_lock()) return;
  const auto now = std::chrono::steady_clock::now();
  const bool log_form = log_interval_s_ > 0.0;
  if (Since(last_print_, now) < (log_form ? log_interval_s_ : 0.25)) return;
  last_print_ = now;
  const double elapsed = Since(start_, now);
  const double stage_elapsed = Since(stage_start_, now);
  const std::uint64_t done = done_.load();
  const std::uint64_t total = total_.load();
  const std::uint64_t sd = stage_done_.load();
  const double rate = stage_elapsed > 0.0 ? static_cast<double>(sd) / stage_elapsed : 0.0;
  const double ep_rate = elapsed > 0.0 ? static_cast<double>(done) / elapsed : 0.0;
  const double eta = ep_rate > 0.0 && total >= done ? static_cast<double>(total - done) / ep_rate : -1.0;
  const std::string line = fmt::format(
      "{}: {}/{} trials, {:.1f} trials/s; overall {:.1f} %, elapsed {}, ETA {}", stage_, sd,
      stage_total_, rate,
      total > 0 ? 100.0 * static_cast<double>(done) / static_cast<double>(total) : 0.0,
      Duration(elapsed), Duration(eta));
  if (log_form) {
    std::fputs(("progress: " + line + "\n").c_str(), stderr);
  } else {
    std::fputs(("\r" + line + "\x1b[K").c_str(), stderr);
    printed_ = true;  // a line to clear in Finish()
  }
  std::fflush(stderr);
}

void ProgressMeter::Finish() {
  if (!enabled_) return;
  std::lock_guard<std::mutex> lock(mu_);
  if (printed_) {
    std::fputs("\r\x1b[K", stderr);
    std::fflush(stderr);
    printed_ = false;
  }
}

}  // namespace bisac
