// Long C++ work called from Python with the GIL released and Ctrl-C honoured
// (issue 14).
#ifndef BISAC_PYTHON_INTERRUPTIBLE_CALL_H_
#define BISAC_PYTHON_INTERRUPTIBLE_CALL_H_

#include <atomic>
#include <functional>

namespace bisac::python {

// Runs `work` on a worker thread while the calling thread, GIL released, waits.
// Every 20 ms the calling thread takes the GIL and runs the Python signal
// handlers (PyErr_CheckSignals: Python, not bisac, owns SIGINT in a Python
// process). When one raises (Ctrl-C: KeyboardInterrupt) it sets *stop, the
// flag the runner polls between trials (RunOptions::stop, as the command
// line's montecarlo/signals.h flag), waits for `work` to return (within about
// one trial) and throws pybind11::error_already_set. Otherwise rethrows what
// `work` threw. Must be called with the GIL held.
void CallInterruptibly(const std::function<void()>& work, std::atomic<int>* stop);

}  // namespace bisac::python

#endif  // BISAC_PYTHON_INTERRUPTIBLE_CALL_H_
