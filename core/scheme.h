// Trajectory schemes (SPEC section 6).
#ifndef BISAC_CORE_SCHEME_H_
#define BISAC_CORE_SCHEME_H_

#include <string>
#include <string_view>

namespace bisac {

enum class Scheme {
  kStatic,        // q_m[n] = q_m[1]: no optimization
  kSemiDynamic,   // UAV-2 fixed at q2^f1 or q2^f2 from slot 1, UAV-1 optimized
  kManeuverable,  // both optimized (the letter's proposal)
  kNonRobust,     // ablation: maneuverable with eps = 0
};

// Where the semi-dynamic scheme holds UAV-2.
enum class FixedPlacement { kF1, kF2 };

struct SchemeConfig {
  Scheme scheme = Scheme::kManeuverable;
  FixedPlacement fixed = FixedPlacement::kF1;  // semi_dynamic only
  // "static", "semi_dynamic_f1", "maneuverable", ...: for tables and files.
  std::string Label() const;
};

std::string_view ToString(Scheme s);
std::string_view ToString(FixedPlacement f);
bool FromString(std::string_view text, Scheme* s);
bool FromString(std::string_view text, FixedPlacement* f);

}  // namespace bisac

#endif  // BISAC_CORE_SCHEME_H_
