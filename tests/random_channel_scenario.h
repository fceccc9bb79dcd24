// A random channel scenario for the property tests of the channel and the
// robust-SNR disc (tests/channel_test.cc, tests/robust_snr_test.cc): the
// default scenario with H1 in [10, 300] m, alpha in [2, 4], e1 in [5, 30],
// e2 in [0.05, 0.5], eps_NLoS in [0.01, 1] and beta0 in [-80, -30] dB, uniform.
#ifndef BISAC_TESTS_RANDOM_CHANNEL_SCENARIO_H_
#define BISAC_TESTS_RANDOM_CHANNEL_SCENARIO_H_

#include <random>

#include "core/scenario.h"

namespace bisac {

inline Scenario RandomChannelScenario(std::mt19937_64& rng) {
  std::uniform_real_distribution<double> u01(0.0, 1.0);
  Scenario s;
  s.altitude1_m = 10.0 + 290.0 * u01(rng);
  s.path_loss_exponent = 2.0 + 2.0 * u01(rng);
  s.los_e1 = 5.0 + 25.0 * u01(rng);
  s.los_e2 = 0.05 + 0.45 * u01(rng);
  s.nlos_factor = 0.01 + 0.99 * u01(rng);
  s.beta0_db = -80.0 + 50.0 * u01(rng);
  return s;
}

}  // namespace bisac

#endif  // BISAC_TESTS_RANDOM_CHANNEL_SCENARIO_H_
