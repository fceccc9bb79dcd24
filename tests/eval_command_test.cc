// Tests of `bisac eval` (montecarlo/eval_command.h, montecarlo/cli/eval_subcommand.cc): the JSON
// of Evaluate against the core models, the argument parsers, and the binary
// itself: a table of bad invocations each rejected with exit status 2 and a
// one-line message naming the argument or field, and good invocations whose
// crb_m2 matches CrbModel.
#include "montecarlo/eval_command.h"

#include <sys/wait.h>
#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <limits>
#include <sstream>
#include <string>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "core/channel.h"
#include "core/crb.h"
#include "core/measurement.h"
#include "core/robust_snr.h"
#include "core/scenario.h"
#include "montecarlo/scenario_file.h"

namespace bisac {
namespace {

TEST(EvalEvaluate, MatchesTheCoreModelsAtTheDefaultGeometry) {
  // Hand values at u = (100, 100), q1 = (140, 100), q2 = (120, 200) are
  // worked out in crb_test, measurement_test and channel_test; here the JSON
  // must carry exactly the core models' numbers.
  const Scenario s;
  EvalInput in{Vec2(100, 100), Vec2(140, 100), Vec2(120, 200), 3e-7, std::nullopt};
  const nlohmann::json j = Evaluate(s, in);
  const CrbModel crb(s);
  const ChannelModel ch(s);
  const DelayMeasurement meas(s);
  const UavPair q{in.q1_m, in.q2_m};
  EXPECT_EQ(j["crb_m2"].get<double>(), crb.Crb(in.u_m, q));
  EXPECT_NEAR(j["crb_m2"].get<double>(), 0.131173764905618, 1e-13);
  EXPECT_FALSE(j["crb_unbounded"].get<bool>());
  const double d1 = std::sqrt(4100.0), d2 = std::sqrt(12900.0);
  EXPECT_NEAR(j["d_m"][0].get<double>(), d1, 1e-12);
  EXPECT_NEAR(j["d_m"][1].get<double>(), d2, 1e-12);
  EXPECT_NEAR(j["sigma_tau_s"][0].get<double>(), 3.075e-10, 1e-22);
  EXPECT_NEAR(j["sigma_tau_s"][1].get<double>(), 9.675e-10, 1e-22);
  EXPECT_NEAR(j["gain"].get<double>(), 5.6493855848562975e-12, 1e-23);
  EXPECT_NEAR(j["snr_db"].get<double>(), 37.52001217444872, 1e-11);
  EXPECT_NEAR(j["los_probability"].get<double>(), 0.43320801519580504, 1e-12);
  const Fim2 fim = crb.Fim(in.u_m, q);
  EXPECT_EQ(j["fim"][0][0].get<double>(), fim.pa);
  EXPECT_EQ(j["fim"][0][1].get<double>(), fim.pc);
  EXPECT_EQ(j["fim"][1][1].get<double>(), fim.pb);
  // Worst-case SNR: Pt (|h| - eps)^2 / sigma^2 with |h| = sqrt(5.6494e-12)
  // = 2.37685e-6, eps = 3e-7: 10 * (2.07685e-6)^2 / 1e-14 = 4313.3 -> 36.348 dB.
  const double a = std::sqrt(5.6493855848562975e-12) - 3e-7;
  EXPECT_NEAR(j["snr_worst_db"].get<double>(), 10 * std::log10(10 * a * a / 1e-14), 1e-10);
  // gamma_c = 25 dB: need |h| >= eps + sqrt(3.1623e-13) = 3e-7 + 5.6234e-7
  // = 8.6234e-7 <= 2.3769e-6: ok.
  EXPECT_EQ(j["gamma_c_db"].get<double>(), 25.0);
  EXPECT_TRUE(j["robust_snr_ok"].get<bool>());
  const RobustDisc disc = ComputeRobustDisc(ch, s.los_angle, 3e-7, MakeSnrRequirement(ch, 25.0));
  EXPECT_EQ(j["r_max_m"].get<double>(), disc.r_max_m);
}

TEST(EvalEvaluate, UnboundedCrbPrintsNullWithFlag) {
  Scenario s;
  s.snr_threshold_db.reset();
  const nlohmann::json j = Evaluate(s, EvalInput{Vec2(100, 100), Vec2(100, 100), Vec2(120, 200), 0.0, std::nullopt});
  EXPECT_TRUE(j["crb_m2"].is_null());
  EXPECT_TRUE(j["crb_unbounded"].get<bool>());
  EXPECT_EQ(j["gamma_c_db"], "off");
  EXPECT_TRUE(j["robust_snr_ok"].get<bool>());
}

TEST(EvalParse, Vec2AndGammaC) {
  Vec2 v;
  std::string why;
  EXPECT_TRUE(ParseVec2("1.5,-2e2", "--u", &v, &why));
  EXPECT_EQ(v, Vec2(1.5, -200.0));
  for (const char* bad : {"", "1", "1,", ",2", "a,2", "1,2,3", "nan,1", "1,inf", "1;2", "1 ,2x"}) {
    why.clear();
    EXPECT_FALSE(ParseVec2(bad, "--q1", &v, &why)) << bad;
    EXPECT_EQ(why.rfind("--q1 = '", 0), 0u) << why;
  }
  std::optional<double> g = 25.0;
  EXPECT_TRUE(ParseGammaC("off", "--gamma-c-db", &g, &why));
  EXPECT_FALSE(g.has_value());
  EXPECT_TRUE(ParseGammaC("-3.5", "--gamma-c-db", &g, &why));
  EXPECT_EQ(*g, -3.5);
  for (const char* bad : {"", "abc", "OFF", "inf", "nan", "25dB"}) {
    why.clear();
    EXPECT_FALSE(ParseGammaC(bad, "--gamma-c-db", &g, &why)) << bad;
    EXPECT_EQ(why.rfind("--gamma-c-db = '", 0), 0u) << why;
  }
}

// ---- The binary. ----

struct ProcessResult {
  int status = -1;
  std::string out, err;
};

class EvalBinaryTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = std::filesystem::temp_directory_path() /
           ("bisac_eval_test_" + std::to_string(::getpid()) + "_" +
            ::testing::UnitTest::GetInstance()->current_test_info()->name());
    std::filesystem::create_directories(dir_);
    ASSERT_TRUE(std::filesystem::exists(binary_)) << binary_;
  }
  void TearDown() override { std::filesystem::remove_all(dir_); }

  std::string Write(const std::string& name, const std::string& text) {
    const std::string path = (dir_ / name).string();
    std::ofstream(path) << text;
    return path;
  }
  static std::string Slurp(const std::filesystem::path& p) {
    std::ifstream in(p);
    std::stringstream ss;
    ss << in.rdbuf();
    return ss.str();
  }
  // Runs `bisac ARGS` (ARGS already shell-quoted), capturing both streams.
  ProcessResult Bisac(const std::string& args) {
    const auto out = dir_ / "stdout.txt", err = dir_ / "stderr.txt";
    const std::string cmd = "'" + binary_ + "' " + args + " >'" + out.string() + "' 2>'" +
                            err.string() + "'";
    const int rc = std::system(cmd.c_str());
    ProcessResult r;
    r.status = WIFEXITED(rc) ? WEXITSTATUS(rc) : -1;
    r.out = Slurp(out);
    r.err = Slurp(err);
    return r;
  }

  std::filesystem::path dir_;
  const std::string binary_ = BISAC_BINARY_DIR "/montecarlo/bisac";
};

constexpr const char* kGood = "--u 100,100 --q1 140,100 --q2 120,200";

TEST_F(EvalBinaryTest, RejectsBadInvocationsWithStatus2AndANamedArgument) {
  const std::string unknown = Write("unknown.toml", "num_slots = 30\nno_such_key = 1\n");
  const std::string wrong_type = Write("type.toml", "num_slots = 2.5\n");
  const std::string invalid = Write("invalid.toml", "confidence_p = 1.5\n");
  const std::string bad_choice = Write("choice.toml", "los_angle = \"vertical\"\n");
  const std::string bad_vec = Write("vec.toml", "uav1_start_m = [1.0]\n");
  const std::string syntax = Write("syntax.toml", "num_slots = \n");
  const std::string too_close = Write("close.toml", "uav2_start_m = [140.0, 110.0]\n");
  const std::string missing = (dir_ / "does_not_exist.toml").string();
  struct Case {
    std::string args;
    std::string name;  // the argument or field the message must name
  };
  const Case cases[] = {
      {"eval --u 1 --q1 140,100 --q2 120,200", "--u"},
      {"eval --u abc,100 --q1 140,100 --q2 120,200", "--u"},
      {"eval --u 100,100,3 --q1 140,100 --q2 120,200", "--u"},
      {"eval --u 100, --q1 140,100 --q2 120,200", "--u"},
      {"eval --q1 140,100 --q2 120,200", "--u"},
      {"eval --u 100,100 --q2 120,200", "--q1"},
      {"eval --u 100,100 --q1 140,100", "--q2"},
      {"eval --u 100,100 --q1 nan,100 --q2 120,200", "--q1"},
      {"eval --u 100,100 --q1 140,100 --q2 120,inf", "--q2"},
      {std::string("eval ") + kGood + " --eps -1", "--eps"},
      {std::string("eval ") + kGood + " --eps abc", "--eps"},
      {std::string("eval ") + kGood + " --eps nan", "--eps"},
      {std::string("eval ") + kGood + " --gamma-c-db abc", "--gamma-c-db"},
      {std::string("eval ") + kGood + " --gamma-c-db inf", "--gamma-c-db"},
      {std::string("eval ") + kGood + " --scenario '" + unknown + "'", "no_such_key"},
      {std::string("eval ") + kGood + " --scenario '" + wrong_type + "'", "num_slots"},
      {std::string("eval ") + kGood + " --scenario '" + invalid + "'", "confidence_p"},
      {std::string("eval ") + kGood + " --scenario '" + bad_choice + "'", "los_angle"},
      {std::string("eval ") + kGood + " --scenario '" + bad_vec + "'", "uav1_start_m"},
      {std::string("eval ") + kGood + " --scenario '" + syntax + "'", "--scenario"},
      {std::string("eval ") + kGood + " --scenario '" + too_close + "'", "uav1_start_m"},
      {std::string("eval ") + kGood + " --scenario '" + missing + "'", "--scenario"},
      {std::string("eval ") + kGood + " --bogus 1", "--bogus"},
  };
  static_assert(sizeof(cases) / sizeof(cases[0]) >= 15);
  for (const Case& c : cases) {
    const ProcessResult r = Bisac(c.args);
    EXPECT_EQ(r.status, 2) << c.args << "\nstderr: " << r.err;
    EXPECT_TRUE(r.out.empty()) << c.args << "\nstdout: " << r.out;
    // Exactly one line, "bisac eval: error: ...", naming the argument.
    ASSERT_FALSE(r.err.empty()) << c.args;
    EXPECT_EQ(r.err.find('\n'), r.err.size() - 1) << c.args << "\nstderr: " << r.err;
    EXPECT_EQ(r.err.rfind("bisac eval: error: ", 0), 0u) << c.args << "\nstderr: " << r.err;
    EXPECT_NE(r.err.find(c.name), std::string::npos)
        << c.args << "\nexpected '" << c.name << "' in: " << r.err;
  }
  // No subcommand at all is a usage error too.
  const ProcessResult none = Bisac("");
  EXPECT_EQ(none.status, 2) << none.err;
  EXPECT_FALSE(none.err.empty());
}

TEST_F(EvalBinaryTest, GoodInvocationPrintsJsonMatchingCrbModel) {
  {
    const ProcessResult r = Bisac(std::string("eval ") + kGood);
    ASSERT_EQ(r.status, 0) << r.err;
    const nlohmann::json j = nlohmann::json::parse(r.out);
    const Scenario s;
    const double crb = CrbModel(s).Crb(Vec2(100, 100), UavPair{Vec2(140, 100), Vec2(120, 200)});
    // JSON prints doubles round-trip exact; allow one ulp-scale difference.
    EXPECT_NEAR(j["crb_m2"].get<double>(), crb, 4e-16 * crb);
    EXPECT_NEAR(j["crb_m2"].get<double>(), 0.131173764905618, 1e-13);
    EXPECT_EQ(j["gamma_c_db"].get<double>(), 25.0);
  }
  {
    // A scenario file and overrides: the model of the loaded scenario.
    const std::string path = Write("s.toml",
                                   "reflection_power = 1e-3\n"
                                   "altitude2_m = 80\n"
                                   "snr_threshold_db = 30\n");
    const ProcessResult r = Bisac("eval --u 10,20 --q1 60,-10 --q2 -30,55 --eps 1e-7 --gamma-c-db off --scenario '" +
                        path + "'");
    ASSERT_EQ(r.status, 0) << r.err;
    const nlohmann::json j = nlohmann::json::parse(r.out);
    Scenario s;
    std::string why;
    ASSERT_TRUE(LoadScenarioFile(path, &s, &why)) << why;
    const double crb = CrbModel(s).Crb(Vec2(10, 20), UavPair{Vec2(60, -10), Vec2(-30, 55)});
    EXPECT_NEAR(j["crb_m2"].get<double>(), crb, 4e-16 * crb);
    // The file's values are in effect (altitude 80 for UAV-2 changes d2).
    EXPECT_NEAR(j["d_m"][1].get<double>(), std::sqrt(40.0 * 40.0 + 35.0 * 35.0 + 6400.0), 1e-12);
    // --gamma-c-db off overrides the file's 30 dB.
    EXPECT_EQ(j["gamma_c_db"], "off");
    EXPECT_EQ(j["eps"].get<double>(), 1e-7);
  }
  {
    // A singular geometry prints null with the flag, still status 0.
    const ProcessResult r = Bisac("eval --u 100,100 --q1 100,100 --q2 120,200");
    ASSERT_EQ(r.status, 0) << r.err;
    const nlohmann::json j = nlohmann::json::parse(r.out);
    EXPECT_TRUE(j["crb_m2"].is_null());
    EXPECT_TRUE(j["crb_unbounded"].get<bool>());
  }
}

}  // namespace
}  // namespace bisac
