// How a Monte Carlo run ended.
#ifndef BISAC_MONTECARLO_RUN_STATUS_H_
#define BISAC_MONTECARLO_RUN_STATUS_H_

namespace bisac {

enum class RunStatus {
  kOk,           // complete
  kInvalid,      // the input was not valid (a message says why)
  kInterrupted,  // the stop flag was set: nothing is complete
};

}  // namespace bisac

#endif  // BISAC_MONTECARLO_RUN_STATUS_H_
