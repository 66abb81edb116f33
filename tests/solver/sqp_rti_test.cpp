// SqpRti on the PAMPC OCP with the product QP (RiccatiQpSolver): heap use, status and fallback
// semantics, the RTI in closed loop on the model, and the integrator on PampcOcp's Jacobians.
#include <gtest/gtest.h>

#include <limits>
#include <memory>
#include <random>

#include "firmware/solver/sqp_rti_instances.hpp"
#include "tests/support/allocation_counter.hpp"
#include "toolchain/timing/synthetic_scenario.hpp"
#include "tests/support/sanitizer.hpp"

namespace pampc {
namespace {

template <typename S>
using Ocp = PampcOcp<S, 40>;
template <typename S>
using Solver = SqpRti<Ocp<S>>;
template <typename S>
using Scenario = timing::SyntheticScenario<S, 40>;

TEST(SqpRtiPampc, PampcDynamicsHaveTheQuadrotorSparsityPatternTheIntegratorAssumes) {
  static_assert(DynamicsStructureOf<Ocp<double>>::value == DynamicsStructure::kQuadrotor,
                "PampcOcp must get the structured kernel");
  Ocp<double> ocp;
  std::mt19937 rng(1);
  std::uniform_real_distribution<double> d(-2, 2);
  for (int t = 0; t < 200; ++t) {
    Vec<double, kNx> x, xdot;
    for (int j = 0; j < kNx; ++j) x[j] = d(rng);
    Vec<double, kNu> u(d(rng) + 9.81, d(rng), d(rng), d(rng));
    Mat<double, kNx, kNx> fx;
    Mat<double, kNx, kNu> fu;
    ocp.dynamicsWithJacobians(x, u, xdot, fx, fu);
    ASSERT_TRUE(quadrotorPatternHolds(fx, fu));
    // structured sensitivities on PampcOcp equal the dense kernel's
    Vec<double, kNx> xa, xb;
    Mat<double, kNx, kNx> Aa, Ab;
    Mat<double, kNx, kNu> Ba, Bb;
    Rk4Integrator<Ocp<double>>::simulateWithSensitivities(ocp, x, u, 0.1, 2, xa, Aa, Ba);
    Rk4Integrator<Ocp<double>, DynamicsStructure::kDense>::simulateWithSensitivities(
        ocp, x, u, 0.1, 2, xb, Ab, Bb);
    EXPECT_LT((Aa - Ab).cwiseAbs().maxCoeff(), 1e-12 * (1 + Ab.cwiseAbs().maxCoeff()));
    EXPECT_LT((Ba - Bb).cwiseAbs().maxCoeff(), 1e-12 * (1 + Bb.cwiseAbs().maxCoeff()));
  }
}

template <typename S>
void runClosedLoop(timing::ReferenceKind kind, bool perception, double offset_m, int ticks,
                   Vec<S, kNx>& x_final, int& failures, Solver<S>& sqp, Ocp<S>& ocp) {
  Scenario<S> sc;
  sc.kind = kind;
  sc.period_s = 1e9;  // one jump only
  ASSERT_EQ(ocp.setHorizon(20, S(0.1)), Status::kOk);
  ASSERT_EQ(ocp.setPerceptionEnabled(perception), Status::kOk);
  Vec<S, kNx> x = sc.initialState();
  x[sx::kPos] -= S(offset_m - sc.jump_m);  // start offset_m behind the goal at jump_m
  sc.setReferences(ocp, 0.0);
  ASSERT_EQ(sqp.initialise(ocp, x, sc.referenceInput()), Status::kOk);
  ASSERT_TRUE(isUsable(sqp.solveToConvergence(ocp, x, 30, S(1e-4))));
  failures = 0;
  for (int k = 0; k < ticks; ++k) {
    const double t = k * 0.1;
    sc.setReferences(ocp, t);
    if (k > 0) {
      sqp.shift(ocp);
      if (!isUsable(sqp.prepare(ocp))) ++failures;
    } else {
      ASSERT_EQ(sqp.prepare(ocp), Status::kOk);
    }
    const Status s = sqp.feedback(ocp, x);
    if (!isUsable(s)) ++failures;
    const Vec<S, kNu> u = sqp.input(0);
    ASSERT_TRUE(u.allFinite());
    Vec<S, kNu> lb, ub;
    ocp.inputBounds(0, lb, ub);
    const S tol = std::is_same<S, float>::value ? S(1e-4) : S(1e-8);
    EXPECT_TRUE(((u - lb).array() >= -tol).all() && ((ub - u).array() >= -tol).all());
    Scenario<S>::simulatePlant(ocp, x, u, S(0.1));
  }
  x_final = x;
}

template <typename S>
void closedLoopConvergesToHover(bool perception) {
  auto sqp = std::make_unique<Solver<S>>();
  auto ocp = std::make_unique<Ocp<S>>();
  Vec<S, kNx> x = Vec<S, kNx>::Zero();  // (filled by runClosedLoop; zero for -Wmaybe-uninitialized)
  int failures = 0;
  runClosedLoop<S>(timing::ReferenceKind::kHover, perception, 2.0, 60, x, failures, *sqp, *ocp);
  EXPECT_EQ(failures, 0);
  const Vec<S, kNx> goal = Scenario<S>::hoverState(2.0, 0, 1.0, 0);
  EXPECT_LT((x.template segment<3>(sx::kPos) - goal.template segment<3>(sx::kPos)).norm(), 0.02);
  EXPECT_LT(x.template segment<3>(sx::kVel).norm(), 0.02);
  // level attitude (the perception term may leave a small tilt towards the point)
  Vec4<S> q = x.template segment<4>(sx::kQuat);
  EXPECT_GT(std::abs(q[0]), S(0.995));
}

TEST(SqpRtiPampc, ClosedLoopRtiConvergesToHoverFromTwoMetresInDouble) {
  closedLoopConvergesToHover<double>(false);
  closedLoopConvergesToHover<double>(true);
}

TEST(SqpRtiPampc, ClosedLoopRtiConvergesToHoverFromTwoMetresInFloat) {
  closedLoopConvergesToHover<float>(false);
  closedLoopConvergesToHover<float>(true);
}

TEST(SqpRtiPampc, TenThousandPrepareAndFeedbackCallsAllocateNothing) {
  auto sqp = std::make_unique<Solver<double>>();
  auto ocp = std::make_unique<Ocp<double>>();
  Scenario<double> sc;
  sc.kind = timing::ReferenceKind::kHover;
  sc.period_s = 2.0;
  ASSERT_EQ(ocp->setHorizon(20, 0.1), Status::kOk);
  Vec<double, kNx> x = sc.initialState();
  sc.setReferences(*ocp, 0.0);
  ASSERT_EQ(sqp->initialise(*ocp, x, sc.referenceInput()), Status::kOk);
  int failures = 0;
  test::AllocationScope scope;
  for (int k = 0; k < test::soakIterations(5000); ++k) {
    sc.setReferences(*ocp, k * 0.1);
    if (!isUsable(sqp->prepare(*ocp))) ++failures;
    if (!isUsable(sqp->feedback(*ocp, x))) ++failures;
    Scenario<double>::simulatePlant(*ocp, x, sqp->input(0), 0.1);
    sqp->shift(*ocp);
  }
  EXPECT_EQ(scope.allocations(), 0u);
  EXPECT_EQ(failures, 0);
}

TEST(SqpRtiPampc, NonFiniteEstimateIsRefusedAndTrajectoriesStayIntact) {
  auto sqp = std::make_unique<Solver<float>>();
  auto ocp = std::make_unique<Ocp<float>>();
  Scenario<float> sc;
  ASSERT_EQ(ocp->setHorizon(20, 0.1f), Status::kOk);
  const Vec<float, kNx> x = sc.initialState();
  sc.setReferences(*ocp, 0.0);
  ASSERT_EQ(sqp->initialise(*ocp, x, sc.referenceInput()), Status::kOk);
  ASSERT_EQ(sqp->prepare(*ocp), Status::kOk);
  ASSERT_TRUE(isUsable(sqp->feedback(*ocp, x)));
  sqp->shift(*ocp);
  ASSERT_EQ(sqp->prepare(*ocp), Status::kOk);
  std::array<Vec<float, kNx>, 21> xs;
  std::array<Vec<float, kNu>, 20> us;
  for (int i = 0; i <= 20; ++i) xs[i] = sqp->state(i);
  for (int i = 0; i < 20; ++i) us[i] = sqp->input(i);
  Vec<float, kNx> bad = x;
  bad[sx::kQuat] = std::numeric_limits<float>::quiet_NaN();
  EXPECT_EQ(sqp->feedback(*ocp, bad), Status::kNonFiniteInput);
  for (int i = 0; i <= 20; ++i) EXPECT_EQ(sqp->state(i), xs[i]);
  for (int i = 0; i < 20; ++i) EXPECT_EQ(sqp->input(i), us[i]);
  EXPECT_TRUE(isUsable(sqp->feedback(*ocp, x)));  // recovers on the next finite estimate
}

TEST(SqpRtiPampc, NonFiniteLinearisationIsReportedAndTheNextQpStartsCold) {
  auto sqp = std::make_unique<Solver<double>>();
  auto ocp = std::make_unique<Ocp<double>>();
  Scenario<double> sc;
  ASSERT_EQ(ocp->setHorizon(20, 0.1), Status::kOk);
  const Vec<double, kNx> x = sc.initialState();
  sc.setReferences(*ocp, 0.0);
  ASSERT_EQ(sqp->initialise(*ocp, x, sc.referenceInput()), Status::kOk);
  ASSERT_EQ(sqp->solveToConvergence(*ocp, x, 100, 1e-6), Status::kOk);
  const Vec<double, kNu> u0 = sqp->input(0);
  // an OCP whose weights overflow: refused by the OCP itself, so corrupt the state instead:
  // a huge estimate makes the residuals overflow in the QP
  Vec<double, kNx> huge = x;
  huge[sx::kPos] = 1e308;
  ASSERT_EQ(sqp->prepare(*ocp), Status::kOk);
  const Status s = sqp->feedback(*ocp, huge);
  EXPECT_FALSE(isUsable(s)) << toString(s);
  EXPECT_EQ(sqp->input(0), u0);
  // the solver recovers from the valid estimate (cold QP)
  EXPECT_EQ(sqp->solveToConvergence(*ocp, x, 100, 1e-6), Status::kOk);
}

// Status says why, lastStatusLayer() says where: the QP's cap and the SQP's cap are told apart.
TEST(SqpRtiPampc, StatusLayerSaysWhichLayerDecidedTheStatus) {
  auto sqp = std::make_unique<Solver<double>>();
  auto ocp = std::make_unique<Ocp<double>>();
  Scenario<double> sc;
  ASSERT_EQ(ocp->setHorizon(20, 0.1), Status::kOk);
  Vec<double, kNx> x = sc.initialState();
  sc.setReferences(*ocp, 0.0);
  ASSERT_EQ(sqp->initialise(*ocp, x, sc.referenceInput()), Status::kOk);
  EXPECT_EQ(sqp->lastStatusLayer(), StatusLayer::kSqp);
  ASSERT_EQ(sqp->prepare(*ocp), Status::kOk);
  EXPECT_EQ(sqp->lastStatusLayer(), StatusLayer::kQp);  // the QP's preparation said ok
  Vec<double, kNx> bad = x;
  bad[sx::kVel] = std::numeric_limits<double>::quiet_NaN();
  EXPECT_EQ(sqp->feedback(*ocp, bad), Status::kNonFiniteInput);
  EXPECT_EQ(sqp->lastStatusLayer(), StatusLayer::kSqp);
  // the SQP's own cap: one iteration to a far goal
  Vec<double, kNx> far = x;
  far[sx::kPos] += 3.0;
  EXPECT_EQ(sqp->solveToConvergence(*ocp, far, 1, 1e-12), Status::kMaxIterations);
  EXPECT_EQ(sqp->lastStatusLayer(), StatusLayer::kSqp);
  // the QP's cap: no working-set change allowed, no fallback, bounds active far from the goal
  sqp->qp().settings.max_iterations = 0;
  sqp->qp().settings.fallback_to_interior_point = false;
  far[sx::kPos] += 20.0;
  ASSERT_EQ(sqp->prepare(*ocp), Status::kOk);
  EXPECT_EQ(sqp->feedback(*ocp, far), Status::kMaxIterations);
  EXPECT_EQ(sqp->lastStatusLayer(), StatusLayer::kQp);
}

// A fraction of a node interval: states interpolated, zero-order-hold inputs averaged with the
// next, the last node extrapolated, the last input held; outside (0, 1) nothing moves.
TEST(SqpRtiPampc, ShiftByFractionInterpolatesTheTrajectories) {
  auto sqp = std::make_unique<Solver<double>>();
  auto ocp = std::make_unique<Ocp<double>>();
  Scenario<double> sc;
  ASSERT_EQ(ocp->setHorizon(20, 0.1), Status::kOk);
  Vec<double, kNx> x = sc.initialState();
  x[sx::kPos] -= 1.0;  // a trajectory that moves
  sc.setReferences(*ocp, 0.0);
  ASSERT_EQ(sqp->initialise(*ocp, x, sc.referenceInput()), Status::kOk);
  ASSERT_TRUE(isUsable(sqp->solveToConvergence(*ocp, x, 10, 1e-6)));
  std::array<Vec<double, kNx>, 21> xs;
  std::array<Vec<double, kNu>, 20> us;
  for (int i = 0; i <= 20; ++i) xs[i] = sqp->state(i);
  for (int i = 0; i < 20; ++i) us[i] = sqp->input(i);
  sqp->shiftByFraction(0.0);
  sqp->shiftByFraction(1.0);
  sqp->shiftByFraction(std::numeric_limits<double>::quiet_NaN());
  for (int i = 0; i <= 20; ++i) ASSERT_EQ(sqp->state(i), xs[i]);
  sqp->shiftByFraction(0.25);
  for (int i = 0; i < 20; ++i)
    EXPECT_LT((sqp->state(i) - (0.75 * xs[i] + 0.25 * xs[i + 1])).cwiseAbs().maxCoeff(), 1e-12);
  EXPECT_LT((sqp->state(20) - (xs[20] + 0.25 * (xs[20] - xs[19]))).cwiseAbs().maxCoeff(), 1e-12);
  for (int i = 0; i < 19; ++i)
    EXPECT_LT((sqp->input(i) - (0.75 * us[i] + 0.25 * us[i + 1])).cwiseAbs().maxCoeff(), 1e-12);
  EXPECT_EQ(sqp->input(19), us[19]);
  // the RTI goes on from the shifted warm start
  ASSERT_EQ(sqp->prepare(*ocp), Status::kOk);
  EXPECT_TRUE(isUsable(sqp->feedback(*ocp, sqp->state(0))));
}

}  // namespace
}  // namespace pampc
