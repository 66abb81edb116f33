// The operator modes flown closed loop: FlightApp<S> with the real PAMPC controller, a scripted
// operator link playing PX4's mode and the ground station, and a plant that is not the
// controller's model (a 20 ms lag on the body rates, thrust 3 % weaker than commanded, a ground
// at z = 0). PX4 is modelled as far as the app can see it: the plant follows the commands only
// while PX4 is armed in offboard and the setpoint is streamed (not kIdle); otherwise it holds.
// Float and double (the board flies float). About 25 s of simulated flight each, injected time.
// Without a point of interest: the perception terms trade position for the view by design.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <memory>

#include "firmware/app/flight_app_types.hpp"
#include "firmware/model/quadrotor_dynamics.hpp"
#include "firmware/model/quaternion.hpp"
#include "tests/app/fake_hal.hpp"
#include "tests/support/allocation_counter.hpp"

namespace {

using namespace pampc;
using namespace pampc::test;

template <typename S>
struct GroundedPlant {
  Vec<S, kNx> x = Vec<S, kNx>::Zero();
  Vec3<S> rate_rad_s = Vec3<S>::Zero();
  QuadrotorDynamics<S> f;
  S thrust_gain = S(0.97);   // the vehicle is 3 % weaker than the model
  S rate_tau_s = S(0.02);
  explicit GroundedPlant(const Vec3<S>& p) {
    x.template segment<3>(sx::kPos) = p;
    x[sx::kQuat] = S(1);
  }
  bool onGround() const { return x[sx::kPos + 2] <= S(0); }
  void step(const RateCommand<S>& cmd, S dt_s) {
    const int n = 20;
    const S h = dt_s / S(n);
    for (int i = 0; i < n; ++i) {
      rate_rad_s += (h / rate_tau_s) * (cmd.bodyrate_rad_s - rate_rad_s);
      Vec<S, kNu> u;
      u << thrust_gain * cmd.thrust_m_s2, rate_rad_s;
      Vec<S, kNx> xdot;
      f.evaluate(x, u, xdot);
      x += h * xdot;
      x.template segment<4>(sx::kQuat).normalize();
      if (x[sx::kPos + 2] <= S(0) && x[sx::kVel + 2] <= S(0)) {  // ground contact: stops, levels
        x[sx::kPos + 2] = S(0);
        x.template segment<3>(sx::kVel).setZero();
        const Vec4<S> q = x.template segment<4>(sx::kQuat);
        x.template segment<4>(sx::kQuat) = quat::fromYaw(app::yawOf(q));
        rate_rad_s.setZero();
      }
    }
  }
};

template <typename S>
struct OperatorRig {
  FakeClock clock;
  FakeEstimates<S> est;
  FakePois<S> poi;
  FakeCommands<S> cmd;
  FakeLog<S> log;
  FakeOperatorLink<S> link;
  app::FlightApp<S> app;
  GroundedPlant<S> plant;
  int tick = 0;
  bool estimator_alive = true;
  std::uint32_t streamed = 0, idle_sent = 0;

  explicit OperatorRig(const Vec3<S>& start)
      : app(app::FlightAppHal<S>{&clock, &est, &poi, &cmd, nullptr, nullptr, &log, &link}), plant(start) {
    const char* why = nullptr;
    EXPECT_EQ(app.configure(ControllerParams<S>(), &why), Status::kOk) << (why ? why : "");
    EXPECT_EQ(app.configureOperatorModes(app::OperatorConfig<S>(), &why), Status::kOk) << (why ? why : "");
    cmd.external_rate_loop = true;
    // No point of interest: the perception terms would trade the position for the view (a
    // point on the ground makes it climb to see it), and these tests are of the modes.
    poi.next.valid = false;
    link.mode.known = true;
  }
  S now() const { return S(0.01) * static_cast<S>(tick); }
  void setPx4(bool armed, bool offboard) {
    link.mode.armed = armed;
    link.mode.offboard = offboard;
  }
  void period() {
    const S t = now();
    if (estimator_alive) {
      est.next.stamp_s = t;
      est.next.x = plant.x;
      est.next.valid = true;
    }
    poi.next.stamp_s = t;
    app.controlTick(t);
    const bool sent = cmd.last.source != CommandSource::kIdle;
    sent ? ++streamed : ++idle_sent;
    if (link.mode.armed && link.mode.offboard && sent) plant.step(cmd.last, S(0.01));
    if (std::getenv("PAMPC_OPERATOR_TRACE") != nullptr && tick % 20 == 0)
      std::printf("t=%.2f mode=%s src=%d reasons=0x%x status=%d p=(%.3f %.3f %.3f) c=%.2f\n", double(t),
                  operatorModeName(app.operatorModes().mode()), int(cmd.last.source),
                  unsigned(cmd.last.fallback_reasons), int(cmd.last.solver_status), double(plant.x[0]),
                  double(plant.x[1]), double(plant.x[2]), double(cmd.last.thrust_m_s2));
    ++tick;
  }
  void runFor(double seconds) {
    const int n = static_cast<int>(seconds * 100 + 0.5);
    for (int i = 0; i < n; ++i) period();
  }
  // Runs until the mode is m (or the time is up); true when it got there.
  bool runUntil(OperatorMode m, double max_seconds) {
    for (int i = 0; i < static_cast<int>(max_seconds * 100); ++i) {
      if (app.operatorModes().mode() == m) return true;
      period();
    }
    return app.operatorModes().mode() == m;
  }
  Vec3<S> position() const { return plant.x.template segment<3>(sx::kPos); }
  void request(OperatorRequestKind k, const Vec3<S>& p = Vec3<S>::Zero(), bool use_yaw = false, S yaw = S(0)) {
    OperatorRequest<S> r;
    r.kind = k;
    r.position_m = p;
    r.use_yaw = use_yaw;
    r.yaw_rad = yaw;
    link.push(r);
  }
};

template <typename S>
void takeoffGoalLand() {
  const Vec3<S> ground(S(0.5), S(-0.3), S(0));
  auto rig = std::make_unique<OperatorRig<S>>(ground);
  rig->runFor(0.5);  // PX4 disarmed: ready, streaming a hold of the pose
  EXPECT_EQ(rig->app.operatorModes().mode(), OperatorMode::kReady);
  EXPECT_GT(rig->streamed, 40u);
  rig->setPx4(true, true);  // the pilot arms and switches to offboard
  rig->runFor(2.0);
  ASSERT_EQ(rig->app.operatorModes().mode(), OperatorMode::kHold);
  EXPECT_LT((rig->position() - ground).norm(), S(0.05)) << "engage holds the pose";

  rig->request(OperatorRequestKind::kTakeoff);
  {
    AllocationScope scope;  // a request, a move planned, its flight: nothing allocated
    rig->period();
    ASSERT_EQ(rig->app.operatorModes().mode(), OperatorMode::kTakeoff);
    ASSERT_TRUE(rig->runUntil(OperatorMode::kHold, 8.0)) << "took off";
    EXPECT_EQ(scope.allocations(), 0u);
  }
  rig->runFor(1.0);
  const Vec3<S> top = ground + Vec3<S>(S(0), S(0), S(1));
  EXPECT_LT((rig->position() - top).norm(), S(0.05));

  const Vec3<S> goal(S(2), S(1), S(1.5));
  rig->request(OperatorRequestKind::kGoal, goal, true, S(0.5));
  rig->period();
  ASSERT_EQ(rig->app.operatorModes().mode(), OperatorMode::kGoal);
  ASSERT_TRUE(rig->runUntil(OperatorMode::kHold, 10.0)) << "reached the goal";
  rig->runFor(1.0);
  EXPECT_LT((rig->position() - goal).norm(), S(0.05));
  // the goal's heading (0.5 rad) is a reference like any other: the perception terms trade it
  // against keeping the point in view, so it is not asserted here

  rig->request(OperatorRequestKind::kLand);
  rig->period();
  ASSERT_EQ(rig->app.operatorModes().mode(), OperatorMode::kLand);
  const S descent_start_z = rig->position()[2];
  double max_descent = 0;
  for (int i = 0; i < 1500 && rig->app.operatorModes().mode() == OperatorMode::kLand; ++i) {
    rig->period();
    max_descent = std::fmax(max_descent, -double(rig->plant.x[sx::kVel + 2]));
  }
  ASSERT_EQ(rig->app.operatorModes().mode(), OperatorMode::kLanded) << "touched down";
  EXPECT_TRUE(rig->plant.onGround());
  EXPECT_LT(max_descent, 0.3 * 1.3) << "descends at about land_speed_m_s";
  EXPECT_LT((rig->position().template head<2>() - goal.template head<2>()).norm(), S(0.1));
  const std::uint32_t streamed = rig->streamed;
  rig->runFor(1.0);
  EXPECT_EQ(rig->streamed, streamed) << "landed: nothing streamed";
  EXPECT_EQ(rig->cmd.last.source, CommandSource::kIdle);
  rig->setPx4(false, false);  // PX4 disarms
  rig->runFor(0.1);
  EXPECT_EQ(rig->app.operatorModes().mode(), OperatorMode::kReady);

  // every change was announced, every request answered yes
  EXPECT_EQ(rig->link.answers, 3);
  for (int i = 0; i < rig->link.answers; ++i) EXPECT_EQ(rig->link.answer[i].result, Status::kOk);
  EXPECT_EQ(static_cast<std::uint32_t>(rig->link.changes), rig->app.counters().operator_transitions);
  EXPECT_EQ(rig->log.last.operator_mode, static_cast<std::uint8_t>(OperatorMode::kReady));
  std::printf("[ info ] descent from %.2f m, max descent speed %.3f m/s\n", double(descent_start_z), max_descent);
}

TEST(OperatorFlight, EngageTakeoffGoalAndLandEachReachTheirTargetInDouble) { takeoffGoalLand<double>(); }
TEST(OperatorFlight, EngageTakeoffGoalAndLandEachReachTheirTargetInFloat) { takeoffGoalLand<float>(); }

template <typename S>
void estimateLossIsLatched() {
  const Vec3<S> start(S(0), S(0), S(1));
  auto rig = std::make_unique<OperatorRig<S>>(start);
  rig->setPx4(true, true);  // already in offboard: engages as soon as it is ready
  rig->runFor(2.0);
  ASSERT_EQ(rig->app.operatorModes().mode(), OperatorMode::kHold);
  rig->estimator_alive = false;  // the VIO dies: the last estimate grows old
  const int lost_at = rig->tick;
  ASSERT_TRUE(rig->runUntil(OperatorMode::kLost, 1.0));
  const double silent_after_s = 0.01 * (rig->tick - lost_at);
  // within estimate_max_age_s (0.1) + estimate_loss_s (0.2) + a tick
  EXPECT_GE(silent_after_s, 0.29);
  EXPECT_LE(silent_after_s, 0.32);
  rig->runFor(0.3);
  EXPECT_EQ(rig->cmd.last.source, CommandSource::kIdle);
  // the estimate comes back while PX4 is still in offboard: the app stays silent
  rig->estimator_alive = true;
  rig->runFor(0.5);
  EXPECT_EQ(rig->app.operatorModes().mode(), OperatorMode::kLost);
  EXPECT_EQ(rig->cmd.last.source, CommandSource::kIdle);
  // PX4's failsafe took it out of offboard: ready; the pilot switches back: engaged again
  rig->setPx4(true, false);
  rig->runFor(0.1);
  EXPECT_EQ(rig->app.operatorModes().mode(), OperatorMode::kReady);
  rig->setPx4(true, true);
  rig->runFor(0.1);
  EXPECT_EQ(rig->app.operatorModes().mode(), OperatorMode::kHold);
}

TEST(OperatorFlight, EstimateLossStopsTheStreamAndTheAppDoesNotTakeOverAgainBehindPx4InDouble) {
  estimateLossIsLatched<double>();
}
TEST(OperatorFlight, EstimateLossStopsTheStreamAndTheAppDoesNotTakeOverAgainBehindPx4InFloat) {
  estimateLossIsLatched<float>();
}

template <typename S>
void circleAndWaypoints() {
  auto rig = std::make_unique<OperatorRig<S>>(Vec3<S>(S(0), S(0), S(1)));
  rig->setPx4(true, true);
  rig->runFor(1.0);
  ASSERT_EQ(rig->app.operatorModes().mode(), OperatorMode::kHold);
  OperatorRequest<S> c;
  c.kind = OperatorRequestKind::kCircle;
  c.position_m = Vec3<S>(S(-1), S(0), S(1));  // the start, 1 m east of the centre, is where it holds
  c.radius_m = S(1);
  c.laps = S(1);
  c.speed_m_s = S(1);
  rig->link.push(c);
  rig->period();
  ASSERT_EQ(rig->app.operatorModes().mode(), OperatorMode::kTrajectory);
  double max_radial = 0, max_height = 0, max_angle = 0;
  for (int i = 0; i < 2000 && rig->app.operatorModes().mode() == OperatorMode::kTrajectory; ++i) {
    rig->period();
    const Vec3<S> d = rig->position() - c.position_m;
    max_radial = std::fmax(max_radial, std::fabs(double(d.template head<2>().norm()) - 1.0));
    max_height = std::fmax(max_height, std::fabs(double(d[2])));
    max_angle = std::fmax(max_angle, std::fabs(std::atan2(double(d[1]), double(d[0]))));
  }
  ASSERT_EQ(rig->app.operatorModes().mode(), OperatorMode::kHold) << "the circle was flown";
  EXPECT_GT(max_angle, 3.0) << "all the way round";
  EXPECT_LT(max_radial, 0.1);
  EXPECT_LT(max_height, 0.1);
  rig->runFor(1.0);
  EXPECT_LT((rig->position() - Vec3<S>(S(0), S(0), S(1))).norm(), S(0.05));

  OperatorRequest<S> w;
  w.kind = OperatorRequestKind::kWaypoints;
  w.speed_m_s = S(1);
  w.waypoint_count = 3;
  w.waypoint_m[0] = Vec3<S>(S(1), S(0), S(1.5));
  w.waypoint_m[1] = Vec3<S>(S(1), S(1), S(1.5));
  w.waypoint_m[2] = Vec3<S>(S(0), S(1), S(1));
  rig->link.push(w);
  double closest[3] = {1e9, 1e9, 1e9};
  for (int i = 0; i < 3000; ++i) {
    rig->period();
    for (int k = 0; k < 3; ++k) closest[k] = std::fmin(closest[k], double((rig->position() - w.waypoint_m[k]).norm()));
    if (i > 10 && rig->app.operatorModes().mode() == OperatorMode::kHold) break;
  }
  ASSERT_EQ(rig->app.operatorModes().mode(), OperatorMode::kHold) << "the waypoints were flown";
  for (int k = 0; k < 3; ++k) EXPECT_LT(closest[k], 0.05) << "waypoint " << k;
  std::printf("[ info ] circle: radial error max %.3f m, height %.3f m; waypoints passed within %.3f, %.3f, %.3f m\n",
              max_radial, max_height, closest[0], closest[1], closest[2]);
}

TEST(OperatorFlight, ACircleAndWaypointsAreFlownInDouble) { circleAndWaypoints<double>(); }
TEST(OperatorFlight, ACircleAndWaypointsAreFlownInFloat) { circleAndWaypoints<float>(); }

TEST(OperatorFlight, ARefusedGoalIsAnsweredWithItsReasonAndTheFlightIsUnchanged) {
  auto rig = std::make_unique<OperatorRig<double>>(Vec3<double>(0, 0, 1));
  rig->setPx4(true, true);
  rig->runFor(2.0);
  const Vec3<double> p = rig->position();
  rig->request(OperatorRequestKind::kGoal, Vec3<double>(50, 0, 1));
  rig->runFor(1.0);
  ASSERT_EQ(rig->link.answers, 1);
  EXPECT_EQ(rig->link.answer[0].result, Status::kInvalidArgument);
  EXPECT_STREQ(rig->link.answer[0].reason, "goal refused: farther from the vehicle than goal_max_distance_m");
  EXPECT_EQ(rig->app.operatorModes().mode(), OperatorMode::kHold);
  EXPECT_LT((rig->position() - p).norm(), 0.05);
  EXPECT_EQ(rig->app.counters().operator_refusals, 1u);
}

}  // namespace
