// FlightAppT's own logic with a scripted controller double: call order within a tick,
// initialisation, overrun reporting, the last-line defence against non-finite commands, the
// rate loop's choices, the log record, and no heap in the loop.
#include "firmware/app/flight_app.hpp"

#include "firmware/app/controller_parameter_store.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <limits>

#include "tests/app/fake_hal.hpp"
#include "tests/support/allocation_counter.hpp"

namespace {

using namespace pampc;
using namespace pampc::test;

template <typename S>
struct ScriptedController {
  EventTrace* trace = nullptr;
  int initialise_calls = 0;
  int hover_calls = 0;
  int trajectory_calls = 0;
  int trajectory_count = 0;
  TrajectorySample<S> trajectory_last{};
  Vec3<S> hover_position_m = Vec3<S>::Constant(S(-99));
  S hover_yaw_rad = S(-99);
  int overrun_reports = 0;
  int feedback_calls = 0;
  int prepare_calls = 0;
  int nan_at_feedback = -1;  // this feedback call returns NaN
  bool overrun_reported_before_last_feedback = false;
  int overrun_reports_at_last_feedback = 0;

  int configure_calls = 0;
  Status configure(const ControllerParams<S>& p, const char** reason) {
    ++configure_calls;
    return validate(p, reason);  // the real validation of the parameter set
  }
  Status initialise(const StateEstimate<S>&) {
    if (trace) trace->add('I');
    ++initialise_calls;
    return Status::kOk;
  }
  void setHoverReference(const Vec3<S>& p, S yaw, bool) {
    ++hover_calls;
    hover_position_m = p;
    hover_yaw_rad = yaw;
  }
  Status setTrajectoryReference(const TrajectorySample<S>* samples, int count) {
    ++trajectory_calls;
    trajectory_count = count;
    if (count > 0) trajectory_last = samples[count - 1];
    return Status::kOk;
  }
  void reportDeadlineOverrun() {
    if (trace) trace->add('O');
    ++overrun_reports;
  }
  RateCommand<S> feedback(const StateEstimate<S>&, const PoiMeasurement<S>&, S t_s) {
    if (trace) trace->add('F');
    overrun_reported_before_last_feedback = overrun_reports > overrun_reports_at_last_feedback;
    overrun_reports_at_last_feedback = overrun_reports;
    RateCommand<S> c;
    c.stamp_s = t_s;
    c.thrust_m_s2 = S(9.81);
    c.bodyrate_rad_s = Vec3<S>(S(0.1), S(-0.2), S(0.3));
    c.source = CommandSource::kPampc;
    c.solver_status = Status::kOk;
    if (feedback_calls == nan_at_feedback) c.bodyrate_rad_s[1] = std::numeric_limits<S>::quiet_NaN();
    ++feedback_calls;
    return c;
  }
  Status prepare(S) {
    if (trace) trace->add('P');
    ++prepare_calls;
    return Status::kOk;
  }
};

// Returns the measured rate it was given as the first motor's thrust, so the test can see it.
template <typename S>
struct EchoRateLoop {
  Vec3<S> last_rate{};
  S last_dt = S(0);
  MotorCommand<S> update(const RateCommand<S>& cmd, const Vec3<S>& rate, S dt) {
    last_rate = rate;
    last_dt = dt;
    MotorCommand<S> m;
    m.thrust_n = {cmd.thrust_m_s2, rate[0], rate[1], rate[2]};
    return m;
  }
};

template <typename S>
StateEstimate<S> hoverEstimate(S t_s, const Vec3<S>& p, S yaw_rad) {
  StateEstimate<S> e;
  e.stamp_s = t_s;
  e.x.setZero();
  e.x.template segment<3>(sx::kPos) = p;
  e.x[sx::kQuat] = std::cos(yaw_rad / 2);
  e.x[sx::kQuat + 3] = std::sin(yaw_rad / 2);
  e.valid = true;
  return e;
}

template <typename S>
struct Rig {
  using App = app::FlightAppT<S, ScriptedController<S>, EchoRateLoop<S>>;
  EventTrace trace;
  FakeClock clock;
  FakeEstimates<S> est;
  FakePois<S> poi;
  FakeGyro<S> gyro;
  FakeCommands<S> cmd{&trace};
  FakeMotors<S> motors;
  FakeLog<S> log{&trace};
  App app;
  explicit Rig(bool with_gyro = false)
      : app(app::FlightAppHal<S>{&clock, &est, &poi, &cmd, &motors, with_gyro ? &gyro : nullptr, &log}) {
    app.controller().trace = &trace;
  }
};

TEST(FlightApp, SendsTheCommandRightAfterFeedbackAndPreparesBeforeLogging) {
  Rig<double> rig;
  rig.est.next = hoverEstimate(0.0, Vec3<double>(0, 0, 1), 0.0);
  rig.app.controlTick(0.0);
  rig.app.controlTick(0.01);
  // tick 1: init, feedback, command, prepare, log; tick 2: the same without init.
  EXPECT_STREQ(rig.trace.events, "IFCPLFCPL");
}

TEST(FlightApp, InitialisesTheControllerOnceAtTheFirstValidEstimateAndHoversThere) {
  Rig<double> rig;
  rig.app.controlTick(0.0);  // nothing received yet (invalid estimate)
  StateEstimate<double> nan_est = hoverEstimate(0.01, Vec3<double>(0, 0, 1), 0.0);
  nan_est.x[0] = std::nan("");
  rig.est.next = nan_est;
  rig.app.controlTick(0.01);
  EXPECT_EQ(rig.app.controller().initialise_calls, 0);
  EXPECT_FALSE(rig.app.controllerInitialised());

  const double yaw = 0.7;
  rig.est.next = hoverEstimate(0.02, Vec3<double>(1, 2, 3), yaw);
  rig.app.controlTick(0.02);
  rig.app.controlTick(0.03);
  EXPECT_EQ(rig.app.controller().initialise_calls, 1);
  EXPECT_TRUE(rig.app.controllerInitialised());
  EXPECT_EQ(rig.app.controller().hover_calls, 1);
  EXPECT_NEAR((rig.app.controller().hover_position_m - Vec3<double>(1, 2, 3)).norm(), 0.0, 1e-12);
  EXPECT_NEAR(rig.app.controller().hover_yaw_rad, yaw, 1e-12);
  EXPECT_EQ(rig.app.controller().feedback_calls, 4);  // feedback runs every tick, even uninitialised
}

TEST(FlightApp, AnExplicitReferenceIsNotOverwrittenByTheFirstEstimate) {
  Rig<double> rig;
  ASSERT_EQ(rig.app.setHoverReference(Vec3<double>(5, 0, 2), 0.0, false), Status::kOk);
  EXPECT_EQ(rig.app.setHoverReference(Vec3<double>(std::nan(""), 0, 2), 0.0, false),
            Status::kNonFiniteInput);
  // A non-finite reference reaches the controller (its fallback policy) and the caller is told.
  EXPECT_EQ(rig.app.controller().hover_calls, 2);
  ASSERT_EQ(rig.app.setHoverReference(Vec3<double>(5, 0, 2), 0.0, false), Status::kOk);
  rig.est.next = hoverEstimate(0.0, Vec3<double>(1, 2, 3), 0.0);
  rig.app.controlTick(0.0);
  EXPECT_EQ(rig.app.controller().hover_calls, 3) << "the first estimate does not override it";
  EXPECT_NEAR((rig.app.controller().hover_position_m - Vec3<double>(5, 0, 2)).norm(), 0.0, 1e-12);
}

TEST(FlightApp, AComputeOverrunIsReportedToTheControllerBeforeTheNextFeedback) {
  Rig<double> rig;
  rig.est.next = hoverEstimate(0.0, Vec3<double>(0, 0, 1), 0.0);
  rig.app.controlTick(0.0);  // init tick: not judged
  rig.app.controlTick(0.01);
  EXPECT_EQ(rig.app.counters().overruns, 0u);
  EXPECT_EQ(rig.app.controller().overrun_reports, 0);

  rig.clock.step_ns = 5000000;  // 3 clock reads per tick: 10 ms > 8 ms budget
  rig.app.controlTick(0.02);
  EXPECT_EQ(rig.app.counters().overruns, 1u);
  EXPECT_TRUE(rig.log.last.flags & hal::kLogFlagOverrun);
  EXPECT_NEAR(rig.log.last.total_us, 10000.0f, 1e-3f);
  EXPECT_EQ(rig.app.controller().overrun_reports, 0) << "reported at the next tick, not this one";

  rig.clock.step_ns = 1000;
  rig.trace.clear();
  rig.app.controlTick(0.03);
  EXPECT_EQ(rig.app.controller().overrun_reports, 1);
  EXPECT_TRUE(rig.app.controller().overrun_reported_before_last_feedback);
  EXPECT_STREQ(rig.trace.events, "OFCPL");
  EXPECT_TRUE(rig.log.last.flags & hal::kLogFlagOverrunReported);
  EXPECT_FALSE(rig.log.last.flags & hal::kLogFlagOverrun);

  rig.app.controlTick(0.04);  // reported once only
  EXPECT_EQ(rig.app.controller().overrun_reports, 1);

  rig.app.reportOverrun();  // from the loop runner
  rig.app.controlTick(0.05);
  EXPECT_EQ(rig.app.controller().overrun_reports, 2);
  EXPECT_EQ(rig.app.counters().external_overruns, 1u);
}

TEST(FlightApp, NeverSendsANonFiniteCommandEvenIfTheControllerProducedOne) {
  Rig<float> rig;
  rig.est.next = hoverEstimate(0.0f, Vec3<float>(0, 0, 1), 0.0f);
  rig.app.controller().nan_at_feedback = 3;
  for (int i = 0; i < 6; ++i) rig.app.controlTick(0.01f * static_cast<float>(i));
  EXPECT_EQ(rig.cmd.count, 6u);
  EXPECT_EQ(rig.cmd.non_finite, 0u);
  EXPECT_EQ(rig.app.counters().commands_replaced, 1u);
  // the replacement keeps the last thrust (9.81) with zero rates and says so
  rig.app.controller().nan_at_feedback = 6;
  rig.app.controlTick(0.06f);
  EXPECT_FLOAT_EQ(rig.cmd.last.thrust_m_s2, 9.81f);
  EXPECT_EQ(rig.cmd.last.bodyrate_rad_s.norm(), 0.0f);
  EXPECT_EQ(rig.cmd.last.source, CommandSource::kHoverHold);
  EXPECT_TRUE(rig.log.last.flags & hal::kLogFlagCommandReplaced);
}

TEST(FlightApp, RateTickUsesTheGyroWhenThereIsOneElseTheEstimatedRate) {
  Rig<double> with_gyro(true);
  with_gyro.est.next = hoverEstimate(0.0, Vec3<double>(0, 0, 1), 0.0);
  with_gyro.est.next.bodyrate_rad_s = Vec3<double>(9, 9, 9);
  with_gyro.gyro.next.valid = true;
  with_gyro.gyro.next.rate_rad_s = Vec3<double>(0.5, 0.6, 0.7);
  with_gyro.app.controlTick(0.0);
  with_gyro.app.rateTick(0.002, 0.002);
  EXPECT_EQ(with_gyro.motors.count, 1u);
  EXPECT_EQ(with_gyro.motors.last.thrust_n[1], 0.5);
  EXPECT_DOUBLE_EQ(with_gyro.motors.last.stamp_s, 0.002);
  EXPECT_DOUBLE_EQ(with_gyro.app.rateLoop().last_dt, 0.002);
  EXPECT_EQ(with_gyro.motors.last.thrust_n[0], 9.81);  // the control tick's thrust reached the loop

  with_gyro.gyro.next.valid = false;  // no measurement: feed-forward (measured := commanded)
  with_gyro.app.rateTick(0.004, 0.002);
  EXPECT_EQ(with_gyro.motors.last.thrust_n[1], 0.1);
  EXPECT_EQ(with_gyro.app.counters().rate_ticks_without_gyro, 1u);

  Rig<double> no_gyro(false);
  no_gyro.est.next = hoverEstimate(0.0, Vec3<double>(0, 0, 1), 0.0);
  no_gyro.est.next.bodyrate_rad_s = Vec3<double>(0.25, 0, 0);
  no_gyro.app.controlTick(0.0);
  no_gyro.app.rateTick(0.002, 0.002);
  EXPECT_EQ(no_gyro.motors.last.thrust_n[1], 0.25);
}

TEST(FlightApp, RateTickIsSkippedWhenAnExternalFlightControllerClosesTheRateLoop) {
  Rig<double> rig;
  rig.cmd.external_rate_loop = true;
  rig.app.rateTick(0.002, 0.002);
  EXPECT_EQ(rig.motors.count, 0u);
  EXPECT_EQ(rig.app.counters().rate_ticks_skipped, 1u);
  rig.cmd.external_rate_loop = false;
  rig.app.rateTick(0.004, std::nan(""));  // a bad dt is refused too
  rig.app.rateTick(0.004, 0.0);
  EXPECT_EQ(rig.motors.count, 0u);
  EXPECT_EQ(rig.app.counters().rate_ticks_skipped, 3u);
}

TEST(FlightApp, LogsOneRecordPerTickWithEstimateCommandAndThePoiInTheImage) {
  Rig<double> rig;
  // Camera 45 deg pitched down (the default q_B_C), vehicle level at the origin. Axes of the
  // camera in body frame, written by hand from DESIGN.md's frame conventions:
  //   optical axis z_c = (cos45, 0, -sin45) (forward and down), image right x_c = (0, -1, 0),
  //   image down y_c = z_c x x_c = (-sin45, 0, -cos45).
  const double s = std::sqrt(0.5);
  const Vec3<double> z_c(s, 0, -s), x_c(0, -1, 0), y_c(-s, 0, -s);
  const Vec3<double> p(0, 0, 2);
  const double depth = 3.0, right = 0.4, down = -0.25;
  rig.est.next = hoverEstimate(0.0, p, 0.0);
  rig.poi.next.valid = true;
  rig.poi.next.tracked_features = 17;
  rig.poi.next.position_w = p + depth * z_c + right * x_c + down * y_c;

  for (int i = 0; i < 5; ++i) rig.app.controlTick(0.01 * i);
  EXPECT_EQ(rig.log.count, 5u);
  const hal::LogRecord<double>& r = rig.log.last;
  EXPECT_EQ(r.tick_index, 4u);
  EXPECT_DOUBLE_EQ(r.t_tick_s, 0.04);
  EXPECT_EQ(r.est_valid, 1u);
  EXPECT_DOUBLE_EQ(r.est_x[2], 2.0);
  EXPECT_DOUBLE_EQ(r.cmd_thrust_m_s2, 9.81);
  EXPECT_DOUBLE_EQ(r.cmd_bodyrate_rad_s[2], 0.3);
  EXPECT_EQ(r.cmd_source, static_cast<std::uint8_t>(CommandSource::kPampc));
  EXPECT_EQ(r.feature_count, 17u);
  EXPECT_EQ(r.poi_valid, 1u);
  const double fx = rig.app.logCamera().fx(), fy = rig.app.logCamera().fy();
  EXPECT_NEAR(r.poi_depth_m, depth, 1e-6);
  EXPECT_NEAR(r.poi_u_px, fx * right / depth, 1e-4);
  EXPECT_NEAR(r.poi_v_px, fy * down / depth, 1e-4);
  EXPECT_GT(r.total_us, 0.0f);
  EXPECT_NEAR(r.total_us, r.feedback_us + r.prepare_us, 1e-3f);

  // A point behind the camera: depth negative, not valid in the image.
  rig.poi.next.position_w = p - 2.0 * z_c;
  rig.app.controlTick(0.05);
  EXPECT_EQ(rig.log.last.poi_valid, 0u);
  EXPECT_NEAR(rig.log.last.poi_depth_m, -2.0, 1e-6);
}

TEST(FlightApp, AppliesAStagedParameterSetOnlyWhenTheControllerAcceptsIt) {
  Rig<double> rig;
  app::ControllerParameterStore<double> store;
  EXPECT_EQ(store.set("fx", 300.0), Status::kOk);
  EXPECT_EQ(store.set("no_such_parameter", 1.0), Status::kInvalidArgument);
  EXPECT_EQ(store.set("fy", std::nan("")), Status::kNonFiniteInput);
  EXPECT_EQ(store.generation(), 1u);
  double fx = 0;
  ASSERT_EQ(store.get("fx", &fx), Status::kOk);
  EXPECT_EQ(fx, 300.0);
  const char* why = nullptr;
  ASSERT_EQ(rig.app.configure(store.staged(), &why), Status::kOk);
  EXPECT_EQ(rig.app.logCamera().fx(), 300.0);  // the logged projection follows the camera

  ASSERT_EQ(store.set("min_thrust", 30.0), Status::kOk);  // above max_thrust: the set is inconsistent
  ASSERT_EQ(store.set("fx", 400.0), Status::kOk);
  why = nullptr;
  EXPECT_NE(rig.app.configure(store.staged(), &why), Status::kOk);
  ASSERT_NE(why, nullptr);
  EXPECT_GT(std::strlen(why), 0u);
  EXPECT_EQ(rig.app.logCamera().fx(), 300.0) << "refused set: the old one stays in force";
  EXPECT_EQ(rig.app.controller().configure_calls, 2);
}

TEST(FlightApp, TenThousandControlAndRateTicksAllocateNothing) {
  auto rig = std::make_unique<Rig<float>>(true);  // built before counting
  rig->est.next = hoverEstimate(0.0f, Vec3<float>(0, 0, 1), 0.0f);
  rig->poi.next.valid = true;
  rig->poi.next.position_w = Vec3<float>(2, 0, 0);
  rig->gyro.next.valid = true;
  AllocationScope scope;
  for (int i = 0; i < 10000; ++i) {
    const float t = 0.01f * static_cast<float>(i);
    rig->app.controlTick(t);
    for (int k = 1; k <= 5; ++k) rig->app.rateTick(t + 0.002f * static_cast<float>(k), 0.002f);
  }
  EXPECT_EQ(scope.allocations(), 0u);
  EXPECT_EQ(rig->log.count, 10000u);
  EXPECT_EQ(rig->motors.count, 50000u);
}

}  // namespace
