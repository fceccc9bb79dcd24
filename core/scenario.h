// Scenario: every parameter of the model contract (docs/model.md section 1, the
// "paper" scenario) with its default, unit and source, plus the switches the
// contract names. A plain value type: copy it, change a field, call IsValid.
#ifndef BISAC_CORE_SCENARIO_H_
#define BISAC_CORE_SCENARIO_H_

#include <optional>
#include <string>
#include <string_view>

#include "core/geometry.h"

namespace bisac {

// SPEC section 2 / erratum E1: which angle feeds the LoS S-curve.
enum class LosAngle {
  kElevation,  // (180/pi) asin(H/d): the contract's default.
  kLetter,     // (180/pi) acos(H/d): the letter's literal form.
};

// SPEC section 3: how the channel-error bound eps_n is obtained.
enum class ChannelErrorBound {
  kPsi,      // eps = psi |M[n|n-1]|_F (the letter, after eq. 16).
  kPerSlot,  // eps_n = p-quantile of |dh| for u ~ N(u_hat, M_pos).
};

// SPEC section 5: the convex surrogate of the CRB inside SCA.
enum class ScaSurrogate {
  kLetter,    // first-order expansion of eq. 28 alone.
  kProximal,  // the same plus (tau_k/2)|q - q^k|^2 (default).
};

// SPEC section 5, "Objective": what the per-slot planners minimize.
enum class Objective {
  kCrb,   // CRB(u_hat; q) = trace(P^-1), eq. 24 (the letter).
  kPcrb,  // trace((A + P)^-1), A = (M[n|n-1]_pos)^-1 (prior-aware, beyond the letter).
};

// SPEC section 5, "Infeasibility policy": what a slot optimizes when the
// robust SNR constraint cannot be met (core/infeasible_policy.h).
enum class InfeasiblePolicy {
  kLeastViolation,    // UAV-1 held at the point of least SNR violation.
  kRelaxedThreshold,  // gamma_c -> min(gamma_c, best reachable worst-case SNR - margin).
  kNominal,           // eps = 0 constraint, else relaxed_threshold.
  kDistanceSlack,     // the disc |q1 - u_hat| <= r_least_violation + slack.
};

std::string_view ToString(LosAngle v);
std::string_view ToString(ChannelErrorBound v);
std::string_view ToString(ScaSurrogate v);
std::string_view ToString(Objective v);
std::string_view ToString(InfeasiblePolicy v);
// Parse the names printed by ToString; false on an unknown name.
bool FromString(std::string_view s, LosAngle* v);
bool FromString(std::string_view s, ChannelErrorBound* v);
bool FromString(std::string_view s, ScaSurrogate* v);
bool FromString(std::string_view s, Objective* v);
bool FromString(std::string_view s, InfeasiblePolicy* v);

// The allowed range of every bounded Scenario field (issue 6; chosen). Wide
// enough for any physical study -- many decades around the letter's values --
// and narrow enough that every product the model forms (gains, FIM, EKF
// covariances, SCA steps) stays finite: tests/robustness_test.cc draws every
// field over its whole range. Levels in dB/dBm lie in [-300, 300].
struct ScenarioLimits {
  static constexpr double kMinSlot_s = 1e-6, kMaxSlot_s = 1e3;         // Delta T [s]
  static constexpr int kMaxSlots = 10000;  // N; a campaign keeps histograms per slot
  static constexpr double kMinAltitude_m = 1e-3, kMaxAltitude_m = 1e5;  // H1, H2 [m]
  // Nt, Nr: a channel vector costs O(Nt) per evaluation (core/channel.cc).
  static constexpr int kMaxAntennas = 4096;
  static constexpr double kMinPathLossExponent = 0.5, kMaxPathLossExponent = 10.0;  // alpha
  static constexpr double kMinLosParameter = 1e-6, kMaxLosParameter = 1e3;          // e1, e2
  static constexpr double kMinMatchedFilterGain = 1e-6, kMaxMatchedFilterGain = 1e12;  // G
  static constexpr double kMinATau = 1e-15, kMaxATau = 1.0;                         // a_tau
  static constexpr double kMinReflectionPower = 1e-30, kMaxReflectionPower = 1e3;   // |xi|^2
  static constexpr double kMinSpeedOfLight_mps = 1.0, kMaxSpeedOfLight_mps = 1e10;  // c [m/s]
  static constexpr double kMinVariance = 1e-12, kMaxVariance = 1e8;  // process / M[1] [m^2, m^2/s^2]
  static constexpr double kMaxCoordinate_m = 1e7;   // |x|, |y| of every position [m]
  static constexpr double kMaxSpeed_mps = 1e4;      // |v[1]|, V_max [m/s]
  static constexpr double kMinMaxSpeed_mps = 1e-6;  // V_max [m/s]
  static constexpr double kMaxSeparation_m = 1e6;   // d_min [m]
  static constexpr double kMinStepTol_m = 1e-15, kMaxStepTol_m = 1e3;  // IEKF step tolerance [m]
  static constexpr int kMaxIterations = 10000;      // IEKF and SCA caps
  static constexpr double kMaxPsi = 1e3;            // psi
  // UKF scaling: alpha in [1e-4, 1e3] (the contract asks > 0; below 1e-4 the
  // weights ~1/alpha^2 exceed 1e8 and the sums cancel every digit), beta in
  // [-1e3, 1e3], kappa in (-4, 1e3].
  static constexpr double kMinUkfAlpha = 1e-4, kMaxUkfParameter = 1e3;
  // n + lambda = alpha^2 (n + kappa) >= 1e-8: the weights 1/(2 (n + lambda))
  // stay <= 5e7 (alpha = 1e-4 with kappa near -4 gave 1e17 and non-finite
  // states in tests/robustness_test.cc).
  static constexpr double kMinUkfScale = 1e-8;
  static constexpr int kMaxHorizonSlots = 20;       // K of `lookahead` (4K variables)
};

struct Scenario {
  // --- Time (letter) ---
  double slot_s = 0.5;   // Delta T, slot duration [s].
  int num_slots = 30;    // N, slots per episode (T = N Delta T = 15 s).

  // --- Platforms (letter) ---
  double altitude1_m = 50.0;  // H1, UAV-1 (transmitter) altitude [m].
  double altitude2_m = 50.0;  // H2, UAV-2 (receiver) altitude [m].
  int num_tx_antennas = 16;   // Nt, vertical ULA, lambda/2 spacing.
  int num_rx_antennas = 16;   // Nr, vertical ULA, lambda/2 spacing.

  // --- Powers and noise ---
  double tx_power_dbm = 40.0;          // Pt [dBm] (10 W), letter.
  double comm_noise_dbm = -110.0;      // sigma_c^2 [dBm], letter.
  double radar_noise_dbm = -110.0;     // sigma_r^2 [dBm], letter.

  // --- Channel (SPEC section 2) ---
  double beta0_db = -60.0;        // beta_0, channel gain at 1 m [dB], letter.
  double path_loss_exponent = 2.76;  // alpha, chosen (A2G models).
  double nlos_factor = 0.2;       // eps_NLoS, NLoS attenuation, chosen.
  double los_e1 = 25.0;           // e1, LoS S-curve parameter, letter.
  double los_e2 = 0.112;          // e2, LoS S-curve parameter, letter.
  LosAngle los_angle = LosAngle::kElevation;  // erratum E1.

  // --- Radar (eq. 8; errata E2, E9) ---
  double matched_filter_gain = 10.0;  // G, letter.
  double a_tau = 1.2e-7;              // a_tau, delay-noise constant, letter.
  double reflection_power = 1e-6;     // |xi|^2 (-60 dB), chosen.
  double speed_of_light_mps = 299792458.0;  // c [m/s].

  // --- Target motion (eq. 1-4; erratum E6: variances) ---
  double process_var_x_m2 = 1.0;       // sigma_x^2 [m^2], letter.
  double process_var_y_m2 = 1.0;       // sigma_y^2 [m^2], letter.
  double process_var_vx_m2ps2 = 0.5;   // sigma_vx^2 [m^2/s^2], letter.
  double process_var_vy_m2ps2 = 0.5;   // sigma_vy^2 [m^2/s^2], letter.
  Vec2 target_start_m{100.0, 100.0};   // u[1] [m], letter.
  double target_speed_mps = 10.0;      // |v[1]| [m/s], letter.
  double target_heading_deg = 45.0;    // heading of v[1] from +x [deg], chosen.

  // --- EKF start (chosen): x_hat[1] = true x[1], M[1] = diag(...) ---
  double init_var_pos_m2 = 1.0;        // M[1] position variances [m^2].
  double init_var_vel_m2ps2 = 0.5;     // M[1] velocity variances [m^2/s^2].
  // SPEC section 2, "Trackers are components": the name of a registered
  // tracker (core/tracker_registry.h): "ekf" (eq. 11-15), "iekf", "ukf" or a user's.
  std::string tracker = "ekf";
  int iekf_iterations = 5;             // IEKF cap, SPEC section 2.
  double iekf_step_tol_m = 1e-9;       // IEKF stop on step norm [m].
  // UKF sigma-point scaling (SPEC section 2; Wan & van der Merwe's defaults
  // for a Gaussian prior: points at +-sqrt(n) sigma, W0m = 0):
  double ukf_alpha = 1.0;   // alpha, spread of the points, > 0.
  double ukf_beta = 2.0;    // beta, prior-knowledge term of W0c (2: Gaussian), finite.
  double ukf_kappa = 0.0;   // kappa, secondary scaling, > -4 (n = 4 states).

  // --- UAVs (letter) ---
  Vec2 uav1_start_m{140.0, 100.0};  // q1[1] [m].
  Vec2 uav2_start_m{120.0, 200.0};  // q2[1] [m].
  double min_separation_m = 40.0;   // d_min [m].
  double max_speed_mps = 20.0;      // V_max [m/s].
  Vec2 uav2_fixed1_m{180.0, 370.0};  // q2^f1, semi-dynamic [m].
  Vec2 uav2_fixed2_m{240.0, 450.0};  // q2^f2, semi-dynamic [m].

  // --- Communication requirement ---
  // gamma_c [dB]; nullopt is "off" (the letter's gamma_c = 0): no SNR
  // constraint. 25 dB: letter.
  std::optional<double> snr_threshold_db = 25.0;

  // --- Channel-error bound (SPEC section 3) ---
  double confidence_p = 0.95;  // p, chosen.
  double psi = 3e-7;           // psi; calibrated (bisac calibrate-psi).
  ChannelErrorBound channel_error_bound = ChannelErrorBound::kPsi;

  // --- SCA (SPEC section 5) ---
  int sca_max_iterations = 20;       // k_max, chosen.
  double sca_rel_tolerance = 1e-4;   // eta, chosen.
  ScaSurrogate sca_surrogate = ScaSurrogate::kProximal;
  // The planners' objective, SPEC section 5 "Objective" (core/planner.h);
  // crb: the letter's eq. 24.
  Objective objective = Objective::kCrb;
  // SPEC section 5, "Infeasibility policy" (core/infeasible_policy.h);
  // relaxed_threshold: chosen by measurement (issue 12; docs/optimizer.md):
  // the only policy with no diverged trial and outage within (1 - p) plus the
  // infeasible share at every gamma_c. least_violation is the letter's.
  InfeasiblePolicy infeasible_policy = InfeasiblePolicy::kRelaxedThreshold;
  // relaxed_threshold (and nominal's fallback): the margin below the best
  // reachable worst-case SNR [dB], in [0, 300].
  double infeasible_margin_db = 1.0;
  // distance_slack: how far beyond the least-violation distance UAV-1 may
  // go [m], in [0, d_max = 1e6].
  double infeasible_slack_m = 10.0;

  // --- Planning ahead (SPEC section 6, "lookahead"; beyond the letter) ---
  // K, the slots the `lookahead` planners plan at once (q[n..n+K-1], only
  // q[n] flown), in [1, kMaxHorizonSlots]; 1 is the greedy maneuverable or
  // semi-dynamic planner with objective pcrb. 5: chosen.
  int horizon_slots = 5;

  // Returns true when the scenario can be simulated: every field within its
  // ScenarioLimits range. Otherwise, when why is not null, sets it to one line
  // naming the field, its value and what is allowed, e.g.
  // "num_slots = 1: must be an integer in [2, 10000]".
  bool IsValid(std::string* why) const;
};

// Derived quantities in linear units (W, linear gains), computed once.
double DbmToWatt(double dbm);
double DbToLinear(double db);

}  // namespace bisac

#endif  // BISAC_CORE_SCENARIO_H_
