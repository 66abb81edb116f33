// RiccatiQpSolver against an independent dense KKT solve of the same QP (qp_test_problems.hpp).
#include "tests/qp/qp_test_problems.hpp"  // first: it lifts EIGEN_NO_MALLOC for this file

#include <gtest/gtest.h>

#include <algorithm>
#include <memory>

#include "firmware/solver/riccati_qp_instances.hpp"

namespace pampc {
namespace {

using namespace qptest;
template <typename S>
using Solver = RiccatiQpSolver<S, kNx, kNu, kNsb, kNmax>;

template <typename S>
WorkingSet reportedWorkingSet(const Solver<S>& solver, int N) {
  WorkingSet ws;
  for (int i = 0; i < N; ++i)
    for (int j = 0; j < kNu; ++j) ws.u[i][j] = solver.inputWorkingSet(i, j);
  for (int i = 0; i <= N; ++i)
    for (int k = 0; k < kNsb; ++k) ws.s[i][k] = solver.softWorkingSet(i, k);
  return ws;
}

template <typename S>
double maxDifference(const Solution<S>& sol, const DenseSolution& d, int N, double& scale) {
  double diff = 0.0;
  scale = 1.0;
  auto upd = [&](double a, double b) {
    diff = std::max(diff, std::abs(a - b));
    scale = std::max(scale, std::abs(b));
  };
  for (int i = 0; i <= N; ++i)
    for (int r = 0; r < kNx; ++r) {
      upd(double(sol.dx[i](r)), d.dx[i](r));
      upd(double(sol.lam[i](r)), d.lam[i](r));
    }
  for (int i = 0; i < N; ++i)
    for (int r = 0; r < kNu; ++r) {
      upd(double(sol.du[i](r)), d.du[i](r));
      upd(double(sol.mu_u[i](r)), d.mu[i](r));
    }
  return diff;
}

struct ActiveCounts {
  int input_active = 0, input_free = 0, soft_active = 0, soft_inactive = 0, fallbacks = 0;
};

void countActivity(const WorkingSet& ws, int N, ActiveCounts& c) {
  for (int i = 0; i < N; ++i)
    for (int j = 0; j < kNu; ++j) (ws.u[i][j] != 0 ? c.input_active : c.input_free)++;
  for (int i = 1; i <= N; ++i)
    for (int k = 0; k < kNsb; ++k) (ws.s[i][k] != 0 ? c.soft_active : c.soft_inactive)++;
}

// Solves one random QP with the double solver and checks it against the dense solve.
void expectMatchesDense(Solver<double>& solver, const Data<double>& qp,
                        const Eigen::Matrix<double, kNx, 1>& dx0, ActiveCounts& counts,
                        const char* label) {
  const int N = qp.horizon_nodes;
  auto sol = std::make_unique<Solution<double>>();
  ASSERT_EQ(solver.prepare(qp), Status::kOk) << label;
  ASSERT_EQ(solver.solve(qp, dx0, *sol), Status::kOk) << label;
  const WorkingSet ws = reportedWorkingSet(solver, N);
  countActivity(ws, N, counts);
  if (solver.counters().last_used_fallback) ++counts.fallbacks;
  const DenseSolution d = denseKktSolve(qp, dx0, ws);
  const std::string kkt = checkKkt(qp, ws, d, 1e-9);
  ASSERT_EQ(kkt, "") << label << ": the reported working set is not optimal";
  double scale = 1.0;
  const double diff = maxDifference(*sol, d, N, scale);
  EXPECT_LE(diff, 1e-8 * scale) << label;
}

TEST(RiccatiQp, MatchesDenseKktOnTwoHundredRandomQpsInDouble) {
  std::mt19937 rng(12345);
  auto solver = std::make_unique<Solver<double>>();
  auto qp = std::make_unique<Data<double>>();
  Eigen::Matrix<double, kNx, 1> dx0;
  ActiveCounts counts;
  for (int t = 0; t < 200; ++t) {
    RandomQpOptions o;
    o.horizon_nodes = (t % 4 == 0) ? 20 : 5;  // 50 long, 150 short (dense solve cost)
    o.psd_q = (t % 3 == 0);
    makeRandomQp(rng, o, *qp, dx0);
    solver->resetWorkingSet();
    const std::string label = "random QP " + std::to_string(t);
    expectMatchesDense(*solver, *qp, dx0, counts, label.c_str());
    if (HasFatalFailure()) return;
  }
  // The set must exercise both sides of every kind of bound.
  EXPECT_GT(counts.input_active, 500);
  EXPECT_GT(counts.input_free, 500);
  EXPECT_GT(counts.soft_active, 100);
  EXPECT_GT(counts.soft_inactive, 500);
  RecordProperty("fallbacks", counts.fallbacks);
}

TEST(RiccatiQp, MatchesDenseKktWithoutAnyBounds) {
  std::mt19937 rng(7);
  auto solver = std::make_unique<Solver<double>>();
  auto qp = std::make_unique<Data<double>>();
  Eigen::Matrix<double, kNx, 1> dx0;
  RandomQpOptions o;
  o.input_bounds = false;
  o.soft_bounds = false;
  ActiveCounts counts;
  for (int t = 0; t < 5; ++t) {
    makeRandomQp(rng, o, *qp, dx0);
    expectMatchesDense(*solver, *qp, dx0, counts, "unconstrained");
    EXPECT_EQ(solver->counters().last_active_set_iterations, 0);
  }
  EXPECT_EQ(counts.input_active, 0);
  EXPECT_EQ(counts.soft_active, 0);
}

// The certificate has teeth: a working set with one entry flipped fails it.
TEST(RiccatiQp, DenseKktCheckRejectsAWrongActiveSet) {
  std::mt19937 rng(99);
  auto solver = std::make_unique<Solver<double>>();
  auto qp = std::make_unique<Data<double>>();
  auto sol = std::make_unique<Solution<double>>();
  Eigen::Matrix<double, kNx, 1> dx0;
  RandomQpOptions o;
  o.horizon_nodes = 10;
  makeRandomQp(rng, o, *qp, dx0);
  ASSERT_EQ(solver->prepare(*qp), Status::kOk);
  ASSERT_EQ(solver->solve(*qp, dx0, *sol), Status::kOk);
  const WorkingSet ws = reportedWorkingSet(*solver, o.horizon_nodes);
  ASSERT_EQ(checkKkt(*qp, ws, denseKktSolve(*qp, dx0, ws), 1e-9), "");
  int flipped_active = 0, flipped_free = 0, flipped_soft = 0;
  for (int i = 0; i < o.horizon_nodes; ++i)
    for (int j = 0; j < kNu; ++j) {
      WorkingSet wrong = ws;
      if (ws.u[i][j] != 0) {
        wrong.u[i][j] = 0;  // release an active bound: the optimum violates it
        ++flipped_active;
      } else if (std::isfinite(qp->du_ub[i](j)) && sol->du[i](j) < qp->du_ub[i](j) - 1e-3) {
        wrong.u[i][j] = 1;  // clamp a strictly inactive input: its multiplier gets the wrong sign
        ++flipped_free;
      } else {
        continue;
      }
      EXPECT_NE(checkKkt(*qp, wrong, denseKktSolve(*qp, dx0, wrong), 1e-9), "")
          << "stage " << i << " input " << j;
    }
  for (int i = 1; i <= o.horizon_nodes; ++i)
    for (int k = 0; k < kNsb; ++k) {
      const double x = sol->dx[i](qp->soft_index[k]);
      WorkingSet wrong = ws;
      if (ws.s[i][k] != 0 && std::abs(x - qp->xs_ub[i](k)) > 1e-3 &&
          std::abs(x - qp->xs_lb[i](k)) > 1e-3) {
        wrong.s[i][k] = 0;
      } else if (ws.s[i][k] == 0 && std::isfinite(qp->xs_ub[i](k)) && x < qp->xs_ub[i](k) - 1e-3) {
        wrong.s[i][k] = 1;
      } else {
        continue;
      }
      ++flipped_soft;
      EXPECT_NE(checkKkt(*qp, wrong, denseKktSolve(*qp, dx0, wrong), 1e-9), "")
          << "node " << i << " soft " << k;
    }
  EXPECT_GT(flipped_active, 0);
  EXPECT_GT(flipped_free, 0);
  EXPECT_GT(flipped_soft, 0);
}

// Float: the same QPs (cast to float, reference from the float data in double). Tolerance:
// 2e-3 relative to the largest |value| of the reference (dx, du, lam, mu) - float Riccati
// over 20 stages loses ~3-4 digits of the 7.
TEST(RiccatiQp, MatchesDenseKktInFloatToItsTolerance) {
  std::mt19937 rng(2024);
  auto solver = std::make_unique<Solver<float>>();
  auto qpd = std::make_unique<Data<double>>();
  auto sol = std::make_unique<Solution<float>>();
  Eigen::Matrix<double, kNx, 1> dx0;
  double worst = 0.0;
  for (int t = 0; t < 60; ++t) {
    RandomQpOptions o;
    o.horizon_nodes = (t % 2 == 0) ? 5 : 20;
    makeRandomQp(rng, o, *qpd, dx0);
    auto qpf = std::make_unique<Data<float>>(castQp<float>(*qpd));
    const Eigen::Matrix<float, kNx, 1> dx0f = dx0.cast<float>();
    // Reference: the float QP exactly, solved in double.
    *qpd = castQp<double>(*qpf);
    const Eigen::Matrix<double, kNx, 1> dx0r = dx0f.cast<double>();
    solver->resetWorkingSet();
    ASSERT_EQ(solver->prepare(*qpf), Status::kOk);
    ASSERT_EQ(solver->solve(*qpf, dx0f, *sol), Status::kOk) << t;
    const WorkingSet ws = reportedWorkingSet(*solver, o.horizon_nodes);
    // Float may pick a different (equally optimal up to its tolerance) set near degeneracy:
    // the reference uses the double solver's set, certified by the dense check.
    auto solver_d = std::make_unique<Solver<double>>();
    auto sol_d = std::make_unique<Solution<double>>();
    ASSERT_EQ(solver_d->prepare(*qpd), Status::kOk);
    ASSERT_EQ(solver_d->solve(*qpd, dx0r, *sol_d), Status::kOk);
    const WorkingSet wsd = reportedWorkingSet(*solver_d, o.horizon_nodes);
    const DenseSolution d = denseKktSolve(*qpd, dx0r, wsd);
    ASSERT_EQ(checkKkt(*qpd, wsd, d, 1e-9), "");
    double scale = 1.0;
    const double diff = maxDifference(*sol, d, o.horizon_nodes, scale);
    worst = std::max(worst, diff / scale);
    EXPECT_LE(diff, 2e-3 * scale) << "float QP " << t;
    (void)ws;
  }
  RecordProperty("worst_relative_error", std::to_string(worst));
}

// Random QPs whose A_i have the quadrotor pattern of ocp_qp.hpp (A e_p = e_p,
// A e_v = dt e_p + e_v, attitude columns dense), marked kQuadrotor: the structured Riccati
// products must give the dense KKT answer, and the same answer as the unmarked (dense) QP.
constexpr int kPos = qp_detail::QuadrotorLayout::kPos;
constexpr int kQuat = qp_detail::QuadrotorLayout::kQuat;
constexpr int kVel = qp_detail::QuadrotorLayout::kVel;

void imposeQuadrotorPattern(std::mt19937& rng, Data<double>& qp) {
  std::uniform_real_distribution<double> ud(0.05, 0.2);
  for (int i = 0; i < qp.horizon_nodes; ++i) {
    Eigen::Matrix<double, kNx, kNx>& A = qp.A[i];
    const double dt = ud(rng);
    A.middleCols<3>(kPos).setZero();
    A.middleCols<3>(kVel).setZero();
    for (int k = 0; k < 3; ++k) {
      A(kPos + k, kPos + k) = 1.0;
      A(kPos + k, kVel + k) = dt;
      A(kVel + k, kVel + k) = 1.0;
    }
  }
  qp.dynamics_structure = DynamicsStructure::kQuadrotor;
}

TEST(RiccatiQp, QuadrotorStructuredDynamicsMatchDenseKktAndTheDensePath) {
  std::mt19937 rng(777);
  auto solver = std::make_unique<Solver<double>>();
  auto dense_solver = std::make_unique<Solver<double>>();
  auto qp = std::make_unique<Data<double>>();
  auto dense_qp = std::make_unique<Data<double>>();
  auto sol = std::make_unique<Solution<double>>();
  auto dense_sol = std::make_unique<Solution<double>>();
  Eigen::Matrix<double, kNx, 1> dx0;
  ActiveCounts counts;
  double worst = 0.0;
  for (int t = 0; t < 60; ++t) {
    RandomQpOptions o;
    o.horizon_nodes = (t % 3 == 0) ? 20 : 6;
    o.psd_q = (t % 2 == 0);
    o.dx0_scale = 0.5;
    makeRandomQp(rng, o, *qp, dx0);
    imposeQuadrotorPattern(rng, *qp);
    solver->resetWorkingSet();
    const std::string label = "structured QP " + std::to_string(t);
    expectMatchesDense(*solver, *qp, dx0, counts, label.c_str());
    if (HasFatalFailure()) return;
    // The same QP through the dense products (flag off): equal to round-off.
    *dense_qp = *qp;
    dense_qp->dynamics_structure = DynamicsStructure::kDense;
    solver->resetWorkingSet();
    dense_solver->resetWorkingSet();
    ASSERT_EQ(solver->prepare(*qp), Status::kOk);
    ASSERT_EQ(solver->solve(*qp, dx0, *sol), Status::kOk);
    ASSERT_EQ(dense_solver->prepare(*dense_qp), Status::kOk);
    ASSERT_EQ(dense_solver->solve(*dense_qp, dx0, *dense_sol), Status::kOk);
    double scale = 1.0, diff = 0.0;
    for (int i = 0; i < o.horizon_nodes; ++i) {
      diff = std::max(diff, (sol->du[i] - dense_sol->du[i]).lpNorm<Eigen::Infinity>());
      scale = std::max(scale, dense_sol->du[i].lpNorm<Eigen::Infinity>());
    }
    worst = std::max(worst, diff / scale);
  }
  EXPECT_LT(worst, 1e-10);
  EXPECT_GT(counts.input_active, 100);
  EXPECT_GT(counts.input_free, 100);
}

TEST(RiccatiQp, QuadrotorFlagOnADenseAIsAnInvalidArgument) {
  std::mt19937 rng(778);
  auto solver = std::make_unique<Solver<double>>();
  auto qp = std::make_unique<Data<double>>();
  Eigen::Matrix<double, kNx, 1> dx0;
  makeRandomQp(rng, RandomQpOptions{}, *qp, dx0);
  imposeQuadrotorPattern(rng, *qp);
  ASSERT_EQ(solver->prepare(*qp), Status::kOk);
  qp->A[7](kQuat + 1, kVel + 2) = 1e-3;  // q depending on v: outside the pattern
  EXPECT_EQ(solver->prepare(*qp), Status::kInvalidArgument);
  qp->A[7](kQuat + 1, kVel + 2) = 0.0;
  qp->A[3](kPos, kVel + 1) = 0.1;  // off the diagonal of the p-v block
  EXPECT_EQ(solver->prepare(*qp), Status::kInvalidArgument);
}

}  // namespace
}  // namespace pampc
