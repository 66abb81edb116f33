// The controller's policies, each alone (float and double): the estimate gate
// (estimate_check.hpp), the point-of-interest memory (poi_memory.hpp), the solution replay
// (solution_replay.hpp), the output edge and the plan check (output_edge.hpp), the counters
// (command_counting.hpp), the prediction with the input held (latency_prediction.hpp) and the
// disturbance observer fed by estimates (disturbance_tracking.hpp). The controller tests fly
// them together; these pin each policy's own contract.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "firmware/control/command_counting.hpp"
#include "firmware/control/disturbance_tracking.hpp"
#include "firmware/control/estimate_check.hpp"
#include "firmware/control/latency_prediction.hpp"
#include "firmware/control/output_edge.hpp"
#include "firmware/control/poi_memory.hpp"
#include "firmware/control/solution_replay.hpp"

namespace pampc {
namespace {

template <typename S>
class ControllerPolicies : public ::testing::Test {};
using Scalars = ::testing::Types<float, double>;
TYPED_TEST_SUITE(ControllerPolicies, Scalars);

template <typename S>
S nan() {
  return std::numeric_limits<S>::quiet_NaN();
}

template <typename S>
StateEstimate<S> levelEstimateAt(S stamp_s) {
  StateEstimate<S> est;
  est.stamp_s = stamp_s;
  est.x.setZero();
  est.x[sx::kQuat] = S(1);
  est.x[sx::kPos + 2] = S(1);
  est.valid = true;
  return est;
}

// ---- estimate_check.hpp ----

TYPED_TEST(ControllerPolicies, EstimateGateAcceptsAFreshEstimateAndNormalisesItsQuaternion) {
  using S = TypeParam;
  StateEstimate<S> est = levelEstimateAt(S(10));
  est.x[sx::kQuat] = S(1.04);  // 4 % off unit norm: rounding of a sender, within 0.1
  Vec<S, kNx> x = Vec<S, kNx>::Constant(S(7));
  EXPECT_EQ(checkEstimate(est, S(10.02), S(0.1), S(0.1), x), kFallbackNone);
  EXPECT_NEAR(x.template segment<4>(sx::kQuat).norm(), S(1), S(1e-6));
  EXPECT_EQ(x[sx::kPos + 2], S(1));
}

TYPED_TEST(ControllerPolicies, EstimateGateNamesWhatIsWrong) {
  using S = TypeParam;
  Vec<S, kNx> x = Vec<S, kNx>::Constant(S(7));
  StateEstimate<S> est = levelEstimateAt(S(10));
  est.x[sx::kVel] = nan<S>();
  EXPECT_EQ(checkEstimate(est, S(10), S(0.1), S(0.1), x), kFallbackEstimateNonFinite);
  est = levelEstimateAt(nan<S>());
  EXPECT_EQ(checkEstimate(est, S(10), S(0.1), S(0.1), x), kFallbackEstimateNonFinite);
  est = levelEstimateAt(S(10));
  est.valid = false;
  EXPECT_EQ(checkEstimate(est, S(10), S(0.1), S(0.1), x), kFallbackEstimateInvalid);
  est = levelEstimateAt(S(10));
  est.x[sx::kQuat] = S(1.2);  // beyond the tolerance: a corrupted attitude, not rounding
  EXPECT_EQ(checkEstimate(est, S(10), S(0.1), S(0.1), x), kFallbackEstimateInvalid);
  est.x.template segment<4>(sx::kQuat).setZero();
  EXPECT_EQ(checkEstimate(est, S(10), S(0.1), S(1), x), kFallbackEstimateInvalid);
  EXPECT_EQ(x, (Vec<S, kNx>::Constant(S(7))));  // untouched by every refusal
}

TYPED_TEST(ControllerPolicies, EstimateGateRefusesOldAndFutureStampsBeyondTheTimeout) {
  using S = TypeParam;
  Vec<S, kNx> x;
  const StateEstimate<S> est = levelEstimateAt(S(10));
  EXPECT_EQ(checkEstimate(est, S(10.09), S(0.1), S(0.1), x), kFallbackNone);
  EXPECT_EQ(checkEstimate(est, S(10.11), S(0.1), S(0.1), x), kFallbackEstimateStale);
  EXPECT_EQ(checkEstimate(est, S(9.95), S(0.1), S(0.1), x), kFallbackNone);         // 50 ms ahead
  EXPECT_EQ(checkEstimate(est, S(9.89), S(0.1), S(0.1), x), kFallbackEstimateStale);  // a clock mix-up
  EXPECT_EQ(checkEstimate(est, nan<S>(), S(0.1), S(0.1), x), kFallbackEstimateStale);
}

// ---- poi_memory.hpp ----

template <typename S, int K>
PoiSet<S, K> onePoint(const Vec3<S>& p_w, const Vec3<S>& v_w) {
  PoiSet<S, K> set;
  set.count = 1;
  set.position_w[0] = p_w;
  set.velocity_w[0] = v_w;
  set.weight[0] = S(1);
  return set;
}

TYPED_TEST(ControllerPolicies, PoiMemoryMovesAFreshPointAlongItsVelocityToEachNodeTime) {
  using S = TypeParam;
  using Memory = PoiMemory<S, 1>;
  Memory memory;
  const auto set = onePoint<S, 1>(Vec3<S>(S(3), S(0), S(0)), Vec3<S>(S(0), S(1), S(0)));
  EXPECT_EQ(memory.store(set, S(5), S(5.01), S(0.1), S(0.5)), Memory::Outcome::kFresh);
  const PoiSet<S, 1> at = memory.atTime(S(5.5));
  ASSERT_EQ(at.count, 1);
  EXPECT_NEAR(at.position_w[0].y(), S(0.5), S(1e-6));
  EXPECT_EQ(at.position_w[0].x(), S(3));
}

TYPED_TEST(ControllerPolicies, PoiMemoryHoldsTheLastUsablePointForTheHoldTimeThenDrops) {
  using S = TypeParam;
  PoiMemory<S, 1> memory;
  using O = typename PoiMemory<S, 1>::Outcome;
  const auto good = onePoint<S, 1>(Vec3<S>(S(3), S(0), S(0)), Vec3<S>::Zero());
  auto bad = good;
  bad.position_w[0].x() = nan<S>();
  // nothing usable yet: dropped, the OCP sees no point
  EXPECT_EQ(memory.store(bad, S(0), S(0), S(0.1), S(0.5)), O::kDropped);
  EXPECT_EQ(memory.atTime(S(0)).count, 0);
  EXPECT_FALSE(memory.usableNow());
  ASSERT_EQ(memory.store(good, S(1), S(1), S(0.1), S(0.5)), O::kFresh);
  // a non-finite point, a negative weight, a bad count, a stale stamp: the good one stands in
  auto negative = good;
  negative.weight[0] = S(-1);
  auto too_many = good;
  too_many.count = 2;
  EXPECT_EQ(memory.store(bad, S(1.1), S(1.1), S(0.1), S(0.5)), O::kHeld);
  EXPECT_EQ(memory.store(negative, S(1.2), S(1.2), S(0.1), S(0.5)), O::kHeld);
  EXPECT_EQ(memory.store(too_many, S(1.3), S(1.3), S(0.1), S(0.5)), O::kHeld);
  EXPECT_EQ(memory.store(good, S(1.2), S(1.4), S(0.1), S(0.5)), O::kHeld);  // 0.2 s old
  EXPECT_TRUE(memory.usableNow());
  EXPECT_EQ(memory.atTime(S(1.4)).position_w[0].x(), S(3));
  // past the hold time (0.5 s after the last usable stamp): dropped
  EXPECT_EQ(memory.store(bad, S(1.6), S(1.6), S(0.1), S(0.5)), O::kDropped);
  EXPECT_EQ(memory.atTime(S(1.6)).count, 0);
  // a point from the future beyond the timeout is as unusable as an old one
  EXPECT_EQ(memory.store(good, S(2), S(1.7), S(0.1), S(0.5)), O::kDropped);
}

TYPED_TEST(ControllerPolicies, PoiMemoryAimsAtTheWeightedCentroidOfTheLastUsablePoints) {
  using S = TypeParam;
  using Memory = PoiMemory<S, 2>;
  Memory memory;
  Vec3<S> aim;
  EXPECT_FALSE(memory.aimPointAt(S(0), aim));  // nothing seen yet
  PoiSet<S, 2> two;
  two.count = 2;
  two.position_w[0] = Vec3<S>(S(0), S(0), S(0));
  two.position_w[1] = Vec3<S>(S(4), S(0), S(0));
  two.velocity_w[0] = two.velocity_w[1] = Vec3<S>(S(0), S(0), S(2));
  two.weight[0] = S(3);
  two.weight[1] = S(1);
  ASSERT_EQ(memory.store(two, S(0), S(0), S(0.1), S(0.5)), Memory::Outcome::kFresh);
  ASSERT_TRUE(memory.aimPointAt(S(0.5), aim));
  EXPECT_NEAR(aim.x(), S(1), S(1e-6));  // (3 * 0 + 1 * 4) / 4
  EXPECT_NEAR(aim.z(), S(1), S(1e-6));  // moved along the velocity
  two.weight[0] = two.weight[1] = S(0);
  ASSERT_EQ(memory.store(two, S(1), S(1), S(0.1), S(0.5)), Memory::Outcome::kFresh);
  EXPECT_FALSE(memory.aimPointAt(S(1), aim));  // weights summing to zero aim nowhere
}

TYPED_TEST(ControllerPolicies, PoiSetFromMeasurementTakesClustersOnlyWithRoomForThem) {
  using S = TypeParam;
  PoiMeasurement<S> m;
  m.valid = true;
  m.position_w = Vec3<S>(S(1), S(2), S(3));
  m.cluster_count = 3;
  for (int k = 0; k < 3; ++k) {
    m.cluster_position_w[k] = Vec3<S>(S(k), S(0), S(0));
    m.cluster_weight[k] = S(k + 1);
  }
  const PoiSet<S, 1> one = poiSetFromMeasurement<S, 1>(m);
  EXPECT_EQ(one.count, 1);
  EXPECT_EQ(one.position_w[0], m.position_w);  // the centroid, not a cluster
  const PoiSet<S, 2> two = poiSetFromMeasurement<S, 2>(m);
  ASSERT_EQ(two.count, 2);  // the first K of them
  EXPECT_EQ(two.position_w[1].x(), S(1));
  EXPECT_EQ(two.weight[1], S(2));
  m.cluster_count = PoiMeasurement<S>::kClustersMax + 1;  // a corrupted count: unusable
  EXPECT_EQ((poiSetFromMeasurement<S, 2>(m).count), 0);
  m.cluster_count = -1;
  EXPECT_EQ((poiSetFromMeasurement<S, 2>(m).count), 0);
  m.valid = false;
  EXPECT_EQ((poiSetFromMeasurement<S, 2>(m).count), 0);
}

// ---- solution_replay.hpp ----

TYPED_TEST(ControllerPolicies, SolutionReplayHoldsEachNodesInputForItsInterval) {
  using S = TypeParam;
  SolutionReplay<S, 5> replay;
  Vec<S, kNu> u = Vec<S, kNu>::Constant(S(-1));
  EXPECT_FALSE(replay.replay(S(0), S(1), u));  // nothing stored
  replay.store([](int i) { return Vec<S, kNu>::Constant(S(i)); }, 5, S(0.1), S(2));
  EXPECT_EQ(replay.solutionTime(), S(2));
  ASSERT_TRUE(replay.replay(S(2), S(1), u));
  EXPECT_EQ(u[0], S(0));
  ASSERT_TRUE(replay.replay(S(2.25), S(1), u));
  EXPECT_EQ(u[0], S(2));  // third interval
  ASSERT_TRUE(replay.replay(S(2.9), S(1), u));
  EXPECT_EQ(u[0], S(4));  // beyond the horizon: the last node
  u.setConstant(S(-1));
  EXPECT_FALSE(replay.replay(S(3), S(1), u));      // max age reached
  EXPECT_FALSE(replay.replay(S(1.9), S(1), u));    // before node 0
  EXPECT_FALSE(replay.replay(nan<S>(), S(1), u));  // no time, no replay
  EXPECT_EQ(u[0], S(-1));
}

// ---- output_edge.hpp ----

TYPED_TEST(ControllerPolicies, OutputEdgeLeavesACommandWithinBoundsAlone) {
  using S = TypeParam;
  const PampcBounds<S> b;
  RateCommand<S> cmd;
  cmd.thrust_m_s2 = S(9);
  cmd.bodyrate_rad_s = Vec3<S>(S(1), S(-2), S(0.5));
  cmd.angular_accel_rad_s2 = Vec3<S>(S(3), S(0), S(0));
  const RateCommand<S> before = cmd;
  const OutputEdgeResult r = applyOutputEdge(b, S(9.81), S(0.1), cmd);
  EXPECT_EQ(r.flags, kEdgeNone);
  EXPECT_FALSE(r.clamped);
  EXPECT_EQ(cmd.thrust_m_s2, before.thrust_m_s2);
  EXPECT_EQ(cmd.bodyrate_rad_s, before.bodyrate_rad_s);
  EXPECT_EQ(cmd.angular_accel_rad_s2, before.angular_accel_rad_s2);
}

TYPED_TEST(ControllerPolicies, OutputEdgeReplacesNonFiniteAndClampsOutOfBoundsAndSaysSo) {
  using S = TypeParam;
  const PampcBounds<S> b;
  RateCommand<S> cmd;
  cmd.thrust_m_s2 = nan<S>();
  cmd.bodyrate_rad_s = Vec3<S>(S(1), nan<S>(), S(0));
  cmd.angular_accel_rad_s2 = Vec3<S>(nan<S>(), S(1e6), S(0));
  OutputEdgeResult r = applyOutputEdge(b, S(9.81), S(0.1), cmd);
  EXPECT_EQ(r.flags, kEdgeNonFinite);
  EXPECT_TRUE(r.clamped);
  EXPECT_EQ(cmd.edge_flags, kEdgeNonFinite);
  EXPECT_EQ(cmd.thrust_m_s2, S(9.81));
  EXPECT_EQ(cmd.bodyrate_rad_s[1], S(0));
  EXPECT_EQ(cmd.angular_accel_rad_s2[0], S(0));
  EXPECT_EQ(cmd.angular_accel_rad_s2[1], S(2) * b.max_bodyrate_xy / S(0.1));
  cmd = RateCommand<S>();
  cmd.thrust_m_s2 = b.max_thrust * S(1.5);
  cmd.bodyrate_rad_s = Vec3<S>(S(0), S(0), -b.max_bodyrate_z * S(2));
  r = applyOutputEdge(b, S(9.81), S(0.1), cmd);
  EXPECT_EQ(r.flags, kEdgeOutOfBounds);
  EXPECT_TRUE(r.clamped);
  EXPECT_EQ(cmd.thrust_m_s2, b.max_thrust);
  EXPECT_EQ(cmd.bodyrate_rad_s[2], -b.max_bodyrate_z);
  // a few ulps outside: clamped, but no flag (the QP's bound, met to rounding)
  cmd = RateCommand<S>();
  cmd.thrust_m_s2 = b.max_thrust * (S(1) + S(1e-6));
  r = applyOutputEdge(b, S(9.81), S(0.1), cmd);
  EXPECT_EQ(r.flags, kEdgeNone);
  EXPECT_LE(cmd.thrust_m_s2, b.max_thrust);
}

TYPED_TEST(ControllerPolicies, PlanCheckRefusesNonFiniteOrFarOutOfBoundsInputsAnywhere) {
  using S = TypeParam;
  const PampcBounds<S> b;
  Vec<S, kNu> plan[3];
  for (auto& u : plan) u << S(9.81), S(0), S(0), S(0);
  const auto at = [&plan](int i) -> const Vec<S, kNu>& { return plan[i]; };
  EXPECT_TRUE(planWithinBounds(b, at, 3));
  plan[2][0] = b.max_thrust * S(1.04);  // within the 5 % slack
  EXPECT_TRUE(planWithinBounds(b, at, 3));
  plan[2][0] = b.max_thrust * S(1.06);
  EXPECT_FALSE(planWithinBounds(b, at, 3));
  EXPECT_TRUE(planWithinBounds(b, at, 2));  // only the nodes asked about
  plan[2][0] = S(9.81);
  plan[1][3] = b.max_bodyrate_z * S(1.1);
  EXPECT_FALSE(planWithinBounds(b, at, 3));
  plan[1][3] = S(0);
  plan[0][1] = nan<S>();
  EXPECT_FALSE(planWithinBounds(b, at, 3));
}

// ---- command_counting.hpp ----

TEST(CommandCounting, CountsTheSourceEveryReasonAndEveryEdgeFlag) {
  ControllerCounters c;
  OutputEdgeResult edge;
  edge.flags = kEdgeNonFinite | kEdgeOutOfBounds;
  edge.clamped = true;
  countCommand(c, CommandSource::kShiftedSolution,
               kFallbackSolverFailed | kFallbackEstimateStale | kFallbackReferenceNonFinite, edge);
  countCommand(c, CommandSource::kHoverHold, kFallbackEstimateNonFinite | kFallbackEstimateInvalid |
                                                 kFallbackDeadlineOverrun, OutputEdgeResult());
  countCommand(c, CommandSource::kPampc, kFallbackNone, OutputEdgeResult());
  EXPECT_EQ(c.shifted_solution_ticks, 1u);
  EXPECT_EQ(c.hover_hold_ticks, 1u);
  EXPECT_EQ(c.pampc_ticks, 1u);
  EXPECT_EQ(c.solver_failures, 1u);
  EXPECT_EQ(c.estimate_stale, 1u);
  EXPECT_EQ(c.reference_non_finite, 1u);
  EXPECT_EQ(c.estimate_non_finite, 1u);
  EXPECT_EQ(c.estimate_invalid, 1u);
  EXPECT_EQ(c.deadline_overruns, 1u);
  EXPECT_EQ(c.output_clamped, 1u);
  EXPECT_EQ(c.pre_clamp_non_finite, 1u);
  EXPECT_EQ(c.pre_clamp_out_of_bounds, 1u);
  EXPECT_EQ(c.ticks, 0u);  // ticks are the controller's to count (idle ticks skip the edge)
}

// ---- latency_prediction.hpp ----

TYPED_TEST(ControllerPolicies, PredictionWithTheInputHeldIsExactForAFreeFallAndAHover) {
  using S = TypeParam;
  const QuadrotorDynamics<S> model;
  Vec<S, kNx> x = levelEstimateAt(S(0)).x;
  x[sx::kVel] = S(2);
  Vec<S, kNu> hover;
  hover << model.gravity_m_s2, S(0), S(0), S(0);
  ASSERT_TRUE(predictWithInputHeld(model, hover, S(0.035), x));
  EXPECT_NEAR(x[sx::kPos], S(0.07), S(1e-6));  // velocity held
  EXPECT_NEAR(x[sx::kPos + 2], S(1), S(1e-6));
  Vec<S, kNu> off = Vec<S, kNu>::Zero();
  ASSERT_TRUE(predictWithInputHeld(model, off, S(0.2), x));  // 20 RK4 steps, exact for t^2
  EXPECT_NEAR(x[sx::kPos + 2], S(1) - S(0.5) * model.gravity_m_s2 * S(0.04), S(1e-5));
  EXPECT_NEAR(x[sx::kVel + 2], -model.gravity_m_s2 * S(0.2), S(1e-5));
  const Vec<S, kNx> before = x;
  off[su::kRate] = nan<S>();
  EXPECT_FALSE(predictWithInputHeld(model, off, S(0.01), x));
  EXPECT_EQ(x, before);  // a prediction that is not finite is not taken
}

// latency_mode 1's horizon: from the stamp to the time the command takes effect, clamped.
TYPED_TEST(ControllerPolicies, LatencyHorizonRunsFromTheStampToTheEffectAndHasADefinedAnswerForBadStamps) {
  using S = TypeParam;
  const S t = S(10), d = S(0.02), bound = S(0.07);  // bound: stale timeout 0.05 + delay
  const S tol = S(1e-5);
  EXPECT_NEAR(latencyPredictionHorizon(t, S(9.97), d, bound), S(0.05), tol);  // 30 ms old + 20 ms
  EXPECT_NEAR(latencyPredictionHorizon(t, t, d, bound), d, tol);              // fresh: the delay only
  EXPECT_NEAR(latencyPredictionHorizon(t, S(9.97), S(0), bound), S(0.03), tol);  // no delay: the age
  // a stamp in the future: past the time the command takes effect predicts nothing; between
  // t_now and that time, the rest of the way
  EXPECT_EQ(latencyPredictionHorizon(t, S(11), d, bound), S(0));
  EXPECT_EQ(latencyPredictionHorizon(t, t + d, d, bound), S(0));
  EXPECT_NEAR(latencyPredictionHorizon(t, S(10.005), d, bound), S(0.015), tol);
  // too old: no further than the bound
  EXPECT_EQ(latencyPredictionHorizon(t, S(9), d, bound), bound);
  EXPECT_EQ(latencyPredictionHorizon(t, -std::numeric_limits<S>::infinity(), d, bound), S(0));
  // not finite: nothing
  EXPECT_EQ(latencyPredictionHorizon(t, nan<S>(), d, bound), S(0));
  EXPECT_EQ(latencyPredictionHorizon(t, std::numeric_limits<S>::infinity(), d, bound), S(0));
  EXPECT_EQ(latencyPredictionHorizon(nan<S>(), S(9.97), d, bound), S(0));
  EXPECT_EQ(latencyPredictionHorizon(t, S(9.97), nan<S>(), bound), S(0));
  EXPECT_EQ(latencyPredictionHorizon(t, S(9.97), d, nan<S>()), S(0));
  EXPECT_EQ(latencyPredictionHorizon(t, S(9.97), d, S(-1)), S(0));
}

TYPED_TEST(ControllerPolicies, CommandHistoryKnowsWhichCommandActsWhenAndDropsTheOldest) {
  using S = TypeParam;
  using U = Vec<S, kNu>;
  const U fallback = U::Constant(S(-1));
  CommandHistory<S, 4> h;
  S next = S(0);
  EXPECT_EQ(h.inputAt(S(1), fallback, &next), fallback);  // empty: the fallback
  EXPECT_TRUE(std::isinf(next));
  for (int i = 0; i < 6; ++i) EXPECT_TRUE(h.push(S(1) + S(0.01) * S(i), U::Constant(S(i))));
  ASSERT_EQ(h.size(), 4);  // 0 and 1 dropped: 2..5 at 1.02 ... 1.05
  EXPECT_NEAR(h.time(0), S(1.02), S(1e-6));
  EXPECT_EQ(h.inputAt(S(1.0), fallback, &next), U::Constant(S(2)));  // before the oldest: the oldest
  EXPECT_NEAR(next, S(1.03), S(1e-6));
  EXPECT_EQ(h.inputAt(S(1.035), fallback, &next), U::Constant(S(3)));
  EXPECT_NEAR(next, S(1.04), S(1e-6));
  EXPECT_EQ(h.inputAt(S(1.04), fallback, &next), U::Constant(S(4)));  // takes effect at its time
  EXPECT_EQ(h.inputAt(S(2), fallback, &next), U::Constant(S(5)));
  EXPECT_TRUE(std::isinf(next));
  // refused: earlier than the newest, non-finite time or input; the history is unchanged
  EXPECT_FALSE(h.push(S(1.0), U::Zero()));
  EXPECT_FALSE(h.push(nan<S>(), U::Zero()));
  U bad = U::Zero();
  bad[su::kThrust] = nan<S>();
  EXPECT_FALSE(h.push(S(3), bad));
  EXPECT_EQ(h.size(), 4);
  EXPECT_EQ(h.inputAt(S(5), fallback, nullptr), U::Constant(S(5)));
  h.clear();
  EXPECT_EQ(h.size(), 0);
}

// The prediction over the commands in effect is the prediction with each held over its piece.
TYPED_TEST(ControllerPolicies, PredictionOverTheCommandHistoryHoldsEachCommandOverItsInterval) {
  using S = TypeParam;
  const QuadrotorDynamics<S> model;
  Vec<S, kNu> hover, climb, off;
  hover << model.gravity_m_s2, S(0), S(0), S(0);
  climb << model.gravity_m_s2 + S(2), S(0.3), S(0), S(0);
  off << S(0), S(0), S(0), S(0);
  CommandHistory<S, 8> h;
  ASSERT_TRUE(h.push(S(4.99), hover));
  ASSERT_TRUE(h.push(S(5.00), climb));
  ASSERT_TRUE(h.push(S(5.02), off));
  Vec<S, kNx> x = levelEstimateAt(S(0)).x;
  x[sx::kVel] = S(1);
  // from 4.995 to 5.035: hover 5 ms, climb 20 ms, off 15 ms
  Vec<S, kNx> expected = x;
  ASSERT_TRUE(predictWithInputHeld(model, hover, S(0.005), expected));
  ASSERT_TRUE(predictWithInputHeld(model, climb, S(0.02), expected));
  ASSERT_TRUE(predictWithInputHeld(model, off, S(0.015), expected));
  Vec<S, kNx> got = x;
  ASSERT_TRUE(predictWithCommandHistory(model, h, hover, S(4.995), S(5.035), got));
  EXPECT_LT((got - expected).cwiseAbs().maxCoeff(), S(1e-5));
  EXPECT_GT((got - x).cwiseAbs().maxCoeff(), S(1e-3));
  // empty history: the fallback held
  const CommandHistory<S, 8> empty;
  Vec<S, kNx> held = x, ref = x;
  ASSERT_TRUE(predictWithCommandHistory(model, empty, climb, S(1), S(1.03), held));
  ASSERT_TRUE(predictWithInputHeld(model, climb, S(0.03), ref));
  EXPECT_LT((held - ref).cwiseAbs().maxCoeff(), S(1e-6));
  // a zero interval moves nothing; a backwards or non-finite one is refused and moves nothing
  Vec<S, kNx> y = x;
  EXPECT_TRUE(predictWithCommandHistory(model, h, hover, S(5), S(5), y));
  EXPECT_EQ(y, x);
  EXPECT_FALSE(predictWithCommandHistory(model, h, hover, S(5.01), S(5), y));
  EXPECT_FALSE(predictWithCommandHistory(model, h, hover, nan<S>(), S(5), y));
  EXPECT_EQ(y, x);
}

// ---- disturbance_tracking.hpp ----

TYPED_TEST(ControllerPolicies, DisturbanceTrackingLearnsWhatThePredictionMissesAndResetsOnAJump) {
  using S = TypeParam;
  using Innovation = typename DisturbanceTracking<S>::Innovation;
  DisturbanceObserverParams<S> p;
  DisturbanceTracking<S> tracking;
  const S dt = S(0.01);
  const Vec3<S> d_true(S(0.5), S(0), S(-1));
  // the world pushes the point mass by d_true; the prediction knows only what was learnt
  Vec<S, kNx> x = levelEstimateAt(S(0)).x;
  const auto predict = [&tracking](Vec<S, kNx>& y, S h) {
    y.template segment<3>(sx::kPos) += y.template segment<3>(sx::kVel) * h;
    y.template segment<3>(sx::kVel) += tracking.accelerationW() * h;
  };
  EXPECT_EQ(tracking.observe(x, S(0), p, S(0.3), false, S(9.81), predict), Innovation::kNone);  // first of a pair
  for (int k = 1; k <= 300; ++k) {
    x.template segment<3>(sx::kPos) += x.template segment<3>(sx::kVel) * dt;
    x.template segment<3>(sx::kVel) += d_true * dt;
    ASSERT_EQ(tracking.observe(x, S(k) * dt, p, S(0.3), false, S(9.81), predict), Innovation::kUpdated);
  }
  EXPECT_LT((tracking.accelerationW() - d_true).norm(), S(0.01));  // 15 time constants
  EXPECT_EQ(tracking.observe(x, S(300) * dt, p, S(0.3), false, S(9.81), predict), Innovation::kNone);  // same stamp
  // a gap beyond 0.1 s: no innovation across it, the next pair starts there
  EXPECT_EQ(tracking.observe(x, S(3.5), p, S(0.3), false, S(9.81), predict), Innovation::kNone);
  tracking.forgetPrevious();
  EXPECT_EQ(tracking.observe(x, S(3.51), p, S(0.3), false, S(9.81), predict), Innovation::kNone);
  EXPECT_GT(tracking.accelerationW().norm(), S(0.5));  // kept what it learnt
  x[sx::kPos] += S(1);  // the estimate jumps 1 m against the prediction
  EXPECT_EQ(tracking.observe(x, S(3.52), p, S(0.3), false, S(9.81), predict), Innovation::kReset);
  EXPECT_EQ(tracking.accelerationW().norm(), S(0));
}

// The thrust-scale form through the tracking: the thrust held (c) along the previous estimate's
// body z, tilted 25 deg and turning at 1.5 rad/s; the plant makes k_true of it and is pushed by
// a horizontal force. Learnt: the scale and the force, not a rotating force.
TYPED_TEST(ControllerPolicies, DisturbanceTrackingInTheThrustScaleFormLearnsTheScale) {
  using S = TypeParam;
  using Innovation = typename DisturbanceTracking<S>::Innovation;
  DisturbanceObserverParams<S> p;
  DisturbanceTracking<S> tracking;
  const S dt = S(0.01), c = S(13);
  const S k_true = S(1) / S(1.2);
  const Vec3<S> d_true(S(0.5), S(-0.2), S(0));
  const Vec3<S> g(S(0), S(0), S(9.81));
  Vec<S, kNx> x = levelEstimateAt(S(0)).x;
  auto attitudeAt = [](S t) {
    const S tilt = S(25.0 * M_PI / 180.0), psi = S(1.5) * t;
    return quat::fromThrustAxisAndYaw<S>(
        Vec3<S>(std::sin(tilt) * std::cos(psi), std::sin(tilt) * std::sin(psi), std::cos(tilt)), psi);
  };
  x.template segment<4>(sx::kQuat) = attitudeAt(S(0));
  Vec3<S> z_prev = quat::bodyZAxisInWorld<S>(attitudeAt(S(0)));
  const auto predict = [&](Vec<S, kNx>& y, S h) {
    y.template segment<3>(sx::kVel) += (tracking.thrustScale() * c * z_prev + tracking.accelerationW() - g) * h;
  };
  EXPECT_EQ(tracking.observe(x, S(0), p, S(0.3), true, c, predict), Innovation::kNone);
  for (int k = 1; k <= 300; ++k) {
    z_prev = quat::bodyZAxisInWorld<S>(x.template segment<4>(sx::kQuat));  // the axis the interval flew
    x.template segment<3>(sx::kVel) += (k_true * c * z_prev + d_true - g) * dt;
    x.template segment<4>(sx::kQuat) = attitudeAt(S(k) * dt);
    ASSERT_EQ(tracking.observe(x, S(k) * dt, p, S(0.3), true, c, predict), Innovation::kUpdated);
  }
  EXPECT_NEAR(tracking.thrustScale(), k_true, 1e-3);
  EXPECT_LT((tracking.accelerationW() - d_true).norm(), S(2e-3));
  tracking.reset();
  EXPECT_EQ(tracking.thrustScale(), S(1));
}

}  // namespace
}  // namespace pampc
