#include "core/slot_problem.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <sstream>

namespace bisac {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

std::string Fmt(double v) {
  std::ostringstream os;
  os.precision(17);
  os << v;
  return os.str();
}

bool FiniteVec(const Vec2& v) { return v.allFinite(); }

// A = (M[n|n-1]_pos)^-1 of the pcrb objective (SPEC section 5): finite,
// symmetric to rounding (|a12 - a21| <= 1e-12 max |a_ij|) and positive
// semi-definite (diagonal >= 0, det >= -1e-12 max |a_ij|^2).
template <typename Fail>
bool PriorInformationIsValid(const Mat2& a, const Fail& fail) {
  auto value = [&a] {
    std::string v = "[[";  // appended piecewise: GCC 12 -Wrestrict false positive
    v += Fmt(a(0, 0));
    v += ", ";
    v += Fmt(a(0, 1));
    v += "], [";
    v += Fmt(a(1, 0));
    v += ", ";
    v += Fmt(a(1, 1));
    v += "]]";
    return v;
  };
  const char* const field = "prior_information";  // a std::string only on failure
  if (!a.allFinite()) return fail(field, value(), "must be finite [1/m^2]");
  const double scale = a.cwiseAbs().maxCoeff();
  if (std::abs(a(0, 1) - a(1, 0)) > 1e-12 * scale) {
    return fail(field, value(), "must be symmetric [1/m^2]");
  }
  const double det = a(0, 0) * a(1, 1) - a(0, 1) * a(1, 0);
  if (a(0, 0) < 0.0 || a(1, 1) < 0.0 || det < -1e-12 * scale * scale) {
    return fail(field, value(), "must be positive semi-definite [1/m^2]");
  }
  return true;
}

}  // namespace

std::string_view ToString(SlotConstraint c) {
  switch (c) {
    case SlotConstraint::kNone: return "none";
    case SlotConstraint::kMobility1: return "mobility1";
    case SlotConstraint::kMobility2: return "mobility2";
    case SlotConstraint::kSeparation: return "separation";
    case SlotConstraint::kSnr: return "snr";
  }
  return "unknown";
}

bool IsValid(const SlotProblem& p, std::string* why) {
  auto fail = [why](const std::string& field, const std::string& value,
                    const std::string& rule) {
    if (why != nullptr) *why = field + " = " + value + ": " + rule;
    return false;
  };
  auto vec = [](const Vec2& v) {
    std::string out = "(";  // appended piecewise: GCC 12 -Wrestrict false positive
    out += Fmt(v.x());
    out += ", ";
    out += Fmt(v.y());
    out += ')';
    return out;
  };
  if (!FiniteVec(p.u_hat)) return fail("u_hat", vec(p.u_hat), "must be finite [m]");
  if (!FiniteVec(p.previous.q1)) {
    return fail("previous.q1", vec(p.previous.q1), "must be finite [m]");
  }
  if (!FiniteVec(p.previous.q2)) {
    return fail("previous.q2", vec(p.previous.q2), "must be finite [m]");
  }
  if (!std::isfinite(p.eps) || p.eps < 0.0) {
    return fail("eps", Fmt(p.eps), "must be a finite number >= 0");
  }
  if (p.snr_threshold_db.has_value() && !std::isfinite(*p.snr_threshold_db)) {
    return fail("snr_threshold_db", Fmt(*p.snr_threshold_db),
                "must be finite (or off)");
  }
  if (!std::isfinite(p.max_step_m) || p.max_step_m < 0.0) {
    return fail("max_step_m", Fmt(p.max_step_m), "must be a finite number >= 0 [m]");
  }
  if (!std::isfinite(p.min_separation_m) || p.min_separation_m < 0.0) {
    return fail("min_separation_m", Fmt(p.min_separation_m),
                "must be a finite number >= 0 [m]");
  }
  return PriorInformationIsValid(p.prior_information, fail);
}

double SlotViolations::MaxViolation_m() const {
  return std::max({mobility1_m, mobility2_m, separation_m, snr_m});
}

SlotConstraint SlotViolations::Worst() const {
  SlotConstraint worst = SlotConstraint::kNone;
  double v = 0.0;
  auto consider = [&](double x, SlotConstraint c) {
    if (x > v) {
      v = x;
      worst = c;
    }
  };
  consider(mobility1_m, SlotConstraint::kMobility1);
  consider(mobility2_m, SlotConstraint::kMobility2);
  consider(separation_m, SlotConstraint::kSeparation);
  consider(snr_m, SlotConstraint::kSnr);
  if (worst == SlotConstraint::kNone && !snr_met) worst = SlotConstraint::kSnr;
  return worst;
}

SlotModel::SlotModel(const Scenario& scenario)
    : crb_(scenario),
      channel_(scenario),
      los_angle_(scenario.los_angle),
      scenario_gamma_c_db_(scenario.snr_threshold_db) {
  if (scenario_gamma_c_db_) scenario_req_ = MakeSnrRequirement(channel_, *scenario_gamma_c_db_);
}

SlotEvaluator::SlotEvaluator(const Scenario& scenario, const SlotProblem& problem)
    : SlotEvaluator(SlotModel(scenario), problem) {}

SlotEvaluator::SlotEvaluator(const SlotModel& model, const SlotProblem& problem,
                             SnrDiscExtent extent)
    : problem_(problem), crb_(model.crb()), channel_(model.channel()) {
  snr_on_ = problem.snr_threshold_db.has_value();
  if (!snr_on_) {
    disc_.r_max_m = kInf;
    disc_.d_max_m = kInf;
    single_interval_ = {0.0, kInf};
    num_single_ = 1;
    return;
  }
  req_ = model.Requirement(*problem.snr_threshold_db);
  if (extent == SnrDiscExtent::kWithinReach) {
    // UAV-1's farthest distance to u_hat this slot (SPEC section 5, eq. 23c).
    const double reach_m = (problem.previous.q1 - problem.u_hat).norm() +
                           (problem.move_uav1 ? problem.max_step_m : 0.0);
    disc_ = ComputeRobustDiscWithin(channel_, model.los_angle(), problem.eps, req_, reach_m);
  } else {
    disc_ = ComputeRobustDisc(channel_, model.los_angle(), problem.eps, req_);
  }
  required_norm_ = problem.eps + std::sqrt(req_.RequiredWorstGain());
  if (disc_.is_disc) {
    if (disc_.reachable) {
      single_interval_ = {0.0, disc_.r_max_m};
      num_single_ = 1;
    }
    return;
  }
  // Not a disc: the feasible distances from the gain test on the same log grid
  // of d in [H1, 1e4 H1] as ComputeRobustDisc, each transition refined by
  // bisection; beyond the grid the last grid state is assumed to continue.
  const double h1 = channel_.altitude1_m();
  const double required_gain = disc_.required_gain;
  auto feasible = [&](double d) { return channel_.Gain(d) >= required_gain; };
  auto r_of_d = [h1](double d) {
    return std::sqrt(std::max(d * d - h1 * h1, 0.0));
  };
  auto bisect = [&](double lo, double hi, bool lo_feasible) {
    for (int i = 0; i < 200 && hi - lo > 1e-13 * hi; ++i) {
      const double mid = 0.5 * (lo + hi);
      (feasible(mid) == lo_feasible ? lo : hi) = mid;
    }
    return lo_feasible ? lo : hi;  // the feasible end
  };
  constexpr int kGrid = 4096;
  const double log_lo = std::log(h1), log_hi = std::log(1e4 * h1);
  auto d_at = [&](int i) {
    return std::exp(log_lo + (log_hi - log_lo) * i / (kGrid - 1));
  };
  bool prev = feasible(d_at(0));
  double start_d = h1;
  for (int i = 1; i < kGrid; ++i) {
    const bool now = feasible(d_at(i));
    if (now != prev) {
      const double edge = bisect(d_at(i - 1), d_at(i), prev);
      if (prev) {
        intervals_.push_back({r_of_d(start_d), r_of_d(edge)});
      } else {
        start_d = edge;
      }
      prev = now;
    }
  }
  if (prev) intervals_.push_back({r_of_d(start_d), kInf});
}

double SlotEvaluator::ChannelNorm(double r_m) const {
  return std::sqrt(channel_.Gain(channel_.SlantRange1_m(r_m)));
}

double SlotEvaluator::SnrDistanceViolation_m(double r_m) const {
  const auto intervals = snr_intervals_m();
  if (intervals.empty()) return r_m;
  double best = kInf;
  for (const auto& [lo, hi] : intervals) {
    if (r_m >= lo && r_m <= hi) return 0.0;
    best = std::min(best, r_m < lo ? lo - r_m : r_m - hi);
  }
  return best;
}

SlotViolations SlotEvaluator::ViolationsWithoutMargin(const UavPair& q) const {
  SlotViolations v;
  const SlotProblem& p = problem_;
  const double step1 = (q.q1 - p.previous.q1).norm();
  const double step2 = (q.q2 - p.previous.q2).norm();
  v.mobility1_m = p.move_uav1 ? std::max(0.0, step1 - p.max_step_m) : step1;
  v.mobility2_m = p.move_uav2 ? std::max(0.0, step2 - p.max_step_m) : step2;
  v.separation_m = std::max(0.0, p.min_separation_m - (q.q1 - q.q2).norm());
  v.snr_margin_db = std::numeric_limits<double>::quiet_NaN();
  if (!snr_on_) return v;
  const double r = (q.q1 - p.u_hat).norm();
  v.snr_m = SnrDistanceViolation_m(r);
  if (disc_.is_disc) {
    v.snr_met = disc_.reachable && v.snr_m <= 0.0;
  } else {
    v.snr_met = ChannelNorm(r) >= required_norm_;
  }
  return v;
}

SlotViolations SlotEvaluator::Violations(const UavPair& q) const {
  SlotViolations v = ViolationsWithoutMargin(q);
  if (!snr_on_) {
    v.snr_margin_db = kInf;
    return v;
  }
  const double h_norm = ChannelNorm((q.q1 - problem_.u_hat).norm());
  v.snr_margin_db = ToDb(WorstCaseSnr(h_norm, problem_.eps, req_.pt_w, req_.noise_w)) -
                    *problem_.snr_threshold_db;
  return v;
}

bool SlotEvaluator::IsFeasible(const UavPair& q, double rel_tol) const {
  const SlotProblem& p = problem_;
  if (!q.q1.allFinite() || !q.q2.allFinite()) return false;
  auto mobility_ok = [&](const Vec2& qm, const Vec2& pm, bool moves) {
    const double step = (qm - pm).norm();
    if (!moves) return step <= rel_tol * std::max(1.0, pm.norm());
    return step <= p.max_step_m * (1.0 + rel_tol);
  };
  if (!mobility_ok(q.q1, p.previous.q1, p.move_uav1)) return false;
  if (!mobility_ok(q.q2, p.previous.q2, p.move_uav2)) return false;
  if ((q.q1 - q.q2).norm() < p.min_separation_m * (1.0 - rel_tol)) return false;
  if (!snr_on_) return true;
  if (!disc_.reachable) return false;
  const double r = (q.q1 - p.u_hat).norm();
  if (disc_.is_disc) return r <= disc_.r_max_m * (1.0 + rel_tol);
  return ChannelNorm(r) >= required_norm_ * (1.0 - rel_tol);
}

}  // namespace bisac
