#include "core/scheme.h"

namespace bisac {

std::string_view ToString(Scheme s) {
  switch (s) {
    case Scheme::kStatic: return "static";
    case Scheme::kSemiDynamic: return "semi_dynamic";
    case Scheme::kManeuverable: return "maneuverable";
    case Scheme::kNonRobust: return "non_robust";
  }
  return "?";
}

std::string_view ToString(FixedPlacement f) {
  return f == FixedPlacement::kF1 ? "f1" : "f2";
}

bool FromString(std::string_view text, Scheme* s) {
  for (Scheme c : {Scheme::kStatic, Scheme::kSemiDynamic, Scheme::kManeuverable,
                   Scheme::kNonRobust}) {
    if (text == ToString(c)) {
      *s = c;
      return true;
    }
  }
  return false;
}

bool FromString(std::string_view text, FixedPlacement* f) {
  if (text == "f1") { *f = FixedPlacement::kF1; return true; }
  if (text == "f2") { *f = FixedPlacement::kF2; return true; }
  return false;
}

std::string SchemeConfig::Label() const {
  std::string label(ToString(scheme));
  if (scheme == Scheme::kSemiDynamic) {
    label += '_';  // appended piecewise: GCC 12 warns falsely (-Wrestrict) on "_" + string&&
    label += ToString(fixed);
  }
  return label;
}

}  // namespace bisac
