// RiccatiQpSolver: warm start, fallback and cap behaviour, bad inputs.
#include "tests/qp/qp_test_problems.hpp"  // first: it lifts EIGEN_NO_MALLOC for this file

#include <gtest/gtest.h>

#include <cstring>
#include <memory>

#include "firmware/solver/riccati_qp_instances.hpp"

namespace pampc {
namespace {

using namespace qptest;
using Solver = RiccatiQpSolver<double, kNx, kNu, kNsb, kNmax>;
using Vx = Eigen::Matrix<double, kNx, 1>;

WorkingSet reportedWorkingSet(const Solver& solver, int N) {
  WorkingSet ws;
  for (int i = 0; i < N; ++i)
    for (int j = 0; j < kNu; ++j) ws.u[i][j] = solver.inputWorkingSet(i, j);
  for (int i = 0; i <= N; ++i)
    for (int k = 0; k < kNsb; ++k) ws.s[i][k] = solver.softWorkingSet(i, k);
  return ws;
}

double maxDiff(const Solution<double>& a, const Solution<double>& b, int N) {
  double d = 0.0;
  for (int i = 0; i <= N; ++i) d = std::max({d, (a.dx[i] - b.dx[i]).lpNorm<Eigen::Infinity>(),
                                             (a.lam[i] - b.lam[i]).lpNorm<Eigen::Infinity>()});
  for (int i = 0; i < N; ++i) d = std::max({d, (a.du[i] - b.du[i]).lpNorm<Eigen::Infinity>(),
                                            (a.mu_u[i] - b.mu_u[i]).lpNorm<Eigen::Infinity>()});
  return d;
}

// Time-invariant MPC-like QP (same stage data at every node) so that a shift is meaningful.
void makeTimeInvariantQp(std::mt19937& rng, Data<double>& qp, Vx& dx0) {
  RandomQpOptions o;
  o.horizon_nodes = 20;
  o.infinite_bound_probability = 0.0;
  makeRandomQp(rng, o, qp, dx0);
  for (int i = 1; i < kNmax; ++i) {
    qp.A[i] = qp.A[0];
    qp.B[i] = qp.B[0];
    qp.b[i] = qp.b[0];
    qp.Q[i] = qp.Q[0];
    qp.S_ux[i] = qp.S_ux[0];
    qp.R[i] = qp.R[0];
    qp.q[i] = qp.q[0];
    qp.r[i] = qp.r[0];
    qp.du_lb[i] = qp.du_lb[0];
    qp.du_ub[i] = qp.du_ub[0];
  }
  for (int i = 0; i <= kNmax; ++i) {
    qp.xs_lb[i] = qp.xs_lb[0];
    qp.xs_ub[i] = qp.xs_ub[0];
  }
  // Contractive dynamics keep the shifted problem close to the old one.
  // (spectral norm by power iteration on A'A)
  Vx v = Vx::Ones();
  for (int it = 0; it < 100; ++it) v = (qp.A[0].transpose() * (qp.A[0] * v)).normalized();
  const double norm = (qp.A[0] * v).norm();
  qp.A[0] *= 0.95 / std::max(1.0, norm);
  for (int i = 1; i < kNmax; ++i) qp.A[i] = qp.A[0];
}

TEST(RiccatiQp, ShiftedWorkingSetNeedsFewerFactorisationsAndGivesTheColdAnswer) {
  std::mt19937 rng(31);
  auto qp = std::make_unique<Data<double>>();
  auto warm = std::make_unique<Solver>();
  auto cold = std::make_unique<Solver>();
  auto sol_w = std::make_unique<Solution<double>>();
  auto sol_c = std::make_unique<Solution<double>>();
  std::normal_distribution<double> nd(0.0, 1.0);
  Vx dx0;
  makeTimeInvariantQp(rng, *qp, dx0);
  ASSERT_EQ(warm->prepare(*qp), Status::kOk);
  ASSERT_EQ(warm->solve(*qp, dx0, *sol_w), Status::kOk);
  long warm_stages = 0, cold_stages = 0;
  int ticks_with_active_bounds = 0;
  for (int tick = 0; tick < 10; ++tick) {
    // Next tick: start from the predicted node 1, slightly perturbed data.
    Vx next = sol_w->dx[1];
    for (int r = 0; r < kNx; ++r) next(r) += 1e-3 * nd(rng);
    for (int i = 0; i <= kNmax; ++i)
      for (int r = 0; r < kNx; ++r) qp->q[i](r) += 1e-3 * nd(rng);
    warm->shiftWorkingSet();
    warm->resetCounters();
    ASSERT_EQ(warm->prepare(*qp), Status::kOk);
    ASSERT_EQ(warm->solve(*qp, next, *sol_w), Status::kOk);
    warm_stages += warm->counters().stage_factorisations;
    cold->resetWorkingSet();
    cold->resetCounters();
    ASSERT_EQ(cold->prepare(*qp), Status::kOk);
    ASSERT_EQ(cold->solve(*qp, next, *sol_c), Status::kOk);
    cold_stages += cold->counters().stage_factorisations;
    EXPECT_LE(maxDiff(*sol_w, *sol_c, 20), 1e-9) << "tick " << tick;
    const WorkingSet ws = reportedWorkingSet(*cold, 20);
    int active = 0;
    for (int i = 0; i < 20; ++i)
      for (int j = 0; j < kNu; ++j) active += ws.u[i][j] != 0;
    ticks_with_active_bounds += active > 0;
  }
  EXPECT_EQ(ticks_with_active_bounds, 10);
  EXPECT_LT(warm_stages, cold_stages);
  RecordProperty("warm_stage_factorisations", std::to_string(warm_stages));
  RecordProperty("cold_stage_factorisations", std::to_string(cold_stages));
}

TEST(RiccatiQp, ResolvingTheSameQpAfterPrepareNeedsNoRefactorisation) {
  std::mt19937 rng(5);
  auto qp = std::make_unique<Data<double>>();
  auto solver = std::make_unique<Solver>();
  auto sol = std::make_unique<Solution<double>>();
  Vx dx0;
  makeRandomQp(rng, RandomQpOptions{}, *qp, dx0);
  ASSERT_EQ(solver->prepare(*qp), Status::kOk);
  ASSERT_EQ(solver->solve(*qp, dx0, *sol), Status::kOk);
  ASSERT_GT(solver->counters().last_active_set_iterations, 0);
  // Same working set predicted: prepare factorises for it, solve only substitutes.
  solver->resetCounters();
  ASSERT_EQ(solver->prepare(*qp), Status::kOk);
  ASSERT_EQ(solver->solve(*qp, dx0, *sol), Status::kOk);
  EXPECT_EQ(solver->counters().factorisations, 1);  // the one of prepare()
  EXPECT_EQ(solver->counters().last_active_set_iterations, 0);
}

void expectMatchesDenseAfterSolve(const Solver& solver, const Data<double>& qp, const Vx& dx0,
                                  const Solution<double>& sol) {
  const WorkingSet ws = reportedWorkingSet(solver, qp.horizon_nodes);
  const DenseSolution d = denseKktSolve(qp, dx0, ws);
  ASSERT_EQ(checkKkt(qp, ws, d, 1e-9), "");
  for (int i = 0; i < qp.horizon_nodes; ++i)
    EXPECT_LE((sol.du[i] - d.du[i]).lpNorm<Eigen::Infinity>(), 1e-8) << i;
}

TEST(RiccatiQp, InteriorPointFallbackGivesTheExactOptimum) {
  std::mt19937 rng(77);
  auto qp = std::make_unique<Data<double>>();
  auto solver = std::make_unique<Solver>();
  auto sol = std::make_unique<Solution<double>>();
  Vx dx0;
  int fallbacks = 0;
  for (int t = 0; t < 10; ++t) {
    RandomQpOptions o;
    o.dx0_scale = 4.0;  // many active bounds: one active-set step cannot be enough
    makeRandomQp(rng, o, *qp, dx0);
    solver->settings.max_iterations = 1;
    solver->resetWorkingSet();
    ASSERT_EQ(solver->prepare(*qp), Status::kOk);
    ASSERT_EQ(solver->solve(*qp, dx0, *sol), Status::kOk);
    fallbacks += solver->counters().last_used_fallback;
    expectMatchesDenseAfterSolve(*solver, *qp, dx0, *sol);
  }
  EXPECT_GE(fallbacks, 8);
}

TEST(RiccatiQp, InteriorPointMethodAloneGivesTheExactOptimum) {
  std::mt19937 rng(78);
  auto qp = std::make_unique<Data<double>>();
  auto solver = std::make_unique<Solver>();
  auto sol = std::make_unique<Solution<double>>();
  Vx dx0;
  solver->settings.method = QpMethod::kInteriorPoint;
  for (int t = 0; t < 10; ++t) {
    makeRandomQp(rng, RandomQpOptions{}, *qp, dx0);
    ASSERT_EQ(solver->prepare(*qp), Status::kOk);
    ASSERT_EQ(solver->solve(*qp, dx0, *sol), Status::kOk);
    EXPECT_GT(solver->counters().last_ipm_iterations, 3);
    expectMatchesDenseAfterSolve(*solver, *qp, dx0, *sol);
  }
}

TEST(RiccatiQp, IterationCapWithoutFallbackReturnsAFeasibleConsistentIterate) {
  std::mt19937 rng(79);
  auto qp = std::make_unique<Data<double>>();
  auto solver = std::make_unique<Solver>();
  auto sol = std::make_unique<Solution<double>>();
  Vx dx0;
  RandomQpOptions o;
  o.dx0_scale = 4.0;
  makeRandomQp(rng, o, *qp, dx0);
  solver->settings.max_iterations = 1;
  solver->settings.fallback_to_interior_point = false;
  ASSERT_EQ(solver->prepare(*qp), Status::kOk);
  ASSERT_EQ(solver->solve(*qp, dx0, *sol), Status::kMaxIterations);
  EXPECT_LE((sol->dx[0] - dx0).lpNorm<Eigen::Infinity>(), 0.0);
  for (int i = 0; i < o.horizon_nodes; ++i) {
    for (int j = 0; j < kNu; ++j) {
      EXPECT_GE(sol->du[i](j), qp->du_lb[i](j));
      EXPECT_LE(sol->du[i](j), qp->du_ub[i](j));
    }
    const Vx next = qp->A[i] * sol->dx[i] + qp->B[i] * sol->du[i] + qp->b[i];
    EXPECT_LE((sol->dx[i + 1] - next).lpNorm<Eigen::Infinity>(), 1e-12);
  }
}

// A solution object filled with a recognisable pattern, to prove it is left untouched.
void fillPattern(Solution<double>& s) { std::memset(static_cast<void*>(&s), 0x5a, sizeof(s)); }
bool hasPattern(const Solution<double>& s) {
  const auto* p = reinterpret_cast<const unsigned char*>(&s);
  for (size_t i = 0; i < sizeof(s); ++i)
    if (p[i] != 0x5a) return false;
  return true;
}

class RiccatiQpBadInput : public ::testing::Test {
 protected:
  void SetUp() override {
    std::mt19937 rng(3);
    makeRandomQp(rng, RandomQpOptions{}, *qp, dx0);
    fillPattern(*sol);
  }
  std::unique_ptr<Data<double>> qp = std::make_unique<Data<double>>();
  std::unique_ptr<Solver> solver = std::make_unique<Solver>();
  std::unique_ptr<Solution<double>> sol = std::make_unique<Solution<double>>();
  Vx dx0;
};

TEST_F(RiccatiQpBadInput, NanInTheDynamicsIsRejectedAsNonFiniteInput) {
  qp->A[3](2, 5) = std::numeric_limits<double>::quiet_NaN();
  EXPECT_EQ(solver->prepare(*qp), Status::kNonFiniteInput);
  EXPECT_EQ(solver->solve(*qp, dx0, *sol), Status::kNotInitialised);
  EXPECT_TRUE(hasPattern(*sol));
}

TEST_F(RiccatiQpBadInput, NanInTheGradientOrABoundIsRejectedAsNonFiniteInput) {
  qp->r[7](1) = std::numeric_limits<double>::quiet_NaN();
  EXPECT_EQ(solver->prepare(*qp), Status::kNonFiniteInput);
  qp->r[7](1) = 0.0;
  qp->du_ub[2](0) = std::numeric_limits<double>::quiet_NaN();
  EXPECT_EQ(solver->prepare(*qp), Status::kNonFiniteInput);
  qp->du_ub[2](0) = 1.0;
  qp->xs_lb[20](2) = std::numeric_limits<double>::quiet_NaN();
  EXPECT_EQ(solver->prepare(*qp), Status::kNonFiniteInput);
  EXPECT_TRUE(hasPattern(*sol));
}

TEST_F(RiccatiQpBadInput, NanInTheInitialStateIsRejectedAndTheSolutionUntouched) {
  ASSERT_EQ(solver->prepare(*qp), Status::kOk);
  Vx bad = dx0;
  bad(4) = std::numeric_limits<double>::infinity();
  EXPECT_EQ(solver->solve(*qp, bad, *sol), Status::kNonFiniteInput);
  bad(4) = std::numeric_limits<double>::quiet_NaN();
  EXPECT_EQ(solver->solve(*qp, bad, *sol), Status::kNonFiniteInput);
  EXPECT_TRUE(hasPattern(*sol));
  // The prepared factorisation survives a rejected call.
  EXPECT_EQ(solver->solve(*qp, dx0, *sol), Status::kOk);
  EXPECT_TRUE(sol->du[0].allFinite());
}

TEST_F(RiccatiQpBadInput, CrossedInputBoundsAreAnInvalidArgument) {
  qp->du_lb[5](2) = 1.0;
  qp->du_ub[5](2) = 0.5;
  EXPECT_EQ(solver->prepare(*qp), Status::kInvalidArgument);
  EXPECT_EQ(solver->solve(*qp, dx0, *sol), Status::kNotInitialised);
  EXPECT_TRUE(hasPattern(*sol));
}

// The Riccati step reads only the lower triangles of Q and R: one asymmetric beyond rounding
// would stand for a different QP without a word, so prepare() refuses it.
TEST_F(RiccatiQpBadInput, AsymmetricStateOrInputHessianIsAnInvalidArgument) {
  ASSERT_EQ(solver->prepare(*qp), Status::kOk);  // the random QP: symmetric up to rounding
  qp->Q[6](1, 4) += 1e-9;
  EXPECT_EQ(solver->prepare(*qp), Status::kInvalidArgument);
  EXPECT_EQ(solver->solve(*qp, dx0, *sol), Status::kNotInitialised);
  qp->Q[6](4, 1) = qp->Q[6](1, 4);
  ASSERT_EQ(solver->prepare(*qp), Status::kOk);
  qp->Q[qp->horizon_nodes](0, 9) += 1.0;  // the terminal Q too
  EXPECT_EQ(solver->prepare(*qp), Status::kInvalidArgument);
  qp->Q[qp->horizon_nodes](9, 0) = qp->Q[qp->horizon_nodes](0, 9);
  qp->R[2](3, 0) -= 0.5;
  EXPECT_EQ(solver->prepare(*qp), Status::kInvalidArgument);
  EXPECT_TRUE(hasPattern(*sol));
}

TEST_F(RiccatiQpBadInput, HorizonBeyondCapacityIsAnInvalidArgument) {
  qp->horizon_nodes = kNmax + 1;
  EXPECT_EQ(solver->prepare(*qp), Status::kInvalidArgument);
  qp->horizon_nodes = 0;
  EXPECT_EQ(solver->prepare(*qp), Status::kInvalidArgument);
}

TEST_F(RiccatiQpBadInput, IndefiniteInputHessianIsNotPositiveDefinite) {
  qp->R[4] = -10.0 * Eigen::Matrix4d::Identity();
  qp->S_ux[4].setZero();
  qp->B[4] *= 0.01;
  EXPECT_EQ(solver->prepare(*qp), Status::kNotPositiveDefinite);
  EXPECT_EQ(solver->solve(*qp, dx0, *sol), Status::kNotInitialised);
  EXPECT_TRUE(hasPattern(*sol));
  solver->settings.method = QpMethod::kInteriorPoint;
  ASSERT_EQ(solver->prepare(*qp), Status::kOk);  // nothing factorised ahead by the IPM
  EXPECT_EQ(solver->solve(*qp, dx0, *sol), Status::kNotPositiveDefinite);
  EXPECT_TRUE(hasPattern(*sol));
}

TEST_F(RiccatiQpBadInput, InfiniteBoundsAreNeverActive) {
  for (int i = 0; i < kNmax; ++i) {
    qp->du_lb[i].setConstant(-std::numeric_limits<double>::infinity());
    qp->du_ub[i].setConstant(std::numeric_limits<double>::infinity());
  }
  ASSERT_EQ(solver->prepare(*qp), Status::kOk);
  ASSERT_EQ(solver->solve(*qp, 100.0 * dx0, *sol), Status::kOk);
  for (int i = 0; i < kNmax; ++i)
    for (int j = 0; j < kNu; ++j) {
      EXPECT_EQ(solver->inputWorkingSet(i, j), 0);
      EXPECT_EQ(sol->mu_u[i](j), 0.0);
    }
}


TEST_F(RiccatiQpBadInput, CheckedDataPrepareSolvesLikePrepareAndStillValidatesBounds) {
  // prepareCheckedData (the SQP's path: it has checked the matrices itself) skips only the
  // finiteness pass over the matrices: same answer, same refusals of bounds and horizons.
  auto full = std::make_unique<Solver>();
  auto sol_full = std::make_unique<Solution<double>>();
  ASSERT_EQ(full->prepare(*qp), Status::kOk);
  ASSERT_EQ(full->solve(*qp, dx0, *sol_full), Status::kOk);
  ASSERT_EQ(solver->prepareCheckedData(*qp), Status::kOk);
  ASSERT_EQ(solver->solve(*qp, dx0, *sol), Status::kOk);
  EXPECT_EQ(maxDiff(*sol, *sol_full, qp->horizon_nodes), 0.0);

  const double ub_old = qp->du_ub[2](0), xs_lb_old = qp->xs_lb[20](2);
  qp->du_ub[2](0) = std::numeric_limits<double>::quiet_NaN();
  EXPECT_EQ(solver->prepareCheckedData(*qp), Status::kNonFiniteInput);
  qp->du_ub[2](0) = ub_old;
  qp->xs_lb[20](2) = std::numeric_limits<double>::quiet_NaN();
  EXPECT_EQ(solver->prepareCheckedData(*qp), Status::kNonFiniteInput);
  qp->xs_lb[20](2) = xs_lb_old;
  ASSERT_EQ(solver->prepareCheckedData(*qp), Status::kOk);
  qp->du_lb[5](2) = 2.0;
  qp->du_ub[5](2) = 1.5;
  EXPECT_EQ(solver->prepareCheckedData(*qp), Status::kInvalidArgument);
  EXPECT_EQ(solver->solve(*qp, dx0, *sol), Status::kNotInitialised);
  qp->horizon_nodes = kNmax + 1;
  EXPECT_EQ(solver->prepareCheckedData(*qp), Status::kInvalidArgument);
}

}  // namespace
}  // namespace pampc
