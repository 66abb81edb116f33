// SqpRti's linearisation and iteration logic, checked with a TEST-ONLY dense QP solver
// (tests/solver/dense_qp.hpp), independent of the product's Riccati QP:
// QP blocks vs the integrator and a dense J'WJ, convergence of the full SQP, status and
// fallback semantics with injected QP faults.
#include <gtest/gtest.h>

#include <limits>
#include <memory>

#include "firmware/solver/sqp_rti.hpp"
#include "tests/solver/dense_qp.hpp"
#include "tests/solver/sqp_test_support.hpp"

namespace pampc {
namespace {

constexpr int kN = 20;
using Ocp = test::TestQuadOcp<double, kN>;
using Qp = test::DenseTestQp<double, kNx, kNu, Ocp::kNsb, kN>;
using Solver = SqpRti<Ocp, Qp>;
using State = Vec<double, kNx>;
using Input = Vec<double, kNu>;

TEST(SqpRtiLinearisation, QpBlocksMatchIntegratorAndDenseGaussNewton) {
  Ocp ocp;
  ocp.setPerceptionWeight(20.0);
  ocp.setAllReferences(test::hoverState<double>({2, 0, 1}), test::hoverInput<double>());
  auto sqp = std::make_unique<Solver>();
  State x0 = test::hoverState<double>({0, 0.3, 1.2}, 0.2);
  x0.segment<3>(sx::kVel) << 0.5, -0.2, 0.1;
  ASSERT_EQ(sqp->initialise(ocp, x0, Input(10.5, 0.3, -0.2, 0.1)), Status::kOk);
  ASSERT_EQ(sqp->prepare(ocp), Status::kOk);
  const auto& d = sqp->qpData();
  EXPECT_EQ(d.horizon_nodes, kN);
  for (int i = 0; i < kN; ++i) {
    State xn;
    Mat<double, kNx, kNx> A;
    Mat<double, kNx, kNu> B;
    Rk4Integrator<Ocp>::simulateWithSensitivities(ocp, sqp->state(i), sqp->input(i), xn, A, B);
    EXPECT_LT((d.A[i] - A).norm(), 1e-14);
    EXPECT_LT((d.B[i] - B).norm(), 1e-14);
    EXPECT_LT((d.b[i] - (xn - sqp->state(i + 1))).norm(), 1e-14);
    // dense Gauss-Newton
    Vec<double, Ocp::kNy> r, w;
    Mat<double, Ocp::kNy, kNx> rx;
    Mat<double, Ocp::kNy, kNu> ru;
    ocp.stageResidual(i, sqp->state(i), sqp->input(i), r, rx, ru);
    ocp.stageWeight(i, w);
    Mat<double, Ocp::kNy, kNx + kNu> J;
    J << rx, ru;
    const Mat<double, kNx + kNu, kNx + kNu> H = J.transpose() * w.asDiagonal() * J;
    const Vec<double, kNx + kNu> g = J.transpose() * w.asDiagonal() * r;
    EXPECT_LT((d.Q[i] - H.topLeftCorner<kNx, kNx>()).norm(), 1e-10 * H.norm());
    EXPECT_LT((d.S_ux[i] - H.bottomLeftCorner<kNu, kNx>()).norm(), 1e-10 * H.norm());
    EXPECT_LT((d.R[i] - H.bottomRightCorner<kNu, kNu>()).norm(), 1e-10 * H.norm());
    EXPECT_LT((d.q[i] - g.head<kNx>()).norm(), 1e-10 * (1 + g.norm()));
    EXPECT_LT((d.r[i] - g.tail<kNu>()).norm(), 1e-10 * (1 + g.norm()));
    EXPECT_GT(H.diagonal().head(kNx).minCoeff(), 0.0);
    // bounds shifted to steps
    Input lb, ub;
    ocp.inputBounds(i, lb, ub);
    EXPECT_LT((d.du_lb[i] - (lb - sqp->input(i))).norm(), 1e-14);
    EXPECT_LT((d.du_ub[i] - (ub - sqp->input(i))).norm(), 1e-14);
    for (int k = 0; k < Ocp::kNsb; ++k) {
      EXPECT_EQ(d.soft_index[k], sx::kVel + k);
      EXPECT_NEAR(d.xs_ub[i][k], 6.0 - sqp->state(i)[sx::kVel + k], 1e-14);
      EXPECT_NEAR(d.xs_lb[i][k], -6.0 - sqp->state(i)[sx::kVel + k], 1e-14);
    }
  }
  // the perception rows contribute off-diagonal position/attitude coupling
  EXPECT_GT(std::abs(d.Q[0](sx::kPos + 1, sx::kQuat + 3)), 0.0);
}

TEST(SqpRtiLinearisation, InitialisationIsAForwardSimulationOfTheHoverInput) {
  Ocp ocp;
  auto sqp = std::make_unique<Solver>();
  State x0 = test::hoverState<double>({0, 0, 1});
  x0[sx::kVel] = 1.0;
  ASSERT_EQ(sqp->initialise(ocp, x0, test::hoverInput<double>()), Status::kOk);
  for (int i = 0; i <= kN; ++i) {
    EXPECT_NEAR(sqp->state(i)[sx::kPos], 0.1 * i, 1e-12);  // constant velocity, hover thrust
    EXPECT_NEAR(sqp->state(i)[sx::kPos + 2], 1.0, 1e-12);
  }
}

TEST(SqpRtiLinearisation, FullSqpConvergesAndSatisfiesDynamicsAndBounds) {
  Ocp ocp;
  ocp.setPerceptionWeight(20.0);
  ocp.setAllReferences(test::hoverState<double>({2, 0, 1}), test::hoverInput<double>());
  auto sqp = std::make_unique<Solver>();
  const State x0 = test::hoverState<double>({0, 0, 1});
  ASSERT_EQ(sqp->initialise(ocp, x0, test::hoverInput<double>()), Status::kOk);
  ASSERT_EQ(sqp->solveToConvergence(ocp, x0, 50, 1e-10), Status::kOk);
  EXPECT_LT(sqp->lastSqpIterations(), 30);
  for (int i = 0; i < kN; ++i) {
    State xn;
    Rk4Integrator<Ocp>::simulate(ocp, sqp->state(i), sqp->input(i), xn);
    EXPECT_LT((xn - sqp->state(i + 1)).norm(), 1e-8) << "defect at node " << i;
    Input lb, ub;
    ocp.inputBounds(i, lb, ub);
    EXPECT_TRUE(((sqp->input(i) - lb).array() >= -1e-9).all());
    EXPECT_TRUE(((ub - sqp->input(i)).array() >= -1e-9).all());
  }
  EXPECT_LT((sqp->state(0) - x0).norm(), 1e-12);
  EXPECT_GT(sqp->state(kN)[sx::kPos], 1.0);  // moved towards the reference
  // a 2 m jump with these weights saturates the body rates at the start
  EXPECT_NEAR(std::abs(sqp->input(0)[su::kRate + 1]), 6.0, 1e-6);
}

TEST(SqpRtiStatus, NonFiniteEstimateIsRefusedAndLeavesTrajectoriesUntouched) {
  Ocp ocp;
  ocp.setAllReferences(test::hoverState<double>({2, 0, 1}), test::hoverInput<double>());
  auto sqp = std::make_unique<Solver>();
  State x0 = test::hoverState<double>({0, 0, 1});
  ASSERT_EQ(sqp->initialise(ocp, x0, test::hoverInput<double>()), Status::kOk);
  ASSERT_EQ(sqp->prepare(ocp), Status::kOk);
  ASSERT_EQ(sqp->feedback(ocp, x0), Status::kOk);
  sqp->shift(ocp);
  ASSERT_EQ(sqp->prepare(ocp), Status::kOk);
  std::array<State, kN + 1> xs;
  for (int i = 0; i <= kN; ++i) xs[i] = sqp->state(i);
  State bad = x0;
  bad[sx::kPos + 1] = std::numeric_limits<double>::quiet_NaN();
  EXPECT_EQ(sqp->feedback(ocp, bad), Status::kNonFiniteInput);
  bad[sx::kPos + 1] = std::numeric_limits<double>::infinity();
  EXPECT_EQ(sqp->feedback(ocp, bad), Status::kNonFiniteInput);
  for (int i = 0; i <= kN; ++i) EXPECT_EQ(sqp->state(i), xs[i]);
  EXPECT_EQ(sqp->solveToConvergence(ocp, bad, 5, 1e-8), Status::kNonFiniteInput);
  // the prepared QP is still valid: a finite estimate goes through
  EXPECT_EQ(sqp->feedback(ocp, x0), Status::kOk);
}

TEST(SqpRtiStatus, QpFailureKeepsPreviousTrajectoriesAndColdStartsTheNextQp) {
  Ocp ocp;
  ocp.setAllReferences(test::hoverState<double>({2, 0, 1}), test::hoverInput<double>());
  auto sqp = std::make_unique<Solver>();
  const State x0 = test::hoverState<double>({0, 0, 1});
  ASSERT_EQ(sqp->initialise(ocp, x0, test::hoverInput<double>()), Status::kOk);
  ASSERT_EQ(sqp->prepare(ocp), Status::kOk);
  ASSERT_EQ(sqp->feedback(ocp, x0), Status::kOk);
  std::array<State, kN + 1> xs;
  std::array<Input, kN> us;
  auto snapshot = [&] {
    for (int i = 0; i <= kN; ++i) xs[i] = sqp->state(i);
    for (int i = 0; i < kN; ++i) us[i] = sqp->input(i);
  };
  auto unchanged = [&] {
    for (int i = 0; i <= kN; ++i)
      if (sqp->state(i) != xs[i]) return false;
    for (int i = 0; i < kN; ++i)
      if (sqp->input(i) != us[i]) return false;
    return true;
  };
  snapshot();
  const State x1 = test::hoverState<double>({0.1, 0, 1});
  for (Status fault : {Status::kNotPositiveDefinite, Status::kNonFiniteResult}) {
    ASSERT_EQ(sqp->prepare(ocp), Status::kOk);
    sqp->qp().force_solve_status = fault;
    const int resets = sqp->qp().resets;
    EXPECT_EQ(sqp->feedback(ocp, x1), fault);
    EXPECT_TRUE(unchanged());
    EXPECT_EQ(sqp->qp().resets, resets + 1);
    sqp->qp().force_solve_status = Status::kOk;
  }
  // a NaN inside the QP's solution: refused, trajectories intact, next QP cold
  ASSERT_EQ(sqp->prepare(ocp), Status::kOk);
  sqp->qp().force_nan_solution = true;
  int resets = sqp->qp().resets;
  EXPECT_EQ(sqp->feedback(ocp, x1), Status::kNonFiniteResult);
  EXPECT_TRUE(unchanged());
  EXPECT_EQ(sqp->qp().resets, resets + 1);
  sqp->qp().force_nan_solution = false;
  // a failed QP preparation: feedback reports it and does nothing
  sqp->qp().force_prepare_status = Status::kNotPositiveDefinite;
  resets = sqp->qp().resets;
  EXPECT_EQ(sqp->prepare(ocp), Status::kNotPositiveDefinite);
  EXPECT_EQ(sqp->qp().resets, resets + 1);
  EXPECT_EQ(sqp->feedback(ocp, x1), Status::kNotPositiveDefinite);
  EXPECT_TRUE(unchanged());
  sqp->qp().force_prepare_status = Status::kOk;
  // max-iterations is usable: the step is applied
  ASSERT_EQ(sqp->prepare(ocp), Status::kOk);
  sqp->qp().force_solve_status = Status::kMaxIterations;
  EXPECT_EQ(sqp->feedback(ocp, x1), Status::kMaxIterations);
  sqp->qp().force_solve_status = Status::kOk;
  ASSERT_EQ(sqp->prepare(ocp), Status::kOk);
  EXPECT_EQ(sqp->feedback(ocp, x1), Status::kOk);
  EXPECT_FALSE(unchanged());
  EXPECT_LT((sqp->state(0) - x1).norm(), 1e-12);
}

TEST(SqpRtiStatus, CallsBeforeInitialisationAndBadHorizonsAreRefused) {
  Ocp ocp;
  auto sqp = std::make_unique<Solver>();
  const State x0 = test::hoverState<double>({0, 0, 1});
  EXPECT_EQ(sqp->prepare(ocp), Status::kNotInitialised);
  EXPECT_EQ(sqp->feedback(ocp, x0), Status::kNotInitialised);
  State bad = x0;
  bad[0] = std::numeric_limits<double>::quiet_NaN();
  EXPECT_EQ(sqp->initialise(ocp, bad, test::hoverInput<double>()), Status::kNonFiniteInput);
  ASSERT_EQ(sqp->initialise(ocp, x0, test::hoverInput<double>()), Status::kOk);
  // feedback without a prepare in between is refused (the linearisation would be stale)
  ASSERT_EQ(sqp->prepare(ocp), Status::kOk);
  ASSERT_EQ(sqp->feedback(ocp, x0), Status::kOk);
  EXPECT_EQ(sqp->feedback(ocp, x0), Status::kNotInitialised);
}

TEST(SqpRtiHorizon, ShorterAndLongerRuntimeHorizonsAreAdopted) {
  Ocp ocp;
  ocp.setAllReferences(test::hoverState<double>({1, 0, 1}), test::hoverInput<double>());
  auto sqp = std::make_unique<Solver>();
  const State x0 = test::hoverState<double>({0, 0, 1});
  ASSERT_TRUE(ocp.setHorizon(10, 0.1));
  ASSERT_EQ(sqp->initialise(ocp, x0, test::hoverInput<double>()), Status::kOk);
  ASSERT_EQ(sqp->solveToConvergence(ocp, x0, 50, 1e-9), Status::kOk);
  ASSERT_TRUE(ocp.setHorizon(20, 0.05));
  ASSERT_EQ(sqp->solveToConvergence(ocp, x0, 50, 1e-9), Status::kOk);
  EXPECT_EQ(sqp->horizonNodes(), 20);
  EXPECT_EQ(sqp->qpData().horizon_nodes, 20);
  for (int i = 0; i < 20; ++i) {
    State xn;
    Rk4Integrator<Ocp>::simulate(ocp, sqp->state(i), sqp->input(i), xn);
    EXPECT_LT((xn - sqp->state(i + 1)).norm(), 1e-7);
  }
}

TEST(SqpRtiShift, ShiftDropsNodeZeroAndSimulatesTheLastInput) {
  Ocp ocp;
  ocp.setAllReferences(test::hoverState<double>({2, 0, 1}), test::hoverInput<double>());
  auto sqp = std::make_unique<Solver>();
  const State x0 = test::hoverState<double>({0, 0, 1});
  ASSERT_EQ(sqp->initialise(ocp, x0, test::hoverInput<double>()), Status::kOk);
  ASSERT_EQ(sqp->solveToConvergence(ocp, x0, 50, 1e-10), Status::kOk);
  std::array<State, kN + 1> xs;
  std::array<Input, kN> us;
  for (int i = 0; i <= kN; ++i) xs[i] = sqp->state(i);
  for (int i = 0; i < kN; ++i) us[i] = sqp->input(i);
  const int shifts = sqp->qp().shifts;
  sqp->shift(ocp);
  EXPECT_EQ(sqp->qp().shifts, shifts + 1);
  for (int i = 0; i < kN; ++i) EXPECT_EQ(sqp->state(i), xs[i + 1]);
  for (int i = 0; i + 1 < kN; ++i) EXPECT_EQ(sqp->input(i), us[i + 1]);
  EXPECT_EQ(sqp->input(kN - 1), us[kN - 1]);
  State xn;
  Rk4Integrator<Ocp>::simulate(ocp, xs[kN], us[kN - 1], xn);
  EXPECT_LT((sqp->state(kN) - xn).norm(), 1e-15);
}

}  // namespace
}  // namespace pampc
