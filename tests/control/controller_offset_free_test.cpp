// Offset-free tracking on a plant that is not the MPC's model: a hover that suddenly carries
// 30 % more mass settles back onto its setpoint with the disturbance observer (either form: the
// thrust scale, the default, or one world-frame acceleration) and sags without it; a steady wind
// with drag is held; with a perfect model the observer changes little.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <memory>

#include "firmware/control/pampc_controller.hpp"
#include "tests/control/controller_test_support.hpp"

namespace pampc {
namespace {

using Controller = PampcController<double, 40>;

struct Flight {
  std::unique_ptr<Controller> ctrl = std::make_unique<Controller>();
  test::ModelPlant<double> plant{Vec3<double>(0.0, 0.0, 1.0)};
  PoiMeasurement<double> poi;
  double t = 50.0;
  const Vec3<double> setpoint{0.0, 0.0, 1.0};
  double estimate_offset_x_m = 0.0;  // the estimator's frame against the truth (after a reset)
  std::uint8_t reset_counter = 0;    // the estimate's reset_counter

  StateEstimate<double> estimate() const {
    StateEstimate<double> e = plant.estimate(t);
    e.x[sx::kPos] += estimate_offset_x_m;
    e.reset_counter = reset_counter;
    return e;
  }

  explicit Flight(bool observer, bool thrust_scale_form = true) {
    ControllerParams<double> p;
    p.disturbance_observer = observer;
    p.disturbance_thrust_scale = thrust_scale_form;
    p.perception_enabled = false;  // the tracking question alone
    const char* why = nullptr;
    EXPECT_EQ(ctrl->configure(p, &why), Status::kOk) << why;
    ctrl->setHoverReference(setpoint, 0.0, false);
    EXPECT_EQ(ctrl->initialise(plant.estimate(t)), Status::kOk);
  }

  // Flies for duration_s; returns the largest position error over its last second.
  double fly(double duration_s) {
    const int ticks = static_cast<int>(std::lround(duration_s / 0.01));
    double worst_last_second = 0.0;
    for (int k = 0; k < ticks; ++k) {
      poi.stamp_s = t;
      const RateCommand<double> c = ctrl->feedback(estimate(), poi, t);
      EXPECT_EQ(c.source, CommandSource::kPampc) << "tick " << k;
      (void)ctrl->prepare(t);
      plant.step(c, 0.01);
      t += 0.01;
      if (k >= ticks - 100) worst_last_second = std::fmax(worst_last_second, error());
    }
    return worst_last_second;
  }

  double error() const { return (plant.x.segment<3>(sx::kPos) - setpoint).norm(); }

  // What the observer has learnt, as an acceleration at hover thrust (m/s^2).
  double learnt() const {
    return ctrl->disturbanceAccelerationW().norm() + std::fabs(ctrl->disturbanceThrustScale() - 1.0) * 9.81;
  }
};

TEST(OffsetFreeTracking, ThirtyPercentMoreMassInHoverSettlesWithinFiveCentimetresInThreeSeconds) {
  Flight with(true), world(true, false), without(false);
  for (Flight* f : {&with, &world, &without}) {
    f->fly(1.0);
    f->plant.thrust_scale = 1.0 / 1.3;  // a payload: 30 % more mass than the model believes
  }
  const double settled = with.fly(3.0);
  const double settled_world = world.fly(3.0);
  const double sagged = without.fly(3.0);
  EXPECT_LT(settled, 0.05);
  EXPECT_LT(settled_world, 0.05);
  // the same flight without the observer: the steady sag the observer removes
  EXPECT_GT(sagged, 0.10);
  // the thrust-scale form: the vehicle makes c / 1.3 of what the model believes, no force
  EXPECT_NEAR(with.ctrl->disturbanceThrustScale(), 1.0 / 1.3, 0.02);
  EXPECT_LT(with.ctrl->disturbanceAccelerationW().norm(), 0.05);
  // the world-frame form: hovering takes c = 1.3 g of which the vehicle makes c / 1.3, the model
  // misses 0.3 g downwards
  EXPECT_NEAR(world.ctrl->disturbanceAccelerationW()[2], -9.81 * 0.3, 0.3);
  EXPECT_EQ(world.ctrl->disturbanceThrustScale(), 1.0);
}

TEST(OffsetFreeTracking, SteadyWindAgainstLinearDragIsHeldWithoutOffset) {
  Flight with(true), world(true, false), without(false);
  for (Flight* f : {&with, &world, &without}) {
    f->plant.drag_1_s = 0.4;  // 0.4 1/s: 3 m/s of wind pushes with 1.2 m/s^2
    f->plant.wind_m_s = Vec3<double>(3.0, -1.0, 0.0);
  }
  EXPECT_LT(with.fly(5.0), 0.05);
  EXPECT_LT(world.fly(5.0), 0.05);
  EXPECT_GT(without.fly(5.0), 0.10);
  // a horizontal wind is a horizontal force in either form
  EXPECT_NEAR(with.ctrl->disturbanceAccelerationW()[0], 1.2, 0.1);
  EXPECT_NEAR(with.ctrl->disturbanceThrustScale(), 1.0, 0.01);
}

TEST(OffsetFreeTracking, WithAPerfectModelTheObserverStaysNearZeroAndTheHoverIsExact) {
  Flight with(true);
  EXPECT_LT(with.fly(3.0), 1e-3);
  EXPECT_LT(with.learnt(), 0.05);
}

TEST(OffsetFreeTracking, SwitchingTheObserverOffTakesItsEstimateOutOfTheModel) {
  Flight with(true);
  with.plant.thrust_scale = 1.0 / 1.2;
  with.fly(2.0);
  ASSERT_GT(with.learnt(), 0.5);
  ControllerParams<double> off = with.ctrl->params();
  off.disturbance_observer = false;
  const char* why = nullptr;
  ASSERT_EQ(with.ctrl->configure(off, &why), Status::kOk) << why;
  EXPECT_EQ(with.ctrl->disturbanceAccelerationW(), Vec3<double>::Zero());
  EXPECT_EQ(with.ctrl->disturbanceThrustScale(), 1.0);
  EXPECT_EQ(with.ctrl->ocp().model().thrust_scale, 1.0);
  with.fly(0.5);
  EXPECT_EQ(with.ctrl->disturbanceAccelerationW(), Vec3<double>::Zero());
  EXPECT_EQ(with.ctrl->disturbanceThrustScale(), 1.0);
}

// Changing the form in flight starts the observer again: a world-frame vertical force is not a
// thrust scale (nor the other way round).
TEST(OffsetFreeTracking, SwitchingTheFormStartsTheObserverAgain) {
  Flight with(true, false);
  with.plant.thrust_scale = 1.0 / 1.2;
  with.fly(2.0);
  ASSERT_GT(with.ctrl->disturbanceAccelerationW().norm(), 0.5);
  ControllerParams<double> p = with.ctrl->params();
  p.disturbance_thrust_scale = true;
  const char* why = nullptr;
  ASSERT_EQ(with.ctrl->configure(p, &why), Status::kOk) << why;
  EXPECT_EQ(with.ctrl->disturbanceAccelerationW(), Vec3<double>::Zero());
  EXPECT_EQ(with.ctrl->disturbanceThrustScale(), 1.0);
  EXPECT_LT(with.fly(3.0), 0.05);
  EXPECT_NEAR(with.ctrl->disturbanceThrustScale(), 1.0 / 1.2, 0.02);
}

TEST(OffsetFreeTracking, AnEstimatorJumpResetsTheObserver) {
  Flight with(true);
  with.plant.thrust_scale = 1.0 / 1.2;
  with.fly(2.0);
  ASSERT_GT(with.learnt(), 0.5);
  // a VIO reset: the estimate jumps 1 m while the vehicle does not move
  StateEstimate<double> e = with.plant.estimate(with.t);
  e.x[sx::kPos] += 1.0;
  (void)with.ctrl->feedback(e, with.poi, with.t);
  EXPECT_EQ(with.ctrl->counters().disturbance_resets, 1u);
  EXPECT_EQ(with.ctrl->disturbanceAccelerationW(), Vec3<double>::Zero());
  EXPECT_EQ(with.ctrl->disturbanceThrustScale(), 1.0);
  EXPECT_EQ(with.ctrl->ocp().model().thrust_scale, 1.0);  // and so is the model's
}

// The same jump announced by the estimator (ODOMETRY reset_counter): counted, PAMPC flies on,
// and the observer keeps the force it learnt (it neither resets nor takes the jump for a force);
// the vehicle settles in the estimator's new frame.
TEST(OffsetFreeTracking, AnAnnouncedEstimatorResetKeepsTheObserverAndSettlesInTheNewFrame) {
  Flight with(true);
  with.plant.thrust_scale = 1.0 / 1.2;
  with.fly(2.0);
  const ControllerCounters before = with.ctrl->counters();
  const Vec3<double> learnt = with.ctrl->disturbanceAccelerationW();
  const double learnt_scale = with.ctrl->disturbanceThrustScale();
  ASSERT_GT(with.learnt(), 0.5);
  with.estimate_offset_x_m = 1.0;  // the VIO re-anchored its frame 1 m away
  with.reset_counter = 1;
  const RateCommand<double> c = with.ctrl->feedback(with.estimate(), with.poi, with.t);
  EXPECT_EQ(c.source, CommandSource::kPampc);
  EXPECT_EQ(c.fallback_reasons, kFallbackNone);
  EXPECT_EQ(with.ctrl->counters().estimator_resets, before.estimator_resets + 1);
  EXPECT_EQ(with.ctrl->counters().disturbance_resets, before.disturbance_resets);
  EXPECT_LT((with.ctrl->disturbanceAccelerationW() - learnt).norm(), 1e-9);  // kept, unchanged
  EXPECT_EQ(with.ctrl->disturbanceThrustScale(), learnt_scale);
  (void)with.ctrl->prepare(with.t);
  with.plant.step(c, 0.01);
  with.t += 0.01;
  with.fly(4.0);  // every tick PAMPC (fly() checks)
  EXPECT_EQ(with.ctrl->counters().estimator_resets, before.estimator_resets + 1);  // once only
  EXPECT_EQ(with.ctrl->counters().disturbance_resets, before.disturbance_resets);
  const Vec3<double> in_new_frame =
      with.plant.x.segment<3>(sx::kPos) + Vec3<double>(with.estimate_offset_x_m, 0.0, 0.0);
  EXPECT_LT((in_new_frame - with.setpoint).norm(), 0.05);
}

// The fallback's hover-hold law flies the learnt thrust scale: a vehicle 30 % heavier than the
// model whose solver fails holds its height in the fallback; with the world-frame form (the
// hover-hold law knows no force) it sinks.
TEST(OffsetFreeTracking, AHeavyVehicleInTheHoverHoldFallbackHoldsItsHeight) {
  Flight scale(true), world(true, false);
  double lost_m[2] = {0.0, 0.0};  // height lost in the fallback: thrust scale, world-frame form
  for (int which = 0; which < 2; ++which) {
    Flight* f = which == 0 ? &scale : &world;
    f->plant.thrust_scale = 1.0 / 1.3;
    f->fly(3.0);
    f->ctrl->injectSolverFailure(true);
    PoiMeasurement<double> poi;
    const double z0 = f->plant.x[sx::kPos + 2];
    int hover_hold = 0;
    for (int k = 0; k < 100; ++k) {  // 1 s: the replay runs out after 0.2 s, then hover-hold
      poi.stamp_s = f->t;
      const RateCommand<double> c = f->ctrl->feedback(f->estimate(), poi, f->t);
      if (c.source == CommandSource::kHoverHold) ++hover_hold;
      (void)f->ctrl->prepare(f->t);
      f->plant.step(c, 0.01);
      f->t += 0.01;
    }
    lost_m[which] = z0 - f->plant.x[sx::kPos + 2];
    EXPECT_GT(hover_hold, 70);
  }
  std::printf("[ figures  ] 1 s of hover-hold, 30 %% heavier: height lost %.3f m (thrust scale), %.3f m (world)\n",
              lost_m[0], lost_m[1]);
  EXPECT_LT(std::fabs(lost_m[0]), 0.05);
  EXPECT_GT(lost_m[1], 0.2);
}

}  // namespace
}  // namespace pampc
