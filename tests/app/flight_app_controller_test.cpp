// FlightApp<S> with the real PampcController and BodyRateController, against HAL doubles and a
// model plant (paper Eq. 3, integrated here with small Euler steps: independent of the
// controller's own RK4). Checks what the app promises: no heap over 10^4 ticks, a finite and
// bounded command every tick, a non-finite estimate passed through to a fallback command, an
// overrun turned into a fallback, and one log record per tick.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <limits>
#include <algorithm>
#include <memory>
#include <vector>

#include "firmware/app/flight_app_types.hpp"
#include "firmware/model/quadrotor_dynamics.hpp"
#include "hal/linux/monotonic_clock.hpp"
#include "hal/linux/standin_io.hpp"
#include "tests/app/fake_hal.hpp"
#include "tests/support/allocation_counter.hpp"
#include "tests/support/sanitizer.hpp"

namespace {

using namespace pampc;
using namespace pampc::test;

// Ideal-rate plant: the body rates are followed exactly, thrust is applied as commanded.
template <typename S>
struct ModelPlant {
  Vec<S, kNx> x = Vec<S, kNx>::Zero();
  QuadrotorDynamics<S> f;
  ModelPlant() { x[sx::kQuat] = S(1); x[sx::kPos + 2] = S(1); }
  void step(const RateCommand<S>& cmd, S dt_s) {
    Vec<S, kNu> u;
    u << cmd.thrust_m_s2, cmd.bodyrate_rad_s;
    const int n = 20;
    const S h = dt_s / S(n);
    for (int i = 0; i < n; ++i) {
      Vec<S, kNx> xdot;
      f.evaluate(x, u, xdot);
      x += h * xdot;
      x.template segment<4>(sx::kQuat).normalize();
    }
  }
};

template <typename S>
struct ControllerRig {
  FakeClock clock;
  FakeEstimates<S> est;
  FakePois<S> poi;
  FakeGyro<S> gyro;
  FakeCommands<S> cmd;
  FakeMotors<S> motors;
  FakeLog<S> log;
  app::FlightApp<S> app;
  ModelPlant<S> plant;
  ControllerParams<S> params;
  std::uint32_t out_of_bounds = 0;
  std::uint32_t fallback_commands = 0;

  ControllerRig()
      : app(app::FlightAppHal<S>{&clock, &est, &poi, &cmd, &motors, &gyro, &log}) {
    clock.step_ns = 1000;  // 3 us of "compute" per tick: never an overrun unless a test asks
    const char* why = nullptr;
    EXPECT_EQ(app.configure(params, &why), Status::kOk) << (why ? why : "");
    EXPECT_EQ(app.rateLoop().configure(VehicleParams<S>()), Status::kOk);
    EXPECT_EQ(app.setHoverReference(Vec3<S>(S(1), S(0), S(1.5)), S(0), false), Status::kOk);
    poi.next.valid = true;
    poi.next.position_w = Vec3<S>(S(4), S(0), S(0));
    poi.next.tracked_features = 30;
  }

  // One 10 ms period: estimate from the plant, control tick, five rate ticks, plant step.
  void period(int i, bool nan_estimate = false) {
    const S t = S(0.01) * static_cast<S>(i);
    est.next.stamp_s = t;
    est.next.x = plant.x;
    est.next.valid = true;
    if (nan_estimate) est.next.x[sx::kPos] = std::numeric_limits<S>::quiet_NaN();
    poi.next.stamp_s = t;
    app.controlTick(t);
    const RateCommand<S>& c = cmd.last;
    const S tol = S(1e-4);
    const bool in_bounds = c.thrust_m_s2 >= params.bounds.min_thrust - tol &&
                           c.thrust_m_s2 <= params.bounds.max_thrust + tol &&
                           std::fabs(c.bodyrate_rad_s[0]) <= params.bounds.max_bodyrate_xy + tol &&
                           std::fabs(c.bodyrate_rad_s[1]) <= params.bounds.max_bodyrate_xy + tol &&
                           std::fabs(c.bodyrate_rad_s[2]) <= params.bounds.max_bodyrate_z + tol;
    if (!in_bounds) ++out_of_bounds;
    if (c.source != CommandSource::kPampc) ++fallback_commands;
    for (int k = 1; k <= 5; ++k) {
      gyro.next.valid = true;
      gyro.next.rate_rad_s = c.bodyrate_rad_s;
      app.rateTick(t + S(0.002) * static_cast<S>(k), S(0.002));
    }
    plant.step(c, S(0.01));
  }
};

template <typename S>
void tenThousandTicks() {
  auto rig = std::make_unique<ControllerRig<S>>();  // everything built before counting
  rig->period(0);                                   // the initialisation tick
  ASSERT_TRUE(rig->app.controllerInitialised());
  const int ticks = test::soakIterations(10000);
  AllocationScope scope;
  for (int i = 1; i < ticks; ++i) rig->period(i);
  EXPECT_EQ(scope.allocations(), 0u);
  EXPECT_EQ(rig->cmd.count, static_cast<unsigned>(ticks));
  EXPECT_EQ(rig->cmd.non_finite, 0u);
  EXPECT_EQ(rig->out_of_bounds, 0u);
  EXPECT_EQ(rig->log.count, static_cast<unsigned>(ticks));
  EXPECT_EQ(rig->app.counters().commands_replaced, 0u);
  EXPECT_EQ(rig->motors.count, 5u * static_cast<unsigned>(ticks));
  // The loop is closed through the app: the plant reached the hover setpoint.
  const Vec3<S> p = rig->plant.x.template segment<3>(sx::kPos);
  EXPECT_LT((p - Vec3<S>(S(1), S(0), S(1.5))).norm(), S(0.1));
  std::printf("[ info ] %d fallback ticks of %d, final position error %.4f m\n",
              static_cast<int>(rig->fallback_commands), ticks,
              static_cast<double>((p - Vec3<S>(S(1), S(0), S(1.5))).norm()));
}

TEST(FlightAppWithPampc, TenThousandTicksInDoubleAllocateNothingAndSendAFiniteBoundedCommandEachTick) {
  tenThousandTicks<double>();
}

TEST(FlightAppWithPampc, TenThousandTicksInFloatAllocateNothingAndSendAFiniteBoundedCommandEachTick) {
  tenThousandTicks<float>();
}

template <typename S>
void nanEstimateFallsBack() {
  auto rig = std::make_unique<ControllerRig<S>>();
  for (int i = 0; i < 100; ++i) rig->period(i);
  ASSERT_EQ(rig->cmd.last.source, CommandSource::kPampc);
  for (int i = 100; i < 105; ++i) {
    rig->period(i, true);
    const RateCommand<S>& c = rig->cmd.last;
    EXPECT_NE(c.source, CommandSource::kPampc) << "tick " << i;
    EXPECT_TRUE(c.fallback_reasons & kFallbackEstimateNonFinite) << "tick " << i;
    EXPECT_TRUE(std::isfinite(c.thrust_m_s2) && c.bodyrate_rad_s.allFinite());
    // the log shows the estimate as received (NaN) and the reason
    EXPECT_TRUE(std::isnan(rig->log.last.est_x[0]));
    EXPECT_TRUE(rig->log.last.fallback_reasons & kFallbackEstimateNonFinite);
    EXPECT_EQ(rig->log.last.poi_valid, 0u);
  }
  EXPECT_EQ(rig->out_of_bounds, 0u);
  EXPECT_EQ(rig->cmd.non_finite, 0u);
  int recovered_at = -1;
  for (int i = 105; i < 200 && recovered_at < 0; ++i) {
    rig->period(i);
    if (rig->cmd.last.source == CommandSource::kPampc) recovered_at = i;
  }
  EXPECT_GE(recovered_at, 105) << "PAMPC resumes once the estimate is sane";
  EXPECT_LE(recovered_at, 110);
  EXPECT_EQ(rig->log.count, static_cast<std::uint32_t>(recovered_at + 1));
}

TEST(FlightAppWithPampc, ANanEstimateIsPassedThroughToAFallbackCommandAndPampcResumesAfter) {
  nanEstimateFallsBack<double>();
}

TEST(FlightAppWithPampc, ANanEstimateIsPassedThroughToAFallbackCommandInFloatToo) {
  nanEstimateFallsBack<float>();
}

TEST(FlightAppWithPampc, AComputeOverrunMakesTheNextTicksCommandAFallback) {
  auto rig = std::make_unique<ControllerRig<double>>();
  for (int i = 0; i < 50; ++i) rig->period(i);
  ASSERT_EQ(rig->cmd.last.source, CommandSource::kPampc);
  rig->clock.step_ns = 6000000;  // 3 reads: 18 ms of compute this tick
  rig->period(50);
  EXPECT_TRUE(rig->log.last.flags & hal::kLogFlagOverrun);
  EXPECT_FALSE(rig->cmd.last.fallback_reasons & kFallbackDeadlineOverrun) << "known only after the tick";
  rig->clock.step_ns = 1000;
  rig->period(51);
  EXPECT_TRUE(rig->cmd.last.fallback_reasons & kFallbackDeadlineOverrun);
  EXPECT_NE(rig->cmd.last.source, CommandSource::kPampc);
  EXPECT_EQ(rig->app.controller().counters().deadline_overruns, 1u);
  rig->period(52);
  EXPECT_FALSE(rig->cmd.last.fallback_reasons & kFallbackDeadlineOverrun);
  EXPECT_EQ(rig->out_of_bounds, 0u);
}

// Information, not a speed goal (those live in tests/bench): the app's tick compute as its own
// log reports it with the linux clock. The assertions are on the log, not on the times.
TEST(FlightAppWithPampc, LogsItsComputeTimeMeasuredWithTheLinuxClock) {
  auto rig = std::make_unique<ControllerRig<double>>();
  hal::rt::MonotonicClock real_clock;
  auto app = std::make_unique<app::FlightApp<double>>(app::FlightAppHal<double>{
      &real_clock, &rig->est, &rig->poi, &rig->cmd, &rig->motors, &rig->gyro, &rig->log});
  const char* why = nullptr;
  ASSERT_EQ(app->configure(rig->params, &why), Status::kOk);
  ASSERT_EQ(app->setHoverReference(Vec3<double>(1, 0, 1.5), 0.0, false), Status::kOk);
  std::vector<float> total_us, feedback_us;
  for (int i = 0; i < 2000; ++i) {
    const double t = 0.01 * i;
    rig->est.next.stamp_s = t;
    rig->est.next.x = rig->plant.x;
    rig->est.next.valid = true;
    rig->poi.next.stamp_s = t;
    app->controlTick(t);
    rig->plant.step(rig->cmd.last, 0.01);
    if (i == 0) continue;  // the initialisation tick
    ASSERT_GT(rig->log.last.total_us, 0.0f);
    ASSERT_GE(rig->log.last.total_us, rig->log.last.feedback_us);
    total_us.push_back(rig->log.last.total_us);
    feedback_us.push_back(rig->log.last.feedback_us);
  }
  auto pct = [](std::vector<float> v, double q) {
    std::sort(v.begin(), v.end());
    return v[static_cast<size_t>(q * static_cast<double>(v.size() - 1))];
  };
  std::printf("[ info ] app tick (double, N=20, perception on, host): feedback median %.0f us, "
              "total median %.0f us, p99 %.0f us, max %.0f us\n",
              pct(feedback_us, 0.5), pct(total_us, 0.5), pct(total_us, 0.99), pct(total_us, 1.0));
}

TEST(FlightAppWithPampc, WithTheBoardsStandInsTheControllerStaysIdleAndTheCommandIsFinite) {
  FakeClock clock;
  hal::rt::StandInNoEstimator<double> est;
  hal::rt::StandInNoPoi<double> poi;
  hal::rt::StandInDiscardCommands<double> cmd;
  FakeLog<double> log;
  auto app = std::make_unique<app::FlightApp<double>>(
      app::FlightAppHal<double>{&clock, &est, &poi, &cmd, nullptr, nullptr, &log});
  for (int i = 0; i < 20; ++i) {
    app->controlTick(0.01 * i);
    app->rateTick(0.01 * i, 0.002);  // skipped: the stand-in sink claims an external FC
  }
  EXPECT_FALSE(app->controllerInitialised());
  EXPECT_EQ(cmd.count(), 20u);
  EXPECT_EQ(cmd.last().source, CommandSource::kIdle);
  EXPECT_TRUE(std::isfinite(cmd.last().thrust_m_s2) && cmd.last().bodyrate_rad_s.allFinite());
  EXPECT_EQ(log.count, 20u);
  EXPECT_EQ(log.last.est_valid, 0u);
  EXPECT_EQ(app->counters().rate_ticks_skipped, 20u);
}

}  // namespace
