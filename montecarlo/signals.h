// SIGINT / SIGTERM handling for long runs (issue 4): the handlers only store
// the signal number in a lock-free std::atomic<int>; the runner checks it
// between trials, stops within about one trial's time, writes no result (only
// its checkpoint, issue 15: montecarlo/checkpoint.h), and the command exits
// 128 + signal (130 for SIGINT, 143 for SIGTERM).
#ifndef BISAC_MONTECARLO_SIGNALS_H_
#define BISAC_MONTECARLO_SIGNALS_H_

#include <atomic>

namespace bisac {

// Installs the handlers (sigaction, no SA_RESTART needed: the runner polls).
void InstallInterruptHandlers();

// The flag the handlers set: 0, or the number of the first signal received.
const std::atomic<int>& InterruptFlag();

// The signal received (0 if none).
int InterruptSignal();

// "SIGINT", "SIGTERM" or "signal N".
const char* SignalName(int sig);

// For tests: sets the flag as a handler would (0 clears it).
void SetInterruptForTesting(int sig);

}  // namespace bisac

#endif  // BISAC_MONTECARLO_SIGNALS_H_
