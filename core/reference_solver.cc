#include "core/reference_solver.h"

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <sstream>
#include <utility>
#include <vector>

#include "core/robust_snr.h"

namespace bisac {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

Vec2 Direction(const Vec2& v) {
  const double n = v.norm();
  return n > 0.0 ? Vec2(v / n) : Vec2(1.0, 0.0);
}

// The slot problem as the reference sees it: its own feasibility test and
// its own radial projections.
class ReferenceSlot {
 public:
  ReferenceSlot(const SlotProblem& p, const CrbModel& crb,
                const ChannelModel& channel, LosAngle los, double rel_tol)
      : p_(p), crb_(crb), channel_(channel), tol_(rel_tol) {
    free_[0] = p.move_uav1 && p.max_step_m > 0.0;
    free_[1] = p.move_uav2 && p.max_step_m > 0.0;
    prev_[0] = p.previous.q1;
    prev_[1] = p.previous.q2;
    snr_on_ = p.snr_threshold_db.has_value();
    if (snr_on_) {
      const SnrRequirement req = MakeSnrRequirement(channel, *p.snr_threshold_db);
      disc_ = ComputeRobustDisc(channel, los, p.eps, req);
      required_norm_ = p.eps + std::sqrt(req.RequiredWorstGain());
    }
  }

  bool free(int m) const { return free_[m]; }
  const Vec2& prev(int m) const { return prev_[m]; }
  bool snr_disc() const {
    return snr_on_ && disc_.is_disc && disc_.reachable && std::isfinite(disc_.r_max_m);
  }
  double r_max() const { return disc_.r_max_m; }

  static Vec2& At(UavPair& q, int m) { return m == 0 ? q.q1 : q.q2; }
  static const Vec2& At(const UavPair& q, int m) { return m == 0 ? q.q1 : q.q2; }

  bool Feasible(const UavPair& q) const {
    for (int m = 0; m < 2; ++m) {
      const double step = (At(q, m) - prev_[m]).norm();
      if (free_[m] ? step > p_.max_step_m * (1.0 + tol_) : step != 0.0) return false;
    }
    if ((q.q1 - q.q2).norm() < p_.min_separation_m * (1.0 - tol_)) return false;
    if (!snr_on_) return true;
    const double r = (q.q1 - p_.u_hat).norm();
    if (disc_.is_disc) return disc_.reachable && r <= disc_.r_max_m * (1.0 + tol_);
    const double h1 = channel_.altitude1_m();
    const double norm = std::sqrt(channel_.Gain(std::sqrt(r * r + h1 * h1)));
    return norm >= required_norm_ * (1.0 - tol_);
  }

  // Radial projections onto violated boundaries (mobility, SNR disc,
  // separation), a few cyclic rounds.
  void Project(UavPair* q) const {
    const double in = 1.0 - 1e-14, out = 1.0 + 1e-14;
    for (int round = 0; round < 8; ++round) {
      bool moved = false;
      for (int m = 0; m < 2; ++m) {
        if (!free_[m]) continue;
        const Vec2 e = At(*q, m) - prev_[m];
        if (e.norm() > p_.max_step_m) {
          At(*q, m) = prev_[m] + p_.max_step_m * in * Direction(e);
          moved = true;
        }
      }
      if (free_[0] && snr_disc()) {
        const Vec2 e = q->q1 - p_.u_hat;
        if (e.norm() > disc_.r_max_m) {
          q->q1 = p_.u_hat + disc_.r_max_m * in * Direction(e);
          moved = true;
        }
      }
      const Vec2 e = q->q1 - q->q2;
      const double d = e.norm();
      if (d < p_.min_separation_m && (free_[0] || free_[1])) {
        const Vec2 n = Direction(e);
        const double push = p_.min_separation_m * out - d;
        const double share = free_[0] && free_[1] ? 0.5 : 1.0;
        if (free_[0]) q->q1 += share * push * n;
        if (free_[1]) q->q2 -= share * push * n;
        moved = true;
      }
      if (!moved) return;
    }
  }

  double Crb(const UavPair& q) const {
    ++evaluations_;
    return crb_.Pcrb(p_.u_hat, q, p_.prior_information);
  }
  long long evaluations() const { return evaluations_; }

 private:
  const SlotProblem& p_;
  const CrbModel& crb_;
  const ChannelModel& channel_;
  const double tol_;
  bool free_[2] = {false, false};
  Vec2 prev_[2];
  bool snr_on_ = false;
  RobustDisc disc_;
  double required_norm_ = 0.0;
  mutable long long evaluations_ = 0;
};

struct Scored {
  double crb;
  UavPair q;
};

// ReferenceSolver::Solve, read top-down:
//   IsUsableInput       its own input check (no code shared with the SCA side)
//   CoarseSamples       a polar grid over each movable UAV's disc, plus points
//                       on the SNR and separation circles
//   CoarsePass          the product of the samples; projected onto the
//                       constraints only when no sample is feasible as it is
//   DistinctCandidates  the best few coarse points, distinct by 1.5 spacings
//   Refine              a shrinking local grid from one candidate

bool IsUsableInput(const SlotProblem& problem) {
  return problem.u_hat.allFinite() && problem.previous.q1.allFinite() &&
         problem.previous.q2.allFinite() && std::isfinite(problem.eps) &&
         problem.eps >= 0.0 && std::isfinite(problem.max_step_m) &&
         problem.max_step_m >= 0.0 && std::isfinite(problem.min_separation_m) &&
         problem.min_separation_m >= 0.0 &&
         (!problem.snr_threshold_db || std::isfinite(*problem.snr_threshold_db));
}

using Samples = std::array<std::vector<Vec2>, 2>;

// Coarse samples of each UAV's admissible positions: the previous position,
// rings i = 1..N of 8 i points over the mobility disc (odd rings turned by
// half a step), and points on the SNR circle (UAV-1) and on the separation
// circle around a held partner that lie inside the disc.
Samples CoarseSamples(const ReferenceSlot& slot, const SlotProblem& problem,
                      const ReferenceOptions& options) {
  const double step = problem.max_step_m;
  const int rings = options.coarse_rings;
  Samples samples;
  for (int m = 0; m < 2; ++m) {
    const Vec2 pm = slot.prev(m);
    samples[m].push_back(pm);
    if (!slot.free(m)) continue;
    for (int i = 1; i <= rings; ++i) {
      const int n = 8 * i;
      const double radius = step * i / rings;
      for (int k = 0; k < n; ++k) {
        const double a = 2.0 * M_PI * (k + 0.5 * (i % 2)) / n;
        samples[m].push_back(pm + radius * Vec2(std::cos(a), std::sin(a)));
      }
    }
    auto circle = [&](const Vec2& c, double radius) {
      for (int k = 0; k < options.boundary_points; ++k) {
        const double a = 2.0 * M_PI * k / options.boundary_points;
        const Vec2 q = c + radius * Vec2(std::cos(a), std::sin(a));
        if ((q - pm).norm() <= step) samples[m].push_back(q);
      }
    };
    if (m == 0 && slot.snr_disc()) circle(problem.u_hat, slot.r_max() * (1.0 - 1e-13));
    if (!slot.free(1 - m) && problem.min_separation_m > 0.0) {
      circle(slot.prev(1 - m), problem.min_separation_m * (1.0 + 1e-13));
    }
  }
  return samples;
}

// A feasible coarse pair in compact form: its objective and sample indices.
struct Coarse {
  double crb;
  int i, j;
};

UavPair PairAt(const ReferenceSlot& slot, const Samples& samples, int i, int j, bool project) {
  UavPair q{samples[0][i], samples[1][j]};
  if (project) slot.Project(&q);
  return q;
}

// Every feasible pair of samples with a finite objective. Sets *projected
// when the pairs had to be projected (no sample pair feasible as it is).
std::vector<Coarse> CoarsePass(const ReferenceSlot& slot, const Samples& samples,
                               bool* projected) {
  std::vector<Coarse> coarse;
  coarse.reserve(samples[0].size() * samples[1].size());
  for (int pass = 0; pass < 2 && coarse.empty(); ++pass) {
    *projected = pass == 1;  // only when no sample is feasible as it is
    for (int i = 0; i < static_cast<int>(samples[0].size()); ++i) {
      for (int j = 0; j < static_cast<int>(samples[1].size()); ++j) {
        const UavPair q = PairAt(slot, samples, i, j, *projected);
        if (!slot.Feasible(q)) continue;
        const double crb = slot.Crb(q);
        if (std::isfinite(crb)) coarse.push_back({crb, i, j});
      }
    }
  }
  return coarse;
}

// The best few hundred coarse pairs sorted, then the best num_candidates of
// them that are distinct (summed distance to every kept one > 1.5 spacing).
std::vector<Scored> DistinctCandidates(const ReferenceSlot& slot, const Samples& samples,
                                       std::vector<Coarse> coarse, bool projected,
                                       double spacing, int num_candidates) {
  const size_t keep = std::min<size_t>(coarse.size(), 64 * num_candidates);
  std::partial_sort(coarse.begin(), coarse.begin() + keep, coarse.end(),
                    [](const Coarse& x, const Coarse& y) { return x.crb < y.crb; });
  std::vector<Scored> candidates;
  for (size_t k = 0; k < keep; ++k) {
    if (static_cast<int>(candidates.size()) >= num_candidates) break;
    const Scored s{coarse[k].crb, PairAt(slot, samples, coarse[k].i, coarse[k].j, projected)};
    bool distinct = true;
    for (const Scored& c : candidates) {
      if ((s.q.q1 - c.q.q1).norm() + (s.q.q2 - c.q.q2).norm() <= 1.5 * spacing) {
        distinct = false;
      }
    }
    if (distinct) candidates.push_back(s);
  }
  return candidates;
}

// One local-grid pass around c: 5 points per free coordinate at spacing h/2
// (the center left out), infeasible points projected first. The best point
// of the grid (c itself when none is better).
Scored BestOfLocalGrid(const ReferenceSlot& slot, const Scored& c, double h) {
  Scored level_best = c;
  const int n1 = slot.free(0) ? 25 : 1;
  const int n2 = slot.free(1) ? 25 : 1;
  for (int i = 0; i < n1; ++i) {
    for (int j = 0; j < n2; ++j) {
      if ((n1 == 1 || i == 12) && (n2 == 1 || j == 12)) continue;  // the center
      UavPair q = c.q;
      if (slot.free(0)) q.q1 += 0.5 * h * Vec2(i % 5 - 2, i / 5 - 2);
      if (slot.free(1)) q.q2 += 0.5 * h * Vec2(j % 5 - 2, j / 5 - 2);
      if (!slot.Feasible(q)) {
        slot.Project(&q);
        if (!slot.Feasible(q)) continue;
      }
      const double crb = slot.Crb(q);
      if (crb < level_best.crb) level_best = {crb, q};
    }
  }
  return level_best;
}

// Shrinking local grids from c: move to a better grid point, else halve the
// step, until the step is below final_step_m or max_refine_levels passes.
Scored Refine(const ReferenceSlot& slot, Scored c, double spacing,
              const ReferenceOptions& options) {
  double h = spacing;
  for (int level = 0; level < options.max_refine_levels && h > options.final_step_m; ++level) {
    const Scored level_best = BestOfLocalGrid(slot, c, h);
    if (level_best.crb < c.crb) {
      c = level_best;
    } else {
      h *= 0.5;
    }
  }
  return c;
}

double MicrosecondsSince(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double, std::micro>(std::chrono::steady_clock::now() - t0)
      .count();
}

}  // namespace

bool ReferenceOptions::IsValid(std::string* why) const {
  auto fail = [why](const std::string& field, const std::string& value,
                    const std::string& rule) {
    if (why != nullptr) *why = field + " = " + value + ": " + rule;
    return false;
  };
  auto num = [](double v) {
    std::ostringstream os;
    os.precision(17);
    os << v;
    return os.str();
  };
  if (coarse_rings < 1) return fail("coarse_rings", std::to_string(coarse_rings), "must be >= 1");
  if (boundary_points < 0) {
    return fail("boundary_points", std::to_string(boundary_points), "must be >= 0");
  }
  if (num_candidates < 1) {
    return fail("num_candidates", std::to_string(num_candidates), "must be >= 1");
  }
  if (!(final_step_m > 0.0) || !std::isfinite(final_step_m)) {
    return fail("final_step_m", num(final_step_m), "must be a finite number > 0 [m]");
  }
  if (max_refine_levels < 0) {
    return fail("max_refine_levels", std::to_string(max_refine_levels), "must be >= 0");
  }
  if (!(rel_tolerance >= 0.0) || !(rel_tolerance < 1e-6)) {
    return fail("rel_tolerance", num(rel_tolerance), "must lie in [0, 1e-6)");
  }
  return true;
}

ReferenceSolver::ReferenceSolver(const Scenario& scenario,
                                 const ReferenceOptions& options)
    : crb_(scenario), channel_(scenario), los_angle_(scenario.los_angle),
      options_(options) {}

ReferenceResult ReferenceSolver::Solve(const SlotProblem& problem) const {
  const auto t0 = std::chrono::steady_clock::now();
  ReferenceResult result;
  result.q = problem.previous;
  if (!IsUsableInput(problem) || !options_.IsValid(nullptr)) return result;
  const ReferenceSlot slot(problem, crb_, channel_, los_angle_, options_.rel_tolerance);

  const Samples samples = CoarseSamples(slot, problem, options_);
  bool projected = false;
  std::vector<Coarse> coarse = CoarsePass(slot, samples, &projected);
  if (coarse.empty()) {
    result.evaluations = slot.evaluations();
    result.solve_time_us = MicrosecondsSince(t0);
    return result;
  }
  const double spacing = problem.max_step_m / options_.coarse_rings;
  const std::vector<Scored> candidates = DistinctCandidates(
      slot, samples, std::move(coarse), projected, spacing, options_.num_candidates);

  Scored best = candidates.front();
  for (const Scored& c : candidates) {
    const Scored refined = Refine(slot, c, spacing, options_);
    if (refined.crb < best.crb) best = refined;
  }
  result.found = true;
  result.q = best.q;
  result.crb_m2 = best.crb;
  result.evaluations = slot.evaluations();
  result.solve_time_us = MicrosecondsSince(t0);
  return result;
}

}  // namespace bisac
