#include "python/interruptible_call.h"

#include <chrono>
#include <csignal>
#include <future>
#include <thread>

#include <pybind11/pybind11.h>

namespace py = pybind11;

namespace bisac::python {

void CallInterruptibly(const std::function<void()>& work, std::atomic<int>* stop) {
  constexpr std::chrono::milliseconds kPoll(20);
  std::packaged_task<void()> task(work);
  std::future<void> done = task.get_future();
  bool raised = false;
  {
    py::gil_scoped_release release;
    std::thread worker(std::move(task));
    while (done.wait_for(kPoll) != std::future_status::ready) {
      py::gil_scoped_acquire gil;
      if (PyErr_CheckSignals() != 0) {  // the exception stays set on this thread
        stop->store(SIGINT);
        raised = true;
        break;
      }
    }
    worker.join();
  }
  if (raised) throw py::error_already_set();
  done.get();
}

}  // namespace bisac::python
