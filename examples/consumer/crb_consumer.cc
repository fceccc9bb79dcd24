// A user's program against an installed bisac (issue 14): the CRB of the
// default (paper) scenario at u = (100, 100), q1 = (140, 100), q2 = (120, 200)
// (the letter's eq. 14 through bisac::CrbModel), printed as "crb_m2 <value>"
// in the shortest text that reads back to the same double, as `bisac eval`'s
// JSON prints it.
#include <charconv>
#include <cstdio>
#include <string>

#include <bisac/core/crb.h>
#include <bisac/core/scenario.h>

int main() {
  const bisac::Scenario scenario;  // the defaults are the paper scenario
  std::string why;
  if (!scenario.IsValid(&why)) {
    std::fprintf(stderr, "crb_consumer: %s\n", why.c_str());
    return 1;
  }
  const bisac::CrbModel crb(scenario);
  const bisac::Vec2 u_m(100.0, 100.0);
  const bisac::UavPair q{bisac::Vec2(140.0, 100.0), bisac::Vec2(120.0, 200.0)};
  const double crb_m2 = crb.Crb(u_m, q);

  char text[64];
  const std::to_chars_result r = std::to_chars(text, text + sizeof text, crb_m2);
  std::printf("crb_m2 %.*s\n", static_cast<int>(r.ptr - text), text);
  return 0;
}
