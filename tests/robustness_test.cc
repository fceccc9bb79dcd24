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
#include <cmath>
#include <cstdint>
#include <random>
#include <string>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "core/channel.h"
#include "core/crb.h"
#include "core/measurement.h"
#include "core/robust_snr.h"
#include "core/sca_optimizer.h"
#include "core/scenario.h"
#include "core/slot_problem.h"
#include "montecarlo/eval_command.h"

namespace bisac {
namespace {

constexpr int kCases = 100000;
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
    if (Pick(8) == 0) s.reflection_power = LogUniform(-30.0, 10.0);
    if (Pick(8) == 0) s.altitude1_m = LogUniform(-3.0, 4.0);
    if (Pick(8) == 0) s.altitude2_m = LogUniform(-3.0, 4.0);
    if (Pick(8) == 0) s.path_loss_exponent = Uniform(0.5, 6.0);
    if (Pick(16) == 0) s.num_tx_antennas = 1 + Pick(64);
    if (Pick(32) == 0) s.los_angle = LosAngle::kLetter;  // the grid scan: slower
    // gamma_c: off, the paper's, or far beyond reach.
    switch (Pick(5)) {
      case 0: s.snr_threshold_db.reset(); break;
      case 1: s.snr_threshold_db = Uniform(100.0, 300.0); break;
      case 2: s.snr_threshold_db = Uniform(-300.0, -50.0); break;
      default: s.snr_threshold_db = Uniform(0.0, 45.0); break;
    }
    // Geometry.
    const double scale = Pick(8) == 0 ? LogUniform(-9.0, 7.0) : 300.0;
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
    // Keep the start positions valid for this scenario (IsValid checks them).
    s.uav1_start_m = c.q1;
    s.uav2_start_m = c.q1 + Vec2(s.min_separation_m + 1.0, 0.0);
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
  Generator gen(20260613);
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
      ADD_FAILURE() << what << "\n  " << c.text;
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
    EvalInput in{c.u, c.q1, c.q2, c.eps};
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
        fail("SCA returned a non-finite position: " + sum.message);
        continue;
      }
      if (!NotNan(sum.crb_m2) || !NotNan(sum.max_violation_m)) fail("SCA summary has NaN: " + sum.message);
      if (sum.feasible) {
        if (!ev.IsFeasible(r, 1e-6)) {
          fail("SCA says feasible but the point violates " + std::string(ToString(ev.Violations(r).Worst())) +
               " by " + std::to_string(ev.Violations(r).MaxViolation_m()) + " m: " + sum.message);
        }
      } else {
        ++sca_flagged;
        if (sum.unmet == SlotConstraint::kNone && sum.termination != ScaTermination::kInvalidInput) {
          fail("SCA flags the slot infeasible without naming the constraint: " + sum.message);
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

}  // namespace
}  // namespace bisac
