// PampcController: configuration, hemisphere alignment, fallback entered and left on each
// trigger with a finite, bounded command, automatic recovery, heap use of the tick.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <limits>
#include <memory>
#include <random>
#include <string>
#include <type_traits>

#include "firmware/control/pampc_controller.hpp"
#include "tests/control/controller_test_support.hpp"
#include "tests/support/allocation_counter.hpp"
#include "tests/support/sanitizer.hpp"

namespace pampc {
namespace {

template <typename S>
using Controller = PampcController<S, 40>;

template <typename S>
void expectSafe(const RateCommand<S>& c, const ControllerParams<S>& p) {
  ASSERT_TRUE(std::isfinite(c.thrust_m_s2));
  ASSERT_TRUE(c.bodyrate_rad_s.allFinite());
  ASSERT_TRUE(c.angular_accel_rad_s2.allFinite());
  EXPECT_GE(c.thrust_m_s2, p.bounds.min_thrust);
  EXPECT_LE(c.thrust_m_s2, p.bounds.max_thrust);
  EXPECT_LE(std::fabs(c.bodyrate_rad_s[0]), p.bounds.max_bodyrate_xy);
  EXPECT_LE(std::fabs(c.bodyrate_rad_s[1]), p.bounds.max_bodyrate_xy);
  EXPECT_LE(std::fabs(c.bodyrate_rad_s[2]), p.bounds.max_bodyrate_z);
}

// A controller at the default parameters, hovering at goal, initialised from est.
template <typename S>
std::unique_ptr<Controller<S>> hoveringController(const Vec3<S>& goal, S yaw_rad, const StateEstimate<S>& est) {
  auto c = std::make_unique<Controller<S>>();
  const char* why = nullptr;
  EXPECT_EQ(c->configure(ControllerParams<S>(), &why), Status::kOk) << why;
  c->setHoverReference(goal, yaw_rad, false);
  EXPECT_EQ(c->initialise(est), Status::kOk);
  return c;
}

template <typename S>
class PampcControllerTest : public ::testing::Test {
 protected:
  void SetUp() override {
    ctrl = std::make_unique<Controller<S>>();
    const char* why = nullptr;
    ASSERT_EQ(ctrl->configure(ControllerParams<S>(), &why), Status::kOk) << why;
    ctrl->setHoverReference(Vec3<S>(S(0.5), S(0), S(1)), S(0), false);
    poi.position_w = Vec3<S>(S(4), S(0), S(0));
    poi.valid = true;
    poi.tracked_features = 40;
    ASSERT_EQ(ctrl->initialise(plant.estimate(t)), Status::kOk);
  }

  // One closed-loop tick with the given estimate (default: the plant's true state, fresh).
  RateCommand<S> tick(const StateEstimate<S>* est = nullptr) {
    const StateEstimate<S> e = est ? *est : plant.estimate(t);
    poi.stamp_s = t;
    const RateCommand<S> c = ctrl->feedback(e, poi, t);
    const Status ps = ctrl->prepare(t);
    EXPECT_TRUE(isUsable(ps) || c.source != CommandSource::kPampc)
        << "prepare: " << toString(ps) << ", feedback: " << toString(c.solver_status);
    plant.step(c, dt);
    t += dt;
    return c;
  }

  std::unique_ptr<Controller<S>> ctrl;
  test::ModelPlant<S> plant{Vec3<S>(S(0), S(0), S(1))};
  PoiMeasurement<S> poi;
  S t = S(100);  // controller time does not start at 0
  const S dt = S(0.01);
};
using Scalars = ::testing::Types<float, double>;
TYPED_TEST_SUITE(PampcControllerTest, Scalars);

TYPED_TEST(PampcControllerTest, NominalTicksComeFromPampcAndAreBounded) {
  for (int k = 0; k < 50; ++k) {
    const RateCommand<TypeParam> c = this->tick();
    EXPECT_EQ(c.source, CommandSource::kPampc) << toString(c.solver_status) << " at tick " << k;
    EXPECT_EQ(c.fallback_reasons, kFallbackNone);
    expectSafe(c, this->ctrl->params());
  }
  EXPECT_EQ(this->ctrl->counters().pampc_ticks, 50u);
  EXPECT_EQ(this->ctrl->counters().ticks, 50u);
  // the solver itself respected the bounds: nothing for the output edge to clamp
  EXPECT_EQ(this->ctrl->counters().pre_clamp_out_of_bounds, 0u);
  EXPECT_EQ(this->ctrl->counters().pre_clamp_non_finite, 0u);
  EXPECT_EQ(this->ctrl->counters().output_clamped, 0u);
  // flying toward the setpoint 0.5 m ahead: it moved forward
  EXPECT_GT(this->plant.x[sx::kPos], TypeParam(0.05));
}

TYPED_TEST(PampcControllerTest, RefusedConfigurationKeepsThePreviousParametersInForce) {
  using S = TypeParam;
  ControllerParams<S> p = this->ctrl->params();
  ASSERT_EQ(setParameter(p, "Q_perception", 55.0), Status::kOk);
  const char* why = nullptr;
  ASSERT_EQ(this->ctrl->configure(p, &why), Status::kOk) << why;
  EXPECT_EQ(this->ctrl->ocp().weights().Q_perception, S(55));
  ControllerParams<S> bad = p;
  bad.weights.Q_perception = S(99);
  bad.bounds.min_thrust = S(30);  // > max_thrust
  EXPECT_EQ(this->ctrl->configure(bad, &why), Status::kInvalidArgument);
  EXPECT_NE(std::string(why).find("min_thrust"), std::string::npos);
  EXPECT_EQ(this->ctrl->params().weights.Q_perception, S(55));
  EXPECT_EQ(this->ctrl->ocp().weights().Q_perception, S(55));
  EXPECT_EQ(this->ctrl->ocp().bounds().min_thrust, p.bounds.min_thrust);
  bad = p;
  bad.horizon_s = S(5);  // 50 nodes > N_MAX
  EXPECT_EQ(this->ctrl->configure(bad, &why), Status::kInvalidArgument);
  EXPECT_EQ(this->ctrl->ocp().horizonNodes(), 20);
  // still flying on the old set
  for (int k = 0; k < 5; ++k) EXPECT_EQ(this->tick().source, CommandSource::kPampc);
}

TYPED_TEST(PampcControllerTest, EstimateWithNegatedQuaternionGivesTheSameCommand) {
  using S = TypeParam;
  // Two controllers with identical histories; at the test tick one sees q, the other -q.
  auto twin = std::make_unique<Controller<S>>();
  const char* why = nullptr;
  ASSERT_EQ(twin->configure(ControllerParams<S>(), &why), Status::kOk);
  twin->setHoverReference(Vec3<S>(S(0.5), S(0), S(1)), S(0), false);
  auto fresh = std::make_unique<Controller<S>>();
  ASSERT_EQ(fresh->configure(ControllerParams<S>(), &why), Status::kOk);
  fresh->setHoverReference(Vec3<S>(S(0.5), S(0), S(1)), S(0), false);
  test::ModelPlant<S> plant(Vec3<S>(S(0), S(0), S(1)));
  S t = S(10);
  ASSERT_EQ(fresh->initialise(plant.estimate(t)), Status::kOk);
  ASSERT_EQ(twin->initialise(plant.estimate(t)), Status::kOk);
  for (int k = 0; k < 30; ++k) {
    const RateCommand<S> a = fresh->feedback(plant.estimate(t), this->poi, t);
    const RateCommand<S> b = twin->feedback(plant.estimate(t), this->poi, t);
    ASSERT_EQ(a.thrust_m_s2, b.thrust_m_s2);
    ASSERT_TRUE(isUsable(fresh->prepare(t)));
    ASSERT_TRUE(isUsable(twin->prepare(t)));
    plant.step(a, this->dt);
    t += this->dt;
  }
  StateEstimate<S> e = plant.estimate(t);
  StateEstimate<S> e_neg = e;
  e_neg.x.template segment<4>(sx::kQuat) *= S(-1);
  const RateCommand<S> a = fresh->feedback(e, this->poi, t);
  const RateCommand<S> b = twin->feedback(e_neg, this->poi, t);
  EXPECT_EQ(b.source, CommandSource::kPampc);
  const S tol = std::is_same<S, float>::value ? S(1e-3) : S(1e-9);
  EXPECT_NEAR(a.thrust_m_s2, b.thrust_m_s2, tol);
  for (int i = 0; i < 3; ++i) EXPECT_NEAR(a.bodyrate_rad_s[i], b.bodyrate_rad_s[i], tol) << i;
}

TYPED_TEST(PampcControllerTest, NanEstimateFallsBackToShiftedSolutionAndRecovers) {
  using S = TypeParam;
  for (int k = 0; k < 20; ++k) this->tick();
  StateEstimate<S> bad = this->plant.estimate(this->t);
  bad.x[sx::kVel + 1] = std::numeric_limits<S>::quiet_NaN();
  for (int k = 0; k < 5; ++k) {
    const RateCommand<S> c = this->tick(&bad);
    EXPECT_EQ(c.source, CommandSource::kShiftedSolution);
    EXPECT_TRUE(c.fallback_reasons & kFallbackEstimateNonFinite);
    expectSafe(c, this->ctrl->params());
    bad.stamp_s = this->t;
  }
  EXPECT_EQ(this->ctrl->counters().estimate_non_finite, 5u);
  const RateCommand<S> c = this->tick();
  EXPECT_EQ(c.source, CommandSource::kPampc);
  EXPECT_EQ(c.fallback_reasons, kFallbackNone);
}

// The pre-clamp figure can fail: a solution planned under wide rate bounds, replayed after the
// bounds were narrowed, reaches the output edge outside them; it is counted, then clamped.
TYPED_TEST(PampcControllerTest, OutputEdgeCountsOutOfBoundsCommandsBeforeItClampsThem) {
  using S = TypeParam;
  for (int k = 0; k < 20; ++k) this->tick();  // accelerating toward the setpoint: rates != 0
  ControllerParams<S> narrow = this->ctrl->params();
  narrow.bounds.max_bodyrate_xy = S(1e-3);
  const char* why = nullptr;
  ASSERT_EQ(this->ctrl->configure(narrow, &why), Status::kOk) << why;
  StateEstimate<S> bad = this->plant.estimate(this->t);
  bad.x[sx::kVel] = std::numeric_limits<S>::quiet_NaN();  // forces the replay of the stored plan
  const RateCommand<S> c = this->tick(&bad);
  ASSERT_EQ(c.source, CommandSource::kShiftedSolution);
  EXPECT_EQ(c.edge_flags, kEdgeOutOfBounds);
  EXPECT_EQ(this->ctrl->counters().pre_clamp_out_of_bounds, 1u);
  EXPECT_EQ(this->ctrl->counters().pre_clamp_non_finite, 0u);
  EXPECT_EQ(this->ctrl->counters().output_clamped, 1u);
  expectSafe(c, this->ctrl->params());
}

TYPED_TEST(PampcControllerTest, StaleEstimateFallsBackThenHoverHoldsThenRecoversWithReinit) {
  using S = TypeParam;
  for (int k = 0; k < 20; ++k) this->tick();
  const StateEstimate<S> frozen = this->plant.estimate(this->t);  // no new estimate arrives
  const ControllerParams<S>& p = this->ctrl->params();
  int shifted = 0, hover = 0;
  for (int k = 0; k < 40; ++k) {  // 0.4 s without estimate
    const RateCommand<S> c = this->tick(&frozen);
    expectSafe(c, p);
    if (this->t - this->dt - frozen.stamp_s > p.estimate_stale_timeout_s) {
      EXPECT_NE(c.source, CommandSource::kPampc);
      EXPECT_TRUE(c.fallback_reasons & kFallbackEstimateStale);
      shifted += c.source == CommandSource::kShiftedSolution;
      hover += c.source == CommandSource::kHoverHold;
    }
  }
  EXPECT_GT(shifted, 0);
  EXPECT_GT(hover, 0);  // the replay ran out after shifted_solution_max_age_s
  const std::uint32_t reinit_before = this->ctrl->counters().reinitialisations;
  const RateCommand<S> c = this->tick();
  EXPECT_EQ(c.source, CommandSource::kPampc);
  EXPECT_EQ(this->ctrl->counters().reinitialisations, reinit_before + 1);
  for (int k = 0; k < 100; ++k) EXPECT_EQ(this->tick().source, CommandSource::kPampc);
}

TYPED_TEST(PampcControllerTest, InvalidEstimateIsRefusedAsInvalid) {
  using S = TypeParam;
  for (int k = 0; k < 5; ++k) this->tick();
  StateEstimate<S> lost = this->plant.estimate(this->t);
  lost.valid = false;
  RateCommand<S> c = this->tick(&lost);
  EXPECT_TRUE(c.fallback_reasons & kFallbackEstimateInvalid);
  EXPECT_EQ(c.source, CommandSource::kShiftedSolution);
  StateEstimate<S> bad_q = this->plant.estimate(this->t);
  bad_q.x.template segment<4>(sx::kQuat) *= S(2);  // |q| = 2: not an attitude
  c = this->tick(&bad_q);
  EXPECT_TRUE(c.fallback_reasons & kFallbackEstimateInvalid);
  expectSafe(c, this->ctrl->params());
  EXPECT_EQ(this->tick().source, CommandSource::kPampc);
}

TYPED_TEST(PampcControllerTest, SolverFailureFallsBackAndRecoversWhenTheSolverWorksAgain) {
  using S = TypeParam;
  for (int k = 0; k < 20; ++k) this->tick();
  this->ctrl->injectSolverFailure(true);
  int shifted = 0, hover = 0;
  for (int k = 0; k < 40; ++k) {
    const RateCommand<S> c = this->tick();
    EXPECT_TRUE(c.fallback_reasons & kFallbackSolverFailed);
    EXPECT_FALSE(isUsable(c.solver_status));
    expectSafe(c, this->ctrl->params());
    shifted += c.source == CommandSource::kShiftedSolution;
    hover += c.source == CommandSource::kHoverHold;
  }
  EXPECT_GT(shifted, 0);
  EXPECT_GT(hover, 0);
  EXPECT_EQ(this->ctrl->counters().solver_failures, 40u);
  this->ctrl->injectSolverFailure(false);
  const RateCommand<S> c = this->tick();
  EXPECT_EQ(c.source, CommandSource::kPampc);
  EXPECT_GT(this->ctrl->counters().reinitialisations, 0u);
  for (int k = 0; k < 200; ++k) ASSERT_EQ(this->tick().source, CommandSource::kPampc);
  // and it still gets to the setpoint after the episode
  EXPECT_NEAR(this->plant.x[0], S(0.5), S(0.1));
  EXPECT_NEAR(this->plant.x[2], S(1.0), S(0.1));
}

TYPED_TEST(PampcControllerTest, DeadlineOverrunReplaysTheSolutionForOneTick) {
  using S = TypeParam;
  for (int k = 0; k < 20; ++k) this->tick();
  this->ctrl->reportDeadlineOverrun();
  RateCommand<S> c = this->tick();
  EXPECT_EQ(c.source, CommandSource::kShiftedSolution);
  EXPECT_EQ(c.fallback_reasons, kFallbackDeadlineOverrun);
  expectSafe(c, this->ctrl->params());
  EXPECT_EQ(this->tick().source, CommandSource::kPampc);
  // the argument form
  c = this->ctrl->feedback(this->plant.estimate(this->t), this->poi, this->t, true);
  EXPECT_EQ(c.fallback_reasons, kFallbackDeadlineOverrun);
  EXPECT_TRUE(isUsable(this->ctrl->prepare(this->t)));
  this->plant.step(c, this->dt);
  this->t += this->dt;
  EXPECT_EQ(this->tick().source, CommandSource::kPampc);
  EXPECT_EQ(this->ctrl->counters().deadline_overruns, 2u);
}

// A non-finite reference is refused and the one in force keeps flying: no fallback, no sticky
// state (one corrupted setpoint must not leave a flight in hover-hold). Counted per refusal.
TYPED_TEST(PampcControllerTest, NonFiniteReferenceIsRefusedAndTheOneInForceKeepsFlying) {
  using S = TypeParam;
  for (int k = 0; k < 10; ++k) this->tick();
  this->ctrl->setHoverReference(Vec3<S>(std::numeric_limits<S>::quiet_NaN(), S(0), S(1)), S(0), false);
  TrajectorySample<S> bad;
  bad.position_m[1] = std::numeric_limits<S>::infinity();
  EXPECT_EQ(this->ctrl->setTrajectoryReference(&bad, 1), Status::kNonFiniteInput);
  EXPECT_TRUE(this->ctrl->ocp().isFinite());  // nothing non-finite reached the OCP
  EXPECT_FALSE(this->ctrl->referenceFault());
  for (int k = 0; k < 150; ++k) {
    const RateCommand<S> c = this->tick();
    EXPECT_EQ(c.fallback_reasons, kFallbackNone);
    EXPECT_EQ(c.source, CommandSource::kPampc);
    expectSafe(c, this->ctrl->params());
  }
  // still on its way to the setpoint set in SetUp, (0.5, 0, 1): from (0, 0, 1), closer now
  EXPECT_LT((this->plant.x.template segment<3>(sx::kPos) - Vec3<S>(S(0.5), S(0), S(1))).norm(), S(0.1));
  EXPECT_EQ(this->ctrl->counters().reference_refused, 2u);
  EXPECT_EQ(this->ctrl->counters().reference_non_finite, 0u);
}

// Before any reference was accepted there is nothing to keep flying: a non-finite one holds
// the fallback (safe commands) until a finite one is set.
TEST(PampcControllerReference, NonFiniteFirstReferenceFallsBackUntilAFiniteOne) {
  using S = double;
  auto ctrl = std::make_unique<Controller<S>>();
  const char* why = nullptr;
  ASSERT_EQ(ctrl->configure(ControllerParams<S>(), &why), Status::kOk) << why;
  ctrl->setHoverReference(Vec3<S>(S(0), std::numeric_limits<S>::quiet_NaN(), S(1)), S(0), false);
  EXPECT_TRUE(ctrl->referenceFault());
  test::ModelPlant<S> plant{Vec3<S>(S(0), S(0), S(1))};
  S t = S(5);
  ASSERT_EQ(ctrl->initialise(plant.estimate(t)), Status::kOk);
  PoiMeasurement<S> no_poi;
  for (int k = 0; k < 30; ++k) {
    const RateCommand<S> c = ctrl->feedback(plant.estimate(t), no_poi, t);
    EXPECT_TRUE(c.fallback_reasons & kFallbackReferenceNonFinite);
    EXPECT_NE(c.source, CommandSource::kPampc);
    expectSafe(c, ctrl->params());
    (void)ctrl->prepare(t);
    plant.step(c, S(0.01));
    t += S(0.01);
  }
  ctrl->setHoverReference(Vec3<S>(S(0.5), S(0), S(1)), S(0), false);
  EXPECT_FALSE(ctrl->referenceFault());
  const RateCommand<S> c = ctrl->feedback(plant.estimate(t), no_poi, t);
  EXPECT_EQ(c.source, CommandSource::kPampc);
  EXPECT_EQ(ctrl->counters().reference_non_finite, 30u);
  EXPECT_EQ(ctrl->counters().reference_refused, 1u);
}

TYPED_TEST(PampcControllerTest, UnusablePointOfInterestDropsPerceptionWithoutFallback) {
  using S = TypeParam;
  ControllerParams<S> p;
  p.poi_hold_s = S(0);  // no stand-in: the terms go at once (the hold has its own test)
  const char* why = nullptr;
  ASSERT_EQ(this->ctrl->configure(p, &why), Status::kOk) << why;
  for (int k = 0; k < 5; ++k) this->tick();
  this->poi.position_w[0] = std::numeric_limits<S>::quiet_NaN();
  for (int k = 0; k < 5; ++k) {
    const RateCommand<S> c = this->tick();
    EXPECT_EQ(c.source, CommandSource::kPampc);
    EXPECT_EQ(this->ctrl->ocp().poi(0).count, 0);
  }
  this->poi.position_w = Vec3<S>(S(4), S(0), S(0));
  this->poi.valid = false;  // features lost
  this->tick();
  EXPECT_EQ(this->ctrl->ocp().poi(0).count, 0);
  EXPECT_EQ(this->ctrl->counters().poi_dropped, 6u);
  this->poi.valid = true;
  this->tick();
  EXPECT_EQ(this->ctrl->ocp().poi(0).count, 1);
  EXPECT_TRUE(this->ctrl->ocp().isFinite());
}

// Features lost: the last usable point (a world point) keeps the perception terms for
// poi_hold_s after its stamp, then they are dropped; a new point replaces it at once.
TYPED_TEST(PampcControllerTest, LostPointOfInterestIsHeldForPoiHoldThenDropped) {
  using S = TypeParam;
  ControllerParams<S> p;
  p.poi_hold_s = S(0.1);
  const char* why = nullptr;
  ASSERT_EQ(this->ctrl->configure(p, &why), Status::kOk) << why;
  this->poi.position_w = Vec3<S>(S(3), S(0.5), S(0));
  for (int k = 0; k < 3; ++k) this->tick();
  this->poi.valid = false;
  int held = 0, dropped = 0;
  for (int k = 0; k < 20; ++k) {  // 0.2 s at 100 Hz
    const RateCommand<S> c = this->tick();
    EXPECT_EQ(c.source, CommandSource::kPampc);
    if (this->ctrl->ocp().poi(0).count == 1) {
      ++held;
      EXPECT_EQ(dropped, 0) << "held again after it was dropped";
      EXPECT_NEAR(this->ctrl->ocp().poi(0).position_w[0][1], S(0.5), S(1e-6));
    } else {
      ++dropped;
    }
  }
  EXPECT_GE(held, 9);
  EXPECT_LE(held, 11);
  EXPECT_EQ(this->ctrl->counters().poi_held, static_cast<std::uint32_t>(held));
  this->poi.valid = true;
  this->poi.position_w = Vec3<S>(S(3), S(-0.5), S(0));
  this->tick();
  EXPECT_EQ(this->ctrl->ocp().poi(0).count, 1);
  EXPECT_NEAR(this->ctrl->ocp().poi(0).position_w[0][1], S(-0.5), S(1e-6));
}

// A point of interest stamped more than poi_stale_timeout_s before now, or as far ahead, is
// not used (counted as dropped, the last usable one held); the flight goes on on the solver.
TYPED_TEST(PampcControllerTest, AStaleOrFuturePointOfInterestIsNotUsed) {
  using S = TypeParam;
  ControllerParams<S> p;
  p.poi_hold_s = S(0);  // no stand-in, so an unused point shows as no point at all
  const char* why = nullptr;
  ASSERT_EQ(this->ctrl->configure(p, &why), Status::kOk) << why;
  for (int k = 0; k < 3; ++k) this->tick();
  ASSERT_EQ(this->ctrl->ocp().poi(0).count, 1);
  const auto dropped = this->ctrl->counters().poi_dropped;
  for (const S offset_s : {S(-0.5), S(0.5)}) {  // 0.5 s old, 0.5 s ahead: beyond the 0.2 s
    PoiMeasurement<S> poi = this->poi;
    poi.stamp_s = this->t + offset_s;
    const RateCommand<S> c = this->ctrl->feedback(this->plant.estimate(this->t), poi, this->t);
    EXPECT_EQ(c.source, CommandSource::kPampc);
    EXPECT_TRUE(isUsable(this->ctrl->prepare(this->t)));
    EXPECT_EQ(this->ctrl->ocp().poi(0).count, 0) << offset_s;
    this->plant.step(c, this->dt);
    this->t += this->dt;
  }
  EXPECT_EQ(this->ctrl->counters().poi_dropped, dropped + 2);
  // 0.1 s old is within the limit: used
  PoiMeasurement<S> recent = this->poi;
  recent.stamp_s = this->t - S(0.1);
  (void)this->ctrl->feedback(this->plant.estimate(this->t), recent, this->t);
  EXPECT_TRUE(isUsable(this->ctrl->prepare(this->t)));
  EXPECT_EQ(this->ctrl->ocp().poi(0).count, 1);
  // the key is checked
  ControllerParams<S> bad;
  bad.poi_stale_timeout_s = S(0);
  EXPECT_EQ(validate(bad, &why), Status::kInvalidArgument);
  EXPECT_NE(std::string(why).find("poi_stale_timeout_s"), std::string::npos) << why;
}

TYPED_TEST(PampcControllerTest, MovingPointIsPredictedAlongTheHorizon) {
  using S = TypeParam;
  this->poi.velocity_w = Vec3<S>(S(0), S(1), S(0));  // 1 m/s to the left
  this->tick();
  const S t_tick = this->t - this->dt;
  const ControllerParams<S>& p = this->ctrl->params();
  for (int i : {0, 5, 19}) {
    const S t_i = t_tick + p.control_period_s + S(i) * p.dt_s;
    EXPECT_NEAR(this->ctrl->ocp().poi(i).position_w[0][1], (t_i - t_tick) * S(1), S(1e-4)) << i;
    EXPECT_NEAR(this->ctrl->ocp().poi(i).velocity_w[0][1], S(1), S(1e-6));
  }
}

TYPED_TEST(PampcControllerTest, NotInitialisedControllerCommandsIdle) {
  using S = TypeParam;
  auto fresh = std::make_unique<Controller<S>>();
  const RateCommand<S> c = fresh->feedback(this->plant.estimate(this->t), this->poi, this->t);
  EXPECT_EQ(c.source, CommandSource::kIdle);
  EXPECT_EQ(fresh->prepare(this->t), Status::kNotInitialised);
  expectSafe(c, ControllerParams<S>());
  StateEstimate<S> nan_est;
  nan_est.valid = true;
  nan_est.x.setConstant(std::numeric_limits<S>::quiet_NaN());
  EXPECT_EQ(fresh->initialise(nan_est), Status::kNonFiniteInput);
  EXPECT_FALSE(fresh->isInitialised());
}

// Each command says which layer decided its status: the QP on a nominal tick, the controller
// for an injected failure and while not initialised, none when the estimate kept the solver out.
TYPED_TEST(PampcControllerTest, EveryCommandNamesTheLayerThatDecidedItsStatus) {
  using S = TypeParam;
  RateCommand<S> c = this->tick();
  ASSERT_EQ(c.source, CommandSource::kPampc);
  EXPECT_EQ(c.status_layer, StatusLayer::kQp);
  EXPECT_EQ(this->ctrl->lastPrepareLayer(), StatusLayer::kQp);
  this->ctrl->injectSolverFailure(true);
  c = this->tick();
  EXPECT_EQ(c.solver_status, Status::kNonFiniteResult);
  EXPECT_EQ(c.status_layer, StatusLayer::kController);
  this->ctrl->injectSolverFailure(false);
  StateEstimate<S> lost = this->plant.estimate(this->t);
  lost.valid = false;
  c = this->tick(&lost);
  EXPECT_EQ(c.fallback_reasons, kFallbackEstimateInvalid);
  EXPECT_EQ(c.status_layer, StatusLayer::kNone);  // the solver was not asked
  auto fresh = std::make_unique<Controller<S>>();
  c = fresh->feedback(this->plant.estimate(this->t), this->poi, this->t);
  EXPECT_EQ(c.status_layer, StatusLayer::kController);
  EXPECT_EQ(fresh->prepare(this->t), Status::kNotInitialised);
  EXPECT_EQ(fresh->lastPrepareLayer(), StatusLayer::kController);
}

// warm_start_time_shift: the warm start follows the time that elapsed, at 100 Hz (a tenth of a
// node per tick) and at 20 Hz (half a node), and with jittered ticks: PAMPC flies every tick to
// the setpoint, within the bounds.
TYPED_TEST(PampcControllerTest, TimeShiftedWarmStartFliesAtAnyTickRate) {
  using S = TypeParam;
  for (const S period : {S(0.01), S(0.05)}) {
    ControllerParams<S> p;
    p.warm_start_time_shift = true;
    p.control_period_s = period;
    StateEstimate<S> est = this->plant.estimate(this->t);
    auto c = std::make_unique<Controller<S>>();
    const char* why = nullptr;
    ASSERT_EQ(c->configure(p, &why), Status::kOk) << why;
    c->setHoverReference(Vec3<S>(S(0.5), S(0), S(1)), S(0), false);
    ASSERT_EQ(c->initialise(est), Status::kOk);
    test::ModelPlant<S> plant{Vec3<S>(S(0), S(0), S(1))};
    S t = this->t;
    const int ticks = static_cast<int>(S(3) / period);
    for (int k = 0; k < ticks; ++k) {
      const S jitter = (k % 3 == 0) ? S(0.2) * period : S(0);  // late ticks now and then
      const RateCommand<S> cmd = c->feedback(plant.estimate(t), this->poi, t);
      ASSERT_EQ(cmd.source, CommandSource::kPampc) << "period " << period << " tick " << k;
      expectSafe(cmd, p);
      ASSERT_TRUE(isUsable(c->prepare(t)));
      plant.step(cmd, period + jitter);
      t += period + jitter;
    }
    EXPECT_NEAR(plant.x[sx::kPos], S(0.5), S(0.05)) << "period " << period;
    EXPECT_NEAR(plant.x[sx::kPos + 2], S(1), S(0.05)) << "period " << period;
    // a tick 30 ms back in time moves nothing (node 0 keeps its later time), and the ticks after
    // it fly on
    const S t_back = t - S(0.03);
    const RateCommand<S> back = c->feedback(plant.estimate(t_back), this->poi, t_back);
    expectSafe(back, p);
    (void)c->prepare(t_back);
    for (int k = 0; k < 20; ++k) {
      const RateCommand<S> cmd = c->feedback(plant.estimate(t), this->poi, t);
      EXPECT_EQ(cmd.source, CommandSource::kPampc) << "period " << period << " after the backwards tick " << k;
      ASSERT_TRUE(isUsable(c->prepare(t)));
      plant.step(cmd, period);
      t += period;
    }
    EXPECT_NEAR(plant.x[sx::kPos], S(0.5), S(0.05)) << "period " << period;
  }
}

// --- time and state edge cases (issue 15) ------------------------------------------------

// The same tick time twice, time going backwards, and jittered ticks: every command finite and
// within its bounds, and PAMPC flying again once time runs forward at the nominal rate.
TYPED_TEST(PampcControllerTest, RepeatedBackwardsAndJitteredTickTimesGiveSafeCommandsAndPampcResumes) {
  using S = TypeParam;
  for (int k = 0; k < 20; ++k) this->tick();
  // the same time twice
  for (int k = 0; k < 2; ++k) {
    const RateCommand<S> c = this->ctrl->feedback(this->plant.estimate(this->t), this->poi, this->t);
    expectSafe(c, this->ctrl->params());
    (void)this->ctrl->prepare(this->t);
  }
  // 50 ms back in time, then on from there
  this->t -= S(0.05);
  for (int k = 0; k < 3; ++k) expectSafe(this->tick(), this->ctrl->params());
  // jitter: ticks 6-14 ms apart
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> jitter(-0.004, 0.004);
  int pampc = 0;
  for (int k = 0; k < 200; ++k) {
    this->t += S(jitter(rng));
    const RateCommand<S> c = this->tick();
    expectSafe(c, this->ctrl->params());
    pampc += c.source == CommandSource::kPampc;
  }
  EXPECT_GE(pampc, 190);
  for (int k = 0; k < 20; ++k) {
    const RateCommand<S> c = this->tick();
    expectSafe(c, this->ctrl->params());
    if (k >= 10) {
      EXPECT_EQ(c.source, CommandSource::kPampc) << "tick " << k << ": " << toString(c.solver_status);
    }
  }
  EXPECT_EQ(this->ctrl->counters().pre_clamp_non_finite, 0u);
}

// An estimate whose quaternion is off unit norm (a VIO that does not renormalise): within
// estimate_quaternion_norm_tolerance (0.1) it flies as the normalised one (the same commands from
// two controllers fed the two); beyond it, it is refused as invalid (fallback, with its reason),
// and the flight resumes on the next good estimate.
TYPED_TEST(PampcControllerTest, EstimateOffUnitNormFliesNormalisedWithinItsToleranceAndIsRefusedBeyond) {
  using S = TypeParam;
  auto other = hoveringController<S>(Vec3<S>(S(0.5), S(0), S(1)), S(0), this->plant.estimate(this->t));
  ASSERT_TRUE(other->isInitialised());
  const S tol = std::is_same<S, float>::value ? S(2e-3) : S(1e-6);
  for (int k = 0; k < 30; ++k) {
    StateEstimate<S> scaled = this->plant.estimate(this->t);
    scaled.x.template segment<4>(sx::kQuat) *= (k % 2 == 0) ? S(1.05) : S(0.95);
    this->poi.stamp_s = this->t;
    const RateCommand<S> a = other->feedback(scaled, this->poi, this->t);
    (void)other->prepare(this->t);
    const RateCommand<S> b = this->tick();
    ASSERT_EQ(a.source, CommandSource::kPampc) << "tick " << k;
    ASSERT_EQ(b.source, CommandSource::kPampc) << "tick " << k;
    EXPECT_NEAR(a.thrust_m_s2, b.thrust_m_s2, tol) << "tick " << k;
    EXPECT_LT((a.bodyrate_rad_s - b.bodyrate_rad_s).norm(), tol) << "tick " << k;
  }
  StateEstimate<S> broken = this->plant.estimate(this->t);
  broken.x.template segment<4>(sx::kQuat) *= S(1.2);
  const RateCommand<S> refused = this->tick(&broken);
  EXPECT_NE(refused.source, CommandSource::kPampc);
  EXPECT_NE(refused.fallback_reasons & kFallbackEstimateInvalid, 0);
  expectSafe(refused, this->ctrl->params());
  EXPECT_EQ(this->tick().source, CommandSource::kPampc);
}

// A first reference far from where the vehicle is: accepted (the goal ramp is the app's, issue
// 13); the MPC's own bounds limit the response: every command the solver produced was within
// them (counted before the clamp), and the vehicle flies towards the goal. In float the first
// solve to a goal this far fails (not_positive_definite) and initialise() converges to a hover at
// the estimate instead (init_from_hover), from where the real-time iterations fly.
TYPED_TEST(PampcControllerTest, AFarFirstReferenceIsFlownWithinTheInputBounds) {
  using S = TypeParam;
  const Vec3<S> goal(S(10), S(-6), S(3));
  test::ModelPlant<S> plant(Vec3<S>(S(0), S(0), S(1)));
  S t = S(0);
  auto far = hoveringController<S>(goal, S(1), plant.estimate(t));
  ASSERT_TRUE(far->isInitialised());
  const S d0 = (plant.x.template head<3>() - goal).norm();
  for (int k = 0; k < 300; ++k) {
    this->poi.stamp_s = t;
    const RateCommand<S> c = far->feedback(plant.estimate(t), this->poi, t);
    expectSafe(c, far->params());
    (void)far->prepare(t);
    plant.step(c, S(0.01));
    t += S(0.01);
  }
  EXPECT_EQ(far->counters().pre_clamp_out_of_bounds, 0u);
  EXPECT_EQ(far->counters().pre_clamp_non_finite, 0u);
  EXPECT_GE(far->counters().pampc_ticks, 295u);
  EXPECT_LT((plant.x.template head<3>() - goal).norm(), d0 - S(3));
  EXPECT_LE(far->counters().init_from_hover, 1u);
  std::printf("far first reference: init_from_hover %u, %.2f m of %.2f m flown in 3 s\n",
              far->counters().init_from_hover, double(d0 - (plant.x.template head<3>() - goal).norm()), double(d0));
}

// Points of interest where the projection has its corner cases: at the camera centre, very far
// along the optical axis, and 0.1 m behind the camera. Every command finite and bounded and the
// OCP finite; far away and behind the camera the solver flies on (PAMPC every tick). At the
// camera centre the float QP loses positive definiteness after a few ticks (open: the image-
// velocity rows' 1 / min_depth^2 gains against the rest; docs/open-items.md) and the controller
// falls back; once the point is back where a camera can see it, PAMPC flies again.
TYPED_TEST(PampcControllerTest, PointAtTheCameraCentreAtInfinityAndJustBehindTheCameraAreFlownSafely) {
  using S = TypeParam;
  for (int k = 0; k < 5; ++k) this->tick();
  const ControllerParams<S>& p = this->ctrl->params();
  const Vec3<S> normal_place = this->poi.position_w;
  auto place = [&](int which) {
    const Mat3<S> R_WB = quat::toRotationMatrix<S>(this->plant.x.template segment<4>(sx::kQuat));
    const Mat3<S> R_BC = quat::toRotationMatrix<S>(p.camera.q_B_C);
    const Vec3<S> centre = this->plant.x.template head<3>() + R_WB * p.camera.p_B_C;
    const Vec3<S> axis = R_WB * R_BC.col(2);
    if (which == 0) return Vec3<S>(centre + S(1e15) * axis);
    if (which == 1) return Vec3<S>(centre - S(0.1) * axis);
    return centre;
  };
  for (int which = 0; which < 3; ++which) {
    for (int k = 0; k < 10; ++k) {
      this->poi.position_w = place(which);
      const RateCommand<S> c = this->tick();
      expectSafe(c, p);
      EXPECT_TRUE(this->ctrl->ocp().isFinite()) << "case " << which;
      if (which == 2 && std::is_same<S, float>::value) continue;  // the open float case above
      EXPECT_EQ(c.source, CommandSource::kPampc) << "case " << which << ", tick " << k << ": "
                                                 << toString(c.solver_status);
    }
  }
  this->poi.position_w = normal_place;
  RateCommand<S> c;
  for (int k = 0; k < 60; ++k) {
    c = this->tick();
    expectSafe(c, p);
  }
  EXPECT_EQ(c.source, CommandSource::kPampc) << toString(c.solver_status);
  EXPECT_EQ(this->ctrl->counters().pre_clamp_non_finite, 0u);
}

TEST(PampcControllerHeap, TenThousandTicksAllocateNothing) {
  using S = double;
  static Controller<S> ctrl;  // static-friendly: no constructor work needs the heap
  const char* why = nullptr;
  ASSERT_EQ(ctrl.configure(ControllerParams<S>(), &why), Status::kOk);
  ctrl.setHoverReference(Vec3<S>(1, 0, 1), 0, false);
  test::ModelPlant<S> plant(Vec3<S>(0, 0, 1));
  PoiMeasurement<S> poi;
  poi.valid = true;
  poi.position_w = Vec3<S>(4, 0, 0);
  S t = 0;
  ASSERT_EQ(ctrl.initialise(plant.estimate(t)), Status::kOk);
  const int ticks = test::soakIterations(10000);
  test::AllocationScope scope;
  for (int k = 0; k < ticks; ++k) {
    if (k % 2000 == 1000) ctrl.setHoverReference(Vec3<S>((k / 1000) % 2, 0, 1), 0, false);
    StateEstimate<S> e = plant.estimate(t);
    if (k % 997 == 500) e.x[0] = std::nan("");  // exercise the fallback path too
    const RateCommand<S> c = ctrl.feedback(e, poi, t);
    (void)ctrl.prepare(t);
    plant.step(c, 0.01);
    t += 0.01;
  }
  EXPECT_EQ(scope.allocations(), 0u);
  EXPECT_GT(ctrl.counters().pampc_ticks, static_cast<unsigned>(ticks - ticks / 100));
  EXPECT_GT(ctrl.counters().estimate_non_finite, 0u);
}

}  // namespace
}  // namespace pampc
