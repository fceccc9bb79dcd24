#include "core/robust_snr.h"

#include <cmath>
#include <limits>
#include <optional>

#include <Eigen/Eigenvalues>

namespace bisac {

SnrRequirement MakeSnrRequirement(const ChannelModel& channel,
                                  double gamma_c_db) {
  SnrRequirement r;
  r.gamma_c = DbToLinear(gamma_c_db);
  r.pt_w = channel.tx_power_w();
  r.noise_w = channel.comm_noise_w();
  return r;
}

double WorstCaseSnr(double h_hat_norm, double eps, double pt_w, double noise_w) {
  const double a = std::max(h_hat_norm - eps, 0.0);
  return pt_w * a * a / noise_w;
}

bool RobustSnrClosedForm(double h_hat_norm, double eps,
                         const SnrRequirement& req) {
  return h_hat_norm >= eps + std::sqrt(req.RequiredWorstGain());
}

namespace {

// Smallest eigenvalue of the scaled LMI matrix at multiplier mu, minus a bound
// on its rounding error: a guaranteed lower bound. The Hermitian eigensolver is
// backward stable, so the computed eigenvalues err by at most a small multiple
// of eps ||M||_2 <= eps ||M||_F; (n + 1) eps ||M||_F is used. Without the bound,
// at large mu (the search goes up to e^60, and with eps = 0 the supremum is at
// mu -> infinity) the rounding ~eps mu swamps the true smallest eigenvalue and
// clearly infeasible cases came out feasible. The bound keeps the objective
// concave in mu (lambda_min of an affine matrix is concave, ||M(mu)||_F convex).
double LmiMinEigenvalue(const CVec& f, const CVec& h_scaled, double eps_scaled,
                        double t_scaled, double mu) {
  const int n = static_cast<int>(f.size());
  Eigen::MatrixXcd m(n + 1, n + 1);
  const Eigen::MatrixXcd ff = f * f.adjoint();  // F
  const CVec fh = ff * h_scaled;                // F h_hat
  m.topLeftCorner(n, n) = ff;
  m.topLeftCorner(n, n).diagonal().array() += mu;
  m.topRightCorner(n, 1) = fh;
  m.bottomLeftCorner(1, n) = fh.adjoint();
  m(n, n) = h_scaled.dot(fh).real() - t_scaled - mu * eps_scaled * eps_scaled;
  Eigen::SelfAdjointEigenSolver<Eigen::MatrixXcd> es(m, Eigen::EigenvaluesOnly);
  const double rounding =
      (n + 1) * std::numeric_limits<double>::epsilon() * m.norm();
  return es.eigenvalues()(0) - rounding;
}

// The boundary in [lo, hi] of {d : Gain(d) >= required}, given Gain(lo) >=
// required > Gain(hi), to the bracket width 1e-13 hi of plain bisection, by
// the Illinois variant of false position on Gain(d) - required (superlinear:
// ~13 gain evaluations instead of ~45 on the default scenario; a trial
// outside the bracket bisects). Returns the feasible end.
double GainBoundary(const ChannelModel& channel, double required, double lo, double hi) {
  double f_lo = channel.Gain(lo) - required;
  double f_hi = channel.Gain(hi) - required;
  int last = 0;  // which end moved last: +1 lo, -1 hi
  for (int i = 0; i < 200 && hi - lo > 1e-13 * hi; ++i) {
    double mid = (lo * f_hi - hi * f_lo) / (f_hi - f_lo);
    if (!(mid > lo && mid < hi)) mid = 0.5 * (lo + hi);
    const double f_mid = channel.Gain(mid) - required;
    if (f_mid >= 0.0) {  // feasible(mid)
      lo = mid;
      f_lo = f_mid;
      if (last == 1) f_hi *= 0.5;
      last = 1;
    } else {
      hi = mid;
      f_hi = f_mid;
      if (last == -1) f_lo *= 0.5;
      last = -1;
    }
  }
  return lo;
}

// The inverse of a strictly decreasing gain (los_angle = elevation) as a
// table: ln Gain and its log-log slope (GainAndLogSlope) at kNodes points
// x_i = ln H1 + i kStep, node 0 at d = H1 itself, out to d = H1 e^kSpan.
// Between nodes ln d is a cubic Hermite function of ln Gain (slopes 1/s_i;
// 0 overhead, where s = -inf): the Newton iteration below starts close
// enough that one step and the closing probe follow (3 evaluations per disc
// on the default scenario instead of ~6 from the power-law guess
// H1 (Gain(H1) / required)^(1/alpha)), and Gain(H1) comes from node 0. Built
// once per channel and thread (a pure function of the channel's constants,
// so results do not depend on what was built before).
class GainInverseTable {
 public:
  static constexpr int kNodes = 256;
  static constexpr double kSpan = 10.0;  // ln(d_max / H1) covered
  static constexpr double kStep = kSpan / (kNodes - 1);

  explicit GainInverseTable(const ChannelModel& channel) : channel_(channel) {
    const double h1 = channel.altitude1_m();
    for (int i = 0; i < kNodes; ++i) {
      x_[i] = std::log(h1) + i * kStep;
      d_[i] = i == 0 ? h1 : std::exp(x_[i]);
      double slope = 0.0;
      const double gain = channel.GainAndLogSlope(d_[i], &slope);
      log_gain_[i] = std::log(gain);
      dx_dy_[i] = 1.0 / slope;
      if (i == 0) gain_h1_ = gain;
    }
  }
  const ChannelModel& channel() const { return channel_; }
  double gain_h1() const { return gain_h1_; }

  // The node pair bracketing ln Gain = y: the largest lo with log_gain_[lo]
  // >= y (log_gain_[0] >= y is given, log_gain_ decreases), so Gain(d_i) >=
  // e^y for every node i <= lo; kNodes - 1 when y is beyond the table.
  int NodeBelow(double y) const {
    if (!(y > log_gain_[kNodes - 1])) return kNodes - 1;
    // By halving steps (kNodes a power of two; a conditional add each, no
    // branch to mispredict).
    static_assert((kNodes & (kNodes - 1)) == 0, "kNodes must be a power of two");
    int lo = 0;
    for (int step = kNodes / 2; step > 0; step /= 2) {
      lo += log_gain_[lo + step] >= y ? step : 0;
    }
    return lo;
  }
  // The distance of node i [m], where its exact Gain was evaluated.
  double node_d(int i) const { return d_[i]; }

  // A first trial distance for the boundary Gain(d) = e^y, y = ln required,
  // given Gain(H1) >= required and lo = NodeBelow(y): interpolated inside
  // the table, beyond it the power law from the last node (an upper bound:
  // beta_d decreases).
  double Start(double y, int lo) const {
    if (lo == kNodes - 1) {
      return std::exp(x_[kNodes - 1] + (log_gain_[kNodes - 1] - y) /
                                           channel_.path_loss_exponent());
    }
    const int hi = lo + 1;
    const double dy = log_gain_[hi] - log_gain_[lo];
    const double t = (y - log_gain_[lo]) / dy;
    const double t2 = t * t, t3 = t2 * t;
    const double x = (2 * t3 - 3 * t2 + 1) * x_[lo] + (t3 - 2 * t2 + t) * dy * dx_dy_[lo] +
                     (-2 * t3 + 3 * t2) * x_[hi] + (t3 - t2) * dy * dx_dy_[hi];
    return std::exp(x);
  }

 private:
  ChannelModel channel_;
  double gain_h1_ = 0.0;
  double x_[kNodes];
  double d_[kNodes];  // e^x_i (node 0: H1 itself), where log_gain_ was evaluated
  double log_gain_[kNodes];
  double dx_dy_[kNodes];
};

const GainInverseTable& GainInverseTableOf(const ChannelModel& channel) {
  thread_local std::optional<GainInverseTable> table;
  if (!table || !(table->channel() == channel)) table.emplace(channel);
  return *table;
}

// The boundary of {d >= lo : Gain(d) >= required} for a strictly decreasing
// gain (los_angle = elevation), given Gain(lo) >= required, to the same
// bracket as GainBoundary (hi - lo <= 1e-13 hi, the feasible end returned),
// or +inf when no finite distance is infeasible. Newton's method on
// g(x) = ln Gain(e^x) - ln required, x = ln d, from the first trial d
// (GainInverseTable::Start): the gain is nearly a power law of d, so g is
// nearly linear in x and the steps converge quadratically. Every evaluation
// is the exact gain and moves one end of the bracket [lo, hi]; a step of
// less than 5e-14 in ln d is replaced by a probe 2e-14 across the Newton
// estimate, which closes the bracket (width <= 7e-14 d). A trial outside
// the bracket bisects it geometrically; after kMaxNewton evaluations the
// bracket is handed to GainBoundary.
double MonotoneGainBoundary(const ChannelModel& channel, double required, double lo, double d) {
  constexpr int kMaxNewton = 12;
  const double inf = std::numeric_limits<double>::infinity();
  double hi = inf;
  if (!(d > lo)) d = 2.0 * lo;
  for (int k = 0; k < kMaxNewton && std::isfinite(d); ++k) {
    double slope = 0.0;
    const double gain = channel.GainAndLogSlope(d, &slope);
    const bool feasible = gain >= required;
    (feasible ? lo : hi) = d;
    if (std::isfinite(hi) && hi - lo <= 1e-13 * hi) return lo;
    const double step = std::log(gain / required) / slope;  // ln d moves by -step
    double next = std::abs(step) < 5e-14
                      ? d * std::exp(-step) * (feasible ? 1.0 + 2e-14 : 1.0 - 2e-14)
                      : d * std::exp(-step);
    if (!(next > lo && next < hi)) {
      next = std::isfinite(hi) ? lo * std::sqrt(hi / lo) : 2.0 * lo;
    }
    d = next;
  }
  while (!std::isfinite(hi)) {  // no infeasible point yet: double outward
    const double trial = 2.0 * lo;
    if (!std::isfinite(trial)) return inf;
    (channel.Gain(trial) >= required ? lo : hi) = trial;
  }
  return GainBoundary(channel, required, lo, hi);
}

}  // namespace

LmiResult RobustSnrLmi(const CVec& h_hat, double eps, const SnrRequirement& req,
                       double tolerance) {
  const double t = req.RequiredWorstGain();
  const double h_norm = h_hat.norm();
  const double s = std::max({h_norm, eps, std::sqrt(t)});
  LmiResult res;
  if (!(s > 0.0)) {  // h = 0, eps = 0, t = 0: the trivial 0 >= 0
    res.feasible = true;
    return res;
  }
  const CVec f = Beamformer(h_hat);
  const CVec h_scaled = h_hat / s;
  const double eps_scaled = eps / s;
  const double t_scaled = t / (s * s);
  auto eval = [&](double mu) {
    ++res.evaluations;
    return LmiMinEigenvalue(f, h_scaled, eps_scaled, t_scaled, mu);
  };
  // Golden-section search on z = log(mu).
  const double phi = 0.5 * (std::sqrt(5.0) - 1.0);
  double lo = -60.0, hi = 60.0;
  double z1 = hi - phi * (hi - lo), z2 = lo + phi * (hi - lo);
  double f1 = eval(std::exp(z1)), f2 = eval(std::exp(z2));
  for (int i = 0; i < 110; ++i) {
    if (f1 < f2) {
      lo = z1;
      z1 = z2;
      f1 = f2;
      z2 = lo + phi * (hi - lo);
      f2 = eval(std::exp(z2));
    } else {
      hi = z2;
      z2 = z1;
      f2 = f1;
      z1 = hi - phi * (hi - lo);
      f1 = eval(std::exp(z1));
    }
  }
  res.mu = f1 >= f2 ? std::exp(z1) : std::exp(z2);
  res.min_eigenvalue = std::max(f1, f2);
  const double at_zero = eval(0.0);
  if (at_zero > res.min_eigenvalue) {
    res.mu = 0.0;
    res.min_eigenvalue = at_zero;
  }
  res.feasible = res.min_eigenvalue >= -tolerance;
  return res;
}

namespace {

// Whether Gain(d) >= required for a strictly decreasing gain, given node =
// NodeBelow(ln required): decided by the table's nodes where d lies clear of
// the bracketing pair (Gain(d_node) >= required > Gain(d_node+1); a 1e-12
// relative margin in d covers the rounding of the computed gains), else by
// the exact Gain (the one evaluation this costs at most).
bool GainMeets(const GainInverseTable& table, int node, double d, double required) {
  if (d <= table.node_d(node) * (1.0 - 1e-12)) return true;
  if (node < GainInverseTable::kNodes - 1 && d >= table.node_d(node + 1) * (1.0 + 1e-12)) {
    return false;
  }
  return table.channel().Gain(d) >= required;
}

// ComputeRobustDisc; with r_reach_m >= 0 (ComputeRobustDiscWithin) the disc
// truncated at r_reach_m (1 + kReachMargin) when the constraint holds there.
RobustDisc RobustDiscOf(const ChannelModel& channel, LosAngle los_angle, double eps,
                        const SnrRequirement& req, double r_reach_m) {
  RobustDisc disc;
  const double a = eps + std::sqrt(req.RequiredWorstGain());
  disc.required_gain = a * a;
  const double h1 = channel.altitude1_m();
  auto r_of_d = [h1](double d) {
    return std::sqrt(std::max(d * d - h1 * h1, 0.0));
  };
  const double inf = std::numeric_limits<double>::infinity();
  if (!(disc.required_gain > 0.0)) {
    disc.r_max_m = inf;
    disc.d_max_m = inf;
    return disc;
  }
  auto feasible = [&](double d) { return channel.Gain(d) >= disc.required_gain; };
  auto boundary = [&](double lo, double hi) {
    return GainBoundary(channel, disc.required_gain, lo, hi);
  };
  if (los_angle == LosAngle::kElevation) {
    // beta_d and d^-alpha both decrease in d: the set is [H1, d_max].
    const GainInverseTable& table = GainInverseTableOf(channel);
    if (!(table.gain_h1() >= disc.required_gain)) {
      disc.reachable = false;
      return disc;
    }
    const double y = std::log(disc.required_gain);
    const int node = table.NodeBelow(y);
    if (r_reach_m >= 0.0) {
      const double r_t = r_reach_m * (1.0 + kReachMargin);
      const double d_t = channel.SlantRange1_m(r_t);
      if (GainMeets(table, node, d_t, disc.required_gain)) {
        disc.truncated = true;
        disc.r_max_m = r_t;
        disc.d_max_m = d_t;
        return disc;
      }
    }
    disc.d_max_m = MonotoneGainBoundary(channel, disc.required_gain, h1, table.Start(y, node));
    disc.r_max_m = std::isfinite(disc.d_max_m) ? r_of_d(disc.d_max_m) : inf;
    return disc;
  }
  // General case: scan a log grid.
  constexpr int kGrid = 4096;
  const double log_lo = std::log(h1), log_hi = std::log(1e4 * h1);
  int last = -1;
  bool gap = false;
  for (int i = 0; i < kGrid; ++i) {
    const double d = std::exp(log_lo + (log_hi - log_lo) * i / (kGrid - 1));
    if (feasible(d)) {
      if (last != i - 1 && last >= 0) gap = true;
      if (last < 0 && i > 0) gap = true;
      last = i;
    }
  }
  if (last < 0) {
    disc.reachable = false;
    disc.is_disc = false;
    return disc;
  }
  disc.is_disc = !gap;
  const double d_last =
      std::exp(log_lo + (log_hi - log_lo) * last / (kGrid - 1));
  if (last == kGrid - 1) {
    disc.d_max_m = d_last;  // feasible up to the end of the grid
  } else {
    const double d_next =
        std::exp(log_lo + (log_hi - log_lo) * (last + 1) / (kGrid - 1));
    disc.d_max_m = boundary(d_last, d_next);
  }
  disc.r_max_m = r_of_d(disc.d_max_m);
  return disc;
}

}  // namespace

RobustDisc ComputeRobustDisc(const ChannelModel& channel, LosAngle los_angle,
                             double eps, const SnrRequirement& req) {
  return RobustDiscOf(channel, los_angle, eps, req, -1.0);
}

RobustDisc ComputeRobustDiscWithin(const ChannelModel& channel, LosAngle los_angle,
                                   double eps, const SnrRequirement& req, double r_reach_m) {
  return RobustDiscOf(channel, los_angle, eps, req, std::max(r_reach_m, 0.0));
}

}  // namespace bisac
