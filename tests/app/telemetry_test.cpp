// Telemetry of the plan (issue 13): FlightApp<S> with the real controller flying the model plant
// to a hover point 1.5 m away with a point of interest in view, a telemetry sink, float and
// double. The record every telemetry_every_ticks holds the solution's positions over the
// horizon (the first where the vehicle is, the last near the goal), the point's image position
// at each (in view), the solver's QP iterations and the tick's timings.
#include <gtest/gtest.h>

#include <cmath>
#include <memory>

#include "firmware/app/flight_app_types.hpp"
#include "firmware/model/quadrotor_dynamics.hpp"
#include "tests/app/fake_hal.hpp"
#include "tests/support/allocation_counter.hpp"

namespace {

using namespace pampc;
using namespace pampc::test;

template <typename S>
struct TelemetryRig {
  FakeClock clock;
  FakeEstimates<S> est;
  FakePois<S> poi;
  FakeCommands<S> cmd;
  FakeLog<S> log;
  FakeTelemetry<S> telemetry;
  app::FlightApp<S> app;
  Vec<S, kNx> x = Vec<S, kNx>::Zero();
  QuadrotorDynamics<S> f;
  int tick = 0;

  explicit TelemetryRig(int every)
      : app(app::FlightAppHal<S>{&clock, &est, &poi, &cmd, nullptr, nullptr, &log, nullptr, nullptr, &telemetry},
            config(every)) {
    const char* why = nullptr;
    EXPECT_EQ(app.configure(ControllerParams<S>(), &why), Status::kOk);
    EXPECT_EQ(app.setHoverReference(Vec3<S>(S(1.5), S(0), S(1)), S(0), false), Status::kOk);
    x[sx::kQuat] = S(1);
    x[sx::kPos + 2] = S(1);
    cmd.external_rate_loop = true;
    poi.next.valid = true;
    poi.next.position_w = Vec3<S>(S(4), S(0), S(0));
    poi.next.tracked_features = 30;
  }
  static app::FlightAppConfig<S> config(int every) {
    app::FlightAppConfig<S> c;
    c.telemetry_every_ticks = every;
    return c;
  }
  void period() {
    const S t = S(0.01) * static_cast<S>(tick++);
    est.next.stamp_s = t;
    est.next.x = x;
    est.next.valid = true;
    poi.next.stamp_s = t;
    app.controlTick(t);
    Vec<S, kNu> u;
    u << cmd.last.thrust_m_s2, cmd.last.bodyrate_rad_s;
    for (int i = 0; i < 20; ++i) {
      Vec<S, kNx> xdot;
      f.evaluate(x, u, xdot);
      x += S(0.0005) * xdot;
      x.template segment<4>(sx::kQuat).normalize();
    }
  }
};

template <typename S>
void telemetryOfThePlan() {
  auto rig = std::make_unique<TelemetryRig<S>>(10);
  rig->period();  // the initialisation tick
  {
    AllocationScope scope;  // the telemetry ticks allocate nothing
    for (int i = 1; i < 31; ++i) rig->period();  // ticks 0, 10, 20, 30 are telemetry ticks
    EXPECT_EQ(scope.allocations(), 0u);
  }
  EXPECT_EQ(rig->telemetry.count, 4u);
  const hal::TelemetryRecord<S>& r = rig->telemetry.last;
  EXPECT_EQ(r.tick_index, 30u);
  EXPECT_NEAR(double(r.t_s), 0.30, 1e-6);
  EXPECT_EQ(r.cmd_source, static_cast<std::uint8_t>(CommandSource::kPampc));
  EXPECT_EQ(r.operator_mode, hal::kLogNoOperatorMode);
  ASSERT_EQ(r.plan_points, hal::TelemetryRecord<S>::kPlanPoints);
  EXPECT_NEAR(double(r.plan_dt_s), 2.0 / 7.0, 1e-6);  // 2 s horizon over 8 points
  EXPECT_EQ(r.qp_iterations, rig->app.controller().solver().lastQpIterations());  // the feedback's
  EXPECT_GT(r.total_us, 0.0f);
  EXPECT_GE(r.total_us, r.feedback_us);
  // the first point is the vehicle (node 0 at the estimate), the last is near the goal, and the
  // plan stays between them (it may overshoot a little)
  const Vec<S, kNx>& x = rig->x;  // the plant after this tick's step: 10 ms on
  EXPECT_LT(std::fabs(double(r.plan_position_m[0][0] - x[0])), 0.05);
  EXPECT_GT(double(r.plan_position_m[7][0]), 1.2);
  EXPECT_GT(double(r.plan_position_m[4][0]), double(r.plan_position_m[0][0]) + 0.3);
  for (int k = 0; k < 8; ++k) {
    EXPECT_GT(double(r.plan_position_m[k][0]), double(x[0]) - 0.05) << k;
    EXPECT_LT(double(r.plan_position_m[k][0]), 1.7) << k;
    EXPECT_LT(std::fabs(double(r.plan_position_m[k][2]) - 1.0), 0.2) << k;
  }
  // the point of interest (4, 0, 0) ahead and below is in view along the plan
  for (int k = 0; k < 8; ++k) {
    EXPECT_TRUE(std::isfinite(r.plan_poi_u_px[k]) && std::isfinite(r.plan_poi_v_px[k])) << k;
    EXPECT_LT(std::fabs(double(r.plan_poi_u_px[k])), 320.0) << k;
  }
}

TEST(Telemetry, EveryTenthTickCarriesThePlanTheSolverAndTheTimingsInDouble) { telemetryOfThePlan<double>(); }
TEST(Telemetry, EveryTenthTickCarriesThePlanTheSolverAndTheTimingsInFloat) { telemetryOfThePlan<float>(); }

TEST(Telemetry, OffSendsNothingAndWithoutAPointTheImagePositionsAreNan) {
  auto off = std::make_unique<TelemetryRig<double>>(0);
  for (int i = 0; i < 30; ++i) off->period();
  EXPECT_EQ(off->telemetry.count, 0u);
  auto rig = std::make_unique<TelemetryRig<double>>(1);
  rig->poi.next.valid = false;
  for (int i = 0; i < 5; ++i) rig->period();
  EXPECT_EQ(rig->telemetry.count, 5u);
  for (int k = 0; k < 8; ++k) EXPECT_TRUE(std::isnan(rig->telemetry.last.plan_poi_u_px[k]));
}

TEST(Telemetry, BeforeTheControllerRunsThereIsNoPlan) {
  auto rig = std::make_unique<TelemetryRig<double>>(1);
  rig->app.controlTick(0.0);  // no valid estimate yet
  ASSERT_EQ(rig->telemetry.count, 1u);
  EXPECT_EQ(rig->telemetry.last.plan_points, 0);
  EXPECT_EQ(rig->telemetry.last.cmd_source, static_cast<std::uint8_t>(CommandSource::kIdle));
}

}  // namespace
