// Tests of the scenario (core/scenario.h) and scenario files
// (montecarlo/scenario_file.h): IsValid rejects each bad value naming the
// field; files load over the defaults, report bad keys with their line, and
// ScenarioToJson / LoadScenarioFile round-trip every field.
#include "core/scenario.h"

#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <functional>
#include <limits>
#include <string>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "montecarlo/scenario_file.h"

namespace bisac {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();
constexpr double kNan = std::numeric_limits<double>::quiet_NaN();

TEST(ScenarioValid, DefaultIsValid) {
  const Scenario s;
  std::string why = "untouched";
  EXPECT_TRUE(s.IsValid(&why));
  EXPECT_TRUE(s.IsValid(nullptr));
  // The paper defaults of SPEC section 1.
  EXPECT_EQ(s.num_slots, 30);
  EXPECT_EQ(s.slot_s, 0.5);
  EXPECT_EQ(s.altitude1_m, 50.0);
  EXPECT_EQ(s.num_tx_antennas, 16);
  EXPECT_EQ(s.path_loss_exponent, 2.76);
  EXPECT_EQ(s.reflection_power, 1e-6);
  ASSERT_TRUE(s.snr_threshold_db.has_value());
  EXPECT_EQ(*s.snr_threshold_db, 25.0);
  EXPECT_EQ(s.los_angle, LosAngle::kElevation);
  EXPECT_EQ(s.tracker, "ekf");
  EXPECT_EQ(s.iekf_iterations, 5);
  EXPECT_EQ(s.sca_surrogate, ScaSurrogate::kProximal);
}

TEST(ScenarioValid, RejectsEachBadInputNamingTheField) {
  struct Case {
    const char* field;
    std::function<void(Scenario*)> mutate;
  };
  const Case cases[] = {
      {"slot_s", [](Scenario* s) { s->slot_s = 0.0; }},
      {"slot_s", [](Scenario* s) { s->slot_s = kNan; }},
      {"num_slots", [](Scenario* s) { s->num_slots = 1; }},
      {"altitude1_m", [](Scenario* s) { s->altitude1_m = -50.0; }},
      {"altitude2_m", [](Scenario* s) { s->altitude2_m = 0.0; }},
      {"num_tx_antennas", [](Scenario* s) { s->num_tx_antennas = 0; }},
      {"num_rx_antennas", [](Scenario* s) { s->num_rx_antennas = -3; }},
      {"tx_power_dbm", [](Scenario* s) { s->tx_power_dbm = kInf; }},
      {"comm_noise_dbm", [](Scenario* s) { s->comm_noise_dbm = kNan; }},
      {"radar_noise_dbm", [](Scenario* s) { s->radar_noise_dbm = -kInf; }},
      {"beta0_db", [](Scenario* s) { s->beta0_db = kNan; }},
      {"path_loss_exponent", [](Scenario* s) { s->path_loss_exponent = 0.0; }},
      {"nlos_factor", [](Scenario* s) { s->nlos_factor = 1.5; }},
      {"nlos_factor", [](Scenario* s) { s->nlos_factor = -0.1; }},
      {"los_e1", [](Scenario* s) { s->los_e1 = 0.0; }},
      {"los_e2", [](Scenario* s) { s->los_e2 = -0.112; }},
      {"matched_filter_gain", [](Scenario* s) { s->matched_filter_gain = 0.0; }},
      {"a_tau", [](Scenario* s) { s->a_tau = -1e-7; }},
      {"reflection_power", [](Scenario* s) { s->reflection_power = 0.0; }},
      {"speed_of_light_mps", [](Scenario* s) { s->speed_of_light_mps = kInf; }},
      {"process_var_x_m2", [](Scenario* s) { s->process_var_x_m2 = -1.0; }},
      {"process_var_y_m2", [](Scenario* s) { s->process_var_y_m2 = kNan; }},
      {"process_var_vx_m2ps2", [](Scenario* s) { s->process_var_vx_m2ps2 = -0.5; }},
      {"process_var_vy_m2ps2", [](Scenario* s) { s->process_var_vy_m2ps2 = -0.5; }},
      {"target_start_m", [](Scenario* s) { s->target_start_m = Vec2(kNan, 0.0); }},
      {"target_speed_mps", [](Scenario* s) { s->target_speed_mps = -10.0; }},
      {"target_heading_deg", [](Scenario* s) { s->target_heading_deg = kInf; }},
      {"init_var_pos_m2", [](Scenario* s) { s->init_var_pos_m2 = 0.0; }},
      {"init_var_vel_m2ps2", [](Scenario* s) { s->init_var_vel_m2ps2 = -1.0; }},
      {"iekf_iterations", [](Scenario* s) { s->iekf_iterations = 0; }},
      {"iekf_step_tol_m", [](Scenario* s) { s->iekf_step_tol_m = 0.0; }},
      {"tracker", [](Scenario* s) { s->tracker = "kalman"; }},
      {"ukf_alpha", [](Scenario* s) { s->ukf_alpha = 0.0; }},
      {"ukf_beta", [](Scenario* s) { s->ukf_beta = kInf; }},
      {"ukf_kappa", [](Scenario* s) { s->ukf_kappa = -4.0; }},
      {"uav1_start_m", [](Scenario* s) { s->uav1_start_m = Vec2(0.0, kInf); }},
      {"uav2_start_m", [](Scenario* s) { s->uav2_start_m = Vec2(kNan, kNan); }},
      {"min_separation_m", [](Scenario* s) { s->min_separation_m = -40.0; }},
      {"max_speed_mps", [](Scenario* s) { s->max_speed_mps = 0.0; }},
      {"uav2_fixed1_m", [](Scenario* s) { s->uav2_fixed1_m = Vec2(kInf, 0.0); }},
      {"uav2_fixed2_m", [](Scenario* s) { s->uav2_fixed2_m = Vec2(0.0, kNan); }},
      {"snr_threshold_db", [](Scenario* s) { s->snr_threshold_db = kNan; }},
      {"confidence_p", [](Scenario* s) { s->confidence_p = 1.0; }},
      {"confidence_p", [](Scenario* s) { s->confidence_p = 0.0; }},
      {"psi", [](Scenario* s) { s->psi = -3e-7; }},
      {"sca_max_iterations", [](Scenario* s) { s->sca_max_iterations = 0; }},
      {"sca_rel_tolerance", [](Scenario* s) { s->sca_rel_tolerance = 0.0; }},
      {"infeasible_margin_db", [](Scenario* s) { s->infeasible_margin_db = -1.0; }},
      {"infeasible_margin_db", [](Scenario* s) { s->infeasible_margin_db = kNan; }},
      {"infeasible_slack_m", [](Scenario* s) { s->infeasible_slack_m = -0.5; }},
      {"infeasible_slack_m", [](Scenario* s) { s->infeasible_slack_m = kInf; }},
      // UAVs starting closer than d_min (uav1 (140,100), uav2 (120,130): 36 m).
      {"uav1_start_m", [](Scenario* s) { s->uav2_start_m = Vec2(120.0, 130.0); }},
  };
  static_assert(sizeof(cases) / sizeof(cases[0]) >= 15);
  for (const Case& c : cases) {
    Scenario s;
    c.mutate(&s);
    std::string why;
    EXPECT_FALSE(s.IsValid(&why)) << c.field;
    EXPECT_FALSE(s.IsValid(nullptr)) << c.field;
    // One line, "field = value: rule".
    EXPECT_EQ(why.rfind(std::string(c.field) + " = ", 0), 0u) << c.field << ": '" << why << "'";
    EXPECT_EQ(why.find('\n'), std::string::npos) << why;
    EXPECT_NE(why.find(": "), std::string::npos) << why;
  }
  // Limits themselves are allowed: num_slots = 2, nlos 0 and 1, zero process
  // noise, speed 0, separation exactly d_min, gamma_c off.
  Scenario edge;
  edge.num_slots = 2;
  edge.nlos_factor = 1.0;
  edge.process_var_x_m2 = 0.0;
  edge.target_speed_mps = 0.0;
  edge.uav2_start_m = Vec2(140.0, 140.0);  // exactly 40 m from (140, 100)
  edge.snr_threshold_db.reset();
  std::string why;
  EXPECT_TRUE(edge.IsValid(&why)) << why;
  edge.nlos_factor = 0.0;
  EXPECT_TRUE(edge.IsValid(&why)) << why;
}

// Every bounded field (ScenarioLimits): both endpoints are accepted, the
// nearest doubles (integers) beyond them are rejected with one line naming
// the field and the allowed range.
TEST(ScenarioValid, EveryBoundedFieldAcceptsItsEndpointsAndRejectsBeyond) {
  using L = ScenarioLimits;
  struct RealCase {
    const char* field;
    double Scenario::*member;
    double lo, hi;
  };
  const RealCase reals[] = {
      {"slot_s", &Scenario::slot_s, L::kMinSlot_s, L::kMaxSlot_s},
      {"altitude1_m", &Scenario::altitude1_m, L::kMinAltitude_m, L::kMaxAltitude_m},
      {"altitude2_m", &Scenario::altitude2_m, L::kMinAltitude_m, L::kMaxAltitude_m},
      {"path_loss_exponent", &Scenario::path_loss_exponent, L::kMinPathLossExponent, L::kMaxPathLossExponent},
      {"los_e1", &Scenario::los_e1, L::kMinLosParameter, L::kMaxLosParameter},
      {"los_e2", &Scenario::los_e2, L::kMinLosParameter, L::kMaxLosParameter},
      {"matched_filter_gain", &Scenario::matched_filter_gain, L::kMinMatchedFilterGain, L::kMaxMatchedFilterGain},
      {"a_tau", &Scenario::a_tau, L::kMinATau, L::kMaxATau},
      {"reflection_power", &Scenario::reflection_power, L::kMinReflectionPower, L::kMaxReflectionPower},
      {"speed_of_light_mps", &Scenario::speed_of_light_mps, L::kMinSpeedOfLight_mps, L::kMaxSpeedOfLight_mps},
      {"process_var_x_m2", &Scenario::process_var_x_m2, 0.0, L::kMaxVariance},
      {"process_var_y_m2", &Scenario::process_var_y_m2, 0.0, L::kMaxVariance},
      {"process_var_vx_m2ps2", &Scenario::process_var_vx_m2ps2, 0.0, L::kMaxVariance},
      {"process_var_vy_m2ps2", &Scenario::process_var_vy_m2ps2, 0.0, L::kMaxVariance},
      {"target_speed_mps", &Scenario::target_speed_mps, 0.0, L::kMaxSpeed_mps},
      {"target_heading_deg", &Scenario::target_heading_deg, -360.0, 360.0},
      {"init_var_pos_m2", &Scenario::init_var_pos_m2, L::kMinVariance, L::kMaxVariance},
      {"init_var_vel_m2ps2", &Scenario::init_var_vel_m2ps2, L::kMinVariance, L::kMaxVariance},
      {"iekf_step_tol_m", &Scenario::iekf_step_tol_m, L::kMinStepTol_m, L::kMaxStepTol_m},
      {"ukf_alpha", &Scenario::ukf_alpha, L::kMinUkfAlpha, L::kMaxUkfParameter},
      {"ukf_beta", &Scenario::ukf_beta, -L::kMaxUkfParameter, L::kMaxUkfParameter},
      {"min_separation_m", &Scenario::min_separation_m, 0.0, L::kMaxSeparation_m},
      {"max_speed_mps", &Scenario::max_speed_mps, L::kMinMaxSpeed_mps, L::kMaxSpeed_mps},
      {"psi", &Scenario::psi, 0.0, L::kMaxPsi},
      {"tx_power_dbm", &Scenario::tx_power_dbm, -300.0, 300.0},
      {"beta0_db", &Scenario::beta0_db, -300.0, 300.0},
      {"infeasible_margin_db", &Scenario::infeasible_margin_db, 0.0, 300.0},
      {"infeasible_slack_m", &Scenario::infeasible_slack_m, 0.0, L::kMaxSeparation_m},
  };
  Scenario base;
  base.uav2_start_m = Vec2(2e6, 100.0);  // farther than the largest d_min
  std::string why;
  ASSERT_TRUE(base.IsValid(&why)) << why;
  for (const RealCase& c : reals) {
    for (const double ok : {c.lo, c.hi}) {
      Scenario s = base;
      s.*c.member = ok;
      EXPECT_TRUE(s.IsValid(&why)) << c.field << " = " << ok << ": " << why;
    }
    for (const double bad : {std::nextafter(c.lo, -kInf), std::nextafter(c.hi, kInf)}) {
      Scenario s = base;
      s.*c.member = bad;
      ASSERT_FALSE(s.IsValid(&why)) << c.field << " = " << bad;
      EXPECT_EQ(why.rfind(std::string(c.field) + " = ", 0), 0u) << why;
      EXPECT_NE(why.find(", "), std::string::npos) << "names the range: " << why;
      EXPECT_EQ(why.find('\n'), std::string::npos) << why;
    }
  }
  struct IntCase {
    const char* field;
    int Scenario::*member;
    int lo, hi;
  };
  const IntCase ints[] = {
      {"num_slots", &Scenario::num_slots, 2, L::kMaxSlots},
      {"num_tx_antennas", &Scenario::num_tx_antennas, 1, L::kMaxAntennas},
      {"num_rx_antennas", &Scenario::num_rx_antennas, 1, L::kMaxAntennas},
      {"iekf_iterations", &Scenario::iekf_iterations, 1, L::kMaxIterations},
      {"sca_max_iterations", &Scenario::sca_max_iterations, 1, L::kMaxIterations},
      {"horizon_slots", &Scenario::horizon_slots, 1, L::kMaxHorizonSlots},
  };
  for (const IntCase& c : ints) {
    for (const int ok : {c.lo, c.hi}) {
      Scenario s = base;
      s.*c.member = ok;
      EXPECT_TRUE(s.IsValid(&why)) << c.field << " = " << ok << ": " << why;
    }
    for (const int bad : {c.lo - 1, c.hi + 1}) {
      Scenario s = base;
      s.*c.member = bad;
      ASSERT_FALSE(s.IsValid(&why)) << c.field << " = " << bad;
      EXPECT_EQ(why, std::string(c.field) + " = " + std::to_string(bad) + ": must be an integer in [" +
                         std::to_string(c.lo) + ", " + std::to_string(c.hi) + "]");
    }
  }
  // Positions: |coordinate| <= kMaxCoordinate_m.
  for (Vec2 Scenario::*member : {&Scenario::target_start_m, &Scenario::uav2_fixed1_m, &Scenario::uav2_fixed2_m}) {
    Scenario s = base;
    s.*member = Vec2(-L::kMaxCoordinate_m, L::kMaxCoordinate_m);
    EXPECT_TRUE(s.IsValid(&why)) << why;
    s.*member = Vec2(0.0, std::nextafter(L::kMaxCoordinate_m, kInf));
    EXPECT_FALSE(s.IsValid(&why));
    EXPECT_NE(why.find("both coordinates must lie in [-10000000, 10000000] m"), std::string::npos) << why;
  }
}

TEST(ScenarioEnums, ToStringFromStringRoundTrip) {
  for (LosAngle v : {LosAngle::kElevation, LosAngle::kLetter}) {
    LosAngle back = v == LosAngle::kElevation ? LosAngle::kLetter : LosAngle::kElevation;
    EXPECT_TRUE(FromString(ToString(v), &back));
    EXPECT_EQ(back, v);
  }
  for (ScaSurrogate v : {ScaSurrogate::kLetter, ScaSurrogate::kProximal}) {
    ScaSurrogate back = v == ScaSurrogate::kLetter ? ScaSurrogate::kProximal : ScaSurrogate::kLetter;
    EXPECT_TRUE(FromString(ToString(v), &back));
    EXPECT_EQ(back, v);
  }
  for (ChannelErrorBound v : {ChannelErrorBound::kPsi, ChannelErrorBound::kPerSlot}) {
    ChannelErrorBound back =
        v == ChannelErrorBound::kPsi ? ChannelErrorBound::kPerSlot : ChannelErrorBound::kPsi;
    EXPECT_TRUE(FromString(ToString(v), &back));
    EXPECT_EQ(back, v);
  }
  EXPECT_EQ(ToString(LosAngle::kElevation), "elevation");
  EXPECT_EQ(ToString(LosAngle::kLetter), "letter");
  EXPECT_EQ(ToString(ChannelErrorBound::kPerSlot), "per_slot");
  LosAngle a = LosAngle::kElevation;
  EXPECT_FALSE(FromString("Elevation", &a));
  EXPECT_FALSE(FromString("", &a));
}

class ScenarioFileTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = std::filesystem::temp_directory_path() /
           ("bisac_scenario_test_" + std::to_string(::getpid()) + "_" +
            ::testing::UnitTest::GetInstance()->current_test_info()->name());
    std::filesystem::create_directories(dir_);
  }
  void TearDown() override { std::filesystem::remove_all(dir_); }
  std::string Write(const std::string& name, const std::string& text) {
    const std::string path = (dir_ / name).string();
    std::ofstream(path) << text;
    return path;
  }
  std::filesystem::path dir_;
};

TEST_F(ScenarioFileTest, LoadsFieldsOverTheDefaults) {
  const std::string path = Write("a.toml",
                                 "# a comment\n"
                                 "num_slots = 40\n"
                                 "tx_power_dbm = 35        # an integer where a real is expected\n"
                                 "snr_threshold_db = \"off\"\n"
                                 "uav1_start_m = [150.5, -20]\n"
                                 "los_angle = \"letter\"\n"
                                 "tracker = \"iekf\"\n"
                                 "reflection_power = 1e-3\n");
  Scenario s;
  std::string why;
  ASSERT_TRUE(LoadScenarioFile(path, &s, &why)) << why;
  EXPECT_EQ(s.num_slots, 40);
  EXPECT_EQ(s.tx_power_dbm, 35.0);
  EXPECT_FALSE(s.snr_threshold_db.has_value());
  EXPECT_EQ(s.uav1_start_m, Vec2(150.5, -20.0));
  EXPECT_EQ(s.los_angle, LosAngle::kLetter);
  EXPECT_EQ(s.tracker, "iekf");
  EXPECT_EQ(s.reflection_power, 1e-3);
  // Untouched fields keep the paper defaults.
  EXPECT_EQ(s.slot_s, 0.5);
  EXPECT_EQ(s.uav2_start_m, Vec2(120.0, 200.0));
  const nlohmann::json j = ScenarioToJson(s);
  EXPECT_EQ(j["snr_threshold_db"], "off");
  EXPECT_EQ(j["num_slots"], 40);
  EXPECT_EQ(j["los_angle"], "letter");
  EXPECT_EQ(j["uav1_start_m"][0], 150.5);
  EXPECT_EQ(j["uav1_start_m"][1], -20.0);
  EXPECT_EQ(j["reflection_power"], 1e-3);
  // And a number again.
  const std::string path2 = Write("b.toml", "snr_threshold_db = 30.5\n");
  ASSERT_TRUE(LoadScenarioFile(path2, &s, &why)) << why;
  ASSERT_TRUE(s.snr_threshold_db.has_value());
  EXPECT_EQ(*s.snr_threshold_db, 30.5);
  EXPECT_EQ(ScenarioToJson(s)["snr_threshold_db"], 30.5);
}

TEST_F(ScenarioFileTest, JsonRoundTripOfEveryField) {
  // A scenario with many non-default fields -> JSON -> a TOML file with one
  // `key = value` line per JSON entry (JSON numbers, strings and arrays are
  // valid TOML) -> LoadScenarioFile -> JSON again: identical, field by field.
  Scenario s;
  s.num_slots = 12;
  s.slot_s = 0.25;
  s.tx_power_dbm = 37.5;
  s.path_loss_exponent = 2.2;
  s.los_angle = LosAngle::kLetter;
  s.reflection_power = 1.0;
  s.tracker = "iekf";
  s.iekf_iterations = 9;
  s.uav1_start_m = Vec2(10.25, -3.5);
  s.uav2_start_m = Vec2(300.0, 0.125);
  s.snr_threshold_db.reset();
  s.psi = 2.5e-7;
  s.channel_error_bound = ChannelErrorBound::kPerSlot;
  s.sca_surrogate = ScaSurrogate::kLetter;
  ASSERT_TRUE(s.IsValid(nullptr));
  const nlohmann::json j = ScenarioToJson(s);
  EXPECT_EQ(j.size(), ScenarioFields().size());
  std::string toml;
  for (const auto& [key, value] : j.items()) toml += key + " = " + value.dump() + "\n";
  const std::string path = Write("round.toml", toml);
  Scenario back;
  std::string why;
  ASSERT_TRUE(LoadScenarioFile(path, &back, &why)) << why << "\n" << toml;
  const nlohmann::json j2 = ScenarioToJson(back);
  for (const auto& [key, value] : j.items()) EXPECT_EQ(j2.at(key), value) << key;
  EXPECT_FALSE(back.snr_threshold_db.has_value());
  EXPECT_EQ(back.num_slots, 12);
  EXPECT_EQ(back.uav2_start_m, Vec2(300.0, 0.125));
  EXPECT_EQ(back.psi, 2.5e-7);
  EXPECT_EQ(back.tracker, "iekf");
  EXPECT_EQ(back.channel_error_bound, ChannelErrorBound::kPerSlot);
  // The default scenario round-trips too, and snr_threshold_db is then 25.
  const nlohmann::json jd = ScenarioToJson(Scenario{});
  EXPECT_EQ(jd["snr_threshold_db"], 25.0);
  EXPECT_EQ(jd["tracker"], "ekf");
}

TEST_F(ScenarioFileTest, ErrorsNameKeyAndLine) {
  struct Case {
    const char* text;
    const char* key;  // must appear in the message
    int line;         // 0: no line expected
  };
  const Case cases[] = {
      {"num_slots = 30\nno_such_field = 1\n", "no_such_field", 2},
      {"\n\nnum_slots = 2.5\n", "num_slots", 3},
      {"num_slots = \"thirty\"\n", "num_slots", 1},
      {"tx_power_dbm = \"40\"\n", "tx_power_dbm", 1},
      {"uav1_start_m = [1.0]\n", "uav1_start_m", 1},
      {"uav1_start_m = [1.0, \"x\"]\n", "uav1_start_m", 1},
      {"los_angle = \"vertical\"\n", "los_angle", 1},
      {"tracker = 1\n", "tracker", 1},
      {"snr_threshold_db = \"of\"\n", "snr_threshold_db", 1},
      {"num_slots = 1\n", "num_slots", 0},         // invalid value (IsValid)
      {"confidence_p = 1.5\n", "confidence_p", 0},  // invalid value (IsValid)
      {"num_slots = \n", "", 1},                   // TOML syntax error
  };
  int i = 0;
  for (const Case& c : cases) {
    const std::string path = Write("bad" + std::to_string(i++) + ".toml", c.text);
    Scenario s;
    std::string why;
    EXPECT_FALSE(LoadScenarioFile(path, &s, &why)) << c.text;
    EXPECT_EQ(why.rfind(path + ":", 0), 0u) << why;
    EXPECT_NE(why.find(c.key), std::string::npos) << c.key << ": " << why;
    if (c.line > 0) {
      EXPECT_EQ(why.rfind(path + ":" + std::to_string(c.line) + ": ", 0), 0u) << why;
    }
    EXPECT_EQ(why.find('\n'), std::string::npos) << why;
  }
  Scenario s;
  std::string why;
  EXPECT_FALSE(LoadScenarioFile((dir_ / "missing.toml").string(), &s, &why));
  EXPECT_NE(why.find("missing.toml"), std::string::npos) << why;
}

TEST(ScenarioFile, SetScenarioScalar) {
  Scenario s;
  std::string why;
  EXPECT_TRUE(SetScenarioScalar("tx_power_dbm", 30.0, &s, &why));
  EXPECT_EQ(s.tx_power_dbm, 30.0);
  EXPECT_TRUE(SetScenarioScalar("num_slots", 10.0, &s, &why));
  EXPECT_EQ(s.num_slots, 10);
  EXPECT_FALSE(SetScenarioScalar("num_slots", 10.5, &s, &why));
  EXPECT_NE(why.find("num_slots"), std::string::npos);
  EXPECT_TRUE(SetScenarioScalar("snr_threshold_db", 35.0, &s, &why));
  EXPECT_EQ(*s.snr_threshold_db, 35.0);
  EXPECT_FALSE(SetScenarioScalar("los_angle", 1.0, &s, &why));
  EXPECT_NE(why.find("los_angle"), std::string::npos);
  EXPECT_FALSE(SetScenarioScalar("bogus", 1.0, &s, &why));
  EXPECT_NE(why.find("bogus"), std::string::npos);
}

}  // namespace
}  // namespace bisac
