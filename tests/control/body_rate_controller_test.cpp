#include <gtest/gtest.h>

#include <cmath>

#include "firmware/control/body_rate_controller.hpp"

namespace pampc {
namespace {

template <typename S>
class BodyRateControllerTest : public ::testing::Test {
 protected:
  void SetUp() override { ASSERT_EQ(rate.configure(vehicle), Status::kOk); }
  Vec4<S> wrenchOf(const MotorCommand<S>& m) const { return rate.mixer().wrench(m.thrust_n); }
  VehicleParams<S> vehicle;
  BodyRateController<S> rate;
};
using Scalars = ::testing::Types<float, double>;
TYPED_TEST_SUITE(BodyRateControllerTest, Scalars);

TYPED_TEST(BodyRateControllerTest, HoverCommandGivesEqualMotorsCarryingTheWeight) {
  using S = TypeParam;
  RateCommand<S> cmd;
  cmd.thrust_m_s2 = S(9.81);
  const MotorCommand<S> m = this->rate.update(cmd, Vec3<S>::Zero(), S(0.002));
  for (S t : m.thrust_n) EXPECT_NEAR(t, S(0.42 * 9.81 / 4), S(1e-5));
  EXPECT_FALSE(m.saturated);
}

TYPED_TEST(BodyRateControllerTest, FeedForwardIsInertiaTimesAccelerationPlusGyroscopicTerm) {
  using S = TypeParam;
  RateCommand<S> cmd;
  cmd.thrust_m_s2 = S(9.81);
  const Vec3<S> w(S(0.5), S(-0.3), S(0.8));
  cmd.bodyrate_rad_s = w;  // no rate error
  cmd.angular_accel_rad_s2 = Vec3<S>(S(2), S(-1), S(0.5));
  const Mat3<S> j = this->vehicle.inertia_kg_m2.asDiagonal();
  const Vec3<S> expected = j * cmd.angular_accel_rad_s2 + w.cross(j * w);
  const Vec4<S> wr = this->wrenchOf(this->rate.update(cmd, w, S(0.002)));
  for (int i = 0; i < 3; ++i) EXPECT_NEAR(wr[i + 1], expected[i], S(1e-6)) << i;
}

TYPED_TEST(BodyRateControllerTest, RateErrorProducesCorrectingTorque) {
  using S = TypeParam;
  RateCommand<S> cmd;
  cmd.thrust_m_s2 = S(9.81);
  cmd.bodyrate_rad_s = Vec3<S>(S(1), S(-1), S(0.5));
  const Vec4<S> wr = this->wrenchOf(this->rate.update(cmd, Vec3<S>::Zero(), S(0.002)));
  EXPECT_GT(wr[1], S(0));
  EXPECT_LT(wr[2], S(0));
  EXPECT_GT(wr[3], S(0));
}

TYPED_TEST(BodyRateControllerTest, NonFiniteInputsGiveFiniteMotorsWithinLimits) {
  using S = TypeParam;
  RateCommand<S> cmd;
  cmd.thrust_m_s2 = std::nan("");
  cmd.bodyrate_rad_s = Vec3<S>(std::nan(""), S(0), S(0));
  cmd.angular_accel_rad_s2 = Vec3<S>(S(0), S(INFINITY), S(0));
  const Vec3<S> rates[2] = {Vec3<S>::Zero(), Vec3<S>(S(std::nan("")), S(0), S(0))};
  for (const Vec3<S>& w : rates) {
    const MotorCommand<S> m = this->rate.update(cmd, w, std::nan(""));
    for (S t : m.thrust_n) {
      EXPECT_TRUE(std::isfinite(t));
      EXPECT_GE(t, this->vehicle.motor_min_thrust_n);
      EXPECT_LE(t, this->vehicle.motor_max_thrust_n);
    }
  }
  // A NaN rate reference holds the measured rate: only the gyroscopic torque remains.
  RateCommand<S> hold;
  hold.thrust_m_s2 = S(9.81);
  hold.bodyrate_rad_s = Vec3<S>(std::nan(""), S(0), S(0));
  const Vec3<S> w(S(0.2), S(0.1), S(0.3));
  this->rate.update(hold, w, S(0.002));
  const Mat3<S> j = this->vehicle.inertia_kg_m2.asDiagonal();
  const Vec3<S> gyro = w.cross(j * w);
  for (int i = 0; i < 3; ++i) EXPECT_NEAR(this->rate.lastRequestedTorque()[i], gyro[i], S(1e-7));
}

TYPED_TEST(BodyRateControllerTest, IntegratorFreezesWhileTheMixerSaturates) {
  using S = TypeParam;
  BodyRateGains<S> g;
  g.ki_1_s2 = Vec3<S>(S(50), S(50), S(20));
  ASSERT_EQ(this->rate.configure(this->vehicle, g), Status::kOk);
  RateCommand<S> cmd;
  cmd.thrust_m_s2 = S(9.81);
  cmd.bodyrate_rad_s = Vec3<S>(S(0.1), S(0), S(0));
  for (int k = 0; k < 10; ++k) this->rate.update(cmd, Vec3<S>::Zero(), S(0.002));
  const S i_unsat = this->rate.integral()[0];
  EXPECT_NEAR(i_unsat, S(10 * 0.002 * 0.1), S(1e-6));
  // a huge rate error saturates the mixer: the integral must stop growing
  cmd.bodyrate_rad_s = Vec3<S>(S(200), S(0), S(0));
  this->rate.update(cmd, Vec3<S>::Zero(), S(0.002));  // integrates once, then saturates
  const S i_after_first = this->rate.integral()[0];
  for (int k = 0; k < 50; ++k) {
    const MotorCommand<S> m = this->rate.update(cmd, Vec3<S>::Zero(), S(0.002));
    EXPECT_TRUE(m.saturated);
  }
  EXPECT_EQ(this->rate.integral()[0], i_after_first);
}

// Rigid-body rotation (J w' = tau - w x J w) driven by the mixer's actual torques converges to
// a step in the rate reference: the loop closes with the right signs.
TYPED_TEST(BodyRateControllerTest, ClosedLoopOnRigidBodyTracksRateStep) {
  using S = TypeParam;
  RateCommand<S> cmd;
  cmd.thrust_m_s2 = S(9.81);
  cmd.bodyrate_rad_s = Vec3<S>(S(1.0), S(-0.5), S(0.3));
  const Vec3<S> j = this->vehicle.inertia_kg_m2;
  Vec3<S> w = Vec3<S>::Zero();
  const S dt = S(0.002);
  for (int k = 0; k < 250; ++k) {  // 0.5 s at 500 Hz
    const MotorCommand<S> m = this->rate.update(cmd, w, dt);
    const Vec3<S> tau = this->wrenchOf(m).template tail<3>();
    const Vec3<S> w_dot = (tau - w.cross(j.cwiseProduct(w))).cwiseQuotient(j);
    w += dt * w_dot;
  }
  for (int i = 0; i < 3; ++i) EXPECT_NEAR(w[i], cmd.bodyrate_rad_s[i], S(0.02)) << i;
}

TYPED_TEST(BodyRateControllerTest, RefusesBadVehicleParameters) {
  using S = TypeParam;
  VehicleParams<S> v;
  v.motor_max_thrust_n = S(-1);
  EXPECT_EQ(this->rate.configure(v), Status::kInvalidArgument);
  v = VehicleParams<S>();
  v.inertia_kg_m2[1] = std::nan("");
  EXPECT_EQ(this->rate.configure(v), Status::kInvalidArgument);
}

}  // namespace
}  // namespace pampc
