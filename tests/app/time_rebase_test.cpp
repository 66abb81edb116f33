// 48 hours of board uptime (issue 12): the board's HAL clock starts near 48 h, the app's time is
// re-based while nothing is flown (firmware/app/app_time_base.hpp), and the flight that follows
// (engage, take-off) commands what the same flight commands at HAL time 0. Without the re-base,
// float app time at 48 h has a resolution of 15.6 ms, more than a tick: the same flight
// commands something else. FlightApp<S> with the real controller and operator modes, the model
// plant, injected time; float (the board's scalar) and double.
#include <gtest/gtest.h>

#include <cmath>
#include <memory>
#include <vector>

#include "firmware/app/app_time_base.hpp"
#include "firmware/app/flight_app_types.hpp"
#include "firmware/model/quadrotor_dynamics.hpp"
#include "tests/app/fake_hal.hpp"

namespace {

using namespace pampc;
using namespace pampc::test;

constexpr double k48h_s = 48.0 * 3600.0;

// One flight as the board runs it: HAL time hal0 + k * 10 ms; every stamp in app time.
template <typename S>
std::vector<RateCommand<S>> fly(double hal0_s, bool rebase, std::uint32_t* rebases = nullptr) {
  FakeClock clock;
  FakeEstimates<S> est;
  FakePois<S> poi;
  FakeCommands<S> cmd;
  FakeOperatorLink<S> link;
  auto app = std::make_unique<app::FlightApp<S>>(
      app::FlightAppHal<S>{&clock, &est, &poi, &cmd, nullptr, nullptr, nullptr, &link});
  const char* why = nullptr;
  EXPECT_EQ(app->configure(ControllerParams<S>(), &why), Status::kOk);
  EXPECT_EQ(app->configureOperatorModes(app::OperatorConfig<S>(), &why), Status::kOk);
  cmd.external_rate_loop = true;
  link.mode.known = true;
  app::AppTimeBase time_base(600.0);
  QuadrotorDynamics<S> f;
  Vec<S, kNx> x = Vec<S, kNx>::Zero();
  x[sx::kQuat] = S(1);
  x[sx::kPos + 2] = S(1);
  std::vector<RateCommand<S>> out;
  for (int k = 0; k < 400; ++k) {
    const double hal_s = hal0_s + 0.01 * k;
    if (rebase && time_base.due(hal_s) && app->timeRebaseSafe()) app->rebaseTime(static_cast<S>(time_base.rebase(hal_s)));
    const S t = time_base.seconds<S>(hal_s);
    if (k == 50) {  // the pilot arms and switches to offboard at 0.5 s
      link.mode.armed = true;
      link.mode.offboard = true;
    }
    if (k == 100) {
      OperatorRequest<S> r;
      r.kind = OperatorRequestKind::kTakeoff;
      link.push(r);
    }
    est.next.stamp_s = t;  // the link stamps with the same base
    est.next.x = x;
    est.next.valid = true;
    app->controlTick(t);
    out.push_back(cmd.last);
    if (link.mode.offboard && cmd.last.source != CommandSource::kIdle) {
      Vec<S, kNu> u;
      u << cmd.last.thrust_m_s2, cmd.last.bodyrate_rad_s;
      for (int i = 0; i < 20; ++i) {
        Vec<S, kNx> xdot;
        f.evaluate(x, u, xdot);
        x += S(0.0005) * xdot;
        x.template segment<4>(sx::kQuat).normalize();
      }
    }
  }
  if (rebases != nullptr) *rebases = app->counters().time_rebases;
  return out;
}

template <typename S>
double maxDifference(const std::vector<RateCommand<S>>& a, const std::vector<RateCommand<S>>& b) {
  double d = 0;
  for (std::size_t k = 0; k < a.size(); ++k) {
    d = std::fmax(d, std::fabs(double(a[k].thrust_m_s2 - b[k].thrust_m_s2)));
    d = std::fmax(d, double((a[k].bodyrate_rad_s - b[k].bodyrate_rad_s).norm()));
  }
  return d;
}

template <typename S>
void fortyEightHours(double same_tolerance) {
  const auto at_zero = fly<S>(0.0, true);
  std::uint32_t rebases = 0;
  const auto rebased = fly<S>(k48h_s, true, &rebases);
  const auto not_rebased = fly<S>(k48h_s, false);
  EXPECT_EQ(rebases, 1u) << "once, at the first tick (nothing flown yet)";
  int pampc = 0;
  for (const auto& c : rebased) pampc += c.source == CommandSource::kPampc;
  EXPECT_GT(pampc, 300);
  const double d_rebased = maxDifference(at_zero, rebased);
  const double d_not = maxDifference(at_zero, not_rebased);
  EXPECT_LT(d_rebased, same_tolerance) << "48 h of uptime, re-based: the flight of t = 0";
  std::printf("[ info ] %s: 48 h re-based differs from t = 0 by %.3g, not re-based by %.3g (thrust m/s^2 / rate rad/s)\n",
              sizeof(S) == 4 ? "float" : "double", d_rebased, d_not);
  return;
}

TEST(AppTimeRebase, FortyEightHoursOfUptimeFlyAsTimeZeroInFloat) {
  fortyEightHours<float>(1e-3);
  // and without the re-base the float flight is another one
  const double d_not = maxDifference(fly<float>(0.0, true), fly<float>(k48h_s, false));
  EXPECT_GT(d_not, 0.05);  // measured 0.124
}

TEST(AppTimeRebase, FortyEightHoursOfUptimeFlyAsTimeZeroInDouble) { fortyEightHours<double>(1e-6); }

TEST(AppTimeRebase, NoRebaseWhileEngagedAndTheBaseMovesOnlyWhenDue) {
  app::AppTimeBase base(600.0);
  EXPECT_FALSE(base.due(599.0));
  EXPECT_TRUE(base.due(600.5));
  EXPECT_DOUBLE_EQ(base.rebase(k48h_s), k48h_s);
  EXPECT_EQ(base.seconds<float>(k48h_s + 0.01), 0.01f);
  FakeClock clock;
  FakeEstimates<double> est;
  FakePois<double> poi;
  FakeCommands<double> cmd;
  FakeOperatorLink<double> link;
  auto app = std::make_unique<app::FlightApp<double>>(
      app::FlightAppHal<double>{&clock, &est, &poi, &cmd, nullptr, nullptr, nullptr, &link});
  const char* why = nullptr;
  ASSERT_EQ(app->configure(ControllerParams<double>(), &why), Status::kOk);
  ASSERT_EQ(app->configureOperatorModes(app::OperatorConfig<double>(), &why), Status::kOk);
  EXPECT_TRUE(app->timeRebaseSafe()) << "standby";
  link.mode = VehicleModeReport{true, true, true, true};
  est.next.valid = true;
  est.next.x[sx::kQuat] = 1;
  for (int k = 0; k < 3; ++k) {
    est.next.stamp_s = 0.01 * k;
    app->controlTick(0.01 * k);
  }
  EXPECT_EQ(app->operatorModes().mode(), OperatorMode::kHold);
  EXPECT_FALSE(app->timeRebaseSafe()) << "engaged: streaming";
}

}  // namespace
