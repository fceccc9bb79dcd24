// Microbenchmarks of the system model (core/): CRB, its gradient and Hessian, EKF
// predict and update, and the robust-SNR test (LMI search against the closed form).
#include <benchmark/benchmark.h>

#include <array>
#include <vector>

#include "core/channel.h"
#include "core/crb.h"
#include "core/ekf.h"
#include "core/random.h"
#include "core/robust_snr.h"
#include "core/scenario.h"

namespace bisac {
namespace {

// A fixed set of random geometries around the default start.
struct Geometries {
  std::vector<Vec2> u, q1, q2;
  explicit Geometries(int n) {
    const RandomStream rs(7, 0);
    for (int i = 0; i < n; ++i) {
      const Eigen::Vector4d a = rs.Uniforms4(RandomPurpose::kTest, i, 0);
      const Eigen::Vector4d b = rs.Uniforms4(RandomPurpose::kTest, i, 1);
      u.emplace_back(100 + 50 * a[0], 100 + 50 * a[1]);
      q1.emplace_back(60 + 150 * a[2], 60 + 150 * a[3]);
      q2.emplace_back(60 + 150 * b[0], 160 + 150 * b[1]);
    }
  }
};

void BM_CrbValue(benchmark::State& state) {
  const Scenario s;
  const CrbModel crb(s);
  const Geometries g(256);
  int i = 0;
  for (auto _ : state) {
    benchmark::DoNotOptimize(crb.Crb(g.u[i], {g.q1[i], g.q2[i]}));
    i = (i + 1) & 255;
  }
}
BENCHMARK(BM_CrbValue);

void BM_CrbValueAndGradient(benchmark::State& state) {
  const Scenario s;
  const CrbModel crb(s);
  const Geometries g(256);
  Vec2 j1, j2;
  int i = 0;
  for (auto _ : state) {
    benchmark::DoNotOptimize(crb.Crb(g.u[i], {g.q1[i], g.q2[i]}, &j1, &j2));
    benchmark::DoNotOptimize(j1);
    benchmark::DoNotOptimize(j2);
    i = (i + 1) & 255;
  }
}
BENCHMARK(BM_CrbValueAndGradient);

// The exact Hessian of the slot objective (CrbModel::PcrbHessian): the A = 0
// ratio form (the default `crb` objective), the trace formula it replaced,
// one UAV's block only (a held UAV-2, semi-dynamic), and with a prior (pcrb).
void CrbHessian(benchmark::State& state, bool traces, bool prior, std::array<bool, 2> free) {
  const Scenario s;
  const CrbModel crb(s);
  const Geometries g(256);
  Mat2 a = Mat2::Zero();
  if (prior) a << 0.4, 0.05, 0.05, 0.2;
  Vec4 j;
  Mat4 h;
  int i = 0;
  for (auto _ : state) {
    const UavPair q{g.q1[i], g.q2[i]};
    benchmark::DoNotOptimize(traces ? crb.PcrbHessianTraces(g.u[i], q, a, &j, &h, free)
                                    : crb.PcrbHessian(g.u[i], q, a, &j, &h, free));
    benchmark::DoNotOptimize(h);
    i = (i + 1) & 255;
  }
}
void BM_CrbHessian(benchmark::State& state) { CrbHessian(state, false, false, {true, true}); }
void BM_CrbHessianUav1(benchmark::State& state) {
  CrbHessian(state, false, false, {true, false});
}
void BM_CrbHessianTraces(benchmark::State& state) {
  CrbHessian(state, true, false, {true, true});
}
void BM_CrbHessianTracesUav1(benchmark::State& state) {
  CrbHessian(state, true, false, {true, false});
}
void BM_PcrbHessian(benchmark::State& state) { CrbHessian(state, false, true, {true, true}); }
BENCHMARK(BM_CrbHessian);
BENCHMARK(BM_CrbHessianUav1);
BENCHMARK(BM_CrbHessianTraces);
BENCHMARK(BM_CrbHessianTracesUav1);
BENCHMARK(BM_PcrbHessian);

void BM_EkfPredict(benchmark::State& state) {
  const Scenario s;
  const Ekf ekf(s);
  Belief b{ekf.motion().InitialState(), ekf.motion().InitialCov()};
  for (auto _ : state) {
    Belief p = ekf.Predict(b);
    benchmark::DoNotOptimize(p);
  }
}
BENCHMARK(BM_EkfPredict);

void TrackerUpdate(benchmark::State& state, const char* tracker) {
  Scenario s;
  s.tracker = tracker;
  const Ekf ekf(s);
  const Belief pred = ekf.Predict({ekf.motion().InitialState(), ekf.motion().InitialCov()});
  const UavPair q{s.uav1_start_m, s.uav2_start_m};
  const Meas y = ekf.measurement().Ranges_m(pred.mean, q) + Meas(0.3, -0.2);
  for (auto _ : state) {
    Belief post = ekf.Update(pred, y, q);
    benchmark::DoNotOptimize(post);
  }
}
// One measurement update of each built-in tracker on the same prediction and
// measurement (the first slot's, 0.3 m / -0.2 m off the predicted ranges).
void BM_EkfUpdate(benchmark::State& state) { TrackerUpdate(state, "ekf"); }
void BM_IekfUpdate(benchmark::State& state) { TrackerUpdate(state, "iekf"); }
void BM_UkfUpdate(benchmark::State& state) { TrackerUpdate(state, "ukf"); }
BENCHMARK(BM_EkfUpdate);
BENCHMARK(BM_IekfUpdate);
BENCHMARK(BM_UkfUpdate);

// The robust-SNR test at the default start: LMI search against the closed form.
struct SnrCase {
  CVec h_hat;
  double eps;
  SnrRequirement req;
  SnrCase() {
    const Scenario s;
    const ChannelModel ch(s);
    h_hat = ch.Vector(s.target_start_m, s.uav1_start_m);
    eps = 0.2 * h_hat.norm();
    req = MakeSnrRequirement(ch, 25.0);
  }
};

void BM_RobustSnrLmi(benchmark::State& state) {
  const SnrCase c;
  for (auto _ : state) {
    benchmark::DoNotOptimize(RobustSnrLmi(c.h_hat, c.eps, c.req));
  }
}
BENCHMARK(BM_RobustSnrLmi)->Unit(benchmark::kMicrosecond);

void BM_RobustSnrClosedForm(benchmark::State& state) {
  const SnrCase c;
  for (auto _ : state) {
    benchmark::DoNotOptimize(RobustSnrClosedForm(c.h_hat.norm(), c.eps, c.req));
  }
}
BENCHMARK(BM_RobustSnrClosedForm);

void BM_RobustDisc(benchmark::State& state) {
  const Scenario s;
  const ChannelModel ch(s);
  const SnrCase c;
  for (auto _ : state) {
    benchmark::DoNotOptimize(ComputeRobustDisc(ch, s.los_angle, c.eps, c.req));
  }
}
BENCHMARK(BM_RobustDisc);

// ComputeRobustDiscWithin (the optimizer's disc) beside ComputeRobustDisc on
// the same requirement, UAV-1's reach at range(0) / 1000 of the full disc's
// radius: 500, well inside (truncated, decided by the inverse table's
// nodes); 999, inside by 0.1 % (truncated, by the one exact gain where the
// node pair brackets it); 1500, beyond the disc (the boundary located, as
// ComputeRobustDisc does).
void BM_RobustDiscWithin(benchmark::State& state) {
  const Scenario s;
  const ChannelModel ch(s);
  const SnrCase c;
  const RobustDisc full = ComputeRobustDisc(ch, s.los_angle, c.eps, c.req);
  const double r_reach = full.r_max_m * static_cast<double>(state.range(0)) / 1000.0;
  for (auto _ : state) {
    benchmark::DoNotOptimize(ComputeRobustDiscWithin(ch, s.los_angle, c.eps, c.req, r_reach));
  }
  state.counters["truncated"] =
      ComputeRobustDiscWithin(ch, s.los_angle, c.eps, c.req, r_reach).truncated ? 1.0 : 0.0;
}
BENCHMARK(BM_RobustDiscWithin)->Arg(500)->Arg(999)->Arg(1500);

}  // namespace
}  // namespace bisac

BENCHMARK_MAIN();
