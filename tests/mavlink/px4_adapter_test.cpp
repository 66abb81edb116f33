// PX4 adapter: NED/FRD <-> ENU/FLU frames, attitude, body rates, the thrust map and the
// SET_ATTITUDE_TARGET type mask. Expected values come from explicit rotation matrices and from
// physical cases worked out by hand, never from the adapter itself.
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "firmware/model/quaternion.hpp"
#include "hal/linux/mavlink/px4_adapter.hpp"

namespace pampc {
namespace mavlink {
namespace {

template <typename S>
class Px4Adapter : public ::testing::Test {
 protected:
  // float: a few rotations of O(1) vectors; the armhf build (NEON) lands near 3e-5. Any wrong
  // frame or sign is an O(1) error.
  static S tol() { return std::is_same<S, float>::value ? S(1e-4) : S(1e-6); }
};
using Scalars = ::testing::Types<float, double>;
TYPED_TEST_SUITE(Px4Adapter, Scalars);

// T_W: NED coordinates -> ENU coordinates; T_B: FLU <-> FRD, written out element by element.
template <typename S>
Mat3<S> worldNedToEnu() {
  Mat3<S> t;
  t << 0, 1, 0, 1, 0, 0, 0, 0, -1;
  return t;
}
template <typename S>
Mat3<S> bodyFluToFrd() {
  Mat3<S> t;
  t << 1, 0, 0, 0, -1, 0, 0, 0, -1;
  return t;
}

// A PX4 attitude from ZYX Euler angles (yaw about down, then pitch, then roll), as PX4 defines it.
template <typename S>
Vec4<S> nedFromEuler(S roll, S pitch, S yaw) {
  const Eigen::Quaternion<S> q = Eigen::AngleAxis<S>(yaw, Vec3<S>::UnitZ()) *
                                 Eigen::AngleAxis<S>(pitch, Vec3<S>::UnitY()) *
                                 Eigen::AngleAxis<S>(roll, Vec3<S>::UnitX());
  return Vec4<S>(q.w(), q.x(), q.y(), q.z());
}

template <typename S>
Odometry levelOdometry() {
  Odometry m;
  for (float& c : m.pose_covariance) c = 0.0f;
  m.frame_id = kMavFrameLocalNed;
  m.child_frame_id = kMavFrameBodyFrd;
  m.quality = 100;
  return m;
}

template <typename S>
void setQ(Odometry& m, const Vec4<S>& q) {
  for (int i = 0; i < 4; ++i) m.q[i] = float(q[i]);
}

TYPED_TEST(Px4Adapter, PositionNorthEastDownBecomesEastNorthUp) {
  using S = TypeParam;
  Odometry m = levelOdometry<S>();
  m.x = 1.0f;   // 1 m north
  m.y = 2.0f;   // 2 m east
  m.z = -3.0f;  // 3 m up
  StateEstimate<S> est;
  ASSERT_EQ(odometryToEstimate(m, S(0.5), est), Status::kOk);
  EXPECT_NEAR(est.x[0], S(2), this->tol());  // east
  EXPECT_NEAR(est.x[1], S(1), this->tol());  // north
  EXPECT_NEAR(est.x[2], S(3), this->tol());  // up
  EXPECT_EQ(est.stamp_s, S(0.5));
  EXPECT_TRUE(est.valid);
}

TYPED_TEST(Px4Adapter, LevelFacingNorthIsOurYawOfPlusNinetyDegrees) {
  using S = TypeParam;
  Odometry m = levelOdometry<S>();
  setQ(m, nedFromEuler<S>(0, 0, 0));
  StateEstimate<S> est;
  ASSERT_EQ(odometryToEstimate(m, S(0), est), Status::kOk);
  const Vec4<S> q = est.x.template segment<4>(sx::kQuat);
  const Vec4<S> expected = quat::fromYaw(S(M_PI / 2));
  EXPECT_LT((quat::alignHemisphere(q, expected) - expected).norm(), this->tol());

  // Facing east in PX4 (yaw +90 deg, clockwise from north seen from above) is our yaw 0.
  setQ(m, nedFromEuler<S>(0, 0, S(M_PI / 2)));
  ASSERT_EQ(odometryToEstimate(m, S(0), est), Status::kOk);
  const Vec4<S> q2 = est.x.template segment<4>(sx::kQuat);
  EXPECT_LT((quat::alignHemisphere(q2, quat::identity<S>()) - quat::identity<S>()).norm(), this->tol());
}

TYPED_TEST(Px4Adapter, NoseUpPitchFacingNorthPointsTheBodyAxisNorthAndUp) {
  using S = TypeParam;
  const S pitch = S(10 * M_PI / 180);  // PX4: positive pitch = nose up
  Odometry m = levelOdometry<S>();
  setQ(m, nedFromEuler<S>(0, pitch, 0));
  StateEstimate<S> est;
  ASSERT_EQ(odometryToEstimate(m, S(0), est), Status::kOk);
  const Vec4<S> q = est.x.template segment<4>(sx::kQuat);
  const Vec3<S> forward = quat::rotate(q, Vec3<S>(1, 0, 0));
  EXPECT_NEAR(forward[0], S(0), this->tol());
  EXPECT_NEAR(forward[1], std::cos(pitch), this->tol());
  EXPECT_NEAR(forward[2], std::sin(pitch), this->tol());
  // Our body y (left) of a vehicle facing north points west = -x in ENU.
  const Vec3<S> left = quat::rotate(q, Vec3<S>(0, 1, 0));
  EXPECT_NEAR(left[0], S(-1), this->tol());
}

TYPED_TEST(Px4Adapter, AttitudeMatchesTheFrameChangeOnRandomTestVectors) {
  using S = TypeParam;
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  const Mat3<S> tw = worldNedToEnu<S>(), tb = bodyFluToFrd<S>();
  for (int k = 0; k < 200; ++k) {
    Vec4<S> q_ned(S(u(rng)), S(u(rng)), S(u(rng)), S(u(rng)));
    ASSERT_TRUE(quat::normalise(q_ned));
    const Vec4<S> q_enu = frames::attitudeNedFrdToEnuFlu(q_ned);
    EXPECT_NEAR(q_enu.norm(), S(1), this->tol());
    for (int j = 0; j < 3; ++j) {
      const Vec3<S> v_flu(S(u(rng)), S(u(rng)), S(u(rng)));
      // v_enu = T_W R_ned (T_B v_flu): rotate the FLU vector as PX4 would, change frames.
      const Vec3<S> expected = tw * (quat::toRotationMatrix(q_ned) * (tb * v_flu));
      EXPECT_LT((quat::rotate(q_enu, v_flu) - expected).norm(), this->tol());
    }
    const Vec4<S> back = frames::attitudeEnuFluToNedFrd(q_enu);
    EXPECT_LT((quat::alignHemisphere(back, q_ned) - q_ned).norm(), this->tol());
  }
}

TYPED_TEST(Px4Adapter, BodyVelocityAndRatesConvertToWorldEnuAndFlu) {
  using S = TypeParam;
  Odometry m = levelOdometry<S>();
  setQ(m, nedFromEuler<S>(0, 0, S(M_PI / 2)));  // facing east
  m.vx = 2.0f;   // forward
  m.vy = 0.5f;   // right
  m.vz = -1.0f;  // up (FRD z down)
  m.rollspeed = 0.1f;
  m.pitchspeed = 0.2f;
  m.yawspeed = 0.3f;  // clockwise seen from above
  StateEstimate<S> est;
  ASSERT_EQ(odometryToEstimate(m, S(0), est), Status::kOk);
  // facing east: forward = +x (east), right = south = -y, up = +z
  EXPECT_NEAR(est.x[sx::kVel + 0], S(2), this->tol());
  EXPECT_NEAR(est.x[sx::kVel + 1], S(-0.5), this->tol());
  EXPECT_NEAR(est.x[sx::kVel + 2], S(1), this->tol());
  EXPECT_NEAR(est.bodyrate_rad_s[0], S(0.1), this->tol());
  EXPECT_NEAR(est.bodyrate_rad_s[1], S(-0.2), this->tol());
  EXPECT_NEAR(est.bodyrate_rad_s[2], S(-0.3), this->tol());  // clockwise = negative about up

  // Velocity given in the world frame (child_frame_id LOCAL_NED) converts without rotation.
  m.child_frame_id = kMavFrameLocalNed;
  m.vx = 1.0f; m.vy = 2.0f; m.vz = 3.0f;
  ASSERT_EQ(odometryToEstimate(m, S(0), est), Status::kOk);
  EXPECT_NEAR(est.x[sx::kVel + 0], S(2), this->tol());
  EXPECT_NEAR(est.x[sx::kVel + 1], S(1), this->tol());
  EXPECT_NEAR(est.x[sx::kVel + 2], S(-3), this->tol());
}

TYPED_TEST(Px4Adapter, EstimateToOdometryIsTheInverse) {
  using S = TypeParam;
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> u(-2.0, 2.0);
  for (int k = 0; k < 50; ++k) {
    StateEstimate<S> est;
    est.valid = true;
    for (int i = 0; i < kNx; ++i) est.x[i] = S(u(rng));
    Vec4<S> q = est.x.template segment<4>(sx::kQuat);
    ASSERT_TRUE(quat::normalise(q));
    if (q[0] < 0) q = -q;
    est.x.template segment<4>(sx::kQuat) = q;
    est.bodyrate_rad_s = Vec3<S>(S(u(rng)), S(u(rng)), S(u(rng)));
    StateEstimate<S> back;
    ASSERT_EQ(odometryToEstimate(estimateToOdometry(est, 123), S(1), back), Status::kOk);
    EXPECT_LT((back.x - est.x).norm(), S(10) * this->tol());
    EXPECT_LT((back.bodyrate_rad_s - est.bodyrate_rad_s).norm(), this->tol());
  }
}

TYPED_TEST(Px4Adapter, RejectsNonFiniteInputsForeignFramesAndFlagsFailedQuality) {
  using S = TypeParam;
  StateEstimate<S> est;
  est.stamp_s = S(-7);
  Odometry m = levelOdometry<S>();
  m.vx = NAN;
  EXPECT_EQ(odometryToEstimate(m, S(0), est), Status::kNonFiniteInput);
  m = levelOdometry<S>();
  m.q[0] = 0.5f;  // not a unit quaternion
  EXPECT_EQ(odometryToEstimate(m, S(0), est), Status::kNonFiniteInput);
  m = levelOdometry<S>();
  m.frame_id = 8;  // MAV_FRAME_BODY_NED: not converted (LOCAL_FRD, 20, is: UdpBoardIo tests)
  EXPECT_EQ(odometryToEstimate(m, S(0), est), Status::kInvalidArgument);
  EXPECT_EQ(est.stamp_s, S(-7));  // untouched on error
  m = levelOdometry<S>();
  m.quality = -1;
  ASSERT_EQ(odometryToEstimate(m, S(0), est), Status::kOk);
  EXPECT_FALSE(est.valid);
}

TYPED_TEST(Px4Adapter, PoiConvertsFromNedAndCarriesValidityAndCount) {
  using S = TypeParam;
  PampcPoi m;
  m.x = 4.0f; m.y = -1.0f; m.z = 0.5f;
  m.vx = 0.1f; m.vy = 0.2f; m.vz = 0.3f;
  m.tracked_features = 37;
  m.flags = kPoiFlagValid;
  PoiMeasurement<S> poi;
  ASSERT_EQ(poiToMeasurement(m, S(2), poi), Status::kOk);
  EXPECT_NEAR(poi.position_w[0], S(-1), this->tol());
  EXPECT_NEAR(poi.position_w[1], S(4), this->tol());
  EXPECT_NEAR(poi.position_w[2], S(-0.5), this->tol());
  EXPECT_NEAR(poi.velocity_w[0], S(0.2), this->tol());
  EXPECT_NEAR(poi.velocity_w[2], S(-0.3), this->tol());
  EXPECT_EQ(poi.tracked_features, 37);
  EXPECT_TRUE(poi.valid);
  m.flags = 0;
  ASSERT_EQ(poiToMeasurement(m, S(2), poi), Status::kOk);
  EXPECT_FALSE(poi.valid);
  m.x = INFINITY;
  EXPECT_EQ(poiToMeasurement(m, S(2), poi), Status::kNonFiniteInput);
}

TYPED_TEST(Px4Adapter, AttitudeTargetAsksForBodyRatesAndThrustOnly) {
  using S = TypeParam;
  RateCommand<S> cmd;
  cmd.thrust_m_s2 = S(9.81);
  cmd.bodyrate_rad_s = Vec3<S>(S(0.4), S(-0.5), S(0.6));
  Px4ThrustMap<S> map;
  map.hover_thrust_normalised = S(0.35);
  SetAttitudeTarget sp;
  ASSERT_EQ(rateCommandToAttitudeTarget(cmd, map, 1234, 1, 1, sp), Status::kOk);
  EXPECT_EQ(sp.type_mask, 128);  // attitude ignored ...
  EXPECT_EQ(sp.type_mask & (1 | 2 | 4), 0);  // ... roll, pitch, yaw rates used ...
  EXPECT_EQ(sp.type_mask & 64, 0);           // ... and thrust used
  EXPECT_NEAR(sp.body_roll_rate, 0.4f, 1e-6f);
  EXPECT_NEAR(sp.body_pitch_rate, 0.5f, 1e-6f);  // FLU -0.5 about left = FRD +0.5 about right
  EXPECT_NEAR(sp.body_yaw_rate, -0.6f, 1e-6f);
  EXPECT_NEAR(sp.thrust, 0.35f, 1e-6f);  // hover thrust at c = g
  EXPECT_EQ(sp.time_boot_ms, 1234u);

  RateCommand<S> back;
  ASSERT_EQ(attitudeTargetToRateCommand(sp, map, S(0), back), Status::kOk);
  EXPECT_NEAR(back.thrust_m_s2, S(9.81), S(1e-4));
  EXPECT_LT((back.bodyrate_rad_s - cmd.bodyrate_rad_s).norm(), S(1e-6));

  sp.type_mask = 128 | 2;  // pitch-rate ignore set: PX4 would not apply body rates
  EXPECT_EQ(attitudeTargetToRateCommand(sp, map, S(0), back), Status::kInvalidArgument);

  cmd.bodyrate_rad_s[1] = S(NAN);
  EXPECT_EQ(rateCommandToAttitudeTarget(cmd, map, 0, 1, 1, sp), Status::kNonFiniteInput);
}

// Regression (fuzz_mavlink): a SET_ATTITUDE_TARGET thrust far outside [0, 1] read as is gave an
// infinite thrust in float with status kOk. PX4 clamps it; its stand-in now does too.
TYPED_TEST(Px4Adapter, AttitudeTargetThrustOutsideZeroToOneIsClampedAsPx4Does) {
  using S = TypeParam;
  Px4ThrustMap<S> map;
  map.hover_thrust_normalised = S(0.5);
  SetAttitudeTarget sp;
  sp.type_mask = 128;
  RateCommand<S> back;
  sp.thrust = 3e38f;
  ASSERT_EQ(attitudeTargetToRateCommand(sp, map, S(0), back), Status::kOk);
  EXPECT_TRUE(std::isfinite(back.thrust_m_s2));
  EXPECT_NEAR(back.thrust_m_s2, S(2 * 9.81), S(1e-4));  // full thrust: 1 / 0.5 x g
  sp.thrust = -2.0f;
  ASSERT_EQ(attitudeTargetToRateCommand(sp, map, S(0), back), Status::kOk);
  EXPECT_EQ(back.thrust_m_s2, S(0));
}

TYPED_TEST(Px4Adapter, ThrustMapIsLinearThroughHoverAndClamped) {
  using S = TypeParam;
  Px4ThrustMap<S> map;
  map.hover_thrust_normalised = S(0.4);
  EXPECT_NEAR(map.toNormalised(S(0)), S(0), S(1e-6));
  EXPECT_NEAR(map.toNormalised(S(9.81)), S(0.4), S(1e-6));
  EXPECT_NEAR(map.toNormalised(S(2 * 9.81)), S(0.8), S(1e-6));
  EXPECT_NEAR(map.toNormalised(S(4.905)), S(0.2), S(1e-6));
  EXPECT_EQ(map.toNormalised(S(100)), S(1));
  EXPECT_EQ(map.toNormalised(S(-1)), S(0));
  map.hover_thrust_normalised = S(0);
  EXPECT_FALSE(map.isValid());
  map.hover_thrust_normalised = S(1.2);
  EXPECT_FALSE(map.isValid());
}

// ---- PX4's mode from its HEARTBEAT ----------------------------------------------------------
// PX4 packs custom_mode as uint16 reserved, uint8 main_mode, uint8 sub_mode (px4_custom_mode.h),
// so on the wire (little-endian) main_mode is the third byte of custom_mode. OFFBOARD = 6.

Heartbeat heartbeatWith(std::uint8_t base_mode, std::uint32_t custom_mode) {
  Heartbeat hb;
  hb.type = 2;
  hb.autopilot = 12;
  hb.base_mode = base_mode;
  hb.custom_mode = custom_mode;
  return hb;
}

TEST(Px4Mode, ArmedAndOffboard) {
  const Px4VehicleMode m = px4VehicleMode(heartbeatWith(1 | 128, 6u << 16));
  EXPECT_TRUE(m.armed);
  EXPECT_TRUE(m.offboard);
}

TEST(Px4Mode, ArmedButNotOffboard) {
  const Px4VehicleMode posctl = px4VehicleMode(heartbeatWith(1 | 128, 3u << 16));
  EXPECT_TRUE(posctl.armed);
  EXPECT_FALSE(posctl.offboard);
  // AUTO (4) with sub mode LOITER (3): PX4's "hold"
  const Px4VehicleMode hold = px4VehicleMode(heartbeatWith(1 | 128, (4u << 16) | (3u << 24)));
  EXPECT_TRUE(hold.armed);
  EXPECT_FALSE(hold.offboard);
}

TEST(Px4Mode, OffboardButNotArmed) {
  const Px4VehicleMode m = px4VehicleMode(heartbeatWith(1, 6u << 16));
  EXPECT_FALSE(m.armed);
  EXPECT_TRUE(m.offboard);
}

TEST(Px4Mode, CustomModeFlagClearMeansNoPx4Mode) {
  const Px4VehicleMode m = px4VehicleMode(heartbeatWith(128, 6u << 16));
  EXPECT_TRUE(m.armed);
  EXPECT_FALSE(m.offboard);
}

TEST(Px4Mode, OnlyTheMainModeByteCounts) {
  EXPECT_FALSE(px4VehicleMode(heartbeatWith(1 | 128, 6u)).offboard);        // reserved low byte
  EXPECT_FALSE(px4VehicleMode(heartbeatWith(1 | 128, 6u << 8)).offboard);   // reserved high byte
  EXPECT_FALSE(px4VehicleMode(heartbeatWith(1 | 128, 6u << 24)).offboard);  // sub mode
  EXPECT_TRUE(px4VehicleMode(heartbeatWith(1 | 128, (6u << 16) | 0xFFFFu)).offboard);
  // Other base_mode flags (PX4 also sets STABILIZE / GUIDED / AUTO bits) change nothing.
  EXPECT_TRUE(px4VehicleMode(heartbeatWith(1 | 4 | 8 | 16 | 128, 6u << 16)).offboard);
  EXPECT_FALSE(px4VehicleMode(heartbeatWith(1 | 4 | 8 | 16, 6u << 16)).armed);
}

TEST(Px4Mode, Px4HeartbeatIsReadBackAndPutsTheMainModeInTheThirdByte) {
  for (int armed = 0; armed < 2; ++armed) {
    for (int offboard = 0; offboard < 2; ++offboard) {
      SCOPED_TRACE(testing::Message() << "armed " << armed << " offboard " << offboard);
      const Heartbeat hb = px4Heartbeat(armed != 0, offboard != 0);
      EXPECT_EQ(hb.type, 2);        // MAV_TYPE_QUADROTOR
      EXPECT_EQ(hb.autopilot, 12);  // MAV_AUTOPILOT_PX4
      EXPECT_EQ(hb.base_mode & 1, 1);
      EXPECT_EQ(hb.base_mode & 128, armed ? 128 : 0);
      EXPECT_EQ(hb.mavlink_version, 3);
      const Px4VehicleMode m = px4VehicleMode(hb);
      EXPECT_EQ(m.armed, armed != 0);
      EXPECT_EQ(m.offboard, offboard != 0);
      std::uint8_t p[kMaxPayload]{};
      ASSERT_EQ(pack(hb, p), 9u);
      EXPECT_EQ(p[0], 0);  // reserved
      EXPECT_EQ(p[1], 0);
      EXPECT_EQ(p[2], offboard ? 6 : 3);  // main_mode: OFFBOARD, else POSCTL
      EXPECT_EQ(p[3], 0);  // sub_mode
    }
  }
}

// ---- The hover goal from SET_POSITION_TARGET_LOCAL_NED -----------------------------------------

SetPositionTargetLocalNed positionGoal(float north, float east, float down, float heading_rad) {
  SetPositionTargetLocalNed m;
  m.x = north;
  m.y = east;
  m.z = down;
  m.yaw = heading_rad;
  m.type_mask = 8 | 16 | 32 | 64 | 128 | 256 | 2048;  // position + yaw: 2552
  m.coordinate_frame = 1;                             // MAV_FRAME_LOCAL_NED
  return m;
}

// The yaw (counter-clockwise from east) of the body x axis of an ENU/FLU attitude.
template <typename S>
S yawOf(const Vec4<S>& q_enu_flu) {
  const Vec3<S> x = quat::rotate(q_enu_flu, Vec3<S>(1, 0, 0));
  return std::atan2(x[1], x[0]);
}

template <typename S>
S angleDiff(S a, S b) {
  return std::remainder(a - b, S(2 * M_PI));
}

template <typename S>
HoverGoal<S> sentinelGoal() {
  HoverGoal<S> g;
  g.position_enu_m = Vec3<S>(S(-7), S(-8), S(-9));
  g.yaw_enu_rad = S(0.123);
  g.hold_heading = true;
  return g;
}

template <typename S>
void expectSentinel(const HoverGoal<S>& g) {
  EXPECT_EQ(g.position_enu_m, Vec3<S>(S(-7), S(-8), S(-9)));
  EXPECT_EQ(g.yaw_enu_rad, S(0.123));
  EXPECT_TRUE(g.hold_heading);
}

TYPED_TEST(Px4Adapter, PositionTargetBecomesAnEnuGoalAndHeadingNorthIsYawPlusNinety) {
  using S = TypeParam;
  HoverGoal<S> g;
  ASSERT_EQ(positionTargetToHoverGoal(positionGoal(1.0f, 2.0f, -3.0f, 0.0f), g), Status::kOk);
  EXPECT_NEAR(g.position_enu_m[0], S(2), this->tol());  // east
  EXPECT_NEAR(g.position_enu_m[1], S(1), this->tol());  // north
  EXPECT_NEAR(g.position_enu_m[2], S(3), this->tol());  // up
  EXPECT_TRUE(g.hold_heading);
  EXPECT_NEAR(g.yaw_enu_rad, S(M_PI / 2), this->tol());  // heading north = our yaw +90 deg
}

TYPED_TEST(Px4Adapter, HeadingEastIsYawZeroAndYawIsWrappedToMinusPiPi) {
  using S = TypeParam;
  struct Case { float heading_rad; double yaw_enu_rad; };
  const Case cases[] = {
      {float(M_PI / 2), 0.0},         // east
      {float(M_PI), -M_PI / 2},       // south (pi/2 - pi)
      {float(-M_PI), -M_PI / 2},      // south again, from the other side (3 pi/2 wrapped)
      {float(5 * M_PI / 2), 0.0},     // east, one turn further
      {float(M_PI / 4), M_PI / 4},    // north-east
      {float(-3 * M_PI / 4), -3 * M_PI / 4},  // south-west: pi/2 + 3 pi/4 = 5 pi/4, wrapped
      {float(-M_PI / 2), M_PI},       // west: +-pi (the float heading decides the side)
  };
  for (const Case& c : cases) {
    SCOPED_TRACE(c.heading_rad);
    HoverGoal<S> g;
    ASSERT_EQ(positionTargetToHoverGoal(positionGoal(0, 0, -1, c.heading_rad), g), Status::kOk);
    EXPECT_NEAR(angleDiff(g.yaw_enu_rad, S(c.yaw_enu_rad)), S(0), this->tol());
    EXPECT_GT(g.yaw_enu_rad, S(-M_PI));  // wrapped to (-pi, pi]
    EXPECT_LE(g.yaw_enu_rad, S(M_PI));
  }
  // Away from the boundary the wrapped value itself is pinned, not only its angle.
  HoverGoal<S> g;
  ASSERT_EQ(positionTargetToHoverGoal(positionGoal(0, 0, -1, float(-M_PI)), g), Status::kOk);
  EXPECT_NEAR(g.yaw_enu_rad, S(-M_PI / 2), this->tol());
  ASSERT_EQ(positionTargetToHoverGoal(positionGoal(0, 0, -1, float(-3 * M_PI / 4)), g), Status::kOk);
  EXPECT_NEAR(g.yaw_enu_rad, S(-3 * M_PI / 4), this->tol());  // 5 pi/4 wrapped
}

TYPED_TEST(Px4Adapter, GoalYawAgreesWithTheAttitudeConversion) {
  using S = TypeParam;
  std::mt19937 rng(17);
  std::uniform_real_distribution<double> u(-M_PI, M_PI);
  for (int k = 0; k < 100; ++k) {
    const S heading = S(float(u(rng)));
    HoverGoal<S> g;
    ASSERT_EQ(positionTargetToHoverGoal(positionGoal(0, 0, 0, float(heading)), g), Status::kOk);
    // The same heading as a PX4 attitude (yaw about down), through frames::attitudeNedFrdToEnuFlu.
    const S yaw = yawOf(frames::attitudeNedFrdToEnuFlu(nedFromEuler<S>(S(0), S(0), heading)));
    EXPECT_NEAR(angleDiff(g.yaw_enu_rad, yaw), S(0), this->tol());
  }
}

TYPED_TEST(Px4Adapter, IgnoredYawKeepsTheHeadingAndMayBeNan) {
  using S = TypeParam;
  SetPositionTargetLocalNed m = positionGoal(1, 2, -3, NAN);
  m.type_mask |= 1024;  // yaw ignored: 3576
  HoverGoal<S> g = sentinelGoal<S>();
  ASSERT_EQ(positionTargetToHoverGoal(m, g), Status::kOk);
  EXPECT_FALSE(g.hold_heading);
  EXPECT_NEAR(g.position_enu_m[2], S(3), this->tol());
}

TYPED_TEST(Px4Adapter, PositionTargetRefusesOtherFramesMasksAndNonFiniteValues) {
  using S = TypeParam;
  HoverGoal<S> g = sentinelGoal<S>();
  // Frames other than LOCAL_NED: LOCAL_ENU 4, LOCAL_OFFSET_NED 7, BODY_NED 8, BODY_OFFSET_NED 9,
  // BODY_FRD 12, LOCAL_FRD 20, GLOBAL 0.
  for (std::uint8_t frame : {0, 4, 7, 8, 9, 12, 20}) {
    SCOPED_TRACE(int(frame));
    SetPositionTargetLocalNed m = positionGoal(1, 2, -3, 0);
    m.coordinate_frame = frame;
    EXPECT_EQ(positionTargetToHoverGoal(m, g), Status::kInvalidArgument);
    expectSentinel(g);
  }
  // Masks: a position bit set (x, y, z ignored); a velocity, acceleration or yaw-rate bit clear
  // (that dimension used); the force bit; a reserved bit; everything used (0).
  const std::uint16_t good = 2552;
  const std::uint16_t bad[] = {
      std::uint16_t(good | 1), std::uint16_t(good | 2), std::uint16_t(good | 4),
      std::uint16_t(good & ~8), std::uint16_t(good & ~16), std::uint16_t(good & ~32),
      std::uint16_t(good & ~64), std::uint16_t(good & ~128), std::uint16_t(good & ~256),
      std::uint16_t(good | 512), std::uint16_t(good & ~2048), std::uint16_t(good | 4096),
      std::uint16_t(good | 1024 | 0x8000), std::uint16_t(0), std::uint16_t(0xFFFF)};
  for (std::uint16_t mask : bad) {
    SCOPED_TRACE(mask);
    SetPositionTargetLocalNed m = positionGoal(1, 2, -3, 0);
    m.type_mask = mask;
    EXPECT_EQ(positionTargetToHoverGoal(m, g), Status::kInvalidArgument);
    expectSentinel(g);
  }
  // Non-finite position (any axis), or yaw while it is used.
  for (int axis = 0; axis < 3; ++axis) {
    for (float v : {NAN, INFINITY, -INFINITY}) {
      SetPositionTargetLocalNed m = positionGoal(1, 2, -3, 0);
      (axis == 0 ? m.x : axis == 1 ? m.y : m.z) = v;
      EXPECT_EQ(positionTargetToHoverGoal(m, g), Status::kNonFiniteInput);
      m.type_mask |= 1024;  // ignoring the yaw does not excuse the position
      EXPECT_EQ(positionTargetToHoverGoal(m, g), Status::kNonFiniteInput);
      expectSentinel(g);
    }
  }
  EXPECT_EQ(positionTargetToHoverGoal(positionGoal(1, 2, -3, NAN), g), Status::kNonFiniteInput);
  EXPECT_EQ(positionTargetToHoverGoal(positionGoal(1, 2, -3, INFINITY), g), Status::kNonFiniteInput);
  expectSentinel(g);
}

TYPED_TEST(Px4Adapter, HoverGoalToPositionTargetIsTheInverse) {
  using S = TypeParam;
  std::mt19937 rng(19);
  std::uniform_real_distribution<double> u(-20.0, 20.0);
  std::uniform_real_distribution<double> yaw(-M_PI + 1e-3, M_PI);
  for (int k = 0; k < 100; ++k) {
    HoverGoal<S> goal;
    goal.position_enu_m = Vec3<S>(S(u(rng)), S(u(rng)), S(u(rng)));
    goal.yaw_enu_rad = S(yaw(rng));
    goal.hold_heading = (k % 2) == 0;
    SetPositionTargetLocalNed m;
    ASSERT_EQ(hoverGoalToPositionTarget(goal, 1000u + k, 1, 1, m), Status::kOk);
    EXPECT_EQ(m.coordinate_frame, 1);
    EXPECT_EQ(m.type_mask, goal.hold_heading ? 2552 : 3576);
    EXPECT_EQ(m.time_boot_ms, 1000u + k);
    EXPECT_NEAR(m.x, float(goal.position_enu_m[1]), 1e-5f * 20);  // north
    EXPECT_NEAR(m.y, float(goal.position_enu_m[0]), 1e-5f * 20);  // east
    EXPECT_NEAR(m.z, float(-goal.position_enu_m[2]), 1e-5f * 20); // down
    HoverGoal<S> back;
    ASSERT_EQ(positionTargetToHoverGoal(m, back), Status::kOk);
    EXPECT_LT((back.position_enu_m - goal.position_enu_m).norm(), S(1e-5 * 20));
    EXPECT_EQ(back.hold_heading, goal.hold_heading);
    if (goal.hold_heading) {
      EXPECT_NEAR(angleDiff(back.yaw_enu_rad, goal.yaw_enu_rad), S(0), S(1e-5));
    }
  }
  // Our yaw 0 (facing east) is PX4 heading +90 deg.
  HoverGoal<S> east;
  east.hold_heading = true;
  SetPositionTargetLocalNed m;
  ASSERT_EQ(hoverGoalToPositionTarget(east, 0, 1, 1, m), Status::kOk);
  EXPECT_NEAR(m.yaw, float(M_PI / 2), 1e-6f);

  SetPositionTargetLocalNed untouched;
  untouched.time_boot_ms = 77;
  east.position_enu_m[1] = S(NAN);
  EXPECT_EQ(hoverGoalToPositionTarget(east, 0, 1, 1, untouched), Status::kNonFiniteInput);
  east.position_enu_m[1] = S(0);
  east.yaw_enu_rad = S(INFINITY);
  EXPECT_EQ(hoverGoalToPositionTarget(east, 0, 1, 1, untouched), Status::kNonFiniteInput);
  EXPECT_EQ(untouched.time_boot_ms, 77u);
  east.hold_heading = false;  // an ignored yaw may be anything
  EXPECT_EQ(hoverGoalToPositionTarget(east, 0, 1, 1, untouched), Status::kOk);
}

}  // namespace
}  // namespace mavlink
}  // namespace pampc
