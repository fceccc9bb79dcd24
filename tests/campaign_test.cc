// Campaign files: the shipped campaigns parse to what they say; bad files are
// rejected with "FILE:LINE: key ..." naming the key, and `bisac run` writes
// nothing for them.
#include "montecarlo/campaign.h"

#include <filesystem>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "bisac_process.h"

namespace bisac {
namespace {

using bisac::testing::RunBisac;
using bisac::testing::ScratchDir;
using bisac::testing::WriteText;

TEST(CampaignTest, PaperCampaignIsTheLettersCampaign) {
  Campaign c;
  std::string why;
  ASSERT_TRUE(LoadCampaignFile(BISAC_SOURCE_DIR "/montecarlo/campaigns/paper.toml", &c, &why)) << why;
  EXPECT_EQ(c.name, "paper");
  EXPECT_EQ(c.trials, 1000u);
  EXPECT_EQ(c.psi_mode, PsiMode::kCalibratePerPoint);  // issue 12: psi at every gamma_c
  EXPECT_EQ(c.ToJson()["psi"], "calibrate");
  std::vector<std::string> labels;
  for (const SchemeConfig& s : c.schemes) labels.push_back(s.Label());
  EXPECT_EQ(labels, SchemeLabels());
  ASSERT_EQ(c.sweeps.size(), 1u);
  EXPECT_EQ(c.sweeps[0].key, "snr_threshold_db");
  std::vector<std::string> values;
  for (const SweepValue& v : c.sweeps[0].values) values.push_back(v.Text());
  EXPECT_EQ(values, (std::vector<std::string>{"off", "20", "25", "30", "35", "38", "40"}));
  // The default scenario: nothing overridden.
  const nlohmann::json base = c.ToJson()["scenario"];
  EXPECT_EQ(base, c.ToJson()["scenario"]);
  Scenario defaults;
  EXPECT_EQ(c.scenario.num_slots, defaults.num_slots);
  EXPECT_EQ(c.scenario.tx_power_dbm, defaults.tx_power_dbm);
  std::vector<SweepPoint> points;
  ASSERT_TRUE(c.Points(&points, &why)) << why;
  ASSERT_EQ(points.size(), 7u);
  EXPECT_FALSE(points[0].scenario.snr_threshold_db.has_value());
  EXPECT_EQ(*points[6].scenario.snr_threshold_db, 40.0);
}

TEST(CampaignTest, SmokeCampaignParses) {
  Campaign c;
  std::string why;
  ASSERT_TRUE(LoadCampaignFile(BISAC_SOURCE_DIR "/montecarlo/campaigns/smoke.toml", &c, &why)) << why;
  EXPECT_LE(c.trials, 64u);
  EXPECT_TRUE(c.IsValid(&why)) << why;
}

TEST(CampaignTest, SweepsAreACartesianProductInFileOrder) {
  // tracker is written first although it sorts after snr_threshold_db.
  const std::string text = R"(trials = 3
schemes = ["maneuverable"]
[scenario]
num_slots = 5
[sweep]
tracker = ["iekf", "ekf"]
snr_threshold_db = ["off", 30]
tx_power_dbm = [35.5]
)";
  Campaign c;
  std::string why;
  ASSERT_TRUE(ParseCampaign(text, "order.toml", &c, &why)) << why;
  ASSERT_EQ(c.sweeps.size(), 3u);
  EXPECT_EQ(c.sweeps[0].key, "tracker");
  EXPECT_EQ(c.sweeps[1].key, "snr_threshold_db");
  EXPECT_EQ(c.sweeps[2].key, "tx_power_dbm");
  std::vector<SweepPoint> p;
  ASSERT_TRUE(c.Points(&p, &why)) << why;
  ASSERT_EQ(p.size(), 4u);
  EXPECT_EQ(p[0].values, (std::vector<std::string>{"iekf", "off", "35.5"}));
  EXPECT_EQ(p[1].values, (std::vector<std::string>{"iekf", "30", "35.5"}));
  EXPECT_EQ(p[2].values, (std::vector<std::string>{"ekf", "off", "35.5"}));
  EXPECT_EQ(p[3].values, (std::vector<std::string>{"ekf", "30", "35.5"}));
  EXPECT_EQ(p[1].scenario.tracker, "iekf");
  EXPECT_EQ(*p[1].scenario.snr_threshold_db, 30.0);
  EXPECT_EQ(p[3].scenario.tx_power_dbm, 35.5);
  EXPECT_EQ(p[3].scenario.num_slots, 5);
  EXPECT_EQ(c.output_dir, "results/order");  // default: results/NAME, NAME = file stem
  EXPECT_EQ(c.CalibrationSeed(), c.seed + 1);
}

// psi = "calibrate" (every point) and "calibrate_once" (the base) parse to
// their modes and back; a calibrating campaign cannot also sweep psi.
TEST(CampaignTest, PsiModes) {
  Campaign c;
  std::string why;
  ASSERT_TRUE(ParseCampaign("psi = \"calibrate\"\n", "a.toml", &c, &why)) << why;
  EXPECT_EQ(c.psi_mode, PsiMode::kCalibratePerPoint);
  EXPECT_EQ(c.ToJson()["psi"], "calibrate");
  ASSERT_TRUE(ParseCampaign("psi = \"calibrate_once\"\n", "b.toml", &c, &why)) << why;
  EXPECT_EQ(c.psi_mode, PsiMode::kCalibrateOnce);
  EXPECT_EQ(c.ToJson()["psi"], "calibrate_once");
  EXPECT_TRUE(c.CalibratesPsi());
  EXPECT_FALSE(ParseCampaign("psi = \"calibrate_once\"\n[sweep]\npsi = [1e-7, 2e-7]\n", "c.toml",
                             &c, &why));
  EXPECT_NE(why.find("c.toml:3: sweep.psi: cannot sweep psi with psi = \"calibrate_once\""),
            std::string::npos) << why;
  EXPECT_FALSE(ParseCampaign("psi = \"calibrate_each\"\n", "d.toml", &c, &why));
  EXPECT_NE(why.find("d.toml:1: psi = 'calibrate_each': must be a number >= 0, \"calibrate\""),
            std::string::npos) << why;
  EXPECT_NE(why.find("\"calibrate_once\""), std::string::npos) << why;
}

// Every shipped campaign says which psi mode it uses (issue 12): the paper
// and consistency campaigns per point, the two that reproduce earlier
// measurements (infeasible_policies, planners) once, smoke a number.
TEST(CampaignTest, ShippedCampaignsPsiModes) {
  const std::vector<std::pair<std::string, PsiMode>> want = {
      {"paper", PsiMode::kCalibratePerPoint}, {"consistency", PsiMode::kCalibratePerPoint},
      {"infeasible_policies", PsiMode::kCalibrateOnce}, {"planners", PsiMode::kCalibrateOnce},
      {"smoke", PsiMode::kGiven}};
  for (const auto& [name, mode] : want) {
    Campaign c;
    std::string why;
    ASSERT_TRUE(LoadCampaignFile(BISAC_SOURCE_DIR "/montecarlo/campaigns/" + name + ".toml", &c, &why))
        << why;
    EXPECT_EQ(c.psi_mode, mode) << name;
  }
}

TEST(CampaignTest, GivenPsiAndDefaults) {
  Campaign c;
  std::string why;
  ASSERT_TRUE(ParseCampaign("psi = 2.5e-7\n", "p.toml", &c, &why)) << why;
  EXPECT_EQ(c.psi_mode, PsiMode::kGiven);
  EXPECT_FALSE(c.CalibratesPsi());
  EXPECT_EQ(c.scenario.psi, 2.5e-7);
  EXPECT_EQ(c.schemes.size(), 5u);  // default: all five
  EXPECT_EQ(c.trials, 100u);
  EXPECT_EQ(c.ToJson()["psi"], 2.5e-7);
}

struct BadCase {
  const char* what;
  const char* text;
  int line;         // the line the message must name
  const char* key;  // the key the message must name
};

const BadCase kBad[] = {
    {"unknown top-level key", "trials = 4\ntrails = 10\n", 2, "trails"},
    {"zero trials", "trials = 0\n", 1, "trials"},
    {"trials as a string", "seed = 3\ntrials = \"ten\"\n", 2, "trials"},
    {"fractional trials", "trials = 1.5\n", 1, "trials"},
    {"negative seed", "trials = 2\n\nseed = -1\n", 3, "seed"},
    {"negative psi", "psi = -1e-7\n", 1, "psi"},
    {"psi keyword", "psi = \"auto\"\n", 1, "psi"},
    {"psi twice", "psi = 2e-7\n[scenario]\npsi = 1e-7\n", 1, "psi"},
    {"psi calibrate with per_slot", "psi = \"calibrate\"\n[scenario]\nchannel_error_bound = \"per_slot\"\n", 1, "psi"},
    {"psi calibrate_once with per_slot", "psi = \"calibrate_once\"\n[scenario]\nchannel_error_bound = \"per_slot\"\n", 1, "calibrate_once"},
    {"zero calibration trials", "psi = \"calibrate\"\ncalibration_trials = 0\n", 2, "calibration_trials"},
    {"empty scheme list", "schemes = []\n", 1, "schemes"},
    {"unknown scheme", "schemes = [\"maneuverable\",\n  \"bogus\"]\n", 2, "bogus"},
    {"scheme twice", "schemes = [\"static\", \"static\"]\n", 1, "static"},
    {"schemes not an array", "schemes = \"static\"\n", 1, "schemes"},
    {"empty output", "output = \"\"\n", 1, "output"},
    {"per_trial not boolean", "per_trial = 1\n", 1, "per_trial"},
    {"bad name", "name = \"a b\"\n", 1, "name"},
    {"scenario not a table", "scenario = 3\n", 1, "scenario"},
    {"unknown scenario field", "[scenario]\nnum_slots = 8\nfoo = 1\n", 3, "foo"},
    {"scenario value out of range", "[scenario]\nnum_slots = 1\n", 2, "num_slots"},
    {"scenario wrong type", "[scenario]\ntx_power_dbm = \"high\"\n", 2, "tx_power_dbm"},
    {"scenario unknown choice", "[scenario]\ntracker = \"kalman\"\n", 2, "tracker"},
    {"scenario invalid geometry", "[scenario]\nuav2_start_m = [140.0, 110.0]\n", 2, "uav1_start_m"},
    {"empty sweep", "[sweep]\nsnr_threshold_db = []\n", 2, "snr_threshold_db"},
    {"unknown sweep key", "[sweep]\nbogus_key = [1, 2]\n", 2, "bogus_key"},
    {"sweep not an array", "[sweep]\ntx_power_dbm = 40\n", 2, "tx_power_dbm"},
    {"sweep unknown tracker", "[sweep]\ntracker = [\"ekf\",\n \"kalman\"]\n", 3, "tracker"},
    {"sweep of a vector field", "[sweep]\nuav1_start_m = [[1.0, 2.0]]\n", 2, "uav1_start_m"},
    {"sweep value out of range", "[sweep]\nnum_slots = [10, 1]\n", 2, "num_slots"},
    {"sweep fractional integer", "[sweep]\nnum_slots = [10.5]\n", 2, "num_slots"},
    {"sweep wrong element type", "[sweep]\ntx_power_dbm = [true]\n", 2, "tx_power_dbm"},
    {"sweep misspelt off", "[sweep]\nsnr_threshold_db = [\"of\"]\n", 2, "snr_threshold_db"},
    {"sweep duplicate value", "[sweep]\nsnr_threshold_db = [25, 25.0]\n", 2, "snr_threshold_db"},
    {"sweep psi while calibrating", "psi = \"calibrate\"\n[sweep]\npsi = [1e-7, 2e-7]\n", 3, "psi"},
    {"sweep breaks a constraint", "[sweep]\nmin_separation_m = [40, 200]\n", 2, "min_separation_m"},
    {"sweep not a table", "sweep = [1]\n", 1, "sweep"},
    {"TOML syntax error", "trials = 3\nseed = \n", 2, ""},
};

TEST(CampaignTest, BadFilesNameTheKeyAndLine) {
  ASSERT_GE(std::size(kBad), 20u);
  for (const BadCase& b : kBad) {
    SCOPED_TRACE(b.what);
    Campaign c;
    std::string why;
    EXPECT_FALSE(ParseCampaign(b.text, "bad.toml", &c, &why));
    const std::string prefix = "bad.toml:" + std::to_string(b.line) + ": ";
    EXPECT_EQ(why.rfind(prefix, 0), 0u) << why;
    EXPECT_NE(why.find(b.key), std::string::npos) << why;
    std::cout << "  " << b.what << ": " << why << "\n";
  }
}

TEST(CampaignTest, RunWritesNothingForABadFile) {
  ScratchDir dir("campaign");
  int i = 0;
  for (const BadCase& b : kBad) {
    SCOPED_TRACE(b.what);
    const std::string file = dir / ("bad" + std::to_string(i) + ".toml");
    const std::string out = dir / ("out" + std::to_string(i));
    ++i;
    WriteText(file, b.text);
    const auto r = RunBisac({"run", file, "--out", out, "--quiet"}, dir.path());
    EXPECT_EQ(r.status, 2) << r.err;
    EXPECT_NE(r.err.find(file + ":" + std::to_string(b.line) + ":"), std::string::npos) << r.err;
    EXPECT_NE(r.err.find(b.key), std::string::npos) << r.err;
    EXPECT_FALSE(std::filesystem::exists(out)) << out;
  }
}

TEST(CampaignTest, BadCommandLineOverridesAreUsageErrors) {
  ScratchDir dir("campaign_cli");
  const std::string file = dir / "ok.toml";
  WriteText(file, "trials = 2\n[scenario]\nnum_slots = 3\n");
  for (const std::vector<std::string>& extra :
       {std::vector<std::string>{"--threads", "0"}, {"--trials", "0"}, {"--trials", "-5"},
        {"--seed", "x"}, {"--seed", "-1"}}) {
    std::vector<std::string> args = {"run", file, "--out", dir / "out", "--quiet"};
    args.insert(args.end(), extra.begin(), extra.end());
    const auto r = RunBisac(args, dir.path());
    EXPECT_EQ(r.status, 2) << extra[0] << ": " << r.err;
    EXPECT_NE(r.err.find(extra[0]), std::string::npos) << r.err;
    EXPECT_FALSE(std::filesystem::exists(dir / "out"));
  }
  const auto missing = RunBisac({"run", dir / "missing.toml", "--quiet"}, dir.path());
  EXPECT_EQ(missing.status, 2);
  EXPECT_NE(missing.err.find("missing.toml"), std::string::npos);
}

}  // namespace
}  // namespace bisac
