#include "bench/slsqp_peer.h"

#include <cmath>
#include <exception>
#include <limits>
#include <vector>

#include <nlopt.hpp>

#include "core/channel.h"
#include "core/robust_snr.h"

namespace bisac::bench {
namespace {

// What the NLopt callbacks see.
struct Data {
  const CrbModel* crb = nullptr;
  Vec2 u = Vec2::Zero();
  Vec2 p[2] = {Vec2::Zero(), Vec2::Zero()};
  int block[2] = {-1, -1};  // offset of UAV m's coordinates in x (-1: held)
  double scale = 1.0;       // L = Vmax dT
  double crb0 = 1.0;        // objective normalization
  double dmin = 0.0;
  double r_max = 0.0;
  int evaluations = 0;

  UavPair Pair(const double* x) const {
    UavPair q{p[0], p[1]};
    if (block[0] >= 0) q.q1 = p[0] + scale * Vec2(x[block[0]], x[block[0] + 1]);
    if (block[1] >= 0) q.q2 = p[1] + scale * Vec2(x[block[1]], x[block[1] + 1]);
    return q;
  }
};

double Objective(unsigned n, const double* x, double* grad, void* raw) {
  Data& d = *static_cast<Data*>(raw);
  ++d.evaluations;
  const UavPair q = d.Pair(x);
  Vec2 j1, j2;
  const double crb = d.crb->Crb(d.u, q, grad ? &j1 : nullptr, grad ? &j2 : nullptr);
  if (!std::isfinite(crb)) {  // singular geometry: a large value, no slope
    if (grad) for (unsigned i = 0; i < n; ++i) grad[i] = 0.0;
    return 1e30;
  }
  if (grad) {
    const double f = d.scale / d.crb0;
    if (d.block[0] >= 0) { grad[d.block[0]] = f * j1.x(); grad[d.block[0] + 1] = f * j1.y(); }
    if (d.block[1] >= 0) { grad[d.block[1]] = f * j2.x(); grad[d.block[1] + 1] = f * j2.y(); }
  }
  return crb / d.crb0;
}

struct MobilityData { int offset; };
double Mobility(unsigned n, const double* x, double* grad, void* raw) {
  const int o = static_cast<MobilityData*>(raw)->offset;
  if (grad) {
    for (unsigned i = 0; i < n; ++i) grad[i] = 0.0;
    grad[o] = 2.0 * x[o];
    grad[o + 1] = 2.0 * x[o + 1];
  }
  return x[o] * x[o] + x[o + 1] * x[o + 1] - 1.0;
}

double Separation(unsigned n, const double* x, double* grad, void* raw) {
  const Data& d = *static_cast<const Data*>(raw);
  const UavPair q = d.Pair(x);
  const Vec2 e = q.q1 - q.q2;
  const double k = 1.0 / (d.dmin * d.dmin);
  if (grad) {
    for (unsigned i = 0; i < n; ++i) grad[i] = 0.0;
    const Vec2 g = -2.0 * k * d.scale * e;  // d/dx1; d/dx2 = -g
    if (d.block[0] >= 0) { grad[d.block[0]] = g.x(); grad[d.block[0] + 1] = g.y(); }
    if (d.block[1] >= 0) { grad[d.block[1]] = -g.x(); grad[d.block[1] + 1] = -g.y(); }
  }
  return 1.0 - k * e.squaredNorm();
}

double SnrDisc(unsigned n, const double* x, double* grad, void* raw) {
  const Data& d = *static_cast<const Data*>(raw);
  const UavPair q = d.Pair(x);
  const Vec2 e = q.q1 - d.u;
  const double k = 1.0 / (d.r_max * d.r_max);
  if (grad) {
    for (unsigned i = 0; i < n; ++i) grad[i] = 0.0;
    grad[d.block[0]] = 2.0 * k * d.scale * e.x();
    grad[d.block[0] + 1] = 2.0 * k * d.scale * e.y();
  }
  return k * e.squaredNorm() - 1.0;
}

// The SNR target unreachable: |q1 - u|^2 / L^2 <= 0 (cannot be met; SLSQP
// is left to do what it does with it).
double SnrUnreachable(unsigned n, const double* x, double* grad, void* raw) {
  const Data& d = *static_cast<const Data*>(raw);
  const UavPair q = d.Pair(x);
  const Vec2 e = q.q1 - d.u;
  const double k = 1.0 / (d.scale * d.scale);
  if (grad) {
    for (unsigned i = 0; i < n; ++i) grad[i] = 0.0;
    grad[d.block[0]] = 2.0 * k * d.scale * e.x();
    grad[d.block[0] + 1] = 2.0 * k * d.scale * e.y();
  }
  return k * e.squaredNorm();
}

const char* ResultName(int code) {
  switch (code) {
    case 1: return "success";
    case 2: return "stopval_reached";
    case 3: return "ftol_reached";
    case 4: return "xtol_reached";
    case 5: return "maxeval_reached";
    case 6: return "maxtime_reached";
    case -1: return "failure";
    case -2: return "invalid_args";
    case -3: return "out_of_memory";
    case -4: return "roundoff_limited";
    case -5: return "forced_stop";
  }
  return "unknown";
}

}  // namespace

SlsqpPeer::SlsqpPeer(const Scenario& scenario, const SlsqpOptions& options)
    : scenario_(scenario), crb_(scenario), options_(options) {}

SlsqpResult SlsqpPeer::Solve(const SlotProblem& problem) const {
  SlsqpResult res;
  res.q = problem.previous;
  Data d;
  d.crb = &crb_;
  d.u = problem.u_hat;
  d.p[0] = problem.previous.q1;
  d.p[1] = problem.previous.q2;
  d.scale = problem.max_step_m;
  d.dmin = problem.min_separation_m;
  int n = 0;
  if (problem.move_uav1 && problem.max_step_m > 0.0) { d.block[0] = n; n += 2; }
  if (problem.move_uav2 && problem.max_step_m > 0.0) { d.block[1] = n; n += 2; }
  if (n == 0) {
    res.result = "nothing to optimize";
    return res;
  }
  const double crb0 = crb_.Crb(d.u, problem.previous);
  d.crb0 = std::isfinite(crb0) && crb0 > 0.0 ? crb0 : 1.0;

  nlopt::opt opt(nlopt::LD_SLSQP, static_cast<unsigned>(n));
  opt.set_min_objective(Objective, &d);
  MobilityData mob[2] = {{d.block[0]}, {d.block[1]}};
  for (int m = 0; m < 2; ++m) {
    if (d.block[m] >= 0) {
      opt.add_inequality_constraint(Mobility, &mob[m], options_.constraint_tol);
    }
  }
  if (d.dmin > 0.0) {
    opt.add_inequality_constraint(Separation, &d, options_.constraint_tol);
  }
  if (problem.snr_threshold_db && d.block[0] >= 0) {
    // The robust SNR constraint as the disc of SPEC section 4 (a disc for the
    // default los_angle = elevation).
    const ChannelModel channel(scenario_);
    const SnrRequirement req = MakeSnrRequirement(channel, *problem.snr_threshold_db);
    const RobustDisc disc =
        ComputeRobustDisc(channel, scenario_.los_angle, problem.eps, req);
    if (!disc.reachable) {
      opt.add_inequality_constraint(SnrUnreachable, &d, options_.constraint_tol);
    } else if (std::isfinite(disc.r_max_m)) {
      d.r_max = disc.r_max_m;
      opt.add_inequality_constraint(SnrDisc, &d, options_.constraint_tol);
    }
  }
  opt.set_xtol_rel(options_.xtol_rel);
  opt.set_ftol_rel(options_.ftol_rel);
  opt.set_maxeval(options_.maxeval);

  std::vector<double> x(static_cast<std::size_t>(n), 0.0);  // q^0 = previous
  double f = 0.0;
  try {
    const nlopt::result r = opt.optimize(x, f);
    res.result_code = static_cast<int>(r);
    res.result = ResultName(res.result_code);
  } catch (const nlopt::roundoff_limited&) {
    res.result_code = -4;
    res.result = ResultName(-4);
  } catch (const nlopt::forced_stop&) {
    res.result_code = -5;
    res.result = ResultName(-5);
    res.failed = true;
  } catch (const std::exception& e) {
    res.result_code = static_cast<int>(opt.last_optimize_result());
    res.result = std::string(ResultName(res.result_code)) + ": " + e.what();
    res.failed = true;
  }
  // x is updated in place by NLopt even when it reports failure.
  bool finite = true;
  for (double v : x) finite = finite && std::isfinite(v);
  if (finite) {
    res.q = d.Pair(x.data());
  } else {
    res.failed = true;
  }
  res.evaluations = d.evaluations;
  return res;
}

}  // namespace bisac::bench
