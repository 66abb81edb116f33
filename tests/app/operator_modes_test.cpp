// The operator modes (firmware/app/operator_modes.hpp) and their moves (rest_to_rest.hpp), on
// scripted inputs with an injected time: every transition, every refusal, every loss answer.
#include <gtest/gtest.h>

#include <cmath>

#include "firmware/app/operator_modes.hpp"
#include "firmware/app/rest_to_rest.hpp"

namespace {

using namespace pampc;
using namespace pampc::app;
using Modes = OperatorModes<double>;
using In = OperatorTickInputs<double>;

In flying(double t, const Vec3<double>& p = Vec3<double>(1, 2, 3), bool armed_offboard = true) {
  In in;
  in.t_s = t;
  in.estimate_usable = true;
  in.position_m = p;
  in.yaw_rad = 0.3;
  in.poi_usable = true;
  in.vehicle.known = true;
  in.vehicle.armed = armed_offboard;
  in.vehicle.offboard = armed_offboard;
  return in;
}

OperatorRequest<double> req(OperatorRequestKind k, const Vec3<double>& p = Vec3<double>::Zero()) {
  OperatorRequest<double> r;
  r.kind = k;
  r.position_m = p;
  return r;
}

// standby -> ready (PX4 not yet in offboard) -> hold (engaged), at the tick's pose.
void engage(Modes& m, double t = 1.0) {
  In in = flying(t, Vec3<double>(1, 2, 3), false);
  ASSERT_TRUE(m.update(in));
  ASSERT_EQ(m.mode(), OperatorMode::kReady);
  in = flying(t + 0.01);
  ASSERT_TRUE(m.update(in));
  ASSERT_EQ(m.mode(), OperatorMode::kHold);
}

TEST(OperatorModes, StandbyUntilAUsableEstimateThenReadyStreamingAHoldOfTheCurrentPose) {
  Modes m;
  In in;
  in.t_s = 0.5;
  EXPECT_FALSE(m.update(in));
  EXPECT_EQ(m.mode(), OperatorMode::kStandby);
  EXPECT_FALSE(m.streams());
  in = flying(1.0, Vec3<double>(4, 5, 6), false);
  EXPECT_TRUE(m.update(in));
  EXPECT_EQ(m.mode(), OperatorMode::kReady);
  EXPECT_TRUE(m.streams());
  EXPECT_EQ(m.referenceKind(), ReferenceKind::kHover);
  EXPECT_EQ(m.holdPosition(), Vec3<double>(4, 5, 6));
  EXPECT_DOUBLE_EQ(m.holdYaw(), 0.3);
  // the held pose follows the vehicle while PX4 is not in offboard
  const auto g = m.referenceGeneration();
  in = flying(1.01, Vec3<double>(4.5, 5, 6), false);
  EXPECT_FALSE(m.update(in));
  EXPECT_NE(m.referenceGeneration(), g);
  EXPECT_EQ(m.holdPosition(), Vec3<double>(4.5, 5, 6));
  // and the estimate gone: standby again, silent
  in.estimate_usable = false;
  EXPECT_TRUE(m.update(in));
  EXPECT_EQ(m.mode(), OperatorMode::kStandby);
  EXPECT_FALSE(m.streams());
}

TEST(OperatorModes, EngagesOnlyWhenPx4ReportsArmedAndOffboard) {
  Modes m;
  In in = flying(1.0, Vec3<double>(1, 2, 3), false);
  m.update(in);
  in.vehicle.armed = true;  // armed, another mode
  EXPECT_FALSE(m.update(in));
  in.vehicle.armed = false;
  in.vehicle.offboard = true;  // offboard, disarmed
  EXPECT_FALSE(m.update(in));
  in.vehicle.armed = true;
  in.vehicle.known = false;  // no report (stale)
  EXPECT_FALSE(m.update(in));
  EXPECT_EQ(m.mode(), OperatorMode::kReady);
  in.vehicle.known = true;
  EXPECT_TRUE(m.update(in));
  EXPECT_EQ(m.mode(), OperatorMode::kHold);
  EXPECT_EQ(m.holdPosition(), Vec3<double>(1, 2, 3));
  EXPECT_STREQ(m.lastTransitionReason(), "engaged: PX4 armed and in offboard; holding the pose");
}

TEST(OperatorModes, WithFirstEstimateEngagementItEngagesWithoutPx4sMode) {
  Modes m;
  OperatorConfig<double> c;
  c.engage = EngageSource::kFirstEstimate;
  ASSERT_EQ(m.configure(c, nullptr), Status::kOk);
  In in = flying(1.0);
  in.vehicle = VehicleModeReport{};  // nothing from PX4
  m.update(in);
  m.update(in);
  EXPECT_EQ(m.mode(), OperatorMode::kHold);
}

TEST(OperatorModes, RequestsAreRefusedWithAReasonUnlessEngaged) {
  Modes m;
  const char* why = nullptr;
  In in = flying(1.0, Vec3<double>(1, 2, 3), false);
  m.update(in);
  EXPECT_EQ(m.request(req(OperatorRequestKind::kTakeoff), in, &why), Status::kInvalidArgument);
  EXPECT_STREQ(why, "refused: not engaged (PX4 armed and in offboard, with a usable estimate)");
  EXPECT_EQ(m.request(req(OperatorRequestKind::kGoal, Vec3<double>(1, 2, 4)), in, &why), Status::kInvalidArgument);
  EXPECT_EQ(m.mode(), OperatorMode::kReady);
}

TEST(OperatorModes, TakeoffClimbsToTheConfiguredHeightAboveTheEngagePointThenHolds) {
  Modes m;
  engage(m);
  const char* why = nullptr;
  In in = flying(2.0);
  ASSERT_EQ(m.request(req(OperatorRequestKind::kTakeoff), in, &why), Status::kOk) << why;
  EXPECT_EQ(m.mode(), OperatorMode::kTakeoff);
  ASSERT_EQ(m.referenceKind(), ReferenceKind::kMove);
  const int n = m.moveSampleCount();
  ASSERT_GE(n, 2);
  EXPECT_EQ(m.moveSamples()[0].position_m, Vec3<double>(1, 2, 3));
  EXPECT_NEAR((m.moveSamples()[n - 1].position_m - Vec3<double>(1, 2, 4)).norm(), 0, 1e-12);
  EXPECT_DOUBLE_EQ(m.moveSamples()[0].t_s, 2.0);
  // a second takeoff is refused (only from hold)
  EXPECT_EQ(m.request(req(OperatorRequestKind::kTakeoff), in, &why), Status::kInvalidArgument);
  EXPECT_STREQ(why, "takeoff refused: only from hold");
  // not there yet at the end of the move: stays
  const double t_end = m.moveSamples()[n - 1].t_s;
  EXPECT_FALSE(m.update(flying(t_end + 0.1, Vec3<double>(1, 2, 3.5))));
  EXPECT_EQ(m.mode(), OperatorMode::kTakeoff);
  // arrived within the tolerance: hold at the target
  EXPECT_TRUE(m.update(flying(t_end + 0.2, Vec3<double>(1, 2, 3.95))));
  EXPECT_EQ(m.mode(), OperatorMode::kHold);
  EXPECT_EQ(m.holdPosition(), Vec3<double>(1, 2, 4));
}

TEST(OperatorModes, AGoalFarFromTheVehicleOrNotFiniteIsRefusedAndNothingChanges) {
  Modes m;
  engage(m);
  const char* why = nullptr;
  const auto g = m.referenceGeneration();
  In in = flying(2.0);
  EXPECT_EQ(m.request(req(OperatorRequestKind::kGoal, Vec3<double>(1, 2, 13.5)), in, &why), Status::kInvalidArgument);
  EXPECT_STREQ(why, "goal refused: farther from the vehicle than goal_max_distance_m");
  EXPECT_EQ(m.request(req(OperatorRequestKind::kGoal, Vec3<double>(NAN, 2, 3)), in, &why), Status::kNonFiniteInput);
  OperatorRequest<double> r = req(OperatorRequestKind::kGoal, Vec3<double>(2, 2, 3));
  r.use_yaw = true;
  r.yaw_rad = INFINITY;
  EXPECT_EQ(m.request(r, in, &why), Status::kNonFiniteInput);
  EXPECT_EQ(m.mode(), OperatorMode::kHold);
  EXPECT_EQ(m.referenceGeneration(), g);
}

TEST(OperatorModes, AGoalIsFlownAsOneMoveAndCanBeReplacedWhileFlying) {
  Modes m;
  engage(m);
  const char* why = nullptr;
  OperatorRequest<double> r = req(OperatorRequestKind::kGoal, Vec3<double>(4, 2, 3));
  r.use_yaw = true;
  r.yaw_rad = 1.0;
  ASSERT_EQ(m.request(r, flying(2.0), &why), Status::kOk);
  EXPECT_EQ(m.mode(), OperatorMode::kGoal);
  const int n = m.moveSampleCount();
  EXPECT_NEAR(m.moveSamples()[n - 1].yaw_rad, 1.0, 1e-12);
  // a new goal mid-way starts from where the reference is then, not from the old start
  const double t_mid = 0.5 * (m.moveSamples()[0].t_s + m.moveSamples()[n - 1].t_s);
  ASSERT_EQ(m.request(req(OperatorRequestKind::kGoal, Vec3<double>(2.5, 4, 3)), flying(t_mid, Vec3<double>(2.5, 2, 3)), &why),
            Status::kOk);
  EXPECT_NEAR(m.moveSamples()[0].position_m[0], 2.5, 0.05);
  EXPECT_EQ(m.mode(), OperatorMode::kGoal);
}

TEST(OperatorModes, LandDescendsAndTouchdownNeedsTheVehicleStillWhileTheReferenceIsBelowIt) {
  Modes m;
  engage(m);
  const char* why = nullptr;
  ASSERT_EQ(m.request(req(OperatorRequestKind::kLand), flying(2.0), &why), Status::kOk);
  EXPECT_EQ(m.mode(), OperatorMode::kLand);
  EXPECT_EQ(m.request(req(OperatorRequestKind::kLand), flying(2.0), &why), Status::kOk);
  EXPECT_STREQ(why, "land: already landing");
  // the descent reference: at most land_speed_m_s (0.3) downwards, level
  const TrajectorySample<double>* s = m.moveSamples();
  double max_descent = 0;
  for (int i = 0; i < m.moveSampleCount(); ++i) {
    max_descent = std::fmax(max_descent, -s[i].velocity_m_s[2]);
    EXPECT_DOUBLE_EQ(s[i].position_m[0], 1.0);
  }
  EXPECT_NEAR(max_descent, 0.3, 1e-9);
  // the vehicle follows (the reference near it): no touchdown however long it is slow
  double t = 2.0;
  for (; t < 4.0; t += 0.01) m.update(flying(t, Vec3<double>(1, 2, 3 - 0.3 * std::fmax(0, t - 2.5))));
  EXPECT_EQ(m.mode(), OperatorMode::kLand);
  // still at z = 2.5 with the reference below but the MPC holding hover thrust: slowed in the
  // air (perception terms, a gust), not on the ground: no touchdown
  for (double t_end = t + 1.0; t < t_end; t += 0.01) m.update(flying(t, Vec3<double>(1, 2, 2.5)));
  EXPECT_EQ(m.mode(), OperatorMode::kLand);
  // on the ground at z = 2.5 while the reference goes on down and the MPC pushes down:
  // touchdown after touchdown_time_s
  int ticks_pressing = 0;
  for (; t < 9.0 && m.mode() == OperatorMode::kLand; t += 0.01) {
    In in = flying(t, Vec3<double>(1, 2, 2.5));
    in.thrust_ratio = 0.3;
    m.update(in);
    ++ticks_pressing;
  }
  EXPECT_NEAR(ticks_pressing, 51, 1);  // 0.5 s
  EXPECT_EQ(m.mode(), OperatorMode::kLanded);
  EXPECT_FALSE(m.streams());
  EXPECT_STREQ(m.lastTransitionReason(), "touchdown: idle, setpoints stopped");
  // landed stays landed (and silent) while PX4 is armed in offboard; disarming ends it
  EXPECT_FALSE(m.update(flying(t + 1, Vec3<double>(1, 2, 2.5))));
  EXPECT_TRUE(m.update(flying(t + 2, Vec3<double>(1, 2, 2.5), false)));
  EXPECT_EQ(m.mode(), OperatorMode::kReady);
}

TEST(OperatorModes, EstimateLossStopsTheStreamAfterItsGraceAndStaysSilentUntilPx4LeavesOffboard) {
  Modes m;
  engage(m);
  In in = flying(2.0);
  m.update(in);
  in.estimate_usable = false;
  in.t_s = 2.1;
  EXPECT_FALSE(m.update(in));  // within estimate_loss_s (0.2): the controller's fallback flies
  EXPECT_TRUE(m.streams());
  in.t_s = 2.2;
  EXPECT_TRUE(m.update(in));
  EXPECT_EQ(m.mode(), OperatorMode::kLost);
  EXPECT_FALSE(m.streams());
  // the estimate is back while PX4 is still in offboard: silent (no take-over behind PX4's back)
  in = flying(2.5);
  EXPECT_FALSE(m.update(in));
  EXPECT_EQ(m.mode(), OperatorMode::kLost);
  const char* why = nullptr;
  EXPECT_EQ(m.request(req(OperatorRequestKind::kHold), in, &why), Status::kInvalidArgument);
  // PX4 left offboard (its failsafe): ready, and a new switch to offboard engages again
  in = flying(3.5, Vec3<double>(0, 0, 1), false);
  EXPECT_TRUE(m.update(in));
  EXPECT_EQ(m.mode(), OperatorMode::kReady);
  in = flying(3.6, Vec3<double>(0, 0, 1));
  EXPECT_TRUE(m.update(in));
  EXPECT_EQ(m.mode(), OperatorMode::kHold);
  EXPECT_EQ(m.holdPosition(), Vec3<double>(0, 0, 1));
}

TEST(OperatorModes, LeavingOffboardWhileEngagedGoesBackToReady) {
  Modes m;
  engage(m);
  EXPECT_TRUE(m.update(flying(2.0, Vec3<double>(1, 2, 3), false)));
  EXPECT_EQ(m.mode(), OperatorMode::kReady);
  EXPECT_STREQ(m.lastTransitionReason(), "PX4 left offboard or disarmed");
}

TEST(OperatorModes, PointOfInterestLossInAGoalHoldsWhereTheVehicleIsWhenConfigured) {
  Modes m;
  OperatorConfig<double> c;
  c.poi_loss_hold_s = 0.5;
  ASSERT_EQ(m.configure(c, nullptr), Status::kOk);
  engage(m);
  const char* why = nullptr;
  ASSERT_EQ(m.request(req(OperatorRequestKind::kGoal, Vec3<double>(5, 2, 3)), flying(2.0), &why), Status::kOk);
  In in = flying(2.1, Vec3<double>(1.1, 2, 3));
  in.poi_usable = false;
  EXPECT_FALSE(m.update(in));
  in.t_s = 2.6;
  in.position_m = Vec3<double>(1.4, 2, 3);
  EXPECT_TRUE(m.update(in));
  EXPECT_EQ(m.mode(), OperatorMode::kHold);
  EXPECT_EQ(m.holdPosition(), Vec3<double>(1.4, 2, 3));
  EXPECT_STREQ(m.lastTransitionReason(), "point of interest lost: holding where it is");
}

TEST(OperatorModes, GroundLinkLossLandsWhenConfiguredSo) {
  Modes m;
  OperatorConfig<double> c;
  c.ground_loss_timeout_s = 1.0;
  c.ground_loss_answer = GroundLossAnswer::kLand;
  ASSERT_EQ(m.configure(c, nullptr), Status::kOk);
  engage(m);
  In in = flying(2.0);
  m.update(in);  // heard at 2.0 s
  in.vehicle.ground_link_alive = false;
  in.t_s = 2.01;
  m.update(in);
  EXPECT_EQ(m.mode(), OperatorMode::kHold);
  in.t_s = 2.99;
  m.update(in);
  EXPECT_EQ(m.mode(), OperatorMode::kHold);
  in.t_s = 3.0;
  EXPECT_TRUE(m.update(in));
  EXPECT_EQ(m.mode(), OperatorMode::kLand);
  EXPECT_STREQ(m.lastTransitionReason(), "ground link lost: landing");
}

TEST(OperatorModes, ACircleIsAMoveToItsStartThenLapsAtTheRadiusFacingTheCentreEndingAtRest) {
  Modes m;
  engage(m);  // holds (1, 2, 3)
  OperatorRequest<double> r;
  r.kind = OperatorRequestKind::kCircle;
  r.position_m = Vec3<double>(1, 2, 3);  // around where it holds: start 1.5 m east
  r.radius_m = 1.5;
  r.laps = 2;
  r.speed_m_s = 2.0;
  const char* why = nullptr;
  ASSERT_EQ(m.request(r, flying(2.0), &why), Status::kOk) << why;
  EXPECT_EQ(m.mode(), OperatorMode::kTrajectory);
  EXPECT_STREQ(m.lastTransitionReason(), "circle");
  const TrajectorySample<double>* s = m.moveSamples();
  const int n = m.moveSampleCount();
  ASSERT_GT(n, 50);
  ASSERT_LE(n, Modes::kMoveSamples);
  EXPECT_EQ(s[0].position_m, Vec3<double>(1, 2, 3));
  const Vec3<double> start(2.5, 2, 3);
  EXPECT_LT((s[n - 1].position_m - start).norm(), 1e-9);
  EXPECT_LT(s[n - 1].velocity_m_s.norm(), 1e-9);
  // once at the start: on the circle, facing the centre, never faster than the speed
  int on_circle = 0;
  double v_max = 0, turned = 0;
  for (int i = 1; i < n; ++i) {
    EXPECT_GT(s[i].t_s, s[i - 1].t_s);
    const Vec3<double> d = s[i].position_m - r.position_m;
    if (std::fabs(d.norm() - 1.5) < 1e-9 && s[i].t_s > s[0].t_s + 0.5) {
      ++on_circle;
      const double to_centre = std::atan2(-d[1], -d[0]);
      EXPECT_NEAR(std::remainder(s[i].yaw_rad - to_centre, 2 * M_PI), 0, 1e-9) << i;
      turned += std::fabs(s[i].yaw_rad - s[i - 1].yaw_rad);
      // centripetal acceleration in the reference
      const double v = s[i].velocity_m_s.norm();
      v_max = std::fmax(v_max, v);
    }
    EXPECT_LT(std::fabs(s[i].yaw_rad - s[i - 1].yaw_rad), 0.5) << "the heading is continuous at " << i;
  }
  EXPECT_GT(on_circle, 40);
  EXPECT_LE(v_max, 2.0 * (1 + 1e-9));
  EXPECT_NEAR(turned, 2 * 2 * M_PI, 0.3);  // two laps of heading
  // flown: hold at the start once there after the end
  EXPECT_FALSE(m.update(flying(s[n - 1].t_s - 0.1, start)));
  EXPECT_TRUE(m.update(flying(s[n - 1].t_s + 0.01, start)));
  EXPECT_EQ(m.mode(), OperatorMode::kHold);
  EXPECT_STREQ(m.lastTransitionReason(), "trajectory flown");
}

TEST(OperatorModes, CirclesAndWaypointsOutsideTheirLimitsAreRefusedNamingWhy) {
  Modes m;
  engage(m);
  const char* why = nullptr;
  OperatorRequest<double> c;
  c.kind = OperatorRequestKind::kCircle;
  c.position_m = Vec3<double>(1, 2, 3);
  c.radius_m = 1.0;
  c.laps = 1;
  c.speed_m_s = 3.0;  // 9 m/s^2 centripetal
  EXPECT_EQ(m.request(c, flying(2.0), &why), Status::kInvalidArgument);
  EXPECT_STREQ(why, "circle refused: speed^2 / radius above circle_max_accel_m_s2");
  c.speed_m_s = 1.0;
  c.radius_m = 0.1;
  EXPECT_EQ(m.request(c, flying(2.0), &why), Status::kInvalidArgument);
  c.radius_m = NAN;
  EXPECT_EQ(m.request(c, flying(2.0), &why), Status::kNonFiniteInput);
  c.radius_m = 1.0;
  c.position_m = Vec3<double>(30, 2, 3);
  EXPECT_EQ(m.request(c, flying(2.0), &why), Status::kInvalidArgument);
  EXPECT_STREQ(why, "circle refused: its start is farther from the vehicle than goal_max_distance_m");
  OperatorRequest<double> w;
  w.kind = OperatorRequestKind::kWaypoints;
  w.speed_m_s = 1.0;
  w.waypoint_count = 0;
  EXPECT_EQ(m.request(w, flying(2.0), &why), Status::kInvalidArgument);
  w.waypoint_count = 2;
  w.waypoint_m[0] = Vec3<double>(2, 2, 3);
  w.waypoint_m[1] = Vec3<double>(14, 2, 3);  // 12 m from the one before
  EXPECT_EQ(m.request(w, flying(2.0), &why), Status::kInvalidArgument);
  EXPECT_STREQ(why, "waypoints refused: a waypoint farther from the one before than goal_max_distance_m");
  EXPECT_EQ(m.mode(), OperatorMode::kHold);
}

TEST(OperatorModes, WaypointsAreFlownInOrderStoppingAtEach) {
  Modes m;
  engage(m);
  OperatorRequest<double> w;
  w.kind = OperatorRequestKind::kWaypoints;
  w.speed_m_s = 1.0;
  w.waypoint_count = 3;
  w.waypoint_m[0] = Vec3<double>(2, 2, 3);
  w.waypoint_m[1] = Vec3<double>(2, 3, 3.5);
  w.waypoint_m[2] = Vec3<double>(1, 3, 3);
  w.waypoint_use_yaw[1] = true;
  w.waypoint_yaw_rad[1] = 1.2;
  const char* why = nullptr;
  ASSERT_EQ(m.request(w, flying(2.0), &why), Status::kOk) << why;
  const TrajectorySample<double>* s = m.moveSamples();
  const int n = m.moveSampleCount();
  int next = 0;
  for (int i = 1; i < n; ++i) {
    EXPECT_GT(s[i].t_s, s[i - 1].t_s) << i;
    if (next < 3 && (s[i].position_m - w.waypoint_m[next]).norm() < 1e-9) {
      EXPECT_LT(s[i].velocity_m_s.norm(), 1e-9) << "at rest at waypoint " << next;
      if (next == 1) {
        EXPECT_NEAR(s[i].yaw_rad, 1.2, 1e-9);
      }
      ++next;
    }
  }
  EXPECT_EQ(next, 3) << "every waypoint, in order";
  EXPECT_NEAR(s[n - 1].yaw_rad, 1.2, 1e-9) << "the last one keeps the heading in force";
}

TEST(OperatorModes, ConfigurationOutsideItsRangesIsRefusedNamingTheKey) {
  Modes m;
  OperatorConfig<double> c;
  c.land_speed_m_s = 3.0;
  const char* why = nullptr;
  EXPECT_EQ(m.configure(c, &why), Status::kInvalidArgument);
  EXPECT_STREQ(why, "land_speed_m_s must lie in [0.05, 1.5]");
  c = OperatorConfig<double>();
  c.move.speed_m_s = NAN;
  EXPECT_EQ(m.configure(c, &why), Status::kInvalidArgument);
  EXPECT_STREQ(why, "move_speed_m_s must lie in [0.05, 5]");
  c = OperatorConfig<double>();
  c.engage = static_cast<EngageSource>(7);
  EXPECT_EQ(m.configure(c, &why), Status::kInvalidArgument);
  EXPECT_EQ(m.config().land_speed_m_s, 0.3);  // unchanged
  // every key of the table is a field (a misspelt key would refuse every set)
  for (const ValueRange& r : kOperatorRanges) EXPECT_NE(operatorSlot(c, r.key), nullptr) << r.key;
}

// ---- the moves ----------------------------------------------------------------------------

template <typename S>
void checkMove(const Vec3<S>& p0, S yaw0, const Vec3<S>& p1, S yaw1, const MoveLimits<S>& lim) {
  TrajectorySample<S> s[128];
  const int n = writeRestToRest(p0, yaw0, p1, yaw1, S(10), lim, S(0.05), s, 128);
  ASSERT_GE(n, 2);
  EXPECT_EQ(s[0].position_m, p0);
  EXPECT_EQ(s[0].t_s, S(10));
  EXPECT_LT((s[n - 1].position_m - p1).norm(), S(1e-5));
  EXPECT_LT(s[n - 1].velocity_m_s.norm(), S(1e-6));
  EXPECT_NEAR(double(s[n - 1].yaw_rad), double(yaw0 + shortestTurn(yaw0, yaw1)), 1e-5);
  double v_max = 0, a_max = 0;
  for (int i = 0; i < n; ++i) {
    if (i > 0) {
      EXPECT_GT(s[i].t_s, s[i - 1].t_s);
    }
    v_max = std::fmax(v_max, double(s[i].velocity_m_s.norm()));
    a_max = std::fmax(a_max, double(s[i].acceleration_m_s2.norm()));
  }
  EXPECT_LE(v_max, double(lim.speed_m_s) * (1 + 1e-5));
  EXPECT_LE(a_max, double(lim.accel_m_s2) * (1 + 1e-5));
}

TEST(RestToRest, ReachesTheTargetAtRestWithinTheSpeedAndAccelerationLimits) {
  MoveLimits<double> lim;
  checkMove<double>(Vec3<double>(0, 0, 1), 0.0, Vec3<double>(3, -1, 2), 0.5, lim);
  checkMove<double>(Vec3<double>(0, 0, 1), 0.0, Vec3<double>(0.05, 0, 1), 0.0, lim);  // no cruise
  checkMove<float>(Vec3<float>(0, 0, 1), 3.0f, Vec3<float>(2, 0, 1), -3.0f, MoveLimits<float>());
  lim.speed_m_s = 0.3;
  checkMove<double>(Vec3<double>(1, 2, 3), 0.3, Vec3<double>(1, 2, -17), 0.3, lim);  // a landing: long, spaced out
}

TEST(RestToRest, TheProfilesRateAndAccelerationAreTheDerivativesOfItsProgress) {
  for (const double v : {0.5, 3.0, 40.0}) {  // with a cruise, without one
    const SmoothTrapezoid<double> p(v, 2.0);
    const double h = 1e-6, total = p.duration();
    EXPECT_NEAR(p.at(total).sigma, 1.0, 1e-12);
    for (double t = 0.013; t < total; t += total / 37) {
      const Progress<double> a = p.at(t), lo = p.at(t - h), hi = p.at(t + h);
      EXPECT_NEAR((hi.sigma - lo.sigma) / (2 * h), a.rate, 1e-6 * (1 + v)) << "v " << v << " t " << t;
      EXPECT_NEAR((hi.rate - lo.rate) / (2 * h), a.accel, 1e-4 * (1 + v * v)) << "v " << v << " t " << t;
      EXPECT_LE(a.rate, v * (1 + 1e-12));
      EXPECT_LE(std::fabs(a.accel), 2.0 * (1 + 1e-9));
    }
  }
}

TEST(RestToRest, TurnsTheShortWayAndATurnOnTheSpotObeysTheYawLimits) {
  MoveLimits<double> lim;
  TrajectorySample<double> s[128];
  const int n = writeRestToRest<double>(Vec3<double>(0, 0, 1), 3.0, Vec3<double>(0, 0, 1), -3.0, 0.0, lim, 0.05, s, 128);
  ASSERT_GE(n, 2);
  EXPECT_NEAR(s[n - 1].yaw_rad - 3.0, 2 * M_PI - 6.0, 1e-9);  // +0.28 rad, not -6 rad
  // turn of 0.28 rad at <= 0.5 rad/s: at least 0.28 / 0.5 s
  EXPECT_GE(s[n - 1].t_s, 0.28 / 0.5);
}

TEST(RestToRest, RefusesNonFiniteInputsAndBadLimitsWithZeroSamples) {
  TrajectorySample<double> s[8];
  MoveLimits<double> lim;
  EXPECT_EQ(writeRestToRest<double>(Vec3<double>(NAN, 0, 0), 0, Vec3<double>::Zero(), 0, 0, lim, 0.05, s, 8), 0);
  EXPECT_EQ(writeRestToRest<double>(Vec3<double>::Zero(), 0, Vec3<double>::Zero(), NAN, 0, lim, 0.05, s, 8), 0);
  lim.accel_m_s2 = 0;
  EXPECT_EQ(writeRestToRest<double>(Vec3<double>::Zero(), 0, Vec3<double>(1, 0, 0), 0, 0, lim, 0.05, s, 8), 0);
  EXPECT_EQ(writeRestToRest<double>(Vec3<double>::Zero(), 0, Vec3<double>(1, 0, 0), 0, 0, MoveLimits<double>(), 0.05, s, 1), 0);
}

}  // namespace
