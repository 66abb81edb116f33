// SQP-RTI benchmarks on the PAMPC OCP (perception on), float and double, N in {10, 20, 40, 80}:
//   Integrate/*   one shooting interval: RK4 + exact sensitivities
//   Linearise/*   the whole horizon: integration, Gauss-Newton blocks, bounds (no QP)
//   Rti/*         closed-loop ticks of the hover-to-hover scenario (2 m jumps every 3 s, so the
//                 body-rate bounds are active at times; tick = dt = 0.1 s): the reported time is
//                 prepare (shift + linearise + QP prepare) + feedback (QP solve + step); the
//                 counters prepare_us / feedback_us / total_us split it, per_node_ns = total / N.
//   RtiCircle/*   the same on the circle (3 m/s, radius 2 m), N = 20.
// Run: solver_bench --benchmark_repetitions=5 --benchmark_report_aggregates_only=true
#include <benchmark/benchmark.h>

#include <time.h>

#include <chrono>
#include <memory>

#include "firmware/solver/sqp_rti_instances.hpp"
#include "toolchain/timing/synthetic_scenario.hpp"

namespace pampc {
namespace {

constexpr int kCap = 80;
template <typename S>
using Ocp = PampcOcp<S, kCap>;
template <typename S>
using Solver = SqpRti<Ocp<S>>;
// Phases are timed in thread CPU time: on a loaded machine (2 cores shared by the team) wall
// time mostly measures the scheduler; pampc-timing reports wall time.
double threadSeconds() {
  timespec ts;
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
  return ts.tv_sec + 1e-9 * ts.tv_nsec;
}

template <typename S>
void Integrate(benchmark::State& state) {
  Ocp<S> ocp;
  Vec<S, kNx> x = timing::SyntheticScenario<S, kCap>::hoverState(0.1, 0.2, 1.0, 0.3), xn;
  x.template segment<3>(sx::kVel) << S(0.5), S(-0.3), S(0.2);
  const Vec<S, kNu> u(S(10.2), S(0.4), S(-0.3), S(0.2));
  Mat<S, kNx, kNx> A;
  Mat<S, kNx, kNu> B;
  for (auto _ : state) {
    Rk4Integrator<Ocp<S>>::simulateWithSensitivities(ocp, x, u, xn, A, B);
    benchmark::DoNotOptimize(A.data());
    benchmark::DoNotOptimize(B.data());
    benchmark::ClobberMemory();
  }
}

template <typename S>
struct Rig {
  std::unique_ptr<Ocp<S>> ocp = std::make_unique<Ocp<S>>();
  std::unique_ptr<Solver<S>> sqp = std::make_unique<Solver<S>>();
  timing::SyntheticScenario<S, kCap> sc;
  Vec<S, kNx> x;
  double t = 0;
  int failures = 0;

  const char* setUp(timing::ReferenceKind kind, int nodes) {
    sc.kind = kind;
    if (ocp->setHorizon(nodes, S(0.1)) != Status::kOk) return "horizon refused";
    (void)ocp->setPerceptionEnabled(true);
    x = sc.initialState();
    sc.setReferences(*ocp, 0.0);
    Status s = sqp->initialise(*ocp, x, sc.referenceInput());
    if (s != Status::kOk) return toString(s);
    s = sqp->solveToConvergence(*ocp, x, 30, S(1e-4));
    if (!isUsable(s)) return toString(s);
    s = sqp->prepare(*ocp);
    return s == Status::kOk ? nullptr : toString(s);
  }
  // outside the timed region: the plant and the references of the next tick
  void advance() {
    Solver<S>& s = *sqp;
    timing::SyntheticScenario<S, kCap>::simulatePlant(*ocp, x, s.input(0), S(0.1));
    t += 0.1;
    sc.setReferences(*ocp, t);
  }
};

template <typename S>
void Linearise(benchmark::State& state) {
  Rig<S> rig;
  if (const char* err = rig.setUp(timing::ReferenceKind::kHover, static_cast<int>(state.range(0)))) {
    state.SkipWithError(err);
    return;
  }
  for (auto _ : state) {
    const Status s = rig.sqp->linearise(*rig.ocp);
    benchmark::DoNotOptimize(s);
  }
}

template <typename S>
void runRti(benchmark::State& state, timing::ReferenceKind kind) {
  Rig<S> rig;
  const int n = static_cast<int>(state.range(0));
  if (const char* err = rig.setUp(kind, n)) {
    state.SkipWithError(err);
    return;
  }
  double prep_s = 0, fb_s = 0;
  long ticks = 0;
  for (auto _ : state) {
    const double t0 = threadSeconds();
    if (!isUsable(rig.sqp->feedback(*rig.ocp, rig.x))) ++rig.failures;
    const double t1 = threadSeconds();
    rig.advance();
    const double t2 = threadSeconds();
    rig.sqp->shift(*rig.ocp);
    if (!isUsable(rig.sqp->prepare(*rig.ocp))) ++rig.failures;
    const double t3 = threadSeconds();
    const double fb = t1 - t0;
    const double pr = t3 - t2;
    state.SetIterationTime(fb + pr);
    prep_s += pr;
    fb_s += fb;
    ++ticks;
  }
  const double k = ticks > 0 ? 1e6 / ticks : 0;
  state.counters["prepare_us"] = prep_s * k;
  state.counters["feedback_us"] = fb_s * k;
  state.counters["total_us"] = (prep_s + fb_s) * k;
  state.counters["per_node_ns"] = (prep_s + fb_s) * k * 1e3 / n;
  state.counters["failures"] = rig.failures;
}

template <typename S>
void Rti(benchmark::State& state) {
  runRti<S>(state, timing::ReferenceKind::kHover);
}
template <typename S>
void RtiCircle(benchmark::State& state) {
  runRti<S>(state, timing::ReferenceKind::kCircle);
}

BENCHMARK_TEMPLATE(Integrate, float);
BENCHMARK_TEMPLATE(Integrate, double);
BENCHMARK_TEMPLATE(Linearise, float)->Arg(10)->Arg(20)->Arg(40)->Arg(80)->Unit(benchmark::kMicrosecond);
BENCHMARK_TEMPLATE(Linearise, double)->Arg(10)->Arg(20)->Arg(40)->Arg(80)->Unit(benchmark::kMicrosecond);
BENCHMARK_TEMPLATE(Rti, float)->Arg(10)->Arg(20)->Arg(40)->Arg(80)->UseManualTime()->Unit(benchmark::kMicrosecond);
BENCHMARK_TEMPLATE(Rti, double)->Arg(10)->Arg(20)->Arg(40)->Arg(80)->UseManualTime()->Unit(benchmark::kMicrosecond);
BENCHMARK_TEMPLATE(RtiCircle, float)->Arg(20)->UseManualTime()->Unit(benchmark::kMicrosecond);
BENCHMARK_TEMPLATE(RtiCircle, double)->Arg(20)->UseManualTime()->Unit(benchmark::kMicrosecond);

}  // namespace
}  // namespace pampc
