#include "montecarlo/eval_command.h"

#include <cmath>
#include <cstdlib>

#include "core/channel.h"
#include "core/crb.h"
#include "core/measurement.h"
#include "core/robust_snr.h"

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
  *out = Vec2(x, y);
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

}  // namespace bisac
