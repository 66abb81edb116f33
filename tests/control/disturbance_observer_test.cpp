// DisturbanceObserver: converges to a constant missing acceleration with its time constant,
// keeps its limits (magnitude, rate), ignores bad input, filters white velocity noise as its
// header states, and resets.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <random>
#include <string>

#include "firmware/control/disturbance_observer.hpp"

namespace pampc {
namespace {

template <typename S>
class DisturbanceObserverTest : public ::testing::Test {};
using Scalars = ::testing::Types<float, double>;
TYPED_TEST_SUITE(DisturbanceObserverTest, Scalars);

// A point mass pushed by d_true while the model believes in the observer's estimate: the model's
// prediction misses (d_true - d) dt of velocity per step.
template <typename S>
Vec3<S> innovationStep(DisturbanceObserver<S>& obs, const Vec3<S>& d_true, S dt,
                       const DisturbanceObserverParams<S>& p) {
  const Vec3<S> v0 = Vec3<S>::Zero();
  const Vec3<S> v_meas = v0 + d_true * dt;
  const Vec3<S> v_pred = v0 + obs.accelerationW() * dt;
  EXPECT_TRUE(obs.update(v_meas, v_pred, dt, p));
  return obs.accelerationW();
}

TYPED_TEST(DisturbanceObserverTest, FollowsAConstantDisturbanceWithItsTimeConstant) {
  using S = TypeParam;
  DisturbanceObserverParams<S> p;
  p.time_constant_s = S(0.5);
  DisturbanceObserver<S> obs;
  const Vec3<S> d_true(S(0.8), S(-0.5), S(-1.6));  // e.g. 20 % more mass plus wind drag
  const S dt = S(0.01);
  for (int k = 0; k < 50; ++k) innovationStep(obs, d_true, dt, p);  // one time constant
  // first order: 1 - (1 - dt / tau)^50 = 63.6 % of the way
  const S fraction = S(1) - std::pow(S(1) - dt / p.time_constant_s, S(50));
  EXPECT_NEAR(obs.accelerationW().norm() / d_true.norm(), fraction, 1e-3);
  for (int k = 0; k < 450; ++k) innovationStep(obs, d_true, dt, p);  // ten time constants
  EXPECT_LT((obs.accelerationW() - d_true).norm(), S(1e-3) * d_true.norm());
}

TYPED_TEST(DisturbanceObserverTest, KeepsItsMagnitudeAndRateLimits) {
  using S = TypeParam;
  DisturbanceObserverParams<S> p;
  p.time_constant_s = S(0.05);
  p.max_accel_m_s2 = S(2);
  p.max_rate_m_s3 = S(5);
  DisturbanceObserver<S> obs;
  const Vec3<S> huge(S(30), S(0), S(0));
  const S dt = S(0.01);
  Vec3<S> previous = obs.accelerationW();
  for (int k = 0; k < 200; ++k) {
    const Vec3<S> d = innovationStep(obs, huge, dt, p);
    EXPECT_LE((d - previous).norm(), p.max_rate_m_s3 * dt * S(1.0001)) << k;
    EXPECT_LE(d.norm(), p.max_accel_m_s2 * S(1.0001)) << k;
    previous = d;
  }
  EXPECT_NEAR(obs.accelerationW()[0], p.max_accel_m_s2, 1e-4);
}

TYPED_TEST(DisturbanceObserverTest, BadInputLeavesTheEstimateAsItIs) {
  using S = TypeParam;
  DisturbanceObserverParams<S> p;
  DisturbanceObserver<S> obs;
  for (int k = 0; k < 20; ++k) innovationStep(obs, Vec3<S>(S(1), S(0), S(0)), S(0.01), p);
  const Vec3<S> before = obs.accelerationW();
  const S nan = std::numeric_limits<S>::quiet_NaN();
  EXPECT_FALSE(obs.update(Vec3<S>(nan, S(0), S(0)), Vec3<S>::Zero(), S(0.01), p));
  EXPECT_FALSE(obs.update(Vec3<S>::Zero(), Vec3<S>::Constant(std::numeric_limits<S>::infinity()), S(0.01), p));
  EXPECT_FALSE(obs.update(Vec3<S>::Zero(), Vec3<S>::Zero(), S(0), p));   // same stamp twice
  EXPECT_FALSE(obs.update(Vec3<S>::Zero(), Vec3<S>::Zero(), S(-0.01), p));  // time going back
  EXPECT_EQ(obs.accelerationW(), before);
  obs.reset();
  EXPECT_EQ(obs.accelerationW(), Vec3<S>::Zero());
}

// ---- The thrust-scale form ----------------------------------------------------------------
// A point mass whose thrust gives k_true c z_b (a wrong mass / thrust map) and a horizontal force
// d_true, while the model believes in the observer's k and d; the thrust axis tilted by 25 deg
// and turning at 1.5 rad/s (the 3 m/s circle), so the scale error has a rotating horizontal part.
template <typename S>
Vec3<S> tiltedThrustAxis(S t_s) {
  const S tilt = S(25.0 * M_PI / 180.0);
  const S psi = S(1.5) * t_s;
  return Vec3<S>(std::sin(tilt) * std::cos(psi), std::sin(tilt) * std::sin(psi), std::cos(tilt));
}

template <typename S>
void thrustScaleStep(DisturbanceObserver<S>& obs, S k_true, const Vec3<S>& d_true, S c, S t_s, S dt,
                     const DisturbanceObserverParams<S>& p) {
  const Vec3<S> thrust_accel = c * tiltedThrustAxis<S>(t_s);
  const Vec3<S> v_meas = (k_true * thrust_accel + d_true) * dt;
  const Vec3<S> v_pred = (obs.thrustScale() * thrust_accel + obs.accelerationW()) * dt;
  ASSERT_TRUE(obs.updateWithThrustScale(v_meas, v_pred, dt, thrust_accel, p));
}

TYPED_TEST(DisturbanceObserverTest, ThrustScaleFormRecoversTheScaleAndTheHorizontalForce) {
  using S = TypeParam;
  DisturbanceObserverParams<S> p;
  DisturbanceObserver<S> obs;
  const S k_true = S(1) / S(1.2);  // 20 % more mass than the model
  const Vec3<S> d_true(S(0.52), S(-0.3), S(0));  // wind drag
  const S dt = S(0.01);
  for (int i = 0; i < 300; ++i) thrustScaleStep(obs, k_true, d_true, S(13), S(i) * dt, dt, p);  // 15 tau
  EXPECT_NEAR(obs.thrustScale(), k_true, 1e-4);
  EXPECT_LT((obs.accelerationW() - d_true).norm(), S(1e-3));
  EXPECT_EQ(obs.accelerationW()[2], S(0));  // no vertical force: that is the scale's
}

// The same mass error read by the world-frame form: after the same time it still misses the
// rotating horizontal part (the reason for the thrust-scale form).
TYPED_TEST(DisturbanceObserverTest, TheWorldFrameFormFollowsARotatingScaleErrorLate) {
  using S = TypeParam;
  DisturbanceObserverParams<S> p;
  DisturbanceObserver<S> obs;
  const S k_true = S(1) / S(1.2), c = S(13), dt = S(0.01);
  S t = S(0);
  for (int i = 0; i < 300; ++i, t += dt) {
    const Vec3<S> thrust_accel = c * tiltedThrustAxis<S>(t);
    const Vec3<S> v_meas = k_true * thrust_accel * dt;
    const Vec3<S> v_pred = (thrust_accel + obs.accelerationW()) * dt;
    ASSERT_TRUE(obs.update(v_meas, v_pred, dt, p));
  }
  const Vec3<S> missing = (k_true - S(1)) * c * tiltedThrustAxis<S>(t - dt);
  // first-order lag at omega tau = 0.3: about 30 % of the 0.9 m/s^2 rotating part
  EXPECT_GT((obs.accelerationW() - missing).norm(), S(0.2));
}

TYPED_TEST(DisturbanceObserverTest, ThrustScaleFormKeepsItsLimitsAndRefusesWhatItCannotSplit) {
  using S = TypeParam;
  DisturbanceObserverParams<S> p;
  p.max_accel_m_s2 = S(2);
  p.max_rate_m_s3 = S(5);
  DisturbanceObserver<S> obs;
  const S dt = S(0.01);
  S k_prev = obs.thrustScale();
  Vec3<S> d_prev = obs.accelerationW();
  for (int i = 0; i < 400; ++i) {  // a vehicle with half the thrust and a strong side force
    thrustScaleStep(obs, S(0.5), Vec3<S>(S(30), S(0), S(0)), S(9.81), S(i) * dt, dt, p);
    // the rate limit is on the model's acceleration at the thrust held: dk c z_b + dd together
    const Vec3<S> step = (obs.thrustScale() - k_prev) * S(9.81) * tiltedThrustAxis<S>(S(i) * dt) +
                         (obs.accelerationW() - d_prev);
    EXPECT_LE(step.norm(), p.max_rate_m_s3 * dt * S(1.001)) << i;
    EXPECT_LE(obs.accelerationW().norm(), p.max_accel_m_s2 * S(1.0001)) << i;
    k_prev = obs.thrustScale();
    d_prev = obs.accelerationW();
  }
  EXPECT_NEAR(obs.thrustScale(), S(1) - p.max_accel_m_s2 / S(9.81), 1e-5);  // the scale's bound
  // low vertical thrust (below half of hover's), non-finite input, time not advancing: refused
  const S k = obs.thrustScale();
  const Vec3<S> d = obs.accelerationW();
  const S nan = std::numeric_limits<S>::quiet_NaN();
  EXPECT_FALSE(obs.updateWithThrustScale(Vec3<S>::Zero(), Vec3<S>::Ones(), dt, Vec3<S>(S(3), S(0), S(0.5)), p));
  EXPECT_FALSE(obs.updateWithThrustScale(Vec3<S>::Zero(), Vec3<S>::Ones(), dt, Vec3<S>(S(0), S(0), S(4.8)), p))
      << "below half of hover's vertical thrust";
  EXPECT_FALSE(obs.updateWithThrustScale(Vec3<S>::Zero(), Vec3<S>::Ones(), dt, Vec3<S>(S(0), S(0), nan), p));
  EXPECT_FALSE(obs.updateWithThrustScale(Vec3<S>(nan, S(0), S(0)), Vec3<S>::Zero(), dt, Vec3<S>(S(0), S(0), S(9.81)), p));
  EXPECT_FALSE(obs.updateWithThrustScale(Vec3<S>::Zero(), Vec3<S>::Zero(), S(0), Vec3<S>(S(0), S(0), S(9.81)), p));
  EXPECT_EQ(obs.thrustScale(), k);
  EXPECT_EQ(obs.accelerationW(), d);
  obs.reset();
  EXPECT_EQ(obs.thrustScale(), S(1));
  EXPECT_EQ(obs.accelerationW(), Vec3<S>::Zero());
}

// Tighter limits in force (a parameter set) apply at once; the scale's floor is 0.1.
TYPED_TEST(DisturbanceObserverTest, ClampToBringsTheEstimateWithinNewLimits) {
  using S = TypeParam;
  DisturbanceObserverParams<S> p;
  DisturbanceObserver<S> obs;
  for (int i = 0; i < 300; ++i) thrustScaleStep(obs, S(0.7), Vec3<S>(S(3), S(0), S(0)), S(13), S(i) * S(0.01), S(0.01), p);
  ASSERT_LT(obs.thrustScale(), S(0.75));
  ASSERT_GT(obs.accelerationW().norm(), S(2.5));
  DisturbanceObserverParams<S> tight = p;
  tight.max_accel_m_s2 = S(0.981);  // k within 0.9 .. 1.1
  obs.clampTo(tight);
  EXPECT_NEAR(obs.thrustScale(), S(0.9), 1e-5);
  EXPECT_NEAR(obs.accelerationW().norm(), S(0.981), 1e-5);
  DisturbanceObserverParams<S> wide = p;
  wide.max_accel_m_s2 = S(15);  // 1 - 15 / 9.81 < 0: the floor
  for (int i = 0; i < 2000; ++i) thrustScaleStep(obs, S(0.05), Vec3<S>(Vec3<S>::Zero()), S(13), S(i) * S(0.01), S(0.01), wide);
  EXPECT_NEAR(obs.thrustScale(), S(0.1), 1e-5);
}

// The header's noise figure: white velocity noise sigma_v gives sigma_v / tau (times
// sqrt(2 / (2 - dt / tau)) for the discrete filter): 0.05 m/s^2 at 0.01 m/s and the default 0.2 s.
TEST(DisturbanceObserverNoise, WhiteVelocityNoiseGivesTheStatedSpread) {
  DisturbanceObserverParams<double> p;
  // the default rate limit (10 m/s^3) clips steps of this noise at 0.2 s (their std is
  // sqrt(2) sigma_v / tau = 7 m/s^3) and the clipped steps no longer cancel: 0.059 instead of
  // 0.051 m/s^2 measured. The formula is the filter's without the limit.
  p.max_rate_m_s3 = 1000.0;
  DisturbanceObserver<double> obs;
  std::mt19937_64 rng(7);
  std::normal_distribution<double> noise(0.0, 0.01);
  const double dt = 0.01;
  double sum_sq = 0.0;
  int n = 0;
  double v_prev_noise = 0.0;
  for (int k = 0; k < 60000; ++k) {
    const double v_noise = noise(rng);
    // true velocity 0, no disturbance: the prediction starts from the previous (noisy) estimate
    const Vec3<double> v_meas(v_noise, 0.0, 0.0);
    const Vec3<double> v_pred(v_prev_noise + obs.accelerationW()[0] * dt, 0.0, 0.0);
    ASSERT_TRUE(obs.update(v_meas, v_pred, dt, p));
    v_prev_noise = v_noise;
    if (k > 1000) {
      sum_sq += obs.accelerationW()[0] * obs.accelerationW()[0];
      ++n;
    }
  }
  const double rms = std::sqrt(sum_sq / n);
  const double a = dt / p.time_constant_s;
  const double expected = 0.01 / p.time_constant_s * std::sqrt(2.0 / (2.0 - a));
  EXPECT_NEAR(rms, expected, 0.1 * expected);
}

TEST(DisturbanceObserverParamsTest, RangesAreChecked) {
  DisturbanceObserverParams<double> p;
  const char* why = nullptr;
  EXPECT_EQ(validate(p, &why), Status::kOk);
  p.time_constant_s = 0.0;
  EXPECT_EQ(validate(p, &why), Status::kInvalidArgument);
  EXPECT_NE(std::string(why).find("disturbance_time_constant_s"), std::string::npos);
  p = DisturbanceObserverParams<double>();
  p.max_accel_m_s2 = -1.0;
  EXPECT_EQ(validate(p, &why), Status::kInvalidArgument);
  p = DisturbanceObserverParams<double>();
  p.max_rate_m_s3 = std::numeric_limits<double>::quiet_NaN();
  EXPECT_EQ(validate(p, &why), Status::kInvalidArgument);
}

}  // namespace
}  // namespace pampc
