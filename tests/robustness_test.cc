// Numerical robustness (issue 6): a property test over random scenarios and
// geometries, weighted toward the degenerate ones -- a UAV directly above the
// target (zero horizontal offset: the FIM is singular), both UAVs on one line
// through the target, coincident UAVs, huge and tiny powers and distances,
// gamma_c far beyond reach, eps larger than |h_hat|. Properties:
//   * nothing crashes or throws;
//   * no output is NaN, and none is infinite unless it is a documented
//     infinity (CrbModel::Crb = +inf at a singular FIM, with NaN gradients;
//     RobustDisc::r_max_m = +inf when unbounded; an SNR of 0 is -inf dB,
//     which `bisac eval` prints as null);
//   * `bisac eval`'s JSON (bisac::Evaluate) holds only finite numbers;
//   * on a subset, ScaOptimizer::Solve returns finite positions that meet
//     every original constraint, or flags the slot (feasible = false with the
//     unmet constraint named).
// Every bounded scenario field (ScenarioLimits) is also drawn over its whole
// allowed range, endpoints included, and a second property runs whole short
// episodes of every scheme over such scenarios: the EKF states, covariances,
// UAV positions, CRBs, SNRs and NEES stay finite (CRB +inf and SNR -inf dB
// documented).
#include <algorithm>
#include <cmath>
#include <iostream>
#include <cstdint>
#include <cstdlib>
#include <random>
#include <string>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "core/channel.h"
#include "core/episode.h"
#include "core/crb.h"
#include "core/measurement.h"
#include "core/robust_snr.h"
#include "core/sca_optimizer.h"
#include "core/scenario.h"
#include "core/slot_problem.h"
#include "montecarlo/eval_command.h"
#include "montecarlo/scenario_file.h"

namespace bisac {
namespace {

constexpr int kCases = 100000;

// The generators' seeds; BISAC_ROBUSTNESS_SEED=K replaces them with K and
// K + 1 to stamp the properties over other draws (the default is fixed).
std::uint64_t Seed(std::uint64_t fallback, std::uint64_t offset) {
  const char* env = std::getenv("BISAC_ROBUSTNESS_SEED");
  return env != nullptr ? std::strtoull(env, nullptr, 10) + offset : fallback;
}
constexpr int kScaEvery = 20;  // 5 000 SCA solves

bool NotNan(double v) { return !std::isnan(v); }
bool FiniteOrPlusInf(double v) { return std::isfinite(v) || v == INFINITY; }

// Every number in the JSON is finite (nlohmann keeps a NaN or inf as a
// number, which dump() would print as null: a silent hole in the output).
bool AllFinite(const nlohmann::json& j, std::string* where, const std::string& path = "") {
  if (j.is_number_float()) {
    if (!std::isfinite(j.get<double>())) {
      *where = path;
      return false;
    }
    return true;
  }
  if (j.is_object()) {
    for (auto it = j.begin(); it != j.end(); ++it) {
      if (!AllFinite(*it, where, path + "." + it.key())) return false;
    }
  } else if (j.is_array()) {
    for (std::size_t i = 0; i < j.size(); ++i) {
      if (!AllFinite(j[i], where, path + "[" + std::to_string(i) + "]")) return false;
    }
  }
  return true;
}

struct Case {
  Scenario s;
  Vec2 u, q1, q2;
  double eps = 0.0;
  std::string text;  // for failure messages
};

class Generator {
 public:
  explicit Generator(std::uint64_t seed) : rng_(seed) {}

  double Uniform(double lo, double hi) { return std::uniform_real_distribution<double>(lo, hi)(rng_); }
  int Pick(int n) { return std::uniform_int_distribution<int>(0, n - 1)(rng_); }
  // A magnitude spread over many decades: 10^U(lo, hi).
  double LogUniform(double lo_exp, double hi_exp) { return std::pow(10.0, Uniform(lo_exp, hi_exp)); }
  Vec2 Point(double scale) { return Vec2(Uniform(-scale, scale), Uniform(-scale, scale)); }
  // A value of [lo, hi] (lo > 0 when `log`): an endpoint a quarter of the
  // time each, else uniform (log-uniform) inside.
  double InRange(double lo, double hi, bool log) {
    switch (Pick(4)) {
      case 0: return lo;
      case 1: return hi;
      default: return log ? std::pow(10.0, Uniform(std::log10(lo), std::log10(hi))) : Uniform(lo, hi);
    }
  }
  // Each bounded field, with probability 1/`every`, over its whole range.
  void DrawBoundedFields(Scenario* s, int every) {
    using L = ScenarioLimits;
    auto maybe = [&](double* field, double lo, double hi, bool log) {
      if (Pick(every) == 0) *field = InRange(lo, hi, log);
    };
    maybe(&s->slot_s, L::kMinSlot_s, L::kMaxSlot_s, true);
    maybe(&s->altitude1_m, L::kMinAltitude_m, L::kMaxAltitude_m, true);
    maybe(&s->altitude2_m, L::kMinAltitude_m, L::kMaxAltitude_m, true);
    if (Pick(every) == 0) s->num_tx_antennas = Pick(2) ? L::kMaxAntennas : 1 + Pick(64);
    if (Pick(every) == 0) s->num_rx_antennas = Pick(2) ? L::kMaxAntennas : 1 + Pick(64);
    maybe(&s->beta0_db, -300.0, 300.0, false);
    maybe(&s->path_loss_exponent, L::kMinPathLossExponent, L::kMaxPathLossExponent, false);
    maybe(&s->nlos_factor, 0.0, 1.0, false);
    maybe(&s->los_e1, L::kMinLosParameter, L::kMaxLosParameter, true);
    maybe(&s->los_e2, L::kMinLosParameter, L::kMaxLosParameter, true);
    maybe(&s->matched_filter_gain, L::kMinMatchedFilterGain, L::kMaxMatchedFilterGain, true);
    maybe(&s->a_tau, L::kMinATau, L::kMaxATau, true);
    maybe(&s->reflection_power, L::kMinReflectionPower, L::kMaxReflectionPower, true);
    maybe(&s->speed_of_light_mps, L::kMinSpeedOfLight_mps, L::kMaxSpeedOfLight_mps, true);
    maybe(&s->max_speed_mps, L::kMinMaxSpeed_mps, L::kMaxSpeed_mps, true);
    maybe(&s->min_separation_m, 1e-6, L::kMaxSeparation_m, true);
    maybe(&s->psi, 1e-30, L::kMaxPsi, true);
  }
  // Episode-only fields too (motion, EKF start, IEKF, SCA caps).
  void DrawEpisodeFields(Scenario* s, int every) {
    using L = ScenarioLimits;
    auto maybe = [&](double* field, double lo, double hi, bool log) {
      if (Pick(every) == 0) *field = InRange(lo, hi, log);
    };
    maybe(&s->process_var_x_m2, 1e-12, L::kMaxVariance, true);
    maybe(&s->process_var_y_m2, 1e-12, L::kMaxVariance, true);
    maybe(&s->process_var_vx_m2ps2, 1e-12, L::kMaxVariance, true);
    maybe(&s->process_var_vy_m2ps2, 1e-12, L::kMaxVariance, true);
    if (Pick(every) == 0) s->process_var_x_m2 = s->process_var_y_m2 = 0.0;  // no position noise
    maybe(&s->target_speed_mps, 1e-6, L::kMaxSpeed_mps, true);
    maybe(&s->target_heading_deg, -360.0, 360.0, false);
    maybe(&s->init_var_pos_m2, L::kMinVariance, L::kMaxVariance, true);
    maybe(&s->init_var_vel_m2ps2, L::kMinVariance, L::kMaxVariance, true);
    maybe(&s->iekf_step_tol_m, L::kMinStepTol_m, L::kMaxStepTol_m, true);
    if (Pick(every) == 0) s->iekf_iterations = Pick(2) ? 1 : 50;
    if (Pick(every) == 0) s->sca_max_iterations = Pick(2) ? 1 : 200;
    if (Pick(every) == 0) s->tracker = Pick(2) ? "iekf" : "ukf";
    maybe(&s->ukf_alpha, L::kMinUkfAlpha, L::kMaxUkfParameter, true);
    maybe(&s->ukf_beta, -L::kMaxUkfParameter, L::kMaxUkfParameter, false);
    maybe(&s->ukf_kappa, -4.0 + 1e-9, L::kMaxUkfParameter, false);  // (-4, 1e3]
    if (s->ukf_alpha * s->ukf_alpha * (4.0 + s->ukf_kappa) < L::kMinUkfScale) {
      s->ukf_kappa = L::kMinUkfScale / (s->ukf_alpha * s->ukf_alpha) - 4.0;  // the edge
    }
    if (Pick(every) == 0) s->channel_error_bound = ChannelErrorBound::kPerSlot;
    if (Pick(every) == 0) s->sca_surrogate = ScaSurrogate::kLetter;
    if (Pick(every) == 0) s->target_start_m = Point(ScenarioLimits::kMaxCoordinate_m);
  }
  // Clamps both coordinates to the allowed position range.
  static Vec2 Clamp(const Vec2& v) {
    const double m = ScenarioLimits::kMaxCoordinate_m;
    return Vec2(std::clamp(v.x(), -m, m), std::clamp(v.y(), -m, m));
  }
  Vec2 Direction() {
    const double a = Uniform(0.0, 2.0 * M_PI);
    return Vec2(std::cos(a), std::sin(a));
  }

  Case Next(int i) {
    Case c;
    Scenario& s = c.s;
    // Powers: the paper's range most of the time, huge and tiny otherwise.
    switch (Pick(4)) {
      case 0: s.tx_power_dbm = Uniform(-300.0, 300.0); break;
      case 1: s.tx_power_dbm = Pick(2) ? 300.0 : -300.0; break;
      default: s.tx_power_dbm = Uniform(20.0, 50.0); break;
    }
    if (Pick(4) == 0) s.comm_noise_dbm = Uniform(-300.0, 300.0);
    if (Pick(4) == 0) s.radar_noise_dbm = Uniform(-300.0, 300.0);
    DrawBoundedFields(&s, 8);
    if (Pick(32) == 0) s.los_angle = LosAngle::kLetter;  // the grid scan: slower
    // gamma_c: off, the paper's, or far beyond reach.
    switch (Pick(5)) {
      case 0: s.snr_threshold_db.reset(); break;
      case 1: s.snr_threshold_db = Uniform(100.0, 300.0); break;
      case 2: s.snr_threshold_db = Uniform(-300.0, -50.0); break;
      default: s.snr_threshold_db = Uniform(0.0, 45.0); break;
    }
    // Geometry.
    const double scale = Pick(8) == 0 ? LogUniform(-9.0, 7.0) : 300.0;  // up to the 1e7 m limit
    c.u = Point(scale);
    switch (i % 7) {
      case 0:  // generic
        c.q1 = Point(scale);
        c.q2 = Point(scale);
        break;
      case 1:  // UAV-1 directly above the target
        c.q1 = c.u;
        c.q2 = Point(scale);
        break;
      case 2:  // UAV-2 directly above the target
        c.q1 = Point(scale);
        c.q2 = c.u;
        break;
      case 3: {  // both on one line through the target
        const Vec2 d = Direction();
        c.q1 = c.u + Uniform(-scale, scale) * d;
        c.q2 = c.u + Uniform(-scale, scale) * d;
        break;
      }
      case 4:  // both above the target
        c.q1 = c.u;
        c.q2 = c.u;
        break;
      case 5: {  // nearly collinear / nearly above: tiny offsets
        const Vec2 d = Direction();
        c.q1 = c.u + LogUniform(-12.0, 0.0) * d;
        c.q2 = c.u - LogUniform(-12.0, 0.0) * d + LogUniform(-15.0, -9.0) * Direction();
        break;
      }
      default:  // huge distances
        c.q1 = c.u + LogUniform(4.0, 9.0) * Direction();
        c.q2 = c.u + LogUniform(4.0, 9.0) * Direction();
        break;
    }
    // Inside the allowed position range (eval rejects the rest).
    c.u = Clamp(c.u);
    c.q1 = Clamp(c.q1);
    c.q2 = Clamp(c.q2);
    // Keep the start positions valid for this scenario (IsValid checks them).
    s.uav1_start_m = c.q1;
    s.uav2_start_m = c.q1 + Vec2((c.q1.x() > 0.0 ? -1.0 : 1.0) * (s.min_separation_m + 1.0), 0.0);
    // eps: zero, the paper's size, or larger than |h_hat|.
    const ChannelModel channel(s);
    const double h = std::sqrt(channel.Gain(SlantRange(c.q1, c.u, s.altitude1_m)));
    switch (Pick(4)) {
      case 0: c.eps = 0.0; break;
      case 1: c.eps = h * Uniform(1.0, 1e6); break;
      case 2: c.eps = LogUniform(-300.0, 300.0); break;
      default: c.eps = h * Uniform(0.0, 0.5); break;
    }
    char buf[512];
    std::snprintf(buf, sizeof buf,
                  "case %d: u=(%.17g,%.17g) q1=(%.17g,%.17g) q2=(%.17g,%.17g) eps=%.17g Pt=%.17g dBm "
                  "noise=%.17g/%.17g dBm gamma_c=%s H=%.17g/%.17g los=%s",
                  i, c.u.x(), c.u.y(), c.q1.x(), c.q1.y(), c.q2.x(), c.q2.y(), c.eps, s.tx_power_dbm,
                  s.comm_noise_dbm, s.radar_noise_dbm,
                  s.snr_threshold_db ? std::to_string(*s.snr_threshold_db).c_str() : "off",
                  s.altitude1_m, s.altitude2_m, std::string(ToString(s.los_angle)).c_str());
    c.text = buf;
    return c;
  }

 private:
  std::mt19937_64 rng_;
};

TEST(RobustnessTest, NoNanNoUndocumentedInfinityNoCrash) {
  Generator gen(Seed(20260613, 0));
  int failures = 0, singular = 0, sca_runs = 0, sca_flagged = 0, invalid = 0;
  for (int i = 0; i < kCases && failures < 20; ++i) {
    Case c = gen.Next(i);
    std::string why;
    if (!c.s.IsValid(&why)) {
      ++invalid;  // a generated scenario outside the contract: must say why
      EXPECT_FALSE(why.empty()) << c.text;
      continue;
    }
    auto fail = [&](const std::string& what) {
      ++failures;
      ADD_FAILURE() << what << "\n  " << c.text << "\n  scenario " << ScenarioToJson(c.s).dump();
    };
    const Scenario& s = c.s;
    const CrbModel crb_model(s);
    const ChannelModel channel(s);
    const DelayMeasurement meas(s);
    const UavPair q{c.q1, c.q2};

    const Fim2 fim = crb_model.Fim(c.u, q);
    if (!std::isfinite(fim.pa) || !std::isfinite(fim.pb) || !std::isfinite(fim.pc) || fim.pa < 0.0 ||
        fim.pb < 0.0) {
      fail("FIM not finite/non-negative: " + std::to_string(fim.pa) + " " + std::to_string(fim.pb) + " " +
           std::to_string(fim.pc));
      continue;
    }
    Vec2 j1, j2;
    const double crb = crb_model.Crb(c.u, q, &j1, &j2);
    if (!FiniteOrPlusInf(crb) || crb < 0.0) {
      fail("CRB neither finite >= 0 nor +inf: " + std::to_string(crb));
      continue;
    }
    if (std::isinf(crb)) {
      ++singular;
    } else if (!j1.allFinite() || !j2.allFinite()) {
      fail("finite CRB with a non-finite gradient");
      continue;
    }
    for (double d : {SlantRange(c.q1, c.u, s.altitude1_m), SlantRange(c.q2, c.u, s.altitude2_m)}) {
      const double v = meas.DelayNoiseVar_s2(d);
      if (!NotNan(v) || v < 0.0) fail("delay variance NaN/negative: " + std::to_string(v));
    }
    const double d1 = SlantRange(c.q1, c.u, s.altitude1_m);
    const double gain = channel.Gain(d1);
    if (!std::isfinite(gain) || gain < 0.0) fail("gain not finite >= 0: " + std::to_string(gain));
    const double snr = channel.SnrPerfect(gain);
    if (!std::isfinite(snr) || snr < 0.0) fail("SNR not finite >= 0: " + std::to_string(snr));
    const double worst = WorstCaseSnr(std::sqrt(gain), c.eps, channel.tx_power_w(), channel.comm_noise_w());
    if (!std::isfinite(worst) || worst < 0.0) fail("worst-case SNR not finite >= 0: " + std::to_string(worst));
    if (s.snr_threshold_db) {
      const SnrRequirement req = MakeSnrRequirement(channel, *s.snr_threshold_db);
      const RobustDisc disc = ComputeRobustDisc(channel, s.los_angle, c.eps, req);
      if (!FiniteOrPlusInf(disc.r_max_m) || disc.r_max_m < 0.0 || !NotNan(disc.required_gain)) {
        fail("robust disc r_max " + std::to_string(disc.r_max_m));
      }
    }
    EvalInput in{c.u, c.q1, c.q2, c.eps, std::nullopt};
    const nlohmann::json j = Evaluate(s, in);
    std::string where;
    if (!AllFinite(j, &where)) fail("eval JSON has a non-finite number at " + where + ": " + j.dump());
    if (j["crb_unbounded"].get<bool>() != std::isinf(crb)) fail("crb_unbounded disagrees with the CRB");

    // The slot problem from these positions, around the target.
    SlotProblem p;
    p.u_hat = c.u;
    p.previous = q;
    p.eps = c.eps;
    p.snr_threshold_db = s.snr_threshold_db;
    p.max_step_m = s.max_speed_mps * s.slot_s;
    p.min_separation_m = s.min_separation_m;
    p.move_uav2 = (i % 3) != 0;
    if (!IsValid(p, &why)) {
      fail("slot problem invalid: " + why);
      continue;
    }
    const SlotEvaluator ev(s, p);
    const SlotViolations v = ev.Violations(q);
    if (!NotNan(v.mobility1_m) || !NotNan(v.mobility2_m) || !NotNan(v.separation_m) || !NotNan(v.snr_m) ||
        !NotNan(v.snr_margin_db) || !std::isfinite(v.MaxViolation_m())) {
      fail("violations NaN/inf");
    }
    if (i % kScaEvery == 0) {
      ++sca_runs;
      const ScaOptimizer opt(s, ScaOptions::FromScenario(s));
      ScaSummary sum;
      const UavPair r = opt.Solve(p, &sum);
      if (!r.q1.allFinite() || !r.q2.allFinite()) {
        fail("SCA returned a non-finite position: " + sum.Message());
        continue;
      }
      if (!NotNan(sum.crb_m2) || !NotNan(sum.max_violation_m)) fail("SCA summary has NaN: " + sum.Message());
      if (sum.feasible) {
        if (!ev.IsFeasible(r, 1e-6)) {
          fail("SCA says feasible but the point violates " + std::string(ToString(ev.Violations(r).Worst())) +
               " by " + std::to_string(ev.Violations(r).MaxViolation_m()) + " m: " + sum.Message());
        }
      } else {
        ++sca_flagged;
        if (sum.unmet == SlotConstraint::kNone && sum.termination != ScaTermination::kInvalidInput) {
          fail("SCA flags the slot infeasible without naming the constraint: " + sum.Message());
        }
      }
    }
  }
  std::cout << "  " << kCases << " cases: " << invalid << " invalid scenarios (rejected with a message), "
            << singular << " singular FIMs (CRB = +inf), " << sca_runs << " SCA solves (" << sca_flagged
            << " flagged infeasible)\n";
  EXPECT_EQ(failures, 0);
  EXPECT_LT(invalid, kCases / 100);
}

// Whole short episodes of every scheme over scenarios whose bounded fields
// (model and episode ones) range over their whole allowed intervals.
TEST(RobustnessTest, EpisodesOverTheWholeAllowedRangeStayFinite) {
  constexpr int kEpisodes = 3000;
  Generator gen(Seed(20261213, 1));
  int failures = 0, invalid = 0, slots = 0, unbounded = 0, infeasible = 0;
  const SchemeConfig schemes[] = {{"static"},       {"semi_dynamic_f1"}, {"semi_dynamic_f2"},
                                  {"maneuverable"}, {"non_robust"},      {"geometric"}};
  for (int i = 0; i < kEpisodes && failures < 20; ++i) {
    Scenario s;
    s.num_slots = 2 + gen.Pick(4);
    switch (gen.Pick(4)) {
      case 0: s.tx_power_dbm = gen.Uniform(-300.0, 300.0); break;
      case 1: s.snr_threshold_db.reset(); break;
      case 2: s.snr_threshold_db = gen.Uniform(-300.0, 300.0); break;
      default: break;
    }
    gen.DrawBoundedFields(&s, 4);
    gen.DrawEpisodeFields(&s, 4);
    if (gen.Pick(4) == 0) s.uav1_start_m = gen.Point(ScenarioLimits::kMaxCoordinate_m);
    if (gen.Pick(4) == 0) s.uav1_start_m = s.target_start_m;  // directly above the target
    s.uav2_start_m = s.uav1_start_m + Vec2((s.uav1_start_m.x() > 0.0 ? -1.0 : 1.0) * (s.min_separation_m + 1.0), 0.0);
    std::string why;
    if (!s.IsValid(&why)) {
      ++invalid;
      EXPECT_FALSE(why.empty());
      continue;
    }
    const SchemeConfig& scheme = schemes[i % 6];
    const std::vector<SlotRecord> records = Episode(s, scheme).Run(/*seed=*/7, /*trial=*/static_cast<std::uint64_t>(i));
    auto fail = [&](int slot, const std::string& what) {
      ++failures;
      ADD_FAILURE() << "episode " << i << " (" << scheme.Label() << "), slot " << slot << ": " << what
                    << "\n  scenario " << ScenarioToJson(s).dump();
    };
    if (records.size() != static_cast<std::size_t>(s.num_slots)) fail(0, "wrong number of slots");
    for (const SlotRecord& r : records) {
      ++slots;
      if (!r.x_true.allFinite() || !r.x_pred.allFinite() || !r.x_hat.allFinite()) {
        fail(r.slot, "a state is not finite");
      } else if (!r.m_pred.allFinite() || !r.m_post.allFinite()) {
        fail(r.slot, "a covariance is not finite");
      } else if (!r.q.q1.allFinite() || !r.q.q2.allFinite()) {
        fail(r.slot, "a UAV position is not finite");
      } else if (!FiniteOrPlusInf(r.crb_pred_m2) || !FiniteOrPlusInf(r.crb_true_m2) || r.crb_pred_m2 < 0.0 ||
                 r.crb_true_m2 < 0.0) {
        fail(r.slot, "CRB neither finite >= 0 nor +inf");
      } else if (std::isnan(r.snr_db) || std::isnan(r.snr_worst_db) || r.snr_db == INFINITY ||
                 r.snr_worst_db == INFINITY) {
        fail(r.slot, "SNR NaN or +inf");
      } else if (!std::isfinite(r.eps) || r.eps < 0.0 || !std::isfinite(r.dh_norm) || !std::isfinite(r.h_hat_norm)) {
        fail(r.slot, "channel-error numbers not finite");
      } else if (r.slot >= 2 && !(std::isfinite(r.nees) && r.nees >= 0.0)) {
        fail(r.slot, "NEES not finite >= 0: " + std::to_string(r.nees));
      }
      if (std::isinf(r.crb_true_m2)) ++unbounded;
      if (!r.feasible) ++infeasible;
    }
  }
  std::cout << "  " << kEpisodes << " episodes: " << invalid << " invalid scenarios, " << slots << " slots ("
            << unbounded << " with CRB = +inf, " << infeasible << " flagged infeasible)\n";
  EXPECT_EQ(failures, 0);
  EXPECT_LT(invalid, kEpisodes / 20);
}

}  // namespace
}  // namespace bisac
