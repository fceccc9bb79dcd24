// Counter-based random numbers (Random123 Philox4x64-10): no shared generator.
// Every draw is a pure function of (campaign seed, trial index, purpose, slot,
// block), so a trial's numbers do not depend on thread count, on the order in
// which trials run, or on the scheme that consumes them (common random numbers).
#ifndef BISAC_CORE_RANDOM_H_
#define BISAC_CORE_RANDOM_H_

#include <cstdint>

#include <Eigen/Core>
#include <Random123/boxmuller.hpp>
#include <Random123/philox.h>
#include <Random123/uniform.hpp>

namespace bisac {

// What a block of numbers is for; distinct purposes never share counters.
enum class RandomPurpose : std::uint64_t {
  kProcessNoise = 1,      // w[n], truth propagation
  kMeasurementNoise = 2,  // z[n], delay noise
  kChannelErrorSample = 3,  // per_slot channel-error bound samples
  kTest = 99,             // tests only
};

class RandomStream {
 public:
  RandomStream(std::uint64_t seed, std::uint64_t trial) : key_{{seed, trial}} {}

  // Four independent standard normals for (purpose, slot, block).
  Eigen::Vector4d Normals4(RandomPurpose purpose, std::uint64_t slot,
                           std::uint64_t block = 0) const {
    const Words w = Raw(purpose, slot, block);
    const r123::double2 a = r123::boxmuller(w[0], w[1]);
    const r123::double2 b = r123::boxmuller(w[2], w[3]);
    return Eigen::Vector4d(a.x, a.y, b.x, b.y);
  }

  // Four independent uniforms in (0, 1) for (purpose, slot, block).
  Eigen::Vector4d Uniforms4(RandomPurpose purpose, std::uint64_t slot,
                            std::uint64_t block = 0) const {
    const Words w = Raw(purpose, slot, block);
    return Eigen::Vector4d(r123::u01<double>(w[0]), r123::u01<double>(w[1]),
                           r123::u01<double>(w[2]), r123::u01<double>(w[3]));
  }

 private:
  using Philox = r123::Philox4x64;
  using Words = Philox::ctr_type;
  Words Raw(RandomPurpose purpose, std::uint64_t slot,
            std::uint64_t block) const {
    const Philox::ctr_type ctr = {
        {static_cast<std::uint64_t>(purpose), slot, block, 0}};
    return Philox()(ctr, key_);
  }
  Philox::key_type key_;
};

}  // namespace bisac

#endif  // BISAC_CORE_RANDOM_H_
