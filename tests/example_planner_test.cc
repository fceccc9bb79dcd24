// The "Add your own planner" example of docs/extending.md
// (examples/planner/toward_target_planner.cc), compiled into a bisac binary
// of its own (bisac_example_planner) and run: its planner is known by name to
// `episode` and to campaign files, is scored beside the built-in schemes on
// the same draws, and leaves their results unchanged; the stock `bisac` does
// not know it.
#include <chrono>
#include <cmath>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "bisac_process.h"

namespace bisac {
namespace {

using testing::Child;
using testing::Lines;
using testing::ReadText;
using testing::ScratchDir;
using testing::Split;
using testing::WriteText;

const std::string kExample = BISAC_BINARY_DIR "/tests/bisac_example_planner";

int RunBinary(const std::string& binary, std::vector<std::string> args, const ScratchDir& dir,
        std::string* err) {
  args.insert(args.begin(), binary);
  Child child(args, dir / "stderr.txt");
  const int status = child.Wait(std::chrono::minutes(5));
  *err = ReadText(dir / "stderr.txt");
  return status;
}

std::size_t Column(const std::vector<std::string>& header, const std::string& name) {
  for (std::size_t k = 0; k < header.size(); ++k) {
    if (header[k] == name) return k;
  }
  ADD_FAILURE() << "no column " << name;
  return 0;
}

TEST(ExamplePlanner, RunsAsAnEpisodeOfTheExtendedBinary) {
  ScratchDir dir("example_planner");
  std::string err;
  ASSERT_EQ(RunBinary(kExample, {"episode", "--scheme", "toward_target", "--seed", "1", "--trace",
                           dir / "t.csv"},
                dir, &err),
            0)
      << err;
  EXPECT_EQ(err.rfind("toward_target: slots 2..30", 0), 0u) << err;
  const std::vector<std::string> lines = Lines(ReadText(dir / "t.csv"));
  ASSERT_EQ(lines.size(), 31u);
  const std::vector<std::string> h = Split(lines[0]);
  // What the example promises: steps of at most Vmax dT = 10 m toward u_hat,
  // never closer than H = 50 m horizontally when it had to move.
  for (std::size_t i = 2; i < lines.size(); ++i) {
    const std::vector<std::string> a = Split(lines[i - 1]), b = Split(lines[i]);
    const double dx = std::stod(b[Column(h, "q1x_m")]) - std::stod(a[Column(h, "q1x_m")]);
    const double dy = std::stod(b[Column(h, "q1y_m")]) - std::stod(a[Column(h, "q1y_m")]);
    EXPECT_LE(std::hypot(dx, dy), 10.0 * (1 + 1e-12)) << lines[i];
    if (std::hypot(dx, dy) > 0.0) {
      const double rx = std::stod(b[Column(h, "q1x_m")]) - std::stod(b[Column(h, "xpred_m")]);
      const double ry = std::stod(b[Column(h, "q1y_m")]) - std::stod(b[Column(h, "ypred_m")]);
      EXPECT_GE(std::hypot(rx, ry), 50.0 * (1 - 1e-12)) << lines[i];
    }
  }
  // The stock binary has no such planner.
  EXPECT_EQ(RunBinary(testing::BisacBinary(),
                {"episode", "--scheme", "toward_target", "--trace", dir / "u.csv"}, dir, &err),
            2);
  EXPECT_NE(err.find("--scheme = 'toward_target': must be semi_dynamic or one of static,"),
            std::string::npos)
      << err;
}

TEST(ExamplePlanner, IsScoredBesideTheBuiltInsWithoutChangingThem) {
  ScratchDir dir("example_campaign");
  const std::string campaign = R"(name = "example"
trials = 6
seed = 3
psi = 3e-7
schemes = [SCHEMES]
[scenario]
num_slots = 6
[sweep]
snr_threshold_db = [25, 38]
)";
  auto with = [&](const std::string& schemes) {
    std::string text = campaign;
    text.replace(text.find("SCHEMES"), 7, schemes);
    return text;
  };
  WriteText(dir / "both.toml", with(R"("maneuverable", "toward_target")"));
  WriteText(dir / "one.toml", with(R"("maneuverable")"));
  std::string err;
  ASSERT_EQ(RunBinary(kExample, {"run", dir / "both.toml", "--out", dir / "both", "--quiet"}, dir, &err),
            0)
      << err;
  ASSERT_EQ(RunBinary(testing::BisacBinary(), {"run", dir / "one.toml", "--out", dir / "one", "--quiet"},
                dir, &err),
            0)
      << err;
  std::string maneuverable_both, maneuverable_one;
  int toward_rows = 0;
  for (const std::string& l : Lines(ReadText(dir / "both/summary.csv"))) {
    if (l.rfind("maneuverable,", 0) == 0) maneuverable_both += l + "\n";
    if (l.rfind("toward_target,none,", 0) == 0) ++toward_rows;
  }
  for (const std::string& l : Lines(ReadText(dir / "one/summary.csv"))) {
    if (l.rfind("maneuverable,", 0) == 0) maneuverable_one += l + "\n";
  }
  EXPECT_EQ(toward_rows, 2 * 7);  // 2 points x (slots 1..6 + "all")
  EXPECT_FALSE(maneuverable_one.empty());
  EXPECT_EQ(maneuverable_both, maneuverable_one);
}

}  // namespace
}  // namespace bisac
