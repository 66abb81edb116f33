// Structured QP solver benchmarks (RiccatiQpSolver), NX = 10, NU = 4, NSB = 3.
//
//   Unconstrained/*   : one Riccati factorisation + one rollout (prepare + solve, no bounds):
//                       the figure HPIPM needs ~10.5 us for at N = 20 on these machines.
//   Prepare/*         : preparation phase (full backward pass for the predicted working set)
//   FeedbackWarm/*    : feedback phase with the working set unchanged (rollout + checks)
//   ColdActiveSet/*   : cold start (empty working set) + prepare + solve, bounds active
//   InteriorPoint/*   : Mehrotra IPM (QpMethod::kInteriorPoint) on the same QP
//   RandomActiveSet/* and RandomInteriorPoint/*: a pool of random QPs (cold), to compare the two
//                       methods on problems without the PAMPC structure.
// The PAMPC-like QP is the hover linearisation of the quadrotor model (x = [p, q, v],
// u = [c, w]), dt = 0.1 s, PAMPC-style weights plus a rank-2 "perception" block on (p, q),
// thrust / rate bounds and soft velocity bounds, with a 3 m position error so that thrust and
// rate bounds are active over the first nodes.
#include <benchmark/benchmark.h>

#include <memory>
#include <random>

#include "firmware/solver/riccati_qp_instances.hpp"

namespace pampc {
namespace {

constexpr int kNx = 10, kNu = 4, kNsb = 3;

template <int N>
constexpr int capacityFor() {
  return N <= 20 ? 20 : (N <= 40 ? 40 : 80);
}

template <typename S, int NMAX>
void pampcLikeQp(OcpQpData<S, kNx, kNu, kNsb, NMAX>& qp, int N, bool bounds, Vec<S, kNx>& dx0) {
  const S inf = std::numeric_limits<S>::infinity();
  const S dt = S(0.1), g = S(9.81);
  Mat<S, kNx, kNx> Ac = Mat<S, kNx, kNx>::Zero();
  Mat<S, kNx, kNu> Bc = Mat<S, kNx, kNu>::Zero();
  Ac.template block<3, 3>(0, 7).setIdentity();  // p' = v
  Ac(7, 5) = S(2) * g;                           // v' = R(q) e3 c, linearised at hover
  Ac(8, 4) = -S(2) * g;
  Bc(9, 0) = S(1);
  Bc(4, 1) = Bc(5, 2) = Bc(6, 3) = S(0.5);       // q' = 1/2 Lambda(w) q
  const Mat<S, kNx, kNx> Ac2 = Ac * Ac;
  const Mat<S, kNx, kNx> A = Mat<S, kNx, kNx>::Identity() + dt * Ac + dt * dt / S(2) * Ac2 +
                             dt * dt * dt / S(6) * Ac2 * Ac;
  const Mat<S, kNx, kNu> B = dt * Bc + dt * dt / S(2) * Ac * Bc + dt * dt * dt / S(6) * Ac2 * Bc;
  Vec<S, kNx> w;
  w << S(200), S(200), S(500), S(50), S(50), S(50), S(50), S(10), S(10), S(10);
  Vec<S, kNx> perception;  // direction of a perception residual Jacobian (p and q rows)
  perception << S(0.3), S(-0.2), S(0.1), S(0), S(1.5), S(-1.2), S(0.4), S(0), S(0), S(0);
  Vec<S, kNx> xref = Vec<S, kNx>::Zero();
  xref << S(3), S(-2), S(1), S(0), S(0), S(0), S(0), S(0), S(0), S(0);
  qp.horizon_nodes = N;
  for (int i = 0; i <= N; ++i) {
    qp.Q[i] = Mat<S, kNx, kNx>(w.asDiagonal()) * dt;
    qp.Q[i] += S(20) * dt * perception * perception.transpose();
    qp.q[i] = -(qp.Q[i] * xref);
    qp.xs_lb[i].setConstant(bounds ? S(-1.5) : -inf);
    qp.xs_ub[i].setConstant(bounds ? S(1.5) : inf);
    if (i == N) break;
    qp.A[i] = A;
    qp.B[i] = B;
    qp.b[i].setZero();
    qp.S_ux[i].setZero();
    qp.R[i] = Vec<S, kNu>(S(1), S(1), S(1), S(1)).asDiagonal();
    qp.R[i] *= dt;
    qp.r[i].setZero();
    if (bounds) {
      qp.du_lb[i] << S(2) - g, S(-3), S(-3), S(-2);
      qp.du_ub[i] << S(20) - g, S(3), S(3), S(2);
    } else {
      qp.du_lb[i].setConstant(-inf);
      qp.du_ub[i].setConstant(inf);
    }
  }
  for (int k = 0; k < kNsb; ++k) qp.soft_index[k] = 7 + k;
  qp.soft_rho.setConstant(S(100));
  dx0.setZero();
}

template <typename S, int NMAX>
struct Fixture {
  std::unique_ptr<OcpQpData<S, kNx, kNu, kNsb, NMAX>> qp =
      std::make_unique<OcpQpData<S, kNx, kNu, kNsb, NMAX>>();
  std::unique_ptr<RiccatiQpSolver<S, kNx, kNu, kNsb, NMAX>> solver =
      std::make_unique<RiccatiQpSolver<S, kNx, kNu, kNsb, NMAX>>();
  std::unique_ptr<OcpQpSolution<S, kNx, kNu, NMAX>> sol =
      std::make_unique<OcpQpSolution<S, kNx, kNu, NMAX>>();
  Vec<S, kNx> dx0;
};

template <typename S, int N>
void Unconstrained(benchmark::State& state) {
  Fixture<S, capacityFor<N>()> f;
  pampcLikeQp(*f.qp, N, false, f.dx0);
  for (auto _ : state) {
    if (f.solver->prepare(*f.qp) != Status::kOk) state.SkipWithError("prepare");
    if (f.solver->solve(*f.qp, f.dx0, *f.sol) != Status::kOk) state.SkipWithError("solve");
    benchmark::DoNotOptimize(f.sol->du[0]);
  }
  state.counters["per_node_ns"] = benchmark::Counter(
      double(N) * 1e-9, benchmark::Counter::kIsIterationInvariantRate | benchmark::Counter::kInvert);
}

template <typename S, int N>
void Prepare(benchmark::State& state) {
  Fixture<S, capacityFor<N>()> f;
  pampcLikeQp(*f.qp, N, true, f.dx0);
  if (f.solver->prepare(*f.qp) != Status::kOk) state.SkipWithError("prepare");
  if (f.solver->solve(*f.qp, f.dx0, *f.sol) != Status::kOk) state.SkipWithError("solve");
  for (auto _ : state) {
    if (f.solver->prepare(*f.qp) != Status::kOk) state.SkipWithError("prepare");
    benchmark::ClobberMemory();
  }
  state.counters["per_node_ns"] = benchmark::Counter(
      double(N) * 1e-9, benchmark::Counter::kIsIterationInvariantRate | benchmark::Counter::kInvert);
}

template <typename S, int N>
void FeedbackWarm(benchmark::State& state) {
  Fixture<S, capacityFor<N>()> f;
  pampcLikeQp(*f.qp, N, true, f.dx0);
  if (f.solver->prepare(*f.qp) != Status::kOk) state.SkipWithError("prepare");
  if (f.solver->solve(*f.qp, f.dx0, *f.sol) != Status::kOk) state.SkipWithError("solve");
  if (f.solver->prepare(*f.qp) != Status::kOk) state.SkipWithError("prepare");
  int active = 0;
  for (int i = 0; i < N; ++i)
    for (int j = 0; j < kNu; ++j) active += f.solver->inputWorkingSet(i, j) != 0;
  for (auto _ : state) {
    if (f.solver->solve(*f.qp, f.dx0, *f.sol) != Status::kOk) state.SkipWithError("solve");
    benchmark::DoNotOptimize(f.sol->du[0]);
  }
  state.counters["active_inputs"] = active;
  state.counters["refactorisations"] = f.solver->counters().last_active_set_iterations;
  state.counters["per_node_ns"] = benchmark::Counter(
      double(N) * 1e-9, benchmark::Counter::kIsIterationInvariantRate | benchmark::Counter::kInvert);
}

template <typename S, int N>
void ColdActiveSet(benchmark::State& state) {
  Fixture<S, capacityFor<N>()> f;
  pampcLikeQp(*f.qp, N, true, f.dx0);
  long iters = 0, runs = 0, fallbacks = 0;
  for (auto _ : state) {
    f.solver->resetWorkingSet();
    if (f.solver->prepare(*f.qp) != Status::kOk) state.SkipWithError("prepare");
    if (f.solver->solve(*f.qp, f.dx0, *f.sol) != Status::kOk) state.SkipWithError("solve");
    iters += f.solver->counters().last_active_set_iterations;
    fallbacks += f.solver->counters().last_used_fallback;
    ++runs;
    benchmark::DoNotOptimize(f.sol->du[0]);
  }
  state.counters["as_iterations"] = double(iters) / double(runs);
  state.counters["fallbacks"] = double(fallbacks) / double(runs);
}

template <typename S, int N>
void InteriorPoint(benchmark::State& state) {
  Fixture<S, capacityFor<N>()> f;
  pampcLikeQp(*f.qp, N, true, f.dx0);
  f.solver->settings.method = QpMethod::kInteriorPoint;
  long iters = 0, runs = 0, not_ok = 0;
  for (auto _ : state) {
    if (f.solver->prepare(*f.qp) != Status::kOk) state.SkipWithError("prepare");
    // Float may end at the iteration cap (usable iterate): counted, not an error.
    const Status s = f.solver->solve(*f.qp, f.dx0, *f.sol);
    if (!isUsable(s)) state.SkipWithError(toString(s));
    not_ok += s != Status::kOk;
    iters += f.solver->counters().last_ipm_iterations;
    ++runs;
    benchmark::DoNotOptimize(f.sol->du[0]);
  }
  state.counters["ipm_iterations"] = double(iters) / double(runs);
  state.counters["not_ok"] = double(not_ok) / double(runs);
}

// Pool of random QPs (time-varying data, PD/PSD Hessians with cross terms, defects, mixed
// finite/infinite bounds): like the unit tests' generator, fixed-size only.
template <typename S, int NMAX>
void randomQp(std::mt19937& rng, OcpQpData<S, kNx, kNu, kNsb, NMAX>& qp, int N, Vec<S, kNx>& dx0) {
  std::normal_distribution<double> nd(0.0, 1.0);
  std::uniform_real_distribution<double> ud(0.0, 1.0);
  const S inf = std::numeric_limits<S>::infinity();
  auto randMat = [&](auto& m, double scale) {
    for (int r = 0; r < m.rows(); ++r)
      for (int c = 0; c < m.cols(); ++c) m(r, c) = S(scale * nd(rng));
  };
  qp.horizon_nodes = N;
  for (int i = 0; i <= N; ++i) {
    Mat<S, kNx + kNu, kNx + kNu> L;
    randMat(L, 1.0 / std::sqrt(double(kNx + kNu)));
    Mat<S, kNx + kNu, kNx + kNu> W = L * L.transpose();
    W.template bottomRightCorner<kNu, kNu>().diagonal().array() += S(0.1);
    qp.Q[i] = W.template topLeftCorner<kNx, kNx>();
    Vec<S, kNx> q;
    randMat(q, 1.0);
    qp.q[i] = q;
    for (int k = 0; k < kNsb; ++k) {
      qp.xs_lb[i](k) = ud(rng) < 0.15 ? -inf : S(-(0.5 + 2.5 * ud(rng)));
      qp.xs_ub[i](k) = ud(rng) < 0.15 ? inf : S(0.5 + 2.5 * ud(rng));
    }
    if (i == N) break;
    qp.S_ux[i] = W.template bottomLeftCorner<kNu, kNx>();
    qp.R[i] = W.template bottomRightCorner<kNu, kNu>();
    Mat<S, kNx, kNx> A;
    randMat(A, 0.25 / std::sqrt(double(kNx)));
    A.diagonal().array() += S(0.95);
    qp.A[i] = A;
    Mat<S, kNx, kNu> B;
    randMat(B, 0.5);
    qp.B[i] = B;
    Vec<S, kNx> b;
    randMat(b, 0.1);
    qp.b[i] = b;
    Vec<S, kNu> r;
    randMat(r, 1.0);
    qp.r[i] = r;
    for (int j = 0; j < kNu; ++j) {
      qp.du_lb[i](j) = ud(rng) < 0.15 ? -inf : S(-(0.1 + 0.9 * ud(rng)));
      qp.du_ub[i](j) = ud(rng) < 0.15 ? inf : S(0.1 + 0.9 * ud(rng));
    }
  }
  for (int k = 0; k < kNsb; ++k) qp.soft_index[k] = 5 + k;
  qp.soft_rho.setConstant(S(10));
  randMat(dx0, 2.0);
}

template <typename S, int N>
void RandomPool(benchmark::State& state, QpMethod method) {
  constexpr int kPool = 16;
  constexpr int NMAX = capacityFor<N>();
  auto pool = std::make_unique<OcpQpData<S, kNx, kNu, kNsb, NMAX>[]>(kPool);
  Vec<S, kNx> dx0[kPool];
  std::mt19937 rng(42);
  for (int p = 0; p < kPool; ++p) randomQp(rng, pool[p], N, dx0[p]);
  Fixture<S, NMAX> f;
  f.solver->settings.method = method;
  long iters = 0, runs = 0, fallbacks = 0, failures = 0;
  int p = 0;
  for (auto _ : state) {
    f.solver->resetWorkingSet();
    if (f.solver->prepare(pool[p]) != Status::kOk) ++failures;
    if (f.solver->solve(pool[p], dx0[p], *f.sol) != Status::kOk) ++failures;
    iters += f.solver->counters().last_active_set_iterations + f.solver->counters().last_ipm_iterations;
    fallbacks += f.solver->counters().last_used_fallback && method == QpMethod::kActiveSet;
    ++runs;
    p = (p + 1) % kPool;
    benchmark::DoNotOptimize(f.sol->du[0]);
  }
  state.counters["iterations"] = double(iters) / double(runs);
  state.counters["fallbacks"] = double(fallbacks) / double(runs);
  state.counters["failures"] = double(failures);
}
template <typename S, int N>
void RandomActiveSet(benchmark::State& state) { RandomPool<S, N>(state, QpMethod::kActiveSet); }
template <typename S, int N>
void RandomInteriorPoint(benchmark::State& state) { RandomPool<S, N>(state, QpMethod::kInteriorPoint); }

#define PAMPC_QP_BENCH(fn)                 \
  BENCHMARK_TEMPLATE(fn, double, 10)->Unit(benchmark::kMicrosecond); \
  BENCHMARK_TEMPLATE(fn, double, 20)->Unit(benchmark::kMicrosecond); \
  BENCHMARK_TEMPLATE(fn, double, 40)->Unit(benchmark::kMicrosecond); \
  BENCHMARK_TEMPLATE(fn, double, 80)->Unit(benchmark::kMicrosecond); \
  BENCHMARK_TEMPLATE(fn, float, 10)->Unit(benchmark::kMicrosecond);  \
  BENCHMARK_TEMPLATE(fn, float, 20)->Unit(benchmark::kMicrosecond);  \
  BENCHMARK_TEMPLATE(fn, float, 40)->Unit(benchmark::kMicrosecond);  \
  BENCHMARK_TEMPLATE(fn, float, 80)->Unit(benchmark::kMicrosecond)

PAMPC_QP_BENCH(Unconstrained);
PAMPC_QP_BENCH(Prepare);
PAMPC_QP_BENCH(FeedbackWarm);
PAMPC_QP_BENCH(ColdActiveSet);
PAMPC_QP_BENCH(InteriorPoint);
BENCHMARK_TEMPLATE(RandomActiveSet, double, 20)->Unit(benchmark::kMicrosecond);
BENCHMARK_TEMPLATE(RandomInteriorPoint, double, 20)->Unit(benchmark::kMicrosecond);
BENCHMARK_TEMPLATE(RandomActiveSet, float, 20)->Unit(benchmark::kMicrosecond);
BENCHMARK_TEMPLATE(RandomInteriorPoint, float, 20)->Unit(benchmark::kMicrosecond);

}  // namespace
}  // namespace pampc
