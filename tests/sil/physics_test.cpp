// Open-loop physics of the Bullet vehicle: no controller, motors commanded directly.
#include <gtest/gtest.h>

#include <cmath>

#include "firmware/control/mixer.hpp"
#include "sim/rotor_layout.hpp"
#include "sim/scenario.hpp"
#include "sim/vehicle_world.hpp"

using namespace pampc::sim;

namespace {

Scenario openSky() {
  return parseScenario("start: {position: [0, 0, 5]}\n");
}

void hold(VehicleWorld& w, double thrust_n, double seconds) {
  w.setMotorCommands({thrust_n, thrust_n, thrust_n, thrust_n});
  const int steps = static_cast<int>(std::lround(seconds / w.dt_s()));
  for (int i = 0; i < steps; ++i) ASSERT_TRUE(w.step());
}

}  // namespace

TEST(SilPhysics, StepsAtOneKilohertzByDefault) {
  VehicleWorld w(openSky());
  EXPECT_DOUBLE_EQ(w.dt_s(), 1e-3);
}

TEST(SilPhysics, FallsFreelyWithMotorsOffAndNoDrag) {
  Scenario s = parseScenario("start: {position: [0, 0, 5]}\n",
                             {"vehicle.min_motor_thrust_fraction=0", "vehicle.drag_n_s_m=[0,0,0]",
                              "vehicle.motor_time_constant_s=0"});
  VehicleWorld w(s);
  hold(w, 0.0, 0.5);
  const TrueState x = w.state();
  const double expected_drop = 0.5 * 9.81 * 0.5 * 0.5;
  EXPECT_NEAR(5.0 - x.p_m.z(), expected_drop, 0.01 * expected_drop);
  EXPECT_NEAR(x.v_m_s.z(), -9.81 * 0.5, 0.01 * 9.81 * 0.5);
  EXPECT_NEAR(x.p_m.head<2>().norm(), 0.0, 1e-9);
}

TEST(SilPhysics, EqualMotorThrustsEqualToWeightHoldAltitude) {
  Scenario s = openSky();
  VehicleWorld w(s);
  hold(w, s.trueMassKg() * 9.81 / 4.0, 3.0);
  const TrueState x = w.state();
  EXPECT_NEAR(x.p_m.z(), 5.0, 0.005);
  EXPECT_LT(x.v_m_s.norm(), 0.005);
  EXPECT_LT(x.w_b_rad_s.norm(), 1e-6);  // equal thrusts: no net torque (yaw drags cancel)
}

TEST(SilPhysics, HeavierVehicleSinksAtNominalHoverThrust) {
  Scenario s = parseScenario("start: {position: [0, 0, 5]}\n", {"disturbances.mass_error=0.2"});
  EXPECT_NEAR(s.trueMassKg(), 0.42 * 1.2, 1e-12);
  VehicleWorld w(s);
  hold(w, 0.42 * 9.81 / 4.0, 1.0);
  EXPECT_LT(w.state().v_m_s.z(), -0.5);  // deficit of 1/6 g, minus drag
}

TEST(SilPhysics, MotorsFollowACommandStepWithFirstOrderLag) {
  Scenario s = openSky();
  VehicleWorld w(s);
  const double start = w.motorThrusts()[0];
  const double target = w.maxMotorThrustN();
  w.setMotorCommands({target, target, target, target});
  const int steps = static_cast<int>(std::lround(s.vehicle.motor_time_constant_s / w.dt_s()));
  for (int i = 0; i < steps; ++i) ASSERT_TRUE(w.step());
  const double fraction = (w.motorThrusts()[0] - start) / (target - start);
  EXPECT_NEAR(fraction, 1.0 - std::exp(-1.0), 0.01);
}

TEST(SilPhysics, MotorCommandsAreClippedToTheMotorLimits) {
  Scenario s = openSky();
  VehicleWorld w(s);
  EXPECT_NEAR(w.maxMotorThrustN(), 2.0 * 0.42 * 9.81 / 4.0, 1e-12);  // thrust-to-weight 2
  w.setMotorCommands({100.0, -5.0, NAN, 1.0});
  for (int i = 0; i < 500; ++i) (void)w.step();
  EXPECT_NEAR(w.motorThrusts()[0], w.maxMotorThrustN(), 1e-6);
  EXPECT_NEAR(w.motorThrusts()[1], w.minMotorThrustN(), 1e-6);
  EXPECT_NEAR(w.motorThrusts()[2], w.minMotorThrustN(), 1e-6);
}

// The torque the physics produces from four thrusts, read back from the angular acceleration,
// must be the mixer's wrench (firmware/control/mixer.hpp):
//   tx = d (T0 + T1 - T2 - T3), ty = d (-T0 + T1 + T2 - T3), tz = k (T0 - T1 + T2 - T3).
TEST(SilPhysics, RotorTorquesMatchTheFirmwareMixerConvention) {
  Scenario s = parseScenario("start: {position: [0, 0, 5]}\n", {"vehicle.motor_time_constant_s=0"});
  pampc::VehicleParams<double> vp;
  vp.arm_length_m = s.vehicle.arm_length_m;
  vp.rotor_torque_constant_m = s.vehicle.rotor_torque_constant_m;
  pampc::QuadXMixer<double> mix;
  ASSERT_EQ(mix.configure(vp), pampc::Status::kOk);
  const double h = s.trueMassKg() * 9.81 / 4.0;
  const std::array<std::array<double, 4>, 3> cases = {{{h + 0.1, h + 0.1, h - 0.1, h - 0.1},
                                                       {h - 0.1, h + 0.1, h + 0.1, h - 0.1},
                                                       {h + 0.3, h - 0.3, h + 0.3, h - 0.3}}};
  for (const auto& t : cases) {
    VehicleWorld w(s);
    w.setMotorCommands(t);
    const int steps = 5;
    for (int i = 0; i < steps; ++i) ASSERT_TRUE(w.step());
    const Eigen::Vector3d alpha = w.state().w_b_rad_s / (steps * w.dt_s());
    const Eigen::Vector3d torque = s.vehicle.inertia_kg_m2.cwiseProduct(alpha);
    const Eigen::Vector3d mixer = mix.wrench(t).tail<3>();
    EXPECT_NEAR(torque.x(), mixer.x(), 0.02 * mixer.norm() + 1e-6);
    EXPECT_NEAR(torque.y(), mixer.y(), 0.02 * mixer.norm() + 1e-6);
    EXPECT_NEAR(torque.z(), mixer.z(), 0.02 * mixer.norm() + 1e-6);
  }
}

TEST(SilPhysics, DragOpposesTheAirRelativeVelocity) {
  Scenario s = parseScenario("start: {position: [0, 0, 5]}\n", {"disturbances.wind_m_s=[2,0,0]"});
  VehicleWorld w(s);
  hold(w, s.trueMassKg() * 9.81 / 4.0, 1.0);
  EXPECT_GT(w.state().v_m_s.x(), 0.1);  // the wind pushes the vehicle along +x
  Scenario calm = openSky();
  VehicleWorld c(calm);
  c.reset(Eigen::Vector3d(0, 0, 5), 0.0, Eigen::Vector3d(0, 3, 0));
  hold(c, calm.trueMassKg() * 9.81 / 4.0, 1.0);
  EXPECT_LT(c.state().v_m_s.y(), 3.0 - 0.3);  // slowed by drag
  EXPECT_GT(c.state().v_m_s.y(), 0.0);
}

TEST(SilPhysics, TouchingTheGroundIsACrash) {
  // no motor lag: the rotors stop at once, so the fall starts at t = 0
  Scenario s = parseScenario("start: {position: [0, 0, 0.3]}\n",
                             {"vehicle.min_motor_thrust_fraction=0", "vehicle.motor_time_constant_s=0"});
  VehicleWorld w(s);
  w.setMotorCommands({0, 0, 0, 0});
  double t_crash = -1;
  for (int i = 0; i < 1000 && t_crash < 0; ++i)
    if (!w.step()) t_crash = w.time_s();
  ASSERT_GT(t_crash, 0) << "no crash reported";
  EXPECT_TRUE(w.crashed());
  // free fall of 0.3 m minus the half-height of the collision box
  const double expected = std::sqrt(2 * (0.3 - s.vehicle.collision_half_extents_m.z()) / 9.81);
  EXPECT_NEAR(t_crash, expected, 0.02);
  EXPECT_FALSE(w.step());
}

TEST(SilPhysics, FlyingIntoAWallIsACrashButHoveringBesideItIsNot) {
  const std::string yaml =
      "start: {position: [0, 0, 1]}\n"
      "occluders: [{type: wall, center: [1.0, 0, 1], size_m: [0.05, 2, 2]}]\n";
  Scenario s = parseScenario(yaml);
  VehicleWorld w(s);
  w.reset(Eigen::Vector3d(0, 0, 1), 0.0, Eigen::Vector3d(2, 0, 0));
  const double h = s.trueMassKg() * 9.81 / 4.0;
  w.setMotorCommands({h, h, h, h});
  bool crashed = false;
  for (int i = 0; i < 1500 && !crashed; ++i) crashed = !w.step();
  EXPECT_TRUE(crashed);
  EXPECT_LT(w.state().p_m.x(), 1.0);

  VehicleWorld still(s);
  still.setMotorCommands({h, h, h, h});
  for (int i = 0; i < 1000; ++i) ASSERT_TRUE(still.step());
}

TEST(SilPhysics, LandmarkBoxesAreSolid) {
  Scenario s = parseScenario(
      "start: {position: [0, 0, 1.2]}\n"
      "landmarks: [{type: box, center: [0, 0, 0.3], size_m: [0.6, 0.6, 0.6]}]\n",
      {"vehicle.min_motor_thrust_fraction=0"});
  VehicleWorld w(s);
  w.setMotorCommands({0, 0, 0, 0});
  bool crashed = false;
  for (int i = 0; i < 1000 && !crashed; ++i) crashed = !w.step();
  EXPECT_TRUE(crashed);
  EXPECT_GT(w.state().p_m.z(), 0.55);  // stopped on top of the box, not at the ground
}

TEST(SilPhysics, RotorLayoutMatchesTheMixerDiagram) {
  const RotorLayout l = defaultRotorLayout(0.11);
  const double d = 0.11 / std::sqrt(2.0);
  // 0 front-left CW, 1 rear-left CCW, 2 rear-right CW, 3 front-right CCW
  EXPECT_NEAR(l.position_b_m[0].x(), d, 1e-12);
  EXPECT_NEAR(l.position_b_m[0].y(), d, 1e-12);
  EXPECT_NEAR(l.position_b_m[1].x(), -d, 1e-12);
  EXPECT_NEAR(l.position_b_m[2].y(), -d, 1e-12);
  EXPECT_NEAR(l.position_b_m[3].x(), d, 1e-12);
  EXPECT_NEAR(l.position_b_m[3].y(), -d, 1e-12);
  EXPECT_EQ(l.yaw_torque_sign[0], 1.0);
  EXPECT_EQ(l.yaw_torque_sign[1], -1.0);
  // 220 mm motor-to-motor diagonal
  EXPECT_NEAR((l.position_b_m[0] - l.position_b_m[2]).norm(), 0.22, 1e-12);
}
