#include "core/scenario.h"

#include <cmath>
#include <initializer_list>
#include <sstream>
#include <string>
#include <string_view>

#include "core/tracker_registry.h"

namespace bisac {
namespace {

// Joins pieces into one string (GCC 12 warns, falsely, -Wrestrict on
// `"literal" + std::string&&` chains).
std::string Cat(std::initializer_list<std::string_view> parts) {
  std::string out;
  for (std::string_view p : parts) out.append(p);
  return out;
}

std::string Fmt(double v) {
  std::ostringstream os;
  os.precision(17);
  os << v;
  return os.str();
}

constexpr double kMaxCoordinate_m = ScenarioLimits::kMaxCoordinate_m;

// A small helper collecting the first failure with its field, value and rule.
class Checker {
 public:
  explicit Checker(std::string* why) : why_(why) {}
  bool ok() const { return ok_; }

  void Fail(std::string_view field, const std::string& value,
            std::string_view rule) {
    if (!ok_) return;
    ok_ = false;
    if (why_ != nullptr) {
      *why_ = Cat({field, " = ", value, ": ", rule});
    }
  }
  void Finite(std::string_view field, double v) {
    if (!std::isfinite(v)) Fail(field, Fmt(v), "must be a finite number");
  }
  // Levels in dB / dBm (issue 6): finite and within +-300, so that the
  // linear value 10^(v/10) and products of a few of them stay finite and > 0.
  void Decibels(std::string_view field, double v) {
    Finite(field, v);
    if (std::isfinite(v) && !(std::abs(v) <= 300.0)) {
      Fail(field, Fmt(v), "must be a finite number in [-300, 300] (dB or dBm)");
    }
  }
  void Positive(std::string_view field, double v) {
    Finite(field, v);
    if (std::isfinite(v) && !(v > 0.0)) Fail(field, Fmt(v), "must be > 0");
  }
  void NonNegative(std::string_view field, double v) {
    Finite(field, v);
    if (std::isfinite(v) && !(v >= 0.0)) Fail(field, Fmt(v), "must be >= 0");
  }
  void OpenUnit(std::string_view field, double v) {
    Finite(field, v);
    if (std::isfinite(v) && !(v > 0.0 && v < 1.0)) {
      Fail(field, Fmt(v), "must lie in the open interval (0, 1)");
    }
  }
  void ClosedUnit(std::string_view field, double v) {
    Finite(field, v);
    if (std::isfinite(v) && !(v >= 0.0 && v <= 1.0)) {
      Fail(field, Fmt(v), "must lie in [0, 1]");
    }
  }
  // A finite number in [lo, hi] (`unit` for the message, e.g. "m"). The
  // bounds of the positive model constants (issue 6) are physically generous
  // and keep every product the model forms finite; tests/robustness_test.cc
  // draws every field over its whole range.
  void Within(std::string_view field, double v, double lo, double hi, std::string_view unit) {
    Finite(field, v);
    if (std::isfinite(v) && !(v >= lo && v <= hi)) {
      Fail(field, Fmt(v),
           Cat({"must be a finite number in [", Fmt(lo), ", ", Fmt(hi), "]", unit.empty() ? "" : " ", unit}));
    }
  }
  void IntWithin(std::string_view field, int v, int lo, int hi) {
    if (v < lo || v > hi) {
      Fail(field, std::to_string(v),
           Cat({"must be an integer in [", std::to_string(lo), ", ", std::to_string(hi), "]"}));
    }
  }
  // Both coordinates finite with |coordinate| <= kMaxCoordinate_m.
  void Position(std::string_view field, const Vec2& v) {
    FiniteVec(field, v);
    if (v.allFinite() && !(v.cwiseAbs().maxCoeff() <= kMaxCoordinate_m)) {
      Fail(field, Cat({"(", Fmt(v.x()), ", ", Fmt(v.y()), ")"}),
           Cat({"both coordinates must lie in [-", Fmt(kMaxCoordinate_m), ", ", Fmt(kMaxCoordinate_m), "] m"}));
    }
  }
  void AtLeast(std::string_view field, int v, int lo) {
    if (v < lo) {
      Fail(field, std::to_string(v),
           Cat({"must be an integer >= ", std::to_string(lo)}));
    }
  }
  // A finite number in (lo, hi].
  void AboveWithin(std::string_view field, double v, double lo, double hi, std::string_view why) {
    Finite(field, v);
    if (std::isfinite(v) && !(v > lo && v <= hi)) {
      Fail(field, Fmt(v), Cat({"must be a finite number in (", Fmt(lo), ", ", Fmt(hi), "] ", why}));
    }
  }
  // The name of a registered tracker (core/tracker_registry.h).
  void TrackerName(std::string_view field, const std::string& name) {
    if (FindTracker(name) == nullptr) {
      Fail(field, Cat({"\"", name, "\""}), Cat({"must be ", TrackerNamesText()}));
    }
  }
  void FiniteVec(std::string_view field, const Vec2& v) {
    if (!v.allFinite()) {
      Fail(field, Cat({"(", Fmt(v.x()), ", ", Fmt(v.y()), ")"}), "both coordinates must be finite numbers [m]");
    }
  }

 private:
  std::string* why_;
  bool ok_ = true;
};

}  // namespace

std::string_view ToString(LosAngle v) {
  return v == LosAngle::kElevation ? "elevation" : "letter";
}
std::string_view ToString(ChannelErrorBound v) {
  return v == ChannelErrorBound::kPsi ? "psi" : "per_slot";
}
std::string_view ToString(ScaSurrogate v) {
  return v == ScaSurrogate::kProximal ? "proximal" : "letter";
}
std::string_view ToString(Objective v) {
  return v == Objective::kCrb ? "crb" : "pcrb";
}
std::string_view ToString(InfeasiblePolicy v) {
  switch (v) {
    case InfeasiblePolicy::kLeastViolation: return "least_violation";
    case InfeasiblePolicy::kRelaxedThreshold: return "relaxed_threshold";
    case InfeasiblePolicy::kNominal: return "nominal";
    case InfeasiblePolicy::kDistanceSlack: return "distance_slack";
  }
  return "unknown";
}

bool FromString(std::string_view s, LosAngle* v) {
  if (s == "elevation") { *v = LosAngle::kElevation; return true; }
  if (s == "letter") { *v = LosAngle::kLetter; return true; }
  return false;
}
bool FromString(std::string_view s, ChannelErrorBound* v) {
  if (s == "psi") { *v = ChannelErrorBound::kPsi; return true; }
  if (s == "per_slot") { *v = ChannelErrorBound::kPerSlot; return true; }
  return false;
}
bool FromString(std::string_view s, ScaSurrogate* v) {
  if (s == "proximal") { *v = ScaSurrogate::kProximal; return true; }
  if (s == "letter") { *v = ScaSurrogate::kLetter; return true; }
  return false;
}
bool FromString(std::string_view s, Objective* v) {
  if (s == "crb") { *v = Objective::kCrb; return true; }
  if (s == "pcrb") { *v = Objective::kPcrb; return true; }
  return false;
}
bool FromString(std::string_view s, InfeasiblePolicy* v) {
  for (InfeasiblePolicy p : {InfeasiblePolicy::kLeastViolation, InfeasiblePolicy::kRelaxedThreshold,
                             InfeasiblePolicy::kNominal, InfeasiblePolicy::kDistanceSlack}) {
    if (s == ToString(p)) { *v = p; return true; }
  }
  return false;
}

double DbmToWatt(double dbm) { return std::pow(10.0, (dbm - 30.0) / 10.0); }
double DbToLinear(double db) { return std::pow(10.0, db / 10.0); }

bool Scenario::IsValid(std::string* why) const {
  // The ranges are listed in core/scenario.h (ScenarioLimits) and docs/reliability.md.
  using L = ScenarioLimits;
  Checker c(why);
  c.Within("slot_s", slot_s, L::kMinSlot_s, L::kMaxSlot_s, "s");
  c.IntWithin("num_slots", num_slots, 2, L::kMaxSlots);
  c.Within("altitude1_m", altitude1_m, L::kMinAltitude_m, L::kMaxAltitude_m, "m");
  c.Within("altitude2_m", altitude2_m, L::kMinAltitude_m, L::kMaxAltitude_m, "m");
  c.IntWithin("num_tx_antennas", num_tx_antennas, 1, L::kMaxAntennas);
  c.IntWithin("num_rx_antennas", num_rx_antennas, 1, L::kMaxAntennas);
  // Powers in dBm and gains in dB lie in [-300, 300] (issue 6: beyond that
  // the linear value overflows to inf or underflows to 0).
  c.Decibels("tx_power_dbm", tx_power_dbm);
  c.Decibels("comm_noise_dbm", comm_noise_dbm);
  c.Decibels("radar_noise_dbm", radar_noise_dbm);
  c.Decibels("beta0_db", beta0_db);
  c.Within("path_loss_exponent", path_loss_exponent, L::kMinPathLossExponent, L::kMaxPathLossExponent, "");
  c.ClosedUnit("nlos_factor", nlos_factor);
  c.Within("los_e1", los_e1, L::kMinLosParameter, L::kMaxLosParameter, "");
  c.Within("los_e2", los_e2, L::kMinLosParameter, L::kMaxLosParameter, "");
  c.Within("matched_filter_gain", matched_filter_gain, L::kMinMatchedFilterGain, L::kMaxMatchedFilterGain, "");
  c.Within("a_tau", a_tau, L::kMinATau, L::kMaxATau, "");
  c.Within("reflection_power", reflection_power, L::kMinReflectionPower, L::kMaxReflectionPower, "");
  c.Within("speed_of_light_mps", speed_of_light_mps, L::kMinSpeedOfLight_mps, L::kMaxSpeedOfLight_mps, "m/s");
  c.Within("process_var_x_m2", process_var_x_m2, 0.0, L::kMaxVariance, "m^2");
  c.Within("process_var_y_m2", process_var_y_m2, 0.0, L::kMaxVariance, "m^2");
  c.Within("process_var_vx_m2ps2", process_var_vx_m2ps2, 0.0, L::kMaxVariance, "m^2/s^2");
  c.Within("process_var_vy_m2ps2", process_var_vy_m2ps2, 0.0, L::kMaxVariance, "m^2/s^2");
  c.Position("target_start_m", target_start_m);
  c.Within("target_speed_mps", target_speed_mps, 0.0, L::kMaxSpeed_mps, "m/s");
  c.Within("target_heading_deg", target_heading_deg, -360.0, 360.0, "deg");
  c.Within("init_var_pos_m2", init_var_pos_m2, L::kMinVariance, L::kMaxVariance, "m^2");
  c.Within("init_var_vel_m2ps2", init_var_vel_m2ps2, L::kMinVariance, L::kMaxVariance, "m^2/s^2");
  c.IntWithin("iekf_iterations", iekf_iterations, 1, L::kMaxIterations);
  c.Within("iekf_step_tol_m", iekf_step_tol_m, L::kMinStepTol_m, L::kMaxStepTol_m, "m");
  c.TrackerName("tracker", tracker);
  c.Within("ukf_alpha", ukf_alpha, L::kMinUkfAlpha, L::kMaxUkfParameter, "");
  c.Within("ukf_beta", ukf_beta, -L::kMaxUkfParameter, L::kMaxUkfParameter, "");
  c.AboveWithin("ukf_kappa", ukf_kappa, -4.0, L::kMaxUkfParameter,
                "(n = 4 states: n + kappa > 0)");
  if (c.ok() && !(ukf_alpha * ukf_alpha * (4.0 + ukf_kappa) >= L::kMinUkfScale)) {
    c.Fail("ukf_kappa", Fmt(ukf_kappa),
           Cat({"with ukf_alpha = ", Fmt(ukf_alpha), ", n + lambda = ukf_alpha^2 (4 + ukf_kappa) = ",
                Fmt(ukf_alpha * ukf_alpha * (4.0 + ukf_kappa)), " must be >= 1e-08"}));
  }
  c.Position("uav1_start_m", uav1_start_m);
  c.Position("uav2_start_m", uav2_start_m);
  c.Within("min_separation_m", min_separation_m, 0.0, L::kMaxSeparation_m, "m");
  c.Within("max_speed_mps", max_speed_mps, L::kMinMaxSpeed_mps, L::kMaxSpeed_mps, "m/s");
  c.Position("uav2_fixed1_m", uav2_fixed1_m);
  c.Position("uav2_fixed2_m", uav2_fixed2_m);
  if (snr_threshold_db.has_value()) {
    c.Decibels("snr_threshold_db", *snr_threshold_db);
  }
  c.OpenUnit("confidence_p", confidence_p);
  c.Within("psi", psi, 0.0, L::kMaxPsi, "");
  c.IntWithin("sca_max_iterations", sca_max_iterations, 1, L::kMaxIterations);
  c.OpenUnit("sca_rel_tolerance", sca_rel_tolerance);  // eta in (0, 1), as ScaOptions
  c.Within("infeasible_margin_db", infeasible_margin_db, 0.0, 300.0, "dB");
  c.Within("infeasible_slack_m", infeasible_slack_m, 0.0, L::kMaxSeparation_m, "m");
  c.IntWithin("horizon_slots", horizon_slots, 1, L::kMaxHorizonSlots);
  if (c.ok() && (uav1_start_m - uav2_start_m).norm() < min_separation_m) {
    c.Fail("uav1_start_m", Cat({"(", Fmt(uav1_start_m.x()), ", ", Fmt(uav1_start_m.y()), ")"}),
           Cat({"must be at least min_separation_m = ", Fmt(min_separation_m), " m from uav2_start_m"}));
  }
  return c.ok();
}

}  // namespace bisac
