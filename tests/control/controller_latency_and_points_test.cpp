// PampcController features with no other test: latency compensation (latency_compensation_s;
// latency_mode 1, from the time of validity)
// and K weighted points of interest (feedbackPoints with K_MAX = 2), on the model.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <deque>
#include <memory>
#include <utility>
#include <vector>

#include "firmware/control/pampc_controller.hpp"
#include "tests/control/controller_test_support.hpp"

namespace pampc {
namespace {

using S = double;
using State = Vec<S, kNx>;
using Controller1 = PampcController<S, 40>;     // K = 1 (compiled in control_instantiations.cpp)
using Controller2 = PampcController<S, 40, 2>;  // K = 2 (also compiled there, for the SIL)

// Forward prediction of x over dt_s with (c, w) held, at its own step size: RK4 at 1 ms steps
// (the controller steps at 10 ms), quaternion renormalised at the end.
State predictIndependently(const State& x, const RateCommand<S>& c, S dt_s) {
  const QuadrotorDynamics<S> model;
  Vec<S, kNu> u;
  u << c.thrust_m_s2, c.bodyrate_rad_s;
  const auto f = [&model, &u](S, const State& y, State& ydot) { model.evaluate(y, u, ydot); };
  const int n = static_cast<int>(std::ceil(dt_s / 0.001));
  const S h = dt_s / n;
  State y = x;
  for (int i = 0; i < n; ++i) rk4Step(f, h, y);
  Vec4<S> q = y.segment<4>(sx::kQuat);
  quat::normalise(q);
  y.segment<4>(sx::kQuat) = q;
  return y;
}

// --- 1. latency compensation ---------------------------------------------------------------

// Two controllers from the same initialisation and a time-invariant (hover) reference: one with
// L = 30 ms fed the estimate, one with L = 0 fed the estimate predicted L ahead by the test. If
// the compensation is the model prediction with the last command, their solvers see the same
// x_hat every tick and give the same commands, over several ticks (so with a non-trivial last
// command, not only the hover input of the initialisation).
TEST(PampcControllerLatency, CommandEqualsTheUncompensatedCommandForTheStatePredictedAhead) {
  const S latency_s = 0.03;
  ControllerParams<S> p;
  p.perception_enabled = false;
  // the observer would learn from the estimates each controller is fed, which differ here by
  // construction (one is predicted ahead): the equality is about the compensation alone
  p.disturbance_observer = false;
  ControllerParams<S> pl = p;
  pl.latency_compensation_s = latency_s;
  auto with_l = std::make_unique<Controller1>();
  auto without = std::make_unique<Controller1>();
  const char* why = nullptr;
  ASSERT_EQ(with_l->configure(pl, &why), Status::kOk) << why;
  ASSERT_EQ(without->configure(p, &why), Status::kOk) << why;
  // forward flight at 1 m/s toward a hover setpoint 2 m ahead
  test::ModelPlant<S> plant(Vec3<S>(0, 0, 1));
  plant.x.segment<3>(sx::kVel) = Vec3<S>(1, 0, 0);
  const Vec3<S> goal(2, 0, 1);
  with_l->setHoverReference(goal, 0, false);
  without->setHoverReference(goal, 0, false);
  S t = 5;
  ASSERT_EQ(with_l->initialise(plant.estimate(t)), Status::kOk);
  ASSERT_EQ(without->initialise(plant.estimate(t)), Status::kOk);

  PoiMeasurement<S> no_poi;  // invalid: perception off anyway
  RateCommand<S> last;       // the controller's last command is the hover input after initialise
  last.thrust_m_s2 = p.gravity_m_s2;
  last.bodyrate_rad_s.setZero();
  double max_diff = 0, max_rate = 0;
  for (int k = 0; k < 20; ++k) {
    const StateEstimate<S> est = plant.estimate(t);
    StateEstimate<S> ahead = est;
    ahead.x = predictIndependently(est.x, last, latency_s);
    const RateCommand<S> a = with_l->feedback(est, no_poi, t);
    const RateCommand<S> b = without->feedback(ahead, no_poi, t);
    ASSERT_EQ(a.source, CommandSource::kPampc);
    ASSERT_EQ(b.source, CommandSource::kPampc);
    max_diff = std::fmax(max_diff, std::fabs(a.thrust_m_s2 - b.thrust_m_s2));
    max_diff = std::fmax(max_diff, (a.bodyrate_rad_s - b.bodyrate_rad_s).cwiseAbs().maxCoeff());
    max_rate = std::fmax(max_rate, a.bodyrate_rad_s.cwiseAbs().maxCoeff());
    EXPECT_TRUE(isUsable(with_l->prepare(t)));
    EXPECT_TRUE(isUsable(without->prepare(t)));
    plant.step(a, 0.01);
    last = a;
    t += 0.01;
  }
  std::printf("[ figures  ] latency 30 ms: max |command difference| %.2e over 20 ticks "
              "(max |body rate| %.3f rad/s)\n", max_diff, max_rate);
  EXPECT_GT(max_rate, 0.05);  // the commands are not trivially the hover input
  EXPECT_LT(max_diff, 1e-5);
  // and the compensation does something: the compensated command differs from the plain one
  auto plain = std::make_unique<Controller1>();
  ASSERT_EQ(plain->configure(p, &why), Status::kOk);
  auto comp = std::make_unique<Controller1>();
  ASSERT_EQ(comp->configure(pl, &why), Status::kOk);
  test::ModelPlant<S> p2(Vec3<S>(0, 0, 1));
  p2.x.segment<3>(sx::kVel) = Vec3<S>(1, 0, 0);
  plain->setHoverReference(goal, 0, false);
  comp->setHoverReference(goal, 0, false);
  ASSERT_EQ(plain->initialise(p2.estimate(t)), Status::kOk);
  ASSERT_EQ(comp->initialise(p2.estimate(t)), Status::kOk);
  const RateCommand<S> c0 = plain->feedback(p2.estimate(t), no_poi, t);
  const RateCommand<S> c1 = comp->feedback(p2.estimate(t), no_poi, t);
  EXPECT_GT((c0.bodyrate_rad_s - c1.bodyrate_rad_s).norm() + std::fabs(c0.thrust_m_s2 - c1.thrust_m_s2),
            100 * max_diff + 1e-6);
}

// Hover-to-hover (2 m forward, 3 s) where the plant applies every command 30 ms (3 ticks) late.
// Figures: RMS distance to the goal over the manoeuvre (the tracking error of a step), final error.
struct DelayedFlight {
  double rms_error_m = 0;
  double final_error_m = 0;
  double max_speed_after_2s = 0;
  int fallback_ticks = 0;
  double overshoot_m = 0;           // max x - x_goal
  std::vector<Vec3<S>> positions;  // after each tick
};

DelayedFlight flyWithDelayedPlant(S compensation_s, S plant_delay_s) {
  ControllerParams<S> p;
  p.perception_enabled = false;
  p.latency_compensation_s = compensation_s;
  auto ctrl = std::make_unique<Controller1>();
  const char* why = nullptr;
  EXPECT_EQ(ctrl->configure(p, &why), Status::kOk) << why;
  const Vec3<S> start(0, 0, 1), goal(2, 0, 1);
  test::ModelPlant<S> plant(start);
  S t = 0;
  ctrl->setHoverReference(start, 0, false);
  EXPECT_EQ(ctrl->initialise(plant.estimate(t)), Status::kOk);
  ctrl->setHoverReference(goal, 0, false);
  RateCommand<S> hover;
  hover.thrust_m_s2 = p.gravity_m_s2;
  hover.bodyrate_rad_s.setZero();
  const int delay_ticks = static_cast<int>(std::lround(plant_delay_s / 0.01));
  std::deque<RateCommand<S>> pipe(delay_ticks, hover);
  PoiMeasurement<S> no_poi;
  DelayedFlight f;
  const int ticks = 300;
  double sum_sq = 0;
  for (int k = 0; k < ticks; ++k) {
    const RateCommand<S> c = ctrl->feedback(plant.estimate(t), no_poi, t);
    EXPECT_TRUE(isUsable(ctrl->prepare(t)));
    if (c.source != CommandSource::kPampc) ++f.fallback_ticks;
    pipe.push_back(c);
    plant.step(pipe.front(), 0.01);
    pipe.pop_front();
    t += 0.01;
    f.positions.push_back(plant.x.segment<3>(sx::kPos));
    f.overshoot_m = std::fmax(f.overshoot_m, plant.x[sx::kPos] - goal[0]);
    const double e = (plant.x.segment<3>(sx::kPos) - goal).norm();
    sum_sq += e * e;
    if (k >= 200) f.max_speed_after_2s = std::fmax(f.max_speed_after_2s, plant.x.segment<3>(sx::kVel).norm());
  }
  f.rms_error_m = std::sqrt(sum_sq / ticks);
  f.final_error_m = (plant.x.segment<3>(sx::kPos) - goal).norm();
  return f;
}

// A plant delay L cannot be undone: the best a controller can do is fly the undelayed loop's
// trajectory L later. The tracking error is the RMS distance of the delayed loop's position
// to the undelayed loop's position L earlier; compensation with L = 30 ms must shrink it.
double rmsToShiftedIdeal(const DelayedFlight& f, const DelayedFlight& ideal, int shift_ticks) {
  double sum_sq = 0;
  int n = 0;
  for (size_t k = 0; k < f.positions.size(); ++k) {
    const Vec3<S> ref = (static_cast<int>(k) >= shift_ticks) ? ideal.positions[k - shift_ticks]
                                                             : Vec3<S>(0, 0, 1);
    sum_sq += (f.positions[k] - ref).squaredNorm();
    ++n;
  }
  return std::sqrt(sum_sq / n);
}

TEST(PampcControllerLatency, CompensationReducesTrackingErrorWhenThePlantActs30msLate) {
  const DelayedFlight off = flyWithDelayedPlant(0.0, 0.03);
  const DelayedFlight on = flyWithDelayedPlant(0.03, 0.03);
  const DelayedFlight ideal = flyWithDelayedPlant(0.0, 0.0);
  for (const DelayedFlight* f : {&ideal, &off, &on}) {
    std::printf("[ figures  ] %-30s: RMS distance to goal %.4f m, RMS to the undelayed loop 30 ms "
                "earlier %.4f m, overshoot %.4f m, final error %.4f m, fallbacks %d\n",
                f == &ideal ? "no delay, no compensation"
                            : (f == &off ? "30 ms delay, no compensation" : "30 ms delay, L = 30 ms"),
                f->rms_error_m, rmsToShiftedIdeal(*f, ideal, 3), f->overshoot_m, f->final_error_m,
                f->fallback_ticks);
    EXPECT_EQ(f->fallback_ticks, 0);
    EXPECT_LT(f->final_error_m, 0.1);
  }
  EXPECT_LT(rmsToShiftedIdeal(on, ideal, 3), rmsToShiftedIdeal(off, ideal, 3));
}

// latency_mode 1 (from the time of validity), actuation delay 20 ms, estimates 30 ms old: the
// command equals the command of a second controller fed the estimate predicted by the test to
// the time the command takes effect (stamped there: nothing left to predict), with the commands
// in effect over the 50 ms (each of the first controller's commands acts 20 ms after its tick;
// before the first, the hover input of the initialisation). The node times are the same in
// both (t + actuation_delay_s), so the equality pins the prediction: its interval and inputs.
TEST(PampcControllerLatency, FromTheTimeOfValidityCommandEqualsTheCommandForTheStatePredictedWithTheCommandsInEffect) {
  const S age_s = 0.03, delay_s = 0.02;
  ControllerParams<S> p;
  p.perception_enabled = false;
  p.disturbance_observer = false;  // fed different estimates by construction
  p.latency_mode = 1;
  p.actuation_delay_s = delay_s;
  auto a = std::make_unique<Controller1>();
  auto b = std::make_unique<Controller1>();
  const char* why = nullptr;
  ASSERT_EQ(a->configure(p, &why), Status::kOk) << why;
  ASSERT_EQ(b->configure(p, &why), Status::kOk) << why;
  test::ModelPlant<S> plant(Vec3<S>(0, 0, 1));
  plant.x.segment<3>(sx::kVel) = Vec3<S>(1, 0, 0);
  const Vec3<S> goal(2, 0, 1);
  a->setHoverReference(goal, 0, false);
  b->setHoverReference(goal, 0, false);
  S t = 5;
  ASSERT_EQ(a->initialise(plant.estimate(t)), Status::kOk);
  ASSERT_EQ(b->initialise(plant.estimate(t)), Status::kOk);
  RateCommand<S> hover;
  hover.thrust_m_s2 = p.gravity_m_s2;
  std::vector<std::pair<S, RateCommand<S>>> sent;  // (takes effect at, command)
  const auto inEffect = [&](S tau) {
    RateCommand<S> c = hover;
    for (const auto& e : sent)
      if (e.first <= tau + 1e-12) c = e.second;
    return c;
  };
  PoiMeasurement<S> no_poi;
  double max_diff = 0, max_rate = 0;
  for (int k = 0; k < 20; ++k) {
    StateEstimate<S> est = plant.estimate(t);
    est.stamp_s = t - age_s;  // the controller only sees the stamp: the equality is algebraic
    StateEstimate<S> ahead = est;
    // 1 ms pieces: every command's effect time is on the grid
    for (int m = 0; m < 50; ++m) {
      const S tau = est.stamp_s + 0.001 * m;
      ahead.x = predictIndependently(ahead.x, inEffect(tau + 0.0005), 0.001);
    }
    ahead.stamp_s = t + delay_s;
    const RateCommand<S> ca = a->feedback(est, no_poi, t);
    const RateCommand<S> cb = b->feedback(ahead, no_poi, t);
    ASSERT_EQ(ca.source, CommandSource::kPampc);
    ASSERT_EQ(cb.source, CommandSource::kPampc);
    max_diff = std::fmax(max_diff, std::fabs(ca.thrust_m_s2 - cb.thrust_m_s2));
    max_diff = std::fmax(max_diff, (ca.bodyrate_rad_s - cb.bodyrate_rad_s).cwiseAbs().maxCoeff());
    max_rate = std::fmax(max_rate, ca.bodyrate_rad_s.cwiseAbs().maxCoeff());
    EXPECT_TRUE(isUsable(a->prepare(t)));
    EXPECT_TRUE(isUsable(b->prepare(t)));
    sent.emplace_back(t + delay_s, ca);
    plant.step(ca, 0.01);
    t += 0.01;
  }
  std::printf("[ figures  ] time of validity, 30 ms age + 20 ms delay: max |command difference| "
              "%.2e over 20 ticks (max |body rate| %.3f rad/s)\n", max_diff, max_rate);
  EXPECT_GT(max_rate, 0.05);
  EXPECT_LT(max_diff, 1e-5);
}

// Stamps the prediction cannot use: one at or after the time the command takes effect predicts
// nothing (the command equals that for the same estimate stamped at the effect time); a NaN
// stamp is a non-finite estimate (the gate's answer: fallback, no solve).
TEST(PampcControllerLatency, FromTheTimeOfValidityAFutureStampPredictsNothingAndANanStampFallsBack) {
  ControllerParams<S> p;
  p.perception_enabled = false;
  p.disturbance_observer = false;
  p.latency_mode = 1;
  p.actuation_delay_s = 0.02;
  const char* why = nullptr;
  test::ModelPlant<S> plant(Vec3<S>(0, 0, 1));
  plant.x.segment<3>(sx::kVel) = Vec3<S>(1, 0, 0);
  const S t = 5;
  PoiMeasurement<S> no_poi;
  RateCommand<S> c[2];
  const S stamps[2] = {t + 0.04, t + 0.02};  // within the stale timeout (0.05) of the gate
  for (int i = 0; i < 2; ++i) {
    auto ctrl = std::make_unique<Controller1>();
    ASSERT_EQ(ctrl->configure(p, &why), Status::kOk) << why;
    ctrl->setHoverReference(Vec3<S>(2, 0, 1), 0, false);
    ASSERT_EQ(ctrl->initialise(plant.estimate(t)), Status::kOk);
    StateEstimate<S> est = plant.estimate(t);
    est.stamp_s = stamps[i];
    c[i] = ctrl->feedback(est, no_poi, t);
    ASSERT_EQ(c[i].source, CommandSource::kPampc);
    if (i == 0) {  // and then a NaN stamp
      est.stamp_s = std::nan("");
      const RateCommand<S> n = ctrl->feedback(est, no_poi, t + 0.01);
      EXPECT_NE(n.source, CommandSource::kPampc);
      EXPECT_NE(n.fallback_reasons & kFallbackEstimateNonFinite, 0);
      EXPECT_TRUE(std::isfinite(n.thrust_m_s2) && n.bodyrate_rad_s.allFinite());
    }
  }
  EXPECT_EQ(c[0].thrust_m_s2, c[1].thrust_m_s2);
  EXPECT_EQ(c[0].bodyrate_rad_s, c[1].bodyrate_rad_s);
}

// --- 2. K = 2 weighted points of interest -------------------------------------------------

const Vec3<S> kPoint1(3, 1, 0), kPoint2(3, -1, 0);

template <class C>
std::unique_ptr<C> hoverController(bool perception) {
  ControllerParams<S> p;
  p.perception_enabled = perception;
  auto c = std::make_unique<C>();
  const char* why = nullptr;
  EXPECT_EQ(c->configure(p, &why), Status::kOk) << why;
  return c;
}

// A tilted, moving start so that the perception terms matter for the first command.
test::ModelPlant<S> movingPlant() {
  test::ModelPlant<S> plant(Vec3<S>(0, 0, 1));
  plant.x.segment<3>(sx::kVel) = Vec3<S>(0.5, 0.2, 0);
  return plant;
}

// Runs the K = 2 controller with weights (w1, w2) and the K = 1 controller with one point side
// by side for some ticks (each on its own plant), returns the max command difference.
double maxDifferenceK2VersusK1(S w1, S w2, const Vec3<S>& single, double* max_rate) {
  auto k2 = hoverController<Controller2>(true);
  auto k1 = hoverController<Controller1>(true);
  const Vec3<S> hover(0, 0, 1);
  k2->setHoverReference(hover, 0, true);
  k1->setHoverReference(hover, 0, true);
  test::ModelPlant<S> plant = movingPlant();
  S t = 1;
  EXPECT_EQ(k2->initialise(plant.estimate(t)), Status::kOk);
  EXPECT_EQ(k1->initialise(plant.estimate(t)), Status::kOk);
  PoiSet<S, 2> two;
  two.count = 2;
  two.position_w = {kPoint1, kPoint2};
  two.velocity_w = {Vec3<S>::Zero(), Vec3<S>::Zero()};
  two.weight = {w1, w2};
  PoiMeasurement<S> one;
  one.valid = true;
  one.position_w = single;
  double d = 0;
  *max_rate = 0;
  for (int k = 0; k < 15; ++k) {
    one.stamp_s = t;
    const RateCommand<S> a = k2->feedbackPoints(plant.estimate(t), two, t, t);
    const RateCommand<S> b = k1->feedback(plant.estimate(t), one, t);
    EXPECT_EQ(a.source, CommandSource::kPampc);
    EXPECT_EQ(b.source, CommandSource::kPampc);
    d = std::fmax(d, std::fabs(a.thrust_m_s2 - b.thrust_m_s2));
    d = std::fmax(d, (a.bodyrate_rad_s - b.bodyrate_rad_s).cwiseAbs().maxCoeff());
    *max_rate = std::fmax(*max_rate, a.bodyrate_rad_s.cwiseAbs().maxCoeff());
    EXPECT_TRUE(isUsable(k2->prepare(t)));
    EXPECT_TRUE(isUsable(k1->prepare(t)));
    plant.step(a, 0.01);
    t += 0.01;
  }
  return d;
}

TEST(PampcControllerPoints, WeightOneZeroEqualsTheSinglePointControllerOnPointOne) {
  double rate = 0;
  const double d = maxDifferenceK2VersusK1(1, 0, kPoint1, &rate);
  std::printf("[ figures  ] K=2 weights (1,0) vs K=1 point 1: max |command difference| %.2e "
              "(max |rate| %.3f rad/s)\n", d, rate);
  EXPECT_LT(d, 1e-6);
  // the two points are told apart: point 2 alone gives a different command
  double rate2 = 0;
  const double d_other = maxDifferenceK2VersusK1(1, 0, kPoint2, &rate2);
  std::printf("[ figures  ] K=2 weights (1,0) vs K=1 point 2: max |command difference| %.2e\n",
              d_other);
  EXPECT_GT(d_other, 1e-3);
}

TEST(PampcControllerPoints, WeightZeroOneEqualsTheSinglePointControllerOnPointTwo) {
  double rate = 0;
  const double d = maxDifferenceK2VersusK1(0, 1, kPoint2, &rate);
  std::printf("[ figures  ] K=2 weights (0,1) vs K=1 point 2: max |command difference| %.2e "
              "(max |rate| %.3f rad/s)\n", d, rate);
  EXPECT_LT(d, 1e-6);
}

// The clusters of a PoiMeasurement are the points of a K = 2 controller (the same commands as
// feedbackPoints with them); a K = 1 controller flies the measurement's centroid and ignores
// them; a cluster count outside [0, kClustersMax] makes the tick's points unusable (held,
// counted), with a command that is still finite and in bounds.
TEST(PampcControllerPoints, MeasuredClustersAreThePointsOfAKTwoControllerAndIgnoredWithKOne) {
  auto direct = hoverController<Controller2>(true);
  auto measured = hoverController<Controller2>(true);
  auto k1_clusters = hoverController<Controller1>(true);
  auto k1_plain = hoverController<Controller1>(true);
  const Vec3<S> hover(0, 0, 1);
  for (auto* c : {direct.get(), measured.get()}) c->setHoverReference(hover, 0, true);
  for (auto* c : {k1_clusters.get(), k1_plain.get()}) c->setHoverReference(hover, 0, true);
  test::ModelPlant<S> p_direct = movingPlant(), p_measured = movingPlant(), p_k1c = movingPlant(),
                      p_k1p = movingPlant();
  S t = 1;
  ASSERT_EQ(direct->initialise(p_direct.estimate(t)), Status::kOk);
  ASSERT_EQ(measured->initialise(p_measured.estimate(t)), Status::kOk);
  ASSERT_EQ(k1_clusters->initialise(p_k1c.estimate(t)), Status::kOk);
  ASSERT_EQ(k1_plain->initialise(p_k1p.estimate(t)), Status::kOk);
  PoiSet<S, 2> two;
  two.count = 2;
  two.position_w = {kPoint1, kPoint2};
  two.velocity_w = {Vec3<S>::Zero(), Vec3<S>::Zero()};
  two.weight = {0.7, 0.3};
  PoiMeasurement<S> with_clusters;
  with_clusters.valid = true;
  with_clusters.position_w = 0.7 * kPoint1 + 0.3 * kPoint2;  // the centroid of all features
  with_clusters.cluster_count = 3;                           // more than K: the first two fly
  with_clusters.cluster_position_w = {kPoint1, kPoint2, Vec3<S>(9, 9, 9), Vec3<S>::Zero()};
  with_clusters.cluster_weight = {0.7, 0.3, 0.1, 0.0};
  PoiMeasurement<S> plain = with_clusters;
  plain.cluster_count = 0;
  double d2 = 0, d1 = 0, d_centroid = 0;
  for (int k = 0; k < 15; ++k) {
    with_clusters.stamp_s = plain.stamp_s = t;
    const RateCommand<S> a = direct->feedbackPoints(p_direct.estimate(t), two, t, t);
    const RateCommand<S> b = measured->feedback(p_measured.estimate(t), with_clusters, t);
    const RateCommand<S> c = k1_clusters->feedback(p_k1c.estimate(t), with_clusters, t);
    const RateCommand<S> e = k1_plain->feedback(p_k1p.estimate(t), plain, t);
    for (const RateCommand<S>* cmd : {&a, &b, &c, &e}) EXPECT_EQ(cmd->source, CommandSource::kPampc);
    d2 = std::fmax(d2, std::fabs(a.thrust_m_s2 - b.thrust_m_s2) + (a.bodyrate_rad_s - b.bodyrate_rad_s).norm());
    d1 = std::fmax(d1, std::fabs(c.thrust_m_s2 - e.thrust_m_s2) + (c.bodyrate_rad_s - e.bodyrate_rad_s).norm());
    d_centroid = std::fmax(d_centroid, (b.bodyrate_rad_s - c.bodyrate_rad_s).norm());
    for (auto* ctrl : {direct.get(), measured.get()}) EXPECT_TRUE(isUsable(ctrl->prepare(t)));
    for (auto* ctrl : {k1_clusters.get(), k1_plain.get()}) EXPECT_TRUE(isUsable(ctrl->prepare(t)));
    p_direct.step(a, 0.01);
    p_measured.step(b, 0.01);
    p_k1c.step(c, 0.01);
    p_k1p.step(e, 0.01);
    t += 0.01;
  }
  EXPECT_EQ(d2, 0.0);
  EXPECT_EQ(d1, 0.0);
  EXPECT_GT(d_centroid, 1e-4);  // two points are not their centroid: the clusters did fly
  // a count that is not one: unusable this tick, the last points held
  const auto dropped = measured->counters().poi_dropped;
  PoiMeasurement<S> bad = with_clusters;
  bad.stamp_s = t;
  bad.cluster_count = PoiMeasurement<S>::kClustersMax + 1;
  const RateCommand<S> cmd = measured->feedback(p_measured.estimate(t), bad, t);
  EXPECT_EQ(measured->counters().poi_dropped, dropped + 1);
  EXPECT_TRUE(std::isfinite(cmd.thrust_m_s2) && cmd.bodyrate_rad_s.allFinite());
  EXPECT_EQ(cmd.edge_flags, kEdgeNone);
}

// Hover at (0,0,1) with fixed heading, points at (3, +-1, 0), camera 45 deg down: the points'
// midpoint sits above the image centre while level. With equal weights the controller tilts to
// bring both toward the centre; mean |image position of the midpoint| over the last second.
double meanMidpointOffsetPx(bool perception) {
  auto c = hoverController<Controller2>(perception);
  const ControllerParams<S>& p = c->params();
  const Vec3<S> hover(0, 0, 1);
  c->setHoverReference(hover, 0, false);
  test::ModelPlant<S> plant(hover);
  S t = 0;
  EXPECT_EQ(c->initialise(plant.estimate(t)), Status::kOk);
  PoiSet<S, 2> two;
  two.count = 2;
  two.position_w = {kPoint1, kPoint2};
  two.velocity_w = {Vec3<S>::Zero(), Vec3<S>::Zero()};
  two.weight = {1, 1};
  double sum = 0;
  int n = 0, fallbacks = 0;
  const int ticks = 200;
  for (int k = 0; k < ticks; ++k) {
    const RateCommand<S> cmd = c->feedbackPoints(plant.estimate(t), two, t, t);
    EXPECT_TRUE(isUsable(c->prepare(t)));
    if (cmd.source != CommandSource::kPampc) ++fallbacks;
    plant.step(cmd, 0.01);
    t += 0.01;
    if (k < ticks - 100) continue;
    S u1 = 0, v1 = 0, u2 = 0, v2 = 0;
    const bool in1 = test::projectPx<S>(plant.x, p.camera, kPoint1, u1, v1);
    const bool in2 = test::projectPx<S>(plant.x, p.camera, kPoint2, u2, v2);
    EXPECT_TRUE(in1 && in2);
    sum += std::hypot(0.5 * (u1 + u2), 0.5 * (v1 + v2));
    ++n;
  }
  EXPECT_EQ(fallbacks, 0);
  const double drift = (plant.x.segment<3>(sx::kPos) - hover).norm();
  std::printf("[ figures  ] K=2 equal weights, perception %-3s: mean |midpoint| %.1f px over "
              "the last 1 s, position offset %.3f m\n", perception ? "on" : "off", sum / n, drift);
  EXPECT_LT(drift, 0.5);
  return n > 0 ? sum / n : 1e9;
}

TEST(PampcControllerPoints, EqualWeightsBringTheMidpointOfTwoPointsNearerTheImageCentre) {
  const double on = meanMidpointOffsetPx(true);
  const double off = meanMidpointOffsetPx(false);
  EXPECT_LT(on, off);
}

}  // namespace
}  // namespace pampc
