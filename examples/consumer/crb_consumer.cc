// A user's program against an installed bisac: the CRB of the default (paper)
// scenario at u = (100, 100), q1 = (140, 100), q2 = (120, 200), twice:
//   crb_m2 <value>       the letter's eq. 14 through bisac::CrbModel (bisac::core);
//   eval_crb_m2 <value>  the crb_m2 of bisac::Evaluate, the JSON of `bisac eval`
//                        (bisac::montecarlo);
// each in the shortest text that reads back to the same double, as `bisac
// eval`'s JSON prints it.
#include <charconv>
#include <cstdio>
#include <string>

#include <bisac/core/crb.h>
#include <bisac/core/scenario.h>
#include <bisac/montecarlo/eval_command.h>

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

  bisac::EvalInput in;
  in.u_m = u_m;
  in.q1_m = q.q1;
  in.q2_m = q.q2;
  const nlohmann::json eval = bisac::Evaluate(scenario, in);
  std::printf("eval_crb_m2 %s\n", eval.at("crb_m2").dump().c_str());
  return 0;
}
