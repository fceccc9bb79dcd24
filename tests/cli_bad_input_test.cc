// Bad input end to end (issue 6): every subcommand of the `bisac` binary and
// every field of scenario and campaign files rejects a bad value with exactly
// one line on stderr, "bisac SUB: error: ...", naming the field (or option),
// the value and what is allowed; exit status 2; and no output file.
#include <filesystem>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "bisac_process.h"
#include "montecarlo/scenario_file.h"

namespace bisac {
namespace {

using bisac::testing::RunBisac;
using bisac::testing::ScratchDir;
using bisac::testing::WriteText;

struct BadCase {
  std::vector<std::string> args;       // after "bisac"; OUT is replaced by the output path
  std::vector<std::string> must_name;  // substrings of the message (field, value, what is allowed)
};

const std::vector<std::string> kGeom = {"--u", "100,100", "--q1", "140,100", "--q2", "120,200"};

std::vector<std::string> Eval(std::vector<std::string> extra) {
  std::vector<std::string> a = {"eval"};
  a.insert(a.end(), kGeom.begin(), kGeom.end());
  a.insert(a.end(), extra.begin(), extra.end());
  return a;
}

// Runs one case in a fresh folder; checks status, message and no output.
void Check(const BadCase& c, const std::string& file_name = "", const std::string& file_text = "") {
  ScratchDir dir("bad_input");
  std::vector<std::string> args;
  const std::string out = dir / "out";
  for (const std::string& a : c.args) {
    if (a == "OUT") {
      args.push_back(out);
    } else if (a == "FILE") {
      args.push_back(dir / file_name);
    } else {
      args.push_back(a);
    }
  }
  if (!file_name.empty()) WriteText(dir / file_name, file_text);
  std::string cmdline;
  for (const std::string& a : c.args) cmdline += " " + a;
  const auto r = RunBisac(args, dir.path(), std::chrono::seconds(60));
  SCOPED_TRACE("bisac" + cmdline + (file_text.empty() ? "" : "\n  file: " + file_text));
  EXPECT_EQ(r.status, 2) << r.err;
  ASSERT_FALSE(r.err.empty());
  EXPECT_EQ(r.err.find('\n'), r.err.size() - 1) << "not exactly one line: " << r.err;
  EXPECT_EQ(r.err.rfind("bisac " + c.args[0] + ": error: ", 0), 0u) << r.err;
  for (const std::string& s : c.must_name) EXPECT_NE(r.err.find(s), std::string::npos) << "'" << s << "' in " << r.err;
  EXPECT_FALSE(std::filesystem::exists(out)) << "an output was written";
  // Nothing else in the folder but the input and the captured stderr.
  for (const auto& e : std::filesystem::directory_iterator(dir.path())) {
    const std::string n = e.path().filename().string();
    EXPECT_TRUE(n == "stderr.txt" || n == file_name) << "unexpected file " << n;
  }
}

TEST(CliBadInput, Eval) {
  const std::vector<BadCase> cases = {
      {{"eval", "--u", "100", "--q1", "1,2", "--q2", "3,4"}, {"--u", "'100'", "two finite numbers"}},
      {{"eval", "--u", "1,2", "--q1", "a,b", "--q2", "3,4"}, {"--q1", "'a,b'", "two finite numbers"}},
      {{"eval", "--u", "1,2", "--q1", "3,4", "--q2", "nan,0"}, {"--q2", "'nan,0'", "two finite numbers"}},
      {{"eval", "--u", "1,2", "--q1", "3,4", "--q2", "1e999,0"}, {"--q2", "1e999", "two finite numbers"}},
      {{"eval", "--u", "1,2", "--q1", "3,4", "--q2", "1e300,0"}, {"--q2", "1e300", "[-10000000, 10000000] m"}},
      {Eval({"--scenario", "/dev/zero"}), {"--scenario", "/dev/zero", "longer than"}},
      {{"eval", "--u", "-2e7,2", "--q1", "3,4", "--q2", "5,6"}, {"--u", "-2e7", "[-10000000, 10000000] m"}},
      {Eval({"--eps", "-1"}), {"--eps", "'-1'", ">= 0"}},
      {Eval({"--eps", "abc"}), {"--eps", "'abc'", ">= 0"}},
      {Eval({"--eps", "inf"}), {"--eps", "'inf'", "finite"}},
      {Eval({"--pt-dbm", "abc"}), {"--pt-dbm", "'abc'", "finite number"}},
      {Eval({"--pt-dbm", "1e999"}), {"--pt-dbm", "1e999", "finite number"}},
      {Eval({"--gamma-c-db", "loud"}), {"--gamma-c-db", "'loud'", "'off'"}},
      {Eval({"--scenario", "/nonexistent/s.toml"}), {"--scenario", "/nonexistent/s.toml"}},
      {{"eval", "--u", "1,2", "--q1", "3,4"}, {"--q2", "required"}},
      {Eval({"--bogus", "1"}), {"--bogus"}},
  };
  for (const BadCase& c : cases) Check(c);
}

TEST(CliBadInput, Episode) {
  const std::vector<BadCase> cases = {
      {{"episode", "--scheme", "fast", "--trace", "OUT"}, {"--scheme", "'fast'", "maneuverable"}},
      {{"episode", "--scheme", "semi_dynamic", "--fixed", "f3", "--trace", "OUT"}, {"--fixed", "'f3'", "f1 or f2"}},
      {{"episode", "--seed", "-1", "--trace", "OUT"}, {"--seed", "-1"}},
      {{"episode", "--seed", "abc", "--trace", "OUT"}, {"--seed", "abc"}},
      {{"episode", "--trial", "-3", "--trace", "OUT"}, {"--trial", "-3"}},
      {{"episode", "--pt-dbm", "abc", "--trace", "OUT"}, {"--pt-dbm", "abc"}},
      {{"episode", "--gamma-c-db", "x", "--trace", "OUT"}, {"--gamma-c-db", "'x'", "'off'"}},
      {{"episode", "--scenario", "/nonexistent.toml", "--trace", "OUT"}, {"--scenario", "/nonexistent.toml"}},
      {{"episode", "--scheme", "static"}, {"--trace", "required"}},
  };
  for (const BadCase& c : cases) Check(c);
}

TEST(CliBadInput, Convergence) {
  const std::vector<BadCase> cases = {
      {{"convergence", "--slot", "1", "--out", "OUT"}, {"--slot", "1", ">= 2"}},
      {{"convergence", "--slot", "31", "--out", "OUT"}, {"--slot", "31", "num_slots"}},
      {{"convergence", "--slot", "x", "--out", "OUT"}, {"--slot", "x"}},
      {{"convergence", "--pt-dbm", "30,abc", "--out", "OUT"}, {"--pt-dbm", "abc"}},
      {{"convergence", "--pt-dbm", "30,1e999", "--out", "OUT"}, {"--pt-dbm", "finite"}},
      {{"convergence", "--seed", "-2", "--out", "OUT"}, {"--seed", "-2"}},
      {{"convergence", "--gamma-c-db", "loud", "--out", "OUT"}, {"--gamma-c-db", "'loud'"}},
      {{"convergence", "--slot", "2"}, {"--out", "required"}},
  };
  for (const BadCase& c : cases) Check(c);
}

const char* kGoodCampaign = "trials = 2\nschemes = [\"maneuverable\"]\n[scenario]\nnum_slots = 3\n";

TEST(CliBadInput, Run) {
  const std::vector<std::pair<BadCase, std::string>> cases = {
      {{{"run", "FILE", "--out", "OUT", "--threads", "0"}, {"--threads", "0", ">= 1"}}, kGoodCampaign},
      {{{"run", "FILE", "--out", "OUT", "--trials", "0"}, {"--trials", "0", ">= 1"}}, kGoodCampaign},
      {{{"run", "FILE", "--out", "OUT", "--trials", "x"}, {"--trials", "x"}}, kGoodCampaign},
      {{{"run", "FILE", "--out", "OUT", "--seed", "-5"}, {"--seed", "-5", ">= 0"}}, kGoodCampaign},
      {{{"run", "FILE", "--out", "OUT", "--progress-every", "0"}, {"--progress-every", "0", "> 0"}}, kGoodCampaign},
      {{{"run", "FILE", "--out", "OUT", "--progress-every", "-3"}, {"--progress-every", "-3", "> 0"}}, kGoodCampaign},
      {{{"run", "FILE", "--out", "OUT", "--progress-every", "inf"}, {"--progress-every", "inf", "finite"}}, kGoodCampaign},
      {{{"run", "FILE", "--out", "OUT", "--progress-every", "x"}, {"--progress-every", "x"}}, kGoodCampaign},
      {{{"run", "FILE", "--out", "OUT", "--shard", "0/2", "--progress-every", "0"}, {"--progress-every", "0"}}, kGoodCampaign},
      {{{"run", "/nonexistent/c.toml", "--out", "OUT"}, {"/nonexistent/c.toml"}}, ""},
      // Not a campaign file: endless, a directory (issue 6: no hang, no memory blow-up).
      {{{"run", "/dev/zero", "--out", "OUT"}, {"/dev/zero", "longer than 1048576 bytes"}}, ""},
      {{{"run", "/dev/zero", "--out", "OUT", "--shard", "0/2"}, {"/dev/zero", "longer than"}}, ""},
      {{{"run", "/tmp", "--out", "OUT"}, {"/tmp", "is a directory"}}, ""},
      {{{"run", "FILE", "--out", "OUT"}, {"trials", "0", "integer"}}, "trials = 0\n"},
  };
  for (const auto& [c, text] : cases) Check(c, text.empty() ? "" : "c.toml", text);
}

TEST(CliBadInput, CalibratePsi) {
  const std::vector<BadCase> cases = {
      {{"calibrate-psi", "--trials", "0", "--json", "OUT"}, {"--trials", "0", ">= 1"}},
      {{"calibrate-psi", "--seed", "-1", "--json", "OUT"}, {"--seed", "-1", ">= 0"}},
      {{"calibrate-psi", "--progress-every", "0", "--json", "OUT"}, {"--progress-every", "0", "> 0"}},
      {{"calibrate-psi", "--p", "1.5", "--json", "OUT"}, {"p", "1.5"}},
      {{"calibrate-psi", "--p", "abc", "--json", "OUT"}, {"--p", "abc"}},
      {{"calibrate-psi", "--threads", "0", "--json", "OUT"}, {"threads", "0"}},
      {{"calibrate-psi", "--pt-dbm", "x", "--json", "OUT"}, {"--pt-dbm", "x"}},
      {{"calibrate-psi", "--gamma-c-db", "x", "--json", "OUT"}, {"--gamma-c-db", "'x'"}},
  };
  for (const BadCase& c : cases) Check(c);
}

// Every scenario field, given a value of the wrong type, through `eval
// --scenario` (the same loader serves every subcommand and [scenario]).
TEST(CliBadInput, EveryScenarioFieldRejectsAWrongValue) {
  int n = 0;
  for (const FieldInfo& f : ScenarioFields()) {
    std::string value = "\"bogus\"";
    std::string shown = "bogus";
    if (f.kind == FieldKind::kVec2) {
      value = "[1.0]";
      shown = "[ 1.0 ]";
    }
    const std::string text = f.name + " = " + value + "\n";
    Check({Eval({"--scenario", "FILE"}), {"--scenario", f.name, "must be"}}, "s.toml", text);
    ++n;
  }
  // Out-of-range values of the right type.
  const std::vector<std::pair<std::string, std::string>> range = {
      {"num_slots = 1\n", "num_slots"},           {"altitude1_m = 0.0\n", "altitude1_m"},
      {"nlos_factor = 1.5\n", "nlos_factor"},     {"confidence_p = 1.0\n", "confidence_p"},
      {"psi = -1.0\n", "psi"},                     {"tx_power_dbm = nan\n", "tx_power_dbm"},
      {"tx_power_dbm = 1e300\n", "tx_power_dbm"}, {"snr_threshold_db = inf\n", "snr_threshold_db"},
      {"num_tx_antennas = 0\n", "num_tx_antennas"}, {"uav1_start_m = [1.0, nan]\n", "uav1_start_m"},
      {"tracker = \"kalman\"\n", "tracker"},         {"bogus_key = 1\n", "bogus_key"},
      // Finite but beyond the ScenarioLimits ranges (once: infinite distances, a NaN FIM).
      {"altitude1_m = 1e300\n", "altitude1_m"},   {"reflection_power = 1e300\n", "reflection_power"},
      {"speed_of_light_mps = 1e-300\n", "speed_of_light_mps"}, {"num_slots = 100000\n", "num_slots"},
      {"uav1_start_m = [1e300, 0.0]\n", "uav1_start_m"},
  };
  for (const auto& [text, field] : range) {
    Check({Eval({"--scenario", "FILE"}), {"--scenario", field}}, "s.toml", text);
    ++n;
  }
  std::cout << "  " << n << " scenario-file cases\n";
}

// Every campaign key.
TEST(CliBadInput, EveryCampaignKeyRejectsABadValue) {
  const std::vector<std::pair<std::string, std::vector<std::string>>> cases = {
      {"trials = 0\n", {"trials", "0"}},
      {"trials = \"many\"\n", {"trials", "many"}},
      {"seed = -1\n", {"seed", "-1"}},
      {"psi = -1.0\n", {"psi", "-1"}},
      {"psi = \"guess\"\n", {"psi", "guess"}},
      {"psi = \"calibrate\"\ncalibration_trials = 0\n", {"calibration_trials", "0"}},
      {"calibration_seed = -4\n", {"calibration_seed", "-4"}},
      {"schemes = [\"fast\"]\n", {"schemes", "fast"}},
      {"schemes = []\n", {"schemes"}},
      {"schemes = [\"static\", \"static\"]\n", {"schemes", "static"}},
      {"output = 3\n", {"output", "3"}},
      {"per_trial = 3\n", {"per_trial", "3"}},
      {"name = 1\n", {"name", "1"}},
      {"bogus = 1\n", {"bogus"}},
      {"[scenario]\nnum_slots = 1\n", {"num_slots", "1"}},
      {"[sweep]\nnum_slots = []\n", {"num_slots"}},
      {"[sweep]\nnum_slots = [3, 3]\n", {"num_slots", "3"}},
      {"[sweep]\nuav1_start_m = [[1.0, 2.0]]\n", {"uav1_start_m"}},
      {"[sweep]\nbogus = [1]\n", {"bogus"}},
      {"[sweep]\ntx_power_dbm = [40, \"loud\"]\n", {"tx_power_dbm", "loud"}},
      {"trials = [\n", {"c.toml"}},
  };
  for (const auto& [text, names] : cases) {
    std::vector<std::string> must = names;
    must.push_back("c.toml:");
    Check({{"run", "FILE", "--out", "OUT", "--quiet"}, must}, "c.toml", text);
  }
  std::cout << "  " << cases.size() << " campaign-file cases\n";
}

}  // namespace
}  // namespace bisac
