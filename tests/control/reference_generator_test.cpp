#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "firmware/control/reference_generator.hpp"

namespace pampc {
namespace {

template <typename S>
class ReferenceGeneratorTest : public ::testing::Test {
 protected:
  ReferenceGenerator<S> gen;  // ~40 kB, fine on the test's heap-allocated fixture
};
using Scalars = ::testing::Types<float, double>;
TYPED_TEST_SUITE(ReferenceGeneratorTest, Scalars);

TYPED_TEST(ReferenceGeneratorTest, HoverGivesPositionYawZeroVelocityAndHoverThrust) {
  using S = TypeParam;
  ASSERT_EQ(this->gen.setHover(Vec3<S>(S(2), S(0), S(1)), S(M_PI / 2), false), Status::kOk);
  const NodeReference<S> r = this->gen.sample(S(3.7));
  EXPECT_NEAR(r.x_ref[0], S(2), S(1e-6));
  EXPECT_NEAR(r.x_ref[2], S(1), S(1e-6));
  // yaw 90 deg: body x along world y
  const Vec3<S> bx = quat::rotate<S>(r.x_ref.template segment<4>(sx::kQuat), Vec3<S>::UnitX());
  EXPECT_NEAR(bx[1], S(1), S(1e-6));
  EXPECT_NEAR(r.x_ref.template segment<3>(sx::kVel).norm(), S(0), S(1e-9));
  EXPECT_NEAR(r.u_ref[0], S(9.81), S(1e-6));
  EXPECT_FALSE(r.free_heading);
  ASSERT_EQ(this->gen.setHover(Vec3<S>(S(0), S(0), S(1)), std::nan(""), true), Status::kOk);
  EXPECT_TRUE(this->gen.sample(S(0)).free_heading);
}

TYPED_TEST(ReferenceGeneratorTest, RefusesNonFiniteHoverAndKeepsThePrevious) {
  using S = TypeParam;
  ASSERT_EQ(this->gen.setHover(Vec3<S>(S(1), S(2), S(3)), S(0), false), Status::kOk);
  EXPECT_EQ(this->gen.setHover(Vec3<S>(S(1), std::nan(""), S(3)), S(0), false),
            Status::kNonFiniteInput);
  EXPECT_NEAR(this->gen.sample(S(0)).x_ref[1], S(2), S(1e-6));
}

TYPED_TEST(ReferenceGeneratorTest, InterpolatesSamplesLinearlyAndHoldsTheEnds) {
  using S = TypeParam;
  TrajectorySample<S> s[3];
  for (int i = 0; i < 3; ++i) {
    s[i].t_s = S(10) + S(i);
    s[i].position_m = Vec3<S>(S(i) * S(2), S(0), S(1));
    s[i].velocity_m_s = Vec3<S>(S(2), S(0), S(0));
  }
  ASSERT_EQ(this->gen.setTrajectory(s, 3), Status::kOk);
  EXPECT_NEAR(this->gen.sample(S(10.25)).x_ref[0], S(0.5), S(1e-5));
  EXPECT_NEAR(this->gen.sample(S(11.5)).x_ref[0], S(3.0), S(1e-5));
  EXPECT_NEAR(this->gen.sample(S(5)).x_ref[0], S(0), S(1e-6));   // before: first held
  EXPECT_NEAR(this->gen.sample(S(20)).x_ref[0], S(4), S(1e-6));  // after: last held
  EXPECT_NEAR(this->gen.sample(S(10.5)).x_ref[sx::kVel], S(2), S(1e-6));
}

TYPED_TEST(ReferenceGeneratorTest, AttitudeFromAccelerationTiltsTheThrustAxis) {
  using S = TypeParam;
  TrajectorySample<S> s;
  s.acceleration_m_s2 = Vec3<S>(S(9.81), S(0), S(0));  // 45 deg forward
  ASSERT_EQ(this->gen.setTrajectory(&s, 1), Status::kOk);
  const NodeReference<S> r = this->gen.sample(S(0));
  const Vec3<S> z_b = quat::rotate<S>(r.x_ref.template segment<4>(sx::kQuat), Vec3<S>::UnitZ());
  EXPECT_NEAR(z_b[0], std::sqrt(S(0.5)), S(1e-5));
  EXPECT_NEAR(z_b[2], std::sqrt(S(0.5)), S(1e-5));
  EXPECT_NEAR(r.u_ref[0], S(9.81) * std::sqrt(S(2)), S(1e-4));
}

TYPED_TEST(ReferenceGeneratorTest, InterpolatedAttitudeIsUnitAndTakesTheShortWay) {
  using S = TypeParam;
  TrajectorySample<S> s[2];
  s[0].t_s = S(0);
  s[0].use_attitude = true;
  s[0].attitude = quat::fromYaw(S(0.2));
  s[1].t_s = S(1);
  s[1].use_attitude = true;
  s[1].attitude = -quat::fromYaw(S(0.4));  // same attitude as +q: must not swing through 180
  ASSERT_EQ(this->gen.setTrajectory(s, 2), Status::kOk);
  const Vec4<S> q = this->gen.sample(S(0.5)).x_ref.template segment<4>(sx::kQuat);
  EXPECT_NEAR(q.norm(), S(1), S(1e-6));  // 8 ulp in float, on every target
  const S yaw = S(2) * std::atan2(q[3], q[0]);
  EXPECT_NEAR(yaw, S(0.3), S(1e-3));
}

TYPED_TEST(ReferenceGeneratorTest, RefusesBadTrajectoriesAndKeepsThePrevious) {
  using S = TypeParam;
  ASSERT_EQ(this->gen.setHover(Vec3<S>(S(1), S(1), S(1)), S(0), false), Status::kOk);
  TrajectorySample<S> s[2];
  s[0].t_s = S(1);
  s[1].t_s = S(1);  // not increasing
  EXPECT_EQ(this->gen.setTrajectory(s, 2), Status::kInvalidArgument);
  s[1].t_s = S(2);
  s[1].position_m[2] = std::nan("");
  EXPECT_EQ(this->gen.setTrajectory(s, 2), Status::kNonFiniteInput);
  EXPECT_EQ(this->gen.setTrajectory(s, 0), Status::kInvalidArgument);
  EXPECT_EQ(this->gen.setTrajectory(s, kTrajectoryCapacity + 1), Status::kInvalidArgument);
  EXPECT_EQ(this->gen.mode(), ReferenceGenerator<S>::Mode::kHover);
  EXPECT_NEAR(this->gen.sample(S(0)).x_ref[0], S(1), S(1e-6));
}

// The observer's thrust scale k: the feed-forward thrust is the command that makes the thrust
// vector (|a + g e_z - a_ext| / k), the attitude is the thrust vector's; k = 1 is the level hover.
TYPED_TEST(ReferenceGeneratorTest, ThrustScaleDividesTheFeedForwardThrustAndKeepsTheAttitude) {
  using S = TypeParam;
  ASSERT_EQ(this->gen.setHover(Vec3<S>(S(0), S(0), S(1)), S(0), false), Status::kOk);
  const NodeReference<S> level = this->gen.sample(S(0));
  ASSERT_EQ(this->gen.setThrustScale(S(0.8)), Status::kOk);
  const NodeReference<S> hover = this->gen.sample(S(0));
  EXPECT_NEAR(hover.u_ref[0], S(9.81 / 0.8), S(1e-5));
  EXPECT_LT((hover.x_ref - level.x_ref).norm(), S(1e-6));
  TrajectorySample<S> tr[2];
  tr[0].t_s = S(0);
  tr[1].t_s = S(1);
  for (TrajectorySample<S>& t : tr) t.acceleration_m_s2 = Vec3<S>(S(3), S(0), S(0));
  ASSERT_EQ(this->gen.setTrajectory(tr, 2), Status::kOk);
  const NodeReference<S> r = this->gen.sample(S(0.5));
  EXPECT_NEAR(r.u_ref[0], std::sqrt(S(9) + S(9.81 * 9.81)) / S(0.8), S(1e-4));
  const Vec3<S> z_b = quat::bodyZAxisInWorld<S>(r.x_ref.template segment<4>(sx::kQuat));
  EXPECT_NEAR(z_b[0], S(3) / std::sqrt(S(9) + S(9.81 * 9.81)), S(1e-5));  // the scale does not tilt it
  // a sample with its own feed-forward: its thrust, too, is divided by k
  tr[0].has_feedforward = tr[1].has_feedforward = true;
  tr[0].thrust_m_s2 = tr[1].thrust_m_s2 = S(12);
  ASSERT_EQ(this->gen.setTrajectory(tr, 2), Status::kOk);
  EXPECT_NEAR(this->gen.sample(S(0.5)).u_ref[0], S(12) / S(0.8), S(1e-5));
  for (TrajectorySample<S>& t : tr) t.has_feedforward = false;
  ASSERT_EQ(this->gen.setTrajectory(tr, 2), Status::kOk);
  EXPECT_EQ(this->gen.setThrustScale(S(0)), Status::kInvalidArgument);
  EXPECT_EQ(this->gen.setThrustScale(std::numeric_limits<S>::quiet_NaN()), Status::kNonFiniteInput);
  EXPECT_NEAR(this->gen.sample(S(0.5)).u_ref[0], r.u_ref[0], S(1e-6));  // kept
}

}  // namespace
}  // namespace pampc
