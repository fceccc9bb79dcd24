// A program of a user's own, built on the installed package with
// bisac_add_build_id (tests/build_id_test.cmake):
//   build_id_probe id          prints bisac::BuildId()
//   build_id_probe write DIR   writes the checkpoint DIR/checkpoint.bisackpt of a small campaign
//   build_id_probe resume DIR  resumes it: 0 when accepted; 2 with the refusal on stderr
#include <iostream>
#include <string>

#include <bisac/montecarlo/build_info.h>
#include <bisac/montecarlo/campaign.h>
#include <bisac/montecarlo/checkpoint.h>
#include <bisac/montecarlo/runner.h>

namespace {

constexpr const char* kCampaign = R"(name = "probe"
trials = 8
seed = 3
psi = 3e-7
schemes = ["maneuverable"]
[scenario]
num_slots = 4
)";

}  // namespace

int main(int argc, char** argv) {
  const std::string mode = argc > 1 ? argv[1] : "";
  if (mode == "id") {
    std::cout << bisac::BuildId() << "\n";
    return 0;
  }
  if (argc != 3 || (mode != "write" && mode != "resume")) {
    std::cerr << "usage: build_id_probe id | write DIR | resume DIR\n";
    return 2;
  }
  std::string why;
  bisac::Campaign campaign;
  if (!bisac::ParseCampaign(kCampaign, "probe.toml", &campaign, &why)) {
    std::cerr << why << "\n";
    return 2;
  }
  bisac::RunOptions options;
  options.threads = 1;
  options.checkpoint.path = std::string(argv[2]) + "/checkpoint.bisackpt";
  options.checkpoint.every_s = 1.0;
  bisac::PreparedCampaign prepared;
  if (mode == "write") {
    if (bisac::PrepareCampaign(campaign, options, nullptr, &prepared, &why) != bisac::RunStatus::kOk) {
      std::cerr << why << "\n";
      return 1;
    }
    bisac::Checkpointer writer(options.checkpoint, prepared, campaign, bisac::ShardSpec{},
                               bisac::CheckpointKind::kFold, 1);
    return writer.Write({}, 0, nlohmann::json::object()) ? 0 : 1;
  }
  options.checkpoint.resume = true;
  bisac::ResumedRun resumed;
  const bisac::RunStatus st = bisac::OpenCheckpointedRun(
      campaign, bisac::ShardSpec{}, bisac::CheckpointKind::kFold, options, nullptr, &prepared,
      &resumed, &why);
  if (st == bisac::RunStatus::kRefused) {
    std::cerr << why << "\n";
    return 2;
  }
  if (st != bisac::RunStatus::kOk || !resumed.found) {
    std::cerr << "not resumed: " << why << "\n";
    return 1;
  }
  std::cout << "resumed\n";
  return 0;
}
