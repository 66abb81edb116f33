#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "firmware/control/hover_hold_law.hpp"
#include "firmware/model/quadrotor_dynamics.hpp"

namespace pampc {
namespace {

template <typename S>
class HoverHoldLawTest : public ::testing::Test {};
using Scalars = ::testing::Types<float, double>;
TYPED_TEST_SUITE(HoverHoldLawTest, Scalars);

template <typename S>
Vec<S, kNx> stateWith(const Vec4<S>& q, const Vec3<S>& v) {
  Vec<S, kNx> x = Vec<S, kNx>::Zero();
  x.template segment<4>(sx::kQuat) = q;
  x.template segment<3>(sx::kVel) = v;
  return x;
}

TYPED_TEST(HoverHoldLawTest, LevelAtRestGivesHoverThrustAndZeroRates) {
  using S = TypeParam;
  ControllerParams<S> p;
  const auto out = hoverHoldLaw(p, stateWith<S>(quat::fromYaw(S(1.0)), Vec3<S>::Zero()), true);
  EXPECT_NEAR(out.thrust_m_s2, p.gravity_m_s2, S(1e-5));
  EXPECT_NEAR(out.bodyrate_rad_s.norm(), S(0), S(1e-6));
}

TYPED_TEST(HoverHoldLawTest, UntrustedOrNanEstimateGivesHoverThrustAndZeroRates) {
  using S = TypeParam;
  ControllerParams<S> p;
  Vec<S, kNx> x = Vec<S, kNx>::Constant(std::nan(""));
  for (bool trusted : {true, false}) {
    const auto out = hoverHoldLaw(p, x, trusted);
    EXPECT_NEAR(out.thrust_m_s2, p.gravity_m_s2, S(1e-6));
    EXPECT_EQ(out.bodyrate_rad_s.norm(), S(0));
  }
}

TYPED_TEST(HoverHoldLawTest, RatesAreBoundedAndLevelTheVehicleOnTheModel) {
  using S = TypeParam;
  ControllerParams<S> p;
  p.hover_hold.velocity_gain_1_s = S(0);  // pure attitude hold
  QuadrotorDynamics<S> model;
  // 60 deg roll and 30 deg pitch
  Vec4<S> q = quat::multiply(quat::fromRotationVector<S>(Vec3<S>(S(1.0472), S(0), S(0))),
                             quat::fromRotationVector<S>(Vec3<S>(S(0), S(0.5236), S(0))));
  Vec<S, kNx> x = stateWith<S>(q, Vec3<S>::Zero());
  const S dt = S(0.01);
  for (int k = 0; k < 300; ++k) {
    const auto out = hoverHoldLaw(p, x, true);
    ASSERT_TRUE(std::isfinite(out.thrust_m_s2));
    EXPECT_LE(out.bodyrate_rad_s.cwiseAbs().maxCoeff(), p.hover_hold.max_bodyrate_rad_s + S(1e-6));
    EXPECT_GE(out.thrust_m_s2, p.bounds.min_thrust);
    EXPECT_LE(out.thrust_m_s2, p.bounds.max_thrust);
    Vec<S, kNu> u;
    u << out.thrust_m_s2, out.bodyrate_rad_s;
    Vec<S, kNx> xdot;
    model.evaluate(x, u, xdot);
    x += dt * xdot;
    Vec4<S> qn = x.template segment<4>(sx::kQuat);
    ASSERT_TRUE(quat::normalise(qn));
    x.template segment<4>(sx::kQuat) = qn;
  }
  const Vec3<S> z_b = quat::rotate<S>(x.template segment<4>(sx::kQuat), Vec3<S>::UnitZ());
  EXPECT_GT(z_b[2], S(0.999));  // level within ~2.5 deg after 3 s
}

TYPED_TEST(HoverHoldLawTest, VelocityDampingTiltsAgainstTheMotion) {
  using S = TypeParam;
  ControllerParams<S> p;
  // flying forward (+x) level: must pitch nose up, i.e. a negative body-y rate
  const auto out = hoverHoldLaw(p, stateWith<S>(quat::identity<S>(), Vec3<S>(S(2), S(0), S(0))), true);
  EXPECT_LT(out.bodyrate_rad_s[1], S(0));
  EXPECT_NEAR(out.bodyrate_rad_s[0], S(0), S(1e-6));
}

// The observer's thrust scale k: hover thrust is the command that makes g on the real vehicle,
// g / k, trusted estimate or not; a k that is not finite and positive is taken as 1.
TYPED_TEST(HoverHoldLawTest, AThrustScaleGivesTheHoverThrustOfTheRealVehicle) {
  using S = TypeParam;
  ControllerParams<S> p;
  const Vec<S, kNx> level = stateWith<S>(quat::fromYaw(S(0.3)), Vec3<S>::Zero());
  EXPECT_NEAR(hoverHoldLaw(p, level, true, S(0.8)).thrust_m_s2, p.gravity_m_s2 / S(0.8), S(1e-5));
  EXPECT_NEAR(hoverHoldLaw(p, level, false, S(0.8)).thrust_m_s2, p.gravity_m_s2 / S(0.8), S(1e-5));
  const Vec<S, kNx> nan_state = Vec<S, kNx>::Constant(std::nan(""));
  EXPECT_NEAR(hoverHoldLaw(p, nan_state, true, S(0.8)).thrust_m_s2, p.gravity_m_s2 / S(0.8), S(1e-5));
  for (S bad : {S(0), S(-1), std::numeric_limits<S>::quiet_NaN(), std::numeric_limits<S>::infinity()}) {
    EXPECT_NEAR(hoverHoldLaw(p, level, true, bad).thrust_m_s2, p.gravity_m_s2, S(1e-5));
  }
  EXPECT_LE(hoverHoldLaw(p, level, true, S(0.1)).thrust_m_s2, p.bounds.max_thrust);  // still clamped
}

}  // namespace
}  // namespace pampc
