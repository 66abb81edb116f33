#include <gtest/gtest.h>

#include <Eigen/LU>
#include <cmath>
#include <random>

#include "firmware/control/mixer.hpp"

namespace pampc {
namespace {

template <typename S>
class MixerTest : public ::testing::Test {
 protected:
  void SetUp() override { ASSERT_EQ(mixer.configure(vehicle), Status::kOk); }
  VehicleParams<S> vehicle;
  QuadXMixer<S> mixer;
};
using Scalars = ::testing::Types<float, double>;
TYPED_TEST_SUITE(MixerTest, Scalars);

// Wrench from rotor positions and spins written out independently of the mixer: r_i x (0,0,T_i)
// plus the reaction torque of each rotor's spin.
template <typename S>
Vec4<S> wrenchFromGeometry(const VehicleParams<S>& v, const std::array<S, 4>& t) {
  const S d = v.arm_length_m / std::sqrt(S(2));
  const Vec3<S> pos[4] = {{d, d, 0}, {-d, d, 0}, {-d, -d, 0}, {d, -d, 0}};
  const S spin_ccw[4] = {-1, 1, -1, 1};  // +1: rotor spins counter-clockwise seen from above
  Vec4<S> w = Vec4<S>::Zero();
  for (int i = 0; i < 4; ++i) {
    const Vec3<S> f(0, 0, t[i]);
    w[0] += t[i];
    w.template tail<3>() += pos[i].cross(f);
    w[3] += -spin_ccw[i] * v.rotor_torque_constant_m * t[i];  // drag torque opposes the spin
  }
  return w;
}

TYPED_TEST(MixerTest, MixingMatrixMatchesRotorGeometry) {
  using S = TypeParam;
  const std::array<S, 4> t = {S(0.3), S(0.7), S(1.1), S(1.9)};
  const Vec4<S> expected = wrenchFromGeometry(this->vehicle, t);
  const Vec4<S> got = this->mixer.wrench(t);
  for (int i = 0; i < 4; ++i) EXPECT_NEAR(got[i], expected[i], S(1e-6)) << i;
  // Front-left motor alone: roll left side up (+x), nose up (-y), yaw +z (it spins CW).
  const Vec4<S> fl = this->mixer.wrench({S(1), S(0), S(0), S(0)});
  EXPECT_GT(fl[1], S(0));
  EXPECT_LT(fl[2], S(0));
  EXPECT_GT(fl[3], S(0));
}

TYPED_TEST(MixerTest, UnsaturatedAllocationEqualsInverseMixingMatrix) {
  using S = TypeParam;
  const Mat<S, 4, 4> m_inv = this->mixer.mixingMatrix().inverse();
  const Vec4<S> requests[] = {{S(4.12), S(0), S(0), S(0)},
                              {S(4.0), S(0.02), S(-0.03), S(0.004)},
                              {S(3.0), S(-0.05), S(0.01), S(-0.006)}};
  for (const Vec4<S>& w : requests) {
    const auto r = this->mixer.allocate(w[0], w.template tail<3>());
    EXPECT_FALSE(r.saturated);
    const Vec4<S> t_ref = m_inv * w;
    for (int i = 0; i < 4; ++i) EXPECT_NEAR(r.thrust_n[i], t_ref[i], S(1e-5));
    const Vec4<S> back = this->mixer.wrench(r.thrust_n);
    for (int i = 0; i < 4; ++i) EXPECT_NEAR(back[i], w[i], S(1e-5));
  }
}

TYPED_TEST(MixerTest, GivesUpYawBeforeRollPitchAndKeepsCollective) {
  using S = TypeParam;
  // Hover collective, moderate roll, yaw far beyond what the motors can give.
  const S f = S(4.12), tx = S(0.03), tz = S(0.05);
  const auto r = this->mixer.allocate(f, Vec3<S>(tx, S(0), tz));
  EXPECT_TRUE(r.saturated);
  EXPECT_LT(r.yaw_scale, S(1));
  EXPECT_GT(r.yaw_scale, S(0));  // some yaw is still possible here
  EXPECT_EQ(r.rollpitch_scale, S(1));
  const Vec4<S> w = this->mixer.wrench(r.thrust_n);
  EXPECT_NEAR(w[0], f, S(1e-5));
  EXPECT_NEAR(w[1], tx, S(1e-6));
  EXPECT_NEAR(w[2], S(0), S(1e-6));
  EXPECT_GT(w[3], S(0));
  EXPECT_LT(w[3], tz);
  // some motor sits at a limit (the yaw was reduced only as far as needed)
  bool at_limit = false;
  for (S t : r.thrust_n) at_limit |= (std::fabs(t - this->vehicle.motor_max_thrust_n) < S(1e-5)) ||
                                     (std::fabs(t - this->vehicle.motor_min_thrust_n) < S(1e-5));
  EXPECT_TRUE(at_limit);
}

TYPED_TEST(MixerTest, ScalesRollPitchKeepingDirectionWhenEvenWithoutYawTheyDoNotFit) {
  using S = TypeParam;
  const S f = S(6.0), tx = S(0.2), ty = S(-0.1), tz = S(0.02);
  const auto r = this->mixer.allocate(f, Vec3<S>(tx, ty, tz));
  EXPECT_TRUE(r.saturated);
  EXPECT_LT(r.rollpitch_scale, S(1));
  const Vec4<S> w = this->mixer.wrench(r.thrust_n);
  EXPECT_NEAR(w[0], f, S(1e-4));                       // collective kept
  EXPECT_NEAR(w[1] / w[2], tx / ty, S(1e-3));          // roll/pitch direction kept
  EXPECT_NEAR(w[3], S(0), S(1e-5));                    // no yaw left
}

TYPED_TEST(MixerTest, ClampsCollectiveBeyondFourMotorsAndHandlesNan) {
  using S = TypeParam;
  const auto hi = this->mixer.allocate(S(100), Vec3<S>::Zero());
  EXPECT_TRUE(hi.saturated);
  for (S t : hi.thrust_n) EXPECT_NEAR(t, this->vehicle.motor_max_thrust_n, S(1e-6));
  const auto nan = this->mixer.allocate(std::nan(""), Vec3<S>(S(0), std::nan(""), S(0)));
  EXPECT_TRUE(nan.saturated);
  for (S t : nan.thrust_n) {
    EXPECT_TRUE(std::isfinite(t));
    EXPECT_NEAR(t, this->vehicle.motor_min_thrust_n, S(1e-6));
  }
}

TYPED_TEST(MixerTest, MotorsStayWithinLimitsForRandomRequests) {
  using S = TypeParam;
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> uf(-2.0, 12.0), ut(-0.5, 0.5), uz(-0.1, 0.1);
  for (int k = 0; k < 2000; ++k) {
    const auto r = this->mixer.allocate(S(uf(rng)), Vec3<S>(S(ut(rng)), S(ut(rng)), S(uz(rng))));
    for (S t : r.thrust_n) {
      EXPECT_GE(t, this->vehicle.motor_min_thrust_n);
      EXPECT_LE(t, this->vehicle.motor_max_thrust_n);
    }
  }
}

}  // namespace
}  // namespace pampc
