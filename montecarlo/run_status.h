// How a Monte Carlo run ended.
#ifndef BISAC_MONTECARLO_RUN_STATUS_H_
#define BISAC_MONTECARLO_RUN_STATUS_H_

namespace bisac {

enum class RunStatus {
  kOk,           // complete
  kInvalid,      // the input was not valid (a message says why)
  kInterrupted,  // the stop flag was set: nothing is complete
  kRefused,      // --resume: the checkpoint is of another run or damaged (a
                 // message says what differs); nothing was changed
};

}  // namespace bisac

#endif  // BISAC_MONTECARLO_RUN_STATUS_H_
