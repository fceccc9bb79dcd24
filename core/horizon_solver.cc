#include "core/horizon_solver.h"

#include <cmath>
#include <limits>

#include <nlopt.h>

namespace bisac {
namespace {

// What the NLopt callbacks see.
struct Callbacks {
  const HorizonProblem* p = nullptr;
  const HorizonCovariance* cov = nullptr;
  int stride = 4;            // variables per step: UAV-1 (x, y), UAV-2 (x, y) when it moves
  double l = 1.0;            // Vmax dT [m]
  double j0 = 1.0;           // objective scale [m^2]
  double margin = 0.0;
  int evaluations = 0;
  std::vector<UavPair> plan;  // scratch
  std::vector<UavPair> grad;  // scratch

  void ToPlan(const double* x) {
    const int n = p->num_steps();
    plan.resize(n);
    for (int k = 0; k < n; ++k) {
      const double* xk = x + k * stride;
      plan[k].q1 = p->previous.q1 + l * Vec2(xk[0], xk[1]);
      plan[k].q2 = stride == 4 ? Vec2(p->previous.q2 + l * Vec2(xk[2], xk[3])) : p->previous.q2;
    }
  }
};

double ObjectiveCallback(unsigned n, const double* x, double* g, void* raw) {
  Callbacks& c = *static_cast<Callbacks*>(raw);
  ++c.evaluations;
  c.ToPlan(x);
  const double j = c.cov->Objective(c.plan, g != nullptr ? &c.grad : nullptr);
  if (!std::isfinite(j)) {
    if (g != nullptr) std::fill(g, g + n, 0.0);
    return 1e30;
  }
  if (g != nullptr) {
    const double f = c.l / c.j0;
    for (int k = 0; k < c.p->num_steps(); ++k) {
      double* gk = g + k * c.stride;
      gk[0] = f * c.grad[k].q1.x();
      gk[1] = f * c.grad[k].q1.y();
      if (c.stride == 4) {
        gk[2] = f * c.grad[k].q2.x();
        gk[3] = f * c.grad[k].q2.y();
      }
    }
  }
  return j / c.j0;
}

int NumConstraints(const HorizonProblem& p) {
  int per = 1 + (p.move_uav2 ? 1 : 0) + (p.min_separation_m > 0.0 ? 1 : 0);
  int m = per * p.num_steps();
  for (const HorizonStep& s : p.steps) m += std::isfinite(s.snr_radius_m) ? 1 : 0;
  return m;
}

// One constraint row: g = value, gradient entries at (offset, offset + 1).
struct Row {
  double* result;
  double* grad;
  unsigned n;
  unsigned i = 0;
  void Add(double value) {
    result[i] = value;
    if (grad != nullptr) std::fill(grad + i * n, grad + (i + 1) * n, 0.0);
    ++i;
  }
  void Grad(int offset, const Vec2& v) {
    if (grad == nullptr || offset < 0) return;
    grad[(i - 1) * n + offset] += v.x();
    grad[(i - 1) * n + offset + 1] += v.y();
  }
};

void ConstraintCallback(unsigned m, double* result, unsigned n, const double* x, double* grad,
                        void* raw) {
  (void)m;
  Callbacks& c = *static_cast<Callbacks*>(raw);
  const HorizonProblem& p = *c.p;
  const double inner = (1.0 - c.margin) * (1.0 - c.margin);
  const double outer = (1.0 + c.margin) * (1.0 + c.margin);
  Row row{result, grad, n};
  for (int k = 0; k < p.num_steps(); ++k) {
    const int o1 = k * c.stride, o2 = c.stride == 4 ? o1 + 2 : -1;
    const int p1 = k == 0 ? -1 : o1 - c.stride, p2 = k == 0 || o2 < 0 ? -1 : o2 - c.stride;
    const Vec2 x1(x[o1], x[o1 + 1]);
    const Vec2 d1 = x1 - (p1 < 0 ? Vec2::Zero() : Vec2(x[p1], x[p1 + 1]));
    row.Add(d1.squaredNorm() - inner);  // mobility of UAV-1, in units of L
    row.Grad(o1, 2.0 * d1);
    row.Grad(p1, -2.0 * d1);
    Vec2 q2 = p.previous.q2;
    if (o2 >= 0) {
      const Vec2 x2(x[o2], x[o2 + 1]);
      const Vec2 d2 = x2 - (p2 < 0 ? Vec2::Zero() : Vec2(x[p2], x[p2 + 1]));
      row.Add(d2.squaredNorm() - inner);
      row.Grad(o2, 2.0 * d2);
      row.Grad(p2, -2.0 * d2);
      q2 += c.l * x2;
    }
    const Vec2 q1 = p.previous.q1 + c.l * x1;
    if (p.min_separation_m > 0.0) {
      const double dm = p.min_separation_m;
      const Vec2 e = (q1 - q2) / dm;
      row.Add(outer - e.squaredNorm());
      row.Grad(o1, -2.0 * c.l / dm * e);
      row.Grad(o2, 2.0 * c.l / dm * e);
    }
    const double r = p.steps[k].snr_radius_m;
    if (std::isfinite(r)) {
      const double rs = std::max(r, 1e-9 * c.l);
      const Vec2 v = (q1 - p.steps[k].u_hat) / rs;
      row.Add(v.squaredNorm() - inner);
      row.Grad(o1, 2.0 * c.l / rs * v);
    }
  }
}

// x of a plan (inverse of Callbacks::ToPlan).
std::vector<double> ToX(const Callbacks& c, std::span<const UavPair> plan) {
  std::vector<double> x(plan.size() * c.stride);
  for (std::size_t k = 0; k < plan.size(); ++k) {
    const Vec2 a = (plan[k].q1 - c.p->previous.q1) / c.l;
    x[k * c.stride] = a.x();
    x[k * c.stride + 1] = a.y();
    if (c.stride == 4) {
      const Vec2 b = (plan[k].q2 - c.p->previous.q2) / c.l;
      x[k * c.stride + 2] = b.x();
      x[k * c.stride + 3] = b.y();
    }
  }
  return x;
}

// Keeps plan as the solution's when it is feasible and better.
void Consider(const HorizonProblem& p, const HorizonCovariance& cov,
              std::span<const UavPair> plan, int start, HorizonSolution* best) {
  const double viol = MaxRelativeViolation(p, plan);
  if (!(viol <= kSlotFeasibilityRelTol)) return;
  const double j = cov.Objective(plan);
  if (!std::isfinite(j) || (best->feasible && !(j < best->objective_m2))) return;
  best->plan.assign(plan.begin(), plan.end());
  best->objective_m2 = j;
  best->max_violation = viol;
  best->best_start = start;
  best->feasible = true;
}

}  // namespace

bool HorizonSolverOptions::IsValid(std::string* why) const {
  auto fail = [why](const char* m) {
    if (why != nullptr) *why = m;
    return false;
  };
  if (max_evaluations < 1) return fail("max_evaluations: must be >= 1");
  if (!(rel_tolerance > 0.0 && rel_tolerance < 1.0)) return fail("rel_tolerance: must be in (0, 1)");
  if (!(x_tolerance > 0.0)) return fail("x_tolerance: must be > 0");
  if (!(constraint_margin >= 0.0 && constraint_margin < 1e-3)) {
    return fail("constraint_margin: must be in [0, 1e-3)");
  }
  return true;
}

HorizonSolution SolveHorizon(const HorizonProblem& problem, const HorizonCovariance& cov,
                             std::span<const std::vector<UavPair>> starts,
                             const HorizonSolverOptions& options) {
  HorizonSolution best;
  best.objective_m2 = std::numeric_limits<double>::infinity();
  if (starts.empty() || problem.num_steps() == 0) return best;
  Callbacks c;
  c.p = &problem;
  c.cov = &cov;
  c.stride = problem.move_uav2 ? 4 : 2;
  c.l = problem.max_step_m;
  c.margin = options.constraint_margin;
  const double j0 = cov.Objective(starts[0]);
  c.j0 = std::isfinite(j0) && j0 > 0.0 ? j0 : 1.0;
  const unsigned n = static_cast<unsigned>(problem.num_steps() * c.stride);
  const unsigned m = static_cast<unsigned>(NumConstraints(problem));
  const std::vector<double> tol(m, 0.0);
  nlopt_opt opt = nlopt_create(NLOPT_LD_SLSQP, n);
  nlopt_set_min_objective(opt, ObjectiveCallback, &c);
  nlopt_add_inequality_mconstraint(opt, m, ConstraintCallback, &c, tol.data());
  nlopt_set_ftol_rel(opt, options.rel_tolerance);
  nlopt_set_xtol_abs1(opt, options.x_tolerance);
  nlopt_set_maxeval(opt, options.max_evaluations);
  for (std::size_t s = 0; s < starts.size(); ++s) {
    Consider(problem, cov, starts[s], static_cast<int>(s), &best);
    std::vector<double> x = ToX(c, starts[s]);
    double f = 0.0;
    nlopt_optimize(opt, x.data(), &f);  // any return code: the result is judged below
    c.ToPlan(x.data());
    const std::vector<UavPair> plan = c.plan;
    Consider(problem, cov, plan, static_cast<int>(s), &best);
  }
  nlopt_destroy(opt);
  best.evaluations = c.evaluations;
  return best;
}

}  // namespace bisac
