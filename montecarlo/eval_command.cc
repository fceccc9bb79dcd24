#include "montecarlo/eval_command.h"

#include <cmath>
#include <cstdlib>
#include <exception>

#include <CLI/CLI.hpp>

#include "core/channel.h"
#include "core/crb.h"
#include "core/measurement.h"
#include "core/planner.h"
#include "core/robust_snr.h"
#include "montecarlo/scenario_file.h"

namespace bisac {
namespace {

nlohmann::json FiniteOrNull(double v) {
  return std::isfinite(v) ? nlohmann::json(v) : nlohmann::json(nullptr);
}

bool ParseNumber(const std::string& t, double* out) {
  if (t.empty()) return false;
  char* end = nullptr;
  const double v = std::strtod(t.c_str(), &end);
  if (end != t.c_str() + t.size() || !std::isfinite(v)) return false;
  *out = v;
  return true;
}

}  // namespace

bool ParseVec2(const std::string& text, const std::string& arg, Vec2* out,
               std::string* why) {
  const std::size_t comma = text.find(',');
  double x = 0.0, y = 0.0;
  if (comma == std::string::npos || !ParseNumber(text.substr(0, comma), &x) ||
      !ParseNumber(text.substr(comma + 1), &y)) {
    *why = arg + " = '" + text + "': must be two finite numbers X,Y in metres";
    return false;
  }
  // The scenario's position range (ScenarioLimits; beyond it distances overflow).
  constexpr double kMax = ScenarioLimits::kMaxCoordinate_m;
  static_assert(kMax == 1e7, "the message below names the range");
  if (!(std::abs(x) <= kMax && std::abs(y) <= kMax)) {
    *why = arg + " = '" + text + "': both coordinates must lie in [-10000000, 10000000] m";
    return false;
  }
  *out = Vec2(x, y);
  return true;
}

bool ParseCovBlock(const std::string& text, const std::string& arg, Mat2* out,
                   std::string* why) {
  double v[3] = {0.0, 0.0, 0.0};
  std::size_t start = 0;
  bool ok = true;
  for (int k = 0; k < 3 && ok; ++k) {
    const std::size_t comma = k < 2 ? text.find(',', start) : text.size();
    ok = comma != std::string::npos && ParseNumber(text.substr(start, comma - start), &v[k]);
    start = comma + 1;
  }
  if (!ok || start <= text.size()) {
    *why = arg + " = '" + text + "': must be three finite numbers XX,XY,YY [m^2]";
    return false;
  }
  if (!(v[0] > 0.0 && v[2] > 0.0 && v[0] * v[2] - v[1] * v[1] > 0.0)) {
    *why = arg + " = '" + text + "': must be a positive-definite covariance block " +
           "(XX > 0, YY > 0, XX*YY > XY^2) [m^2]";
    return false;
  }
  *out << v[0], v[1], v[1], v[2];
  return true;
}

bool ParseGammaC(const std::string& text, const std::string& arg,
                 std::optional<double>* out, std::string* why) {
  if (text == "off") {
    out->reset();
    return true;
  }
  double v = 0.0;
  if (!ParseNumber(text, &v)) {
    *why = arg + " = '" + text + "': must be a finite number [dB] or 'off'";
    return false;
  }
  *out = v;
  return true;
}

nlohmann::json Evaluate(const Scenario& s, const EvalInput& in) {
  const ChannelModel channel(s);
  const DelayMeasurement meas(s);
  const CrbModel crb_model(s);
  const UavPair q{in.q1_m, in.q2_m};

  const double d1 = SlantRange(in.q1_m, in.u_m, s.altitude1_m);
  const double d2 = SlantRange(in.q2_m, in.u_m, s.altitude2_m);
  const Fim2 fim = crb_model.Fim(in.u_m, q);
  const double crb = crb_model.Crb(in.u_m, q);
  const double gain = channel.Gain(d1);
  const double snr = channel.SnrPerfect(gain);

  nlohmann::json j;
  j["u_m"] = {in.u_m.x(), in.u_m.y()};
  j["q1_m"] = {in.q1_m.x(), in.q1_m.y()};
  j["q2_m"] = {in.q2_m.x(), in.q2_m.y()};
  j["crb_m2"] = FiniteOrNull(crb);
  j["crb_unbounded"] = !std::isfinite(crb);
  j["fim"] = {{fim.pa, fim.pc}, {fim.pc, fim.pb}};
  j["fim_unit"] = "1/m^2";
  // SPEC section 5, "Objective": the prior-aware bound for a given M_pos.
  std::optional<double> pcrb;
  if (in.mpp_m2) {
    pcrb = PriorAwareCrb(fim, InverseOfPositionCov(*in.mpp_m2));
    j["mpp_m2"] = {{(*in.mpp_m2)(0, 0), (*in.mpp_m2)(0, 1)},
                   {(*in.mpp_m2)(1, 0), (*in.mpp_m2)(1, 1)}};
    j["pcrb_m2"] = FiniteOrNull(*pcrb);
  }
  j["objective"] = std::string(ToString(s.objective));
  const std::optional<double> objective = s.objective == Objective::kCrb ? crb : pcrb;
  j["objective_value_m2"] = objective ? FiniteOrNull(*objective) : nlohmann::json(nullptr);
  j["d_m"] = {d1, d2};
  j["sigma_tau_s"] = {std::sqrt(meas.DelayNoiseVar_s2(d1)),
                      std::sqrt(meas.DelayNoiseVar_s2(d2))};
  j["sigma_range_m"] = {std::sqrt(meas.RangeNoiseVar_m2(d1)),
                        std::sqrt(meas.RangeNoiseVar_m2(d2))};
  j["los_angle_deg"] = channel.LosAngleDeg(d1);
  j["los_probability"] = channel.LosProbability(d1);
  j["gain"] = gain;
  j["snr_db"] = FiniteOrNull(ToDb(snr));
  j["eps"] = in.eps;
  const double worst =
      WorstCaseSnr(std::sqrt(gain), in.eps, channel.tx_power_w(), channel.comm_noise_w());
  j["snr_worst_db"] = FiniteOrNull(ToDb(worst));
  if (s.snr_threshold_db.has_value()) {
    const SnrRequirement req = MakeSnrRequirement(channel, *s.snr_threshold_db);
    const RobustDisc disc = ComputeRobustDisc(channel, s.los_angle, in.eps, req);
    j["gamma_c_db"] = *s.snr_threshold_db;
    j["robust_snr_ok"] = RobustSnrClosedForm(std::sqrt(gain), in.eps, req);
    j["r_max_m"] = disc.reachable ? FiniteOrNull(disc.r_max_m) : nlohmann::json(nullptr);
    j["r_max_reachable"] = disc.reachable;
    j["r_max_is_disc"] = disc.is_disc;
  } else {
    j["gamma_c_db"] = "off";
    j["robust_snr_ok"] = true;
    j["r_max_m"] = nullptr;
  }
  return j;
}

void AddEvalOptions(CLI::App* cmd, EvalArgs* a) {
  cmd->add_option("--u", a->u_text, "target position X,Y [m]")->required();
  cmd->add_option("--q1", a->q1_text, "UAV-1 (transmitter) position X,Y [m]")->required();
  cmd->add_option("--q2", a->q2_text, "UAV-2 (receiver) position X,Y [m]")->required();
  cmd->add_option("--eps", a->eps_text, "channel-error bound epsilon (>= 0)");
  cmd->add_option("--scenario", a->scenario_path, "scenario TOML file (default: the paper scenario)");
  cmd->add_option("--gamma-c-db", a->gamma_text, "SNR threshold gamma_c [dB] or 'off' (default: scenario)");
  cmd->add_option("--pt-dbm", a->pt_text, "transmit power Pt [dBm] (default: scenario)");
  cmd->add_option("--objective", a->objective_text, "objective reported as objective_value_m2: crb | pcrb (pcrb needs --mpp)");
  cmd->add_option("--mpp", a->mpp_text, "position block XX,XY,YY of M[n|n-1] [m^2]: adds pcrb_m2");
}

bool ResolveScenarioArgs(const std::string& scenario_path, const std::string& gamma_text,
                         const std::string& pt_text, Scenario* s, std::string* why) {
  if (!scenario_path.empty() && !LoadScenarioFile(scenario_path, s, why)) {
    *why = "--scenario: " + *why;
    return false;
  }
  if (!gamma_text.empty() && !ParseGammaC(gamma_text, "--gamma-c-db", &s->snr_threshold_db, why)) {
    return false;
  }
  if (!pt_text.empty()) {
    double pt = 0.0;
    if (!ParseNumber(pt_text, &pt)) {
      *why = "--pt-dbm = '" + pt_text + "': must be a finite number [dBm]";
      return false;
    }
    s->tx_power_dbm = pt;
  }
  std::string inner;
  if (!s->IsValid(&inner)) {
    *why = "scenario: " + inner;
    return false;
  }
  return true;
}

bool ResolveEvalArgs(const EvalArgs& a, Scenario* s, EvalInput* in, std::string* why) {
  if (!ResolveScenarioArgs(a.scenario_path, a.gamma_text, a.pt_text, s, why)) return false;
  if (!a.objective_text.empty() && !FromString(a.objective_text, &s->objective)) {
    *why = "--objective = '" + a.objective_text + "': must be crb or pcrb";
    return false;
  }
  if (!a.mpp_text.empty()) {
    Mat2 mpp;
    if (!ParseCovBlock(a.mpp_text, "--mpp", &mpp, why)) return false;
    in->mpp_m2 = mpp;
  }
  if (a.objective_text == "pcrb" && !in->mpp_m2) {
    *why = "--objective = 'pcrb': needs --mpp XX,XY,YY (the position block of M[n|n-1])";
    return false;
  }
  if (!ParseVec2(a.u_text, "--u", &in->u_m, why) || !ParseVec2(a.q1_text, "--q1", &in->q1_m, why) ||
      !ParseVec2(a.q2_text, "--q2", &in->q2_m, why)) {
    return false;
  }
  if (!a.eps_text.empty() && (!ParseNumber(a.eps_text, &in->eps) || in->eps < 0.0)) {
    *why = "--eps = '" + a.eps_text + "': must be a finite number >= 0";
    return false;
  }
  return true;
}

int RunEval(const EvalArgs& a, std::ostream& out, std::ostream& err) {
  std::string why;
  Scenario s;
  EvalInput in;
  if (!ResolveEvalArgs(a, &s, &in, &why)) {
    err << "bisac eval: error: " << why << "\n";
    return 2;
  }
  out << Evaluate(s, in).dump(2) << "\n";
  return 0;
}

int EvalCommandMain(const std::vector<std::string>& args, std::ostream& out, std::ostream& err) {
  try {
    CLI::App app{"bisac eval"};
    EvalArgs a;
    AddEvalOptions(&app, &a);
    std::vector<std::string> reversed(args.rbegin(), args.rend());  // CLI11 takes them reversed
    try {
      app.parse(reversed);
    } catch (const CLI::CallForHelp&) {
      out << app.help();
      return 0;
    } catch (const CLI::CallForAllHelp&) {
      out << app.help();
      return 0;
    } catch (const CLI::ParseError& e) {
      err << "bisac eval: error: " << e.what() << "\n";
      return 2;
    }
    return RunEval(a, out, err);
  } catch (const std::exception& e) {
    err << "bisac eval: error: " << e.what() << "\n";
    return 1;
  }
}

}  // namespace bisac
