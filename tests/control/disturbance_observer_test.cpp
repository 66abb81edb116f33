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
