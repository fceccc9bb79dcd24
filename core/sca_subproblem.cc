#include "core/sca_subproblem.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include <ceres/tiny_solver.h>

#include "core/sca_dense.h"
#include "core/sca_planar.h"

namespace bisac {
namespace {

// A KKT system counts as solved below this residual (scaled units).
constexpr double kKktTolerance = 1e-9;
// Newton iterates until this residual (~1e-12 m in metres; the rounding
// floor of the system is ~1e-15 times its condition).
constexpr double kNewtonTarget = 1e-13;

// The KKT residual of sca_subproblem.h with its analytic Jacobian J_r_v
// (column-major, as TinySolver stores it); at the Fischer-Burmeister kink
// a = b = 0 the element (1 - 1/sqrt 2)(1, 1) of the generalized Jacobian.
class KktResidual {
 public:
  using Scalar = double;
  enum { NUM_RESIDUALS = kScaKktSize, NUM_PARAMETERS = kScaKktSize };

  explicit KktResidual(const ConvexSubproblem& p)
      : p_(p),
        y_scale_(std::max(p.g.lpNorm<Eigen::Infinity>() +
                              p.b.cwiseAbs().rowwise().sum().maxCoeff(),
                          1e-300)) {}

  double y_scale() const { return y_scale_; }

  bool operator()(const double* v_in, double* r_out, double* J_r_v_out) const {
    const Eigen::Map<const KktVector> v(v_in);
    Eigen::Map<KktVector> r(r_out);
    const int nv = p_.num_vars, nc = p_.NumConstraints();
    Vec4 x = p_.x_k;
    x.head(nv) = v.head(nv);
    Vec4 stationarity = p_.g + p_.b * (x - p_.x_k);
    const bool want_J = J_r_v_out != nullptr;
    Eigen::Map<KktMatrix> J(want_J ? J_r_v_out : nullptr);
    if (want_J) {
      J.setIdentity();  // the padding rows: x_i = x^k_i, y_j = 0
      J.topLeftCorner<4, 4>() = p_.b;
    }
    for (int j = 0; j < nc; ++j) {
      const int row = kScaMaxVars + j;
      const double y = v[row];
      Vec4 grad;
      double curvature = 0.0;
      int block = -1;
      const double s = p_.Slack(j, x, &grad, &curvature, &block);
      const double y_plus = std::max(y, 0.0);
      stationarity -= y_plus * grad;
      const double a = y / y_scale_;
      const double rho = std::sqrt(a * a + s * s);  // both O(1): no overflow
      r[row] = a + s - rho;
      if (!want_J) continue;
      if (block >= 0) {
        J.block<2, 2>(2 * block, 2 * block) += (y_plus * curvature) * Mat2::Identity();
      }
      const double dphi_da = rho > 0.0 ? 1.0 - a / rho : 1.0 - M_SQRT1_2;
      const double dphi_db = rho > 0.0 ? 1.0 - s / rho : 1.0 - M_SQRT1_2;
      J.block<4, 1>(0, row) = y >= 0.0 ? Vec4(-grad / y_scale_) : Vec4::Zero();
      J.block<1, 4>(row, 0) = dphi_db * grad.transpose();
      J(row, row) = dphi_da / y_scale_;
    }
    r.head<4>() = stationarity / y_scale_;
    for (int i = nv; i < kScaMaxVars; ++i) r[i] = v[i] - p_.x_k[i];
    for (int j = nc; j < kScaMaxConstraints; ++j) r[kScaMaxVars + j] = v[kScaMaxVars + j];
    if (want_J) {
      J.topLeftCorner<4, 4>() /= y_scale_;
      for (int i = nv; i < kScaMaxVars; ++i) {
        J.row(i).setZero();
        J(i, i) = 1.0;
      }
      for (int j = nc; j < kScaMaxConstraints; ++j) {
        J.row(kScaMaxVars + j).setZero();
        J(kScaMaxVars + j, kScaMaxVars + j) = 1.0;
      }
    }
    return r.allFinite();
  }

 private:
  const ConvexSubproblem& p_;
  const double y_scale_;
};

// Solves J d = -r on the rows and columns of the live unknowns (the
// padding rows are identity with zero residual: d = 0 there). A constraint
// row without x entries (an inactive constraint: y_j = 0, s_j > 0, so
// d phi / d s = 0) is solved first, d_j = -r_j / J_jj, and its column moved
// to the right-hand side: the dense solve keeps the binding set only.
bool NewtonDirection(const KktMatrix& J, const KktVector& r, int nv, int nc, KktVector* d) {
  d->setZero();
  KktVector rhs = -r;
  int idx[kScaKktSize];
  int n = 0;
  for (int i = 0; i < nv; ++i) idx[n++] = i;
  for (int j = 0; j < nc; ++j) {
    const int row = kScaMaxVars + j;
    bool decoupled = J(row, row) != 0.0;
    for (int i = 0; i < nv && decoupled; ++i) decoupled = J(row, i) == 0.0;
    if (!decoupled) {
      idx[n++] = row;
      continue;
    }
    (*d)[row] = rhs[row] / J(row, row);
    for (int i = 0; i < nv; ++i) rhs[i] -= J(i, row) * (*d)[row];
  }
  double a[kScaKktSize][kScaKktSize + 1];
  for (int i = 0; i < n; ++i) {
    for (int k = 0; k < n; ++k) a[i][k] = J(idx[i], idx[k]);
    a[i][n] = rhs[idx[i]];
  }
  double x[kScaKktSize];
  if (!SolveDense(a, n, x)) return false;
  for (int i = 0; i < n; ++i) (*d)[idx[i]] = x[i];
  return d->allFinite();
}

// The unconstrained minimizer x^k - B^-1 g of the subproblem's model, by a
// Cholesky factorization of the leading n x n block of B (symmetric positive
// definite: [H]_+ + tau I with tau > 0, sca_surrogate.h); NaN when B is not.
template <int N>
Vec4 UnconstrainedMinimizerN(const ConvexSubproblem& p) {
  double l[kScaMaxVars][kScaMaxVars];
  if (!CholeskyLower(p.b, N, l)) return Vec4::Constant(std::numeric_limits<double>::quiet_NaN());
  const Vec4 d = CholeskySolve<N>(l, -p.g);
  Vec4 x = p.x_k;
  for (int i = 0; i < N; ++i) x[i] += d[i];
  return x;
}

// At the fixed sizes 2 and 4 (every loop unrolled).
Vec4 UnconstrainedMinimizer(const ConvexSubproblem& p) {
  if (p.num_vars == 2) return UnconstrainedMinimizerN<2>(p);
  if (p.num_vars == 4) return UnconstrainedMinimizerN<4>(p);
  return Vec4::Constant(std::numeric_limits<double>::quiet_NaN());
}

// The subproblem's solution when disc j is its only binding constraint, in
// closed form (no KKT iteration): the other block's coordinates f, if any,
// are eliminated (d_f = -B_ff^-1 (g_f + B_fb d_b)), leaving on the disc's
// block b the trust-region problem
//   minimize h^T d + 1/2 d^T S d  s.t. |z| = rho,  z = x^k_b + d - c,
//   S = B_bb - B_bf B_ff^-1 B_fb,  h = g_b - B_bf B_ff^-1 g_f,
// whose stationarity (S + mu I) z = S w - h (w = x^k_b - c, mu = y / rho)
// fixes mu >= 0 by |z(mu)| = rho: Newton on 1/rho - 1/|z(mu)| from mu = 0
// (monotone, Moré & Sorensen 1983). False when it does not apply; the
// caller checks the result against every constraint by the KKT residual.
bool SingleDiscSolution(const ConvexSubproblem& p, int j, KktVector* v) {
  const ScaledDisc& disc = p.discs[j];
  const int b = 2 * disc.block, f = 2 - b;  // f: the other block (nv = 4)
  Mat2 S = p.b.block<2, 2>(b, b);
  Vec2 h = p.g.segment<2>(b);
  Mat2 K = Mat2::Zero();  // B_ff^-1 B_fb
  Vec2 k = Vec2::Zero();  // B_ff^-1 g_f
  if (p.num_vars == 4) {
    const Mat2 bff = p.b.block<2, 2>(f, f);
    const double det = bff.determinant();
    if (!(det > 0.0)) return false;
    const Mat2 inv = (Mat2() << bff(1, 1), -bff(0, 1), -bff(1, 0), bff(0, 0)).finished() / det;
    K = inv * p.b.block<2, 2>(f, b);
    k = inv * p.g.segment<2>(f);
    S -= p.b.block<2, 2>(b, f) * K;
    h -= p.b.block<2, 2>(b, f) * k;
  }
  const Vec2 w = p.x_k.segment<2>(b) - disc.center;
  const Vec2 rhs = S * w - h;
  const double rho = disc.radius;
  double mu = 0.0;
  Vec2 z = Vec2::Zero();
  for (int it = 0; it < 50; ++it) {
    const double a = S(0, 0) + mu, c = S(1, 1) + mu, o = 0.5 * (S(0, 1) + S(1, 0));
    const double det = a * c - o * o;
    if (!(det > 0.0)) return false;
    z = Vec2(c * rhs[0] - o * rhs[1], a * rhs[1] - o * rhs[0]) / det;
    const Vec2 u = Vec2(c * z[0] - o * z[1], a * z[1] - o * z[0]) / det;  // (S + mu I)^-1 z
    const double zn = z.norm();
    if (it == 0 && !(zn > rho)) return false;  // the disc does not bind
    // The circle met to rounding: z and mu agree, stop (a test on the step
    // alone can miss it, the last steps oscillating at rounding level).
    if (std::abs(zn - rho) <= 1e-14 * zn) break;
    const double step = (zn - rho) / rho * zn * zn / z.dot(u);  // -phi / phi'
    if (!std::isfinite(step)) return false;
    mu += step;
  }
  if (!(mu >= 0.0)) return false;
  const Vec2 d_b = z - w;
  v->setZero();
  v->head<kScaMaxVars>() = p.x_k;
  v->segment<2>(b) += d_b;
  if (p.num_vars == 4) v->segment<2>(f) -= k + K * d_b;
  (*v)[kScaMaxVars + j] = mu * rho;
  return v->allFinite();
}

// s_j(x), the value only (ConvexSubproblem::Slack adds its derivatives).
double SlackValue(const ConvexSubproblem& p, int j, const Vec4& x) {
  if (j < p.num_discs) {
    const ScaledDisc& d = p.discs[j];
    const Vec2 e = x.segment<2>(2 * d.block) - d.center;
    return (d.radius * d.radius - e.squaredNorm()) / (2.0 * d.radius);
  }
  const ScaledHalfplane& h = p.halfplanes[j - p.num_discs];
  return h.a.dot(x) - h.b;
}

// The subproblem's solution when two discs j0, j1 on different blocks (nv = 4;
// e.g. both mobility discs: both UAVs at full step) are its binding
// constraints, the half-planes slack. Stationarity with mu_b = y_b / rho_b,
//   (B + M) x = B x^k - g + M c,   M = diag(mu_0 I_2, mu_1 I_2),
// c = (c_0, c_1) the discs' centers, leaves two unknowns fixed by the
// secular equations phi_b(mu) = 1 / rho_b - 1 / |x_b(mu) - c_b| = 0 (the
// form that is nearly linear in mu, as in SingleDiscSolution): Newton in mu
// from mu_start, with d x / d mu_a = -(B + M)^-1 E_a (x - c) (E_a: block a)
// and one Cholesky factorization of B + M per step, until both circles are
// met to 1e-14 relative (3-5 steps). False when it does not converge to
// mu >= 0; the caller checks the result against every constraint by the KKT
// residual.
bool DiscPairSolution(const ConvexSubproblem& p, int j0, int j1, const Vec2& mu_start,
                      KktVector* v) {
  if (p.num_vars != 4) return false;
  const int j[2] = {j0, j1};
  const ScaledDisc* disc[2] = {&p.discs[j0], &p.discs[j1]};
  if (disc[0]->block == disc[1]->block) return false;
  Vec4 center = Vec4::Zero();
  for (int b = 0; b < 2; ++b) center.segment<2>(2 * disc[b]->block) = disc[b]->center;
  const Vec4 rhs0 = p.b * p.x_k - p.g;
  Vec2 mu = mu_start;
  Vec4 x = Vec4::Zero();
  bool converged = false;
  for (int it = 0; it < 30 && !converged; ++it) {
    Mat4 k = p.b;
    Vec4 m_diag = Vec4::Zero();
    for (int b = 0; b < 2; ++b) m_diag.segment<2>(2 * disc[b]->block).setConstant(mu[b]);
    k.diagonal() += m_diag;
    double l[kScaMaxVars][kScaMaxVars];
    if (!CholeskyLower(k, 4, l)) return false;
    auto solve = [&l](const Vec4& r) { return CholeskySolve<4>(l, r); };  // (B + M)^-1 r
    x = solve(rhs0 + m_diag.cwiseProduct(center));
    Vec2 phi;
    Mat2 jac;
    Vec4 e[2];  // E_b (x - c)
    double zn[2];
    for (int b = 0; b < 2; ++b) {
      const int o = 2 * disc[b]->block;
      e[b] = Vec4::Zero();
      e[b].segment<2>(o) = x.segment<2>(o) - disc[b]->center;
      zn[b] = e[b].norm();
      if (!(zn[b] > 0.0)) return false;
      phi[b] = 1.0 / disc[b]->radius - 1.0 / zn[b];
    }
    // |phi_b| rho_b = | |x_b - c_b| - rho_b | / |x_b - c_b|: met to rounding.
    converged = std::abs(phi[0]) * disc[0]->radius <= 1e-14 &&
                std::abs(phi[1]) * disc[1]->radius <= 1e-14;
    if (converged) break;
    for (int a = 0; a < 2; ++a) {
      const Vec4 u = solve(e[a]);  // -d x / d mu_a
      for (int b = 0; b < 2; ++b) jac(b, a) = -e[b].dot(u) / (zn[b] * zn[b] * zn[b]);
    }
    const double det = jac.determinant();
    if (!(std::abs(det) > 0.0)) return false;
    const Vec2 step = -Vec2(jac(1, 1) * phi[0] - jac(0, 1) * phi[1],
                            jac(0, 0) * phi[1] - jac(1, 0) * phi[0]) / det;
    if (!step.allFinite()) return false;
    mu += step;
  }
  if (!converged) return false;
  if (!(mu[0] >= 0.0) || !(mu[1] >= 0.0)) return false;
  v->setZero();
  v->head<kScaMaxVars>() = x;
  for (int b = 0; b < 2; ++b) (*v)[kScaMaxVars + j[b]] = mu[b] * disc[b]->radius;
  return v->allFinite();
}

// A start for the KKT solve when the unconstrained minimizer x_u violates
// some constraints (a guess of the binding set): x_u moved onto the violated
// ones by cyclic projections (discs radially, half-planes orthogonally), and
// the multipliers of the constraints it was moved onto from stationarity,
// g + B (x - x^k) = sum_j y_j grad s_j(x), by least squares (clamped >= 0).
// Where the guess is right, Newton converges from here in a few steps;
// otherwise the caller's other starts follow.
KktVector ProjectedStart(const ConvexSubproblem& p, const Vec4& x_u) {
  const int nv = p.num_vars, nc = p.NumConstraints();
  Vec4 x = x_u;
  bool active[kScaMaxConstraints] = {};
  for (int round = 0; round < 8; ++round) {
    bool moved = false;
    for (int j = 0; j < nc; ++j) {
      Vec4 grad;
      double curvature;
      int block;
      const double s = p.Slack(j, x, &grad, &curvature, &block);
      if (s >= 0.0) continue;
      active[j] = moved = true;
      if (j < p.num_discs) {
        const ScaledDisc& d = p.discs[j];
        const Vec2 e = x.segment<2>(2 * d.block) - d.center;
        const double en = e.norm();
        if (en > 0.0) x.segment<2>(2 * d.block) = d.center + (d.radius / en) * e;
      } else {
        x -= s * grad;  // |a| = 1: onto a^T x = b
      }
    }
    if (!moved) break;
  }
  KktVector v = KktVector::Zero();
  v.head<kScaMaxVars>() = x;
  // Normal equations (G^T G + ridge) y = G^T (g + B (x - x^k)) over the
  // active columns G = [grad s_j].
  int cols[kScaMaxConstraints];
  Vec4 grads[kScaMaxConstraints];
  int m = 0;
  for (int j = 0; j < nc; ++j) {
    if (!active[j]) continue;
    double curvature;
    int block;
    p.Slack(j, x, &grads[m], &curvature, &block);
    cols[m++] = j;
  }
  const Vec4 rhs = p.g + p.b * (x - p.x_k);
  double a[kScaKktSize][kScaKktSize + 1];
  // Plain loops over the first nv entries (GCC 12 warns, -Warray-bounds, a
  // false positive, on Eigen's vectorized dot of a dynamic head of a Vec4).
  auto dot = [nv](const Vec4& u, const Vec4& w) {
    double sum = 0.0;
    for (int i = 0; i < nv; ++i) sum += u[i] * w[i];
    return sum;
  };
  for (int i = 0; i < m; ++i) {
    for (int k = 0; k < m; ++k) a[i][k] = dot(grads[i], grads[k]) + (i == k ? 1e-14 : 0.0);
    a[i][m] = dot(grads[i], rhs);
  }
  double y[kScaKktSize];
  if (m > 0 && SolveDense(a, m, y)) {
    for (int i = 0; i < m; ++i) v[kScaMaxVars + cols[i]] = std::max(y[i], 0.0);
  }
  return v;
}

// Semismooth Newton on r(v) = 0 with Armijo backtracking on 1/2 |r|^2
// (the Newton direction d = -J^-1 r is a descent direction of the merit
// wherever J is the generalized Jacobian of a semismooth r).
void NewtonSolve(const KktResidual& residual, int nv, int nc, KktVector* v) {
  KktVector r, r_trial, d, trial;
  KktMatrix J;
  if (!residual(v->data(), r.data(), J.data())) return;
  for (int it = 0; it < 40; ++it) {
    const double merit = r.squaredNorm();
    if (r.lpNorm<Eigen::Infinity>() <= kNewtonTarget) return;
    if (!NewtonDirection(J, r, nv, nc, &d)) return;
    // At most 12 halvings: a step that short means rounding has been
    // reached (or a stall, which the caller's restarts handle).
    double t = 1.0;
    int halvings = 0;
    for (; halvings <= 12; ++halvings, t *= 0.5) {
      trial = *v + t * d;
      if (residual(trial.data(), r_trial.data(), nullptr) &&
          r_trial.squaredNorm() <= (1.0 - 1e-4 * t) * merit) {
        break;
      }
      // Solved to the acceptance tolerance and the full step no longer
      // helps: rounding level, stop here.
      if (halvings == 0 && r.lpNorm<Eigen::Infinity>() <= kKktTolerance) return;
    }
    if (halvings > 12) return;
    *v = trial;
    if (r_trial.lpNorm<Eigen::Infinity>() <= kNewtonTarget) return;
    residual(v->data(), r.data(), J.data());
  }
}

// TinySolver on dynamic-size Eigen types (NumResiduals() = 9): one
// instantiation of its LDLT and loops, not an unrolled fixed 9 x 9 one (the
// build cost of the former per-(variables, constraints) types).
class DynamicKktResidual {
 public:
  using Scalar = double;
  enum { NUM_RESIDUALS = Eigen::Dynamic, NUM_PARAMETERS = Eigen::Dynamic };
  explicit DynamicKktResidual(const KktResidual& r) : r_(r) {}
  int NumResiduals() const { return kScaKktSize; }
  int NumParameters() const { return kScaKktSize; }
  bool operator()(const double* v, double* r, double* J) const { return r_(v, r, J); }

 private:
  const KktResidual& r_;
};

void CeresSolve(const KktResidual& residual, KktVector* v) {
  ceres::TinySolver<DynamicKktResidual> solver;
  solver.options.max_num_iterations = 60;
  solver.options.gradient_tolerance = 1e-30;
  solver.options.parameter_tolerance = 1e-16;
  solver.options.function_tolerance = 1e-34;  // an absolute cost change
  // 1/2 |r|^2 < 1e-28: |r| < 1.4e-14 in the scaled units (~1e-13 m).
  solver.options.cost_threshold = 1e-28;
  Eigen::VectorXd x = *v;
  solver.Solve(DynamicKktResidual(residual), &x);
  *v = x;
}

}  // namespace

double ConvexSubproblem::Slack(int j, const Vec4& x, Vec4* grad, double* curvature,
                               int* block) const {
  grad->setZero();
  if (j < num_discs) {
    const ScaledDisc& d = discs[j];
    const Vec2 e = x.segment<2>(2 * d.block) - d.center;
    grad->segment<2>(2 * d.block) = -e / d.radius;
    *curvature = 1.0 / d.radius;
    *block = d.block;
    return SlackValue(*this, j, x);
  }
  *grad = halfplanes[j - num_discs].a;
  *curvature = 0.0;
  *block = -1;
  return SlackValue(*this, j, x);
}

namespace {

// The candidates of one subproblem, each judged by the same KKT residual;
// the best is kept.
class KktCandidates {
 public:
  KktCandidates(const ConvexSubproblem& p, SubproblemSolver solver, int* solves)
      : p_(p), residual_(p), solver_(solver), solves_(solves) {}

  const SubproblemSolution& best() const { return best_; }
  double y_scale() const { return residual_.y_scale(); }

  // Keeps v when its residual is the smallest so far.
  void Score(const KktVector& v) {
    KktVector r;
    if (!residual_(v.data(), r.data(), nullptr) || !v.allFinite()) return;
    const double res = r.lpNorm<Eigen::Infinity>();
    if (res < best_.kkt_residual) {
      best_.kkt_residual = res;
      best_.v = v;
      best_.x = v.head<kScaMaxVars>();
      best_.ok = res <= kKktTolerance;
    }
  }
  // Scores a point x with y = 0 at which every constraint is strictly met
  // (s_j > 0): the residual's constraint rows are phi(0, s_j) = 0 exactly, so
  // only the stationarity rows (g + B (x - x^k)) / y_s remain to evaluate.
  void ScoreInterior(const KktVector& v) {
    // Over all 4 coordinates: the padding has g_i = 0, d_i = 0 and zero rows
    // and columns of B (SetSurrogate), so its rows are 0.
    const Vec4 d = v.head<kScaMaxVars>() - p_.x_k;
    const double res = (p_.g + p_.b * d).cwiseAbs().maxCoeff() / residual_.y_scale();
    if (!std::isfinite(res) || !(res < best_.kkt_residual)) return;
    best_.kkt_residual = res;
    best_.v = v;
    best_.x = v.head<kScaMaxVars>();
    best_.ok = res <= kKktTolerance;
  }
  // A solver run from v, then scored.
  void Attempt(KktVector v, SubproblemSolver solver) {
    if (solver == SubproblemSolver::kNewton) {
      NewtonSolve(residual_, p_.num_vars, p_.NumConstraints(), &v);
    } else {
      CeresSolve(residual_, &v);
    }
    ++*solves_;
    Score(v);
  }
  void Attempt(const KktVector& v) { Attempt(v, solver_); }
  // Starts 1-3 of docs/optimizer.md: the unconstrained minimizer, the
  // single-disc closed form (then the pair of discs on both blocks; with
  // one UAV free, every disc alone, face and vertex: Rest), the projected
  // start. True when one solved it.
  bool Structured();

 private:
  // The disc j on the other block than disc `disc` that x violates, -1 if
  // none (or more than one).
  int ViolatedDiscOnOtherBlock(const Vec4& x, int disc) const {
    int found = -1;
    for (int j = 0; j < p_.num_discs; ++j) {
      if (p_.discs[j].block == p_.discs[disc].block) continue;
      if (!(SlackValue(p_, j, x) < 0.0)) continue;
      if (found >= 0) return -1;
      found = j;
    }
    return found;
  }

  // Disc j's closed form (SingleDiscSolution) into *v, scored; false when it
  // does not apply.
  bool ScoreSingleDisc(int j, KktVector* v) {
    if (!SingleDiscSolution(p_, j, v)) return false;
    ++*solves_;
    Score(*v);
    return true;
  }

  // Where the closed forms of Structured did not solve it: with one UAV
  // free (num_vars = 2), each disc's closed form, then the half-planes'
  // faces and the vertices (sca_planar.h), scored until one is the KKT
  // point; else Newton from the projected start. tried: a disc whose closed
  // form Structured scored already (-1: none). Out of line: the rare path
  // keeps Structured small enough to inline into SolveSubproblem.
  [[gnu::noinline]] bool Rest(const Vec4& x_u, int tried) {
    if (p_.num_vars == 2 && Planar(x_u, tried)) return true;
    Attempt(ProjectedStart(p_, x_u));
    return best_.ok;
  }
  bool Planar(const Vec4& x_u, int tried) {
    for (int j = 0; j < p_.num_discs; ++j) {
      KktVector vd;
      if (j != tried && ScoreSingleDisc(j, &vd) && best_.ok) return true;
    }
    KktVector candidates[kMaxPlanarCandidates];
    const int n = PlanarCandidates(p_, x_u, candidates);
    if (n > 0) ++*solves_;
    for (int i = 0; i < n && !best_.ok; ++i) Score(candidates[i]);
    return best_.ok;
  }

  const ConvexSubproblem& p_;
  const KktResidual residual_;
  const SubproblemSolver solver_;
  int* const solves_;
  SubproblemSolution best_;
};

bool KktCandidates::Structured() {
  const int nv = p_.num_vars, nc = p_.NumConstraints();
  if (nv == 0) return false;
  KktVector vu = KktVector::Zero();
  vu.head<kScaMaxVars>() = UnconstrainedMinimizer(p_);
  if (!vu.allFinite()) return false;
  int violated = 0, first = -1, second = -1;
  for (int j = 0; j < nc; ++j) {
    if (!(SlackValue(p_, j, vu.head<kScaMaxVars>()) < 0.0)) continue;
    ++violated;
    (first < 0 ? first : second) = j;
  }
  if (violated == 0) {
    ++*solves_;
    ScoreInterior(vu);  // exact up to rounding: no solver run needed
    if (!best_.ok) Attempt(vu);
    return best_.ok;
  }
  // A pair of discs on the two blocks (both UAVs at full step): solved
  // directly when both are violated at x_u, or after the single disc's
  // solution when that violates the other one (from its multiplier).
  auto try_pair = [this](int j0, int j1, const Vec2& mu) {
    KktVector vp;
    if (j1 < 0 || j1 >= p_.num_discs || !DiscPairSolution(p_, j0, j1, mu, &vp)) return false;
    ++*solves_;
    Score(vp);
    return best_.ok;
  };
  KktVector vd;
  if (violated == 1 && first < p_.num_discs && ScoreSingleDisc(first, &vd)) {
    if (best_.ok) return true;
    const Vec2 mu(vd[kScaMaxVars + first] / p_.discs[first].radius, 0.0);
    if (try_pair(first, ViolatedDiscOnOtherBlock(vd.head<kScaMaxVars>(), first), mu)) {
      return true;
    }
  } else if (violated == 2 && second < p_.num_discs && try_pair(first, second, Vec2::Zero())) {
    return true;
  }
  // The single disc above, when it applied, was tried already (scored, or
  // its closed form failed, as it would again).
  return Rest(vu.head<kScaMaxVars>(), violated == 1 && first < p_.num_discs ? first : -1);
}

}  // namespace

SubproblemSolution SolveSubproblem(const ConvexSubproblem& p, const KktVector& warm,
                                   SubproblemSolver solver, int* solves, int* fallbacks) {
  KktCandidates c(p, solver, solves);
  if (c.Structured()) return c.best();
  // Start 4: the previous subproblem's (x, y) (padding reset), then cold.
  KktVector v0 = warm;
  v0.segment(p.num_vars, kScaMaxVars - p.num_vars) =
      p.x_k.segment(p.num_vars, kScaMaxVars - p.num_vars);
  v0.tail(kScaMaxConstraints - p.NumConstraints()).setZero();
  const KktVector warm_start = v0;
  c.Attempt(v0);
  if (!c.best().ok) {
    v0.setZero();
    v0.head<kScaMaxVars>() = p.x_k;
    c.Attempt(v0);
  }
  if (!c.best().ok) {
    // Every multiplier positive (y = y_s): a strongly convex Lagrangian, from
    // which the iteration does not wander into y < 0 where it is concave.
    v0.segment(kScaMaxVars, p.NumConstraints()).setConstant(c.y_scale());
    c.Attempt(v0);
  }
  if (!c.best().ok && solver == SubproblemSolver::kNewton) {
    // Newton's last resort: Levenberg-Marquardt from the warm start. Needed
    // by the letter's near-linear objective (tau -> 1e-6 |g|), where the
    // system is nearly degenerate and the undamped steps stall.
    c.Attempt(warm_start, SubproblemSolver::kCeresTinySolver);
    if (fallbacks != nullptr) ++*fallbacks;
  }
  return c.best();
}

}  // namespace bisac
