#include "core/scenario.h"

#include <cmath>
#include <sstream>

namespace bisac {
namespace {

std::string Fmt(double v) {
  std::ostringstream os;
  os.precision(17);
  os << v;
  return os.str();
}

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
      *why_ = std::string(field) + " = " + value + ": " + std::string(rule);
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
  void AtLeast(std::string_view field, int v, int lo) {
    if (v < lo) {
      Fail(field, std::to_string(v),
           "must be an integer >= " + std::to_string(lo));
    }
  }
  void FiniteVec(std::string_view field, const Vec2& v) {
    if (!v.allFinite()) {
      Fail(field, "(" + Fmt(v.x()) + ", " + Fmt(v.y()) + ")",
           "both coordinates must be finite numbers [m]");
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
std::string_view ToString(Tracker v) {
  return v == Tracker::kEkf ? "ekf" : "iekf";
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
bool FromString(std::string_view s, Tracker* v) {
  if (s == "ekf") { *v = Tracker::kEkf; return true; }
  if (s == "iekf") { *v = Tracker::kIekf; return true; }
  return false;
}

double DbmToWatt(double dbm) { return std::pow(10.0, (dbm - 30.0) / 10.0); }
double DbToLinear(double db) { return std::pow(10.0, db / 10.0); }

bool Scenario::IsValid(std::string* why) const {
  Checker c(why);
  c.Positive("slot_s", slot_s);
  c.AtLeast("num_slots", num_slots, 2);
  c.Positive("altitude1_m", altitude1_m);
  c.Positive("altitude2_m", altitude2_m);
  c.AtLeast("num_tx_antennas", num_tx_antennas, 1);
  c.AtLeast("num_rx_antennas", num_rx_antennas, 1);
  // Powers in dBm and gains in dB lie in [-300, 300] (issue 6: beyond that
  // the linear value overflows to inf or underflows to 0).
  c.Decibels("tx_power_dbm", tx_power_dbm);
  c.Decibels("comm_noise_dbm", comm_noise_dbm);
  c.Decibels("radar_noise_dbm", radar_noise_dbm);
  c.Decibels("beta0_db", beta0_db);
  c.Positive("path_loss_exponent", path_loss_exponent);
  c.ClosedUnit("nlos_factor", nlos_factor);
  c.Positive("los_e1", los_e1);
  c.Positive("los_e2", los_e2);
  c.Positive("matched_filter_gain", matched_filter_gain);
  c.Positive("a_tau", a_tau);
  c.Positive("reflection_power", reflection_power);
  c.Positive("speed_of_light_mps", speed_of_light_mps);
  c.NonNegative("process_var_x_m2", process_var_x_m2);
  c.NonNegative("process_var_y_m2", process_var_y_m2);
  c.NonNegative("process_var_vx_m2ps2", process_var_vx_m2ps2);
  c.NonNegative("process_var_vy_m2ps2", process_var_vy_m2ps2);
  c.FiniteVec("target_start_m", target_start_m);
  c.NonNegative("target_speed_mps", target_speed_mps);
  c.Finite("target_heading_deg", target_heading_deg);
  c.Positive("init_var_pos_m2", init_var_pos_m2);
  c.Positive("init_var_vel_m2ps2", init_var_vel_m2ps2);
  c.AtLeast("iekf_iterations", iekf_iterations, 1);
  c.Positive("iekf_step_tol_m", iekf_step_tol_m);
  c.FiniteVec("uav1_start_m", uav1_start_m);
  c.FiniteVec("uav2_start_m", uav2_start_m);
  c.NonNegative("min_separation_m", min_separation_m);
  c.Positive("max_speed_mps", max_speed_mps);
  c.FiniteVec("uav2_fixed1_m", uav2_fixed1_m);
  c.FiniteVec("uav2_fixed2_m", uav2_fixed2_m);
  if (snr_threshold_db.has_value()) {
    c.Decibels("snr_threshold_db", *snr_threshold_db);
  }
  c.OpenUnit("confidence_p", confidence_p);
  c.NonNegative("psi", psi);
  c.AtLeast("sca_max_iterations", sca_max_iterations, 1);
  c.OpenUnit("sca_rel_tolerance", sca_rel_tolerance);  // eta in (0, 1), as ScaOptions
  if (c.ok() && (uav1_start_m - uav2_start_m).norm() < min_separation_m) {
    c.Fail("uav1_start_m", "(" + Fmt(uav1_start_m.x()) + ", " +
                               Fmt(uav1_start_m.y()) + ")",
           "must be at least min_separation_m = " + Fmt(min_separation_m) +
               " m from uav2_start_m");
  }
  return c.ok();
}

}  // namespace bisac
