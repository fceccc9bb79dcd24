// Fuzz target (issue 6): the campaign and scenario file parsers. The input is
// TOML text; it goes through ParseCampaign (campaign files, their [scenario]
// and [sweep] tables) and, as a scenario file, through toml::parse +
// ApplyScenarioTable (what LoadScenarioFile does after reading the file).
// Either may reject it; neither may crash, hang, leak or hit undefined
// behaviour, and a rejection must come with a message naming where.
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <string>
#include <string_view>

#include <toml++/toml.h>

#include "montecarlo/campaign.h"
#include "montecarlo/scenario_file.h"

namespace {

void Check(bool ok, const std::string& why) {
  if (!ok && why.empty()) std::abort();  // a rejection without a message
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  if (size > 4096) return 0;  // files are small; keep executions fast
  const std::string_view text(reinterpret_cast<const char*>(data), size);

  {
    bisac::Campaign c;
    std::string why;
    const bool ok = bisac::ParseCampaign(text, "fuzz.toml", &c, &why);
    Check(ok, why);
    if (ok) {
      std::string inner;
      Check(c.IsValid(&inner), inner);
      (void)c.ToJson().dump();
    }
  }
  {
    bisac::Scenario s;
    std::string why;
    bool ok = false;
    try {
      const toml::table table = toml::parse(text, std::string_view("fuzz.toml"));
      ok = bisac::ApplyScenarioTable(table, "fuzz.toml", &s, &why);
      Check(ok, why);
    } catch (const toml::parse_error&) {
      // rejected by toml++ (LoadScenarioFile turns this into FILE:LINE: ...)
    }
    if (ok) (void)bisac::ScenarioToJson(s).dump();
  }
  return 0;
}
