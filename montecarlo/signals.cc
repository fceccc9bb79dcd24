#include "montecarlo/signals.h"

#include <csignal>

namespace bisac {
namespace {

std::atomic<int> g_signal{0};
static_assert(std::atomic<int>::is_always_lock_free,
              "the signal flag must be lock-free to be set from a handler");

extern "C" void BisacInterruptHandler(int sig) {
  int expected = 0;
  g_signal.compare_exchange_strong(expected, sig);
}

}  // namespace

void InstallInterruptHandlers() {
  struct sigaction sa {};
  sa.sa_handler = BisacInterruptHandler;
  sigemptyset(&sa.sa_mask);
  sa.sa_flags = 0;
  sigaction(SIGINT, &sa, nullptr);
  sigaction(SIGTERM, &sa, nullptr);
}

const std::atomic<int>& InterruptFlag() { return g_signal; }

int InterruptSignal() { return g_signal.load(); }

const char* SignalName(int sig) {
  switch (sig) {
    case SIGINT: return "SIGINT";
    case SIGTERM: return "SIGTERM";
    default: return "a signal";
  }
}

void SetInterruptForTesting(int sig) { g_signal.store(sig); }

}  // namespace bisac
