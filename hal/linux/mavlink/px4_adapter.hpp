// The PX4 side of the board I/O: converts between MAVLink messages as PX4 uses them and the
// controller's messages (firmware/messages/controller_io.hpp).
//
// Frames. PX4 (MAVLink) : world NED (x north, y east, z down), body FRD (x forward, y right,
// z down). Ours: world ENU (x east, y north, z up), body FLU (x forward, y left, z up).
//   vectors, world:  v_enu = T_W v_ned,  T_W = [[0,1,0],[1,0,0],[0,0,-1]]  (swap x/y, negate z)
//   vectors, body:   v_flu = T_B v_frd,  T_B = diag(1,-1,-1)
//   both are their own inverse. Attitude (q rotates body vectors into the world):
//   R_enu_flu = T_W R_ned_frd T_B, i.e. q_enu_flu = q_W (x) q_ned_frd (x) q_B with
//   q_W = (0, 1/sqrt2, 1/sqrt2, 0) (180 deg about the NE diagonal, R(q_W) = T_W) and
//   q_B = (0, 1, 0, 0) (180 deg about body x, R(q_B) = T_B). Example: PX4 level, facing north
//   (q = identity) is our yaw +90 deg (body x along world y = north).
//
// Thrust. Our command carries mass-normalised collective thrust c (m/s^2, as
// rpg_quadrotor_control's ControlCommand). PX4 takes a normalised thrust 0..1. The documented map
// is linear through the hover point:
//   thrust_normalised = clamp(c / g * hover_thrust_normalised, 0, 1)
// with hover_thrust_normalised = PX4's MPC_THR_HOVER (the normalised thrust that holds the
// vehicle in hover, read off a hover flight log) and g = 9.81 m/s^2. Linear is PX4's own model
// (its hover-thrust estimator and position controller assume thrust proportional to the
// normalised command); where the ESC/propeller curve is not linear, set PX4's THR_MDL_FAC.
//
// SET_ATTITUDE_TARGET: type_mask = ATTITUDE_IGNORE (128) only: the three body-rate ignore bits
// (1, 2, 4) and the thrust-ignore bit (64) stay clear, because PX4 applies body rates only when
// both roll- and pitch-rate bits are clear. Rates are sent in FRD.
//
// The operator side (issue 13: the board is flown as a PX4 offboard companion): PX4's HEARTBEAT
// tells whether the vehicle is armed and in OFFBOARD; SET_POSITION_TARGET_LOCAL_NED from the
// operator becomes the controller's hover goal (position in NED, heading clockwise from north,
// converted here to ENU and yaw counter-clockwise from east).
#pragma once

#include <cstdint>

#include "firmware/common/status.hpp"
#include "firmware/messages/controller_io.hpp"
#include "hal/interfaces/telemetry_sink.hpp"
#include "hal/linux/mavlink/messages.hpp"

namespace pampc {
namespace mavlink {

template <typename S>
struct Px4ThrustMap {
  S hover_thrust_normalised = S(0.5);  // PX4 MPC_THR_HOVER, in (0, 1]
  S gravity_m_s2 = S(9.81);

  bool isValid() const;
  // c (m/s^2) -> PX4 thrust in [0, 1] (clamped).
  S toNormalised(S thrust_m_s2) const;
  // PX4 thrust in [0, 1] -> c (m/s^2); the inverse on the unclamped range.
  S toMassNormalised(S thrust_normalised) const;
};

namespace frames {
template <typename S> Vec3<S> nedToEnu(const Vec3<S>& v);   // = enuToNed
// PX4's heading (rad, clockwise from north) -> our yaw (counter-clockwise from east), (-pi, pi]
template <typename S> S headingToYawEnu(S heading_rad);
template <typename S> Vec3<S> frdToFlu(const Vec3<S>& v);   // = fluToFrd
template <typename S> Vec4<S> attitudeNedFrdToEnuFlu(const Vec4<S>& q_ned_frd);
template <typename S> Vec4<S> attitudeEnuFluToNedFrd(const Vec4<S>& q_enu_flu);
}  // namespace frames

// ODOMETRY (frame_id LOCAL_NED or LOCAL_FRD; child_frame_id BODY_FRD, or frame_id for the
// velocity) -> StateEstimate. stamp_s is the HAL clock time to stamp it with (the sender's
// time_usec is on another clock). valid = quality >= 0 (PX4/MAVLink: -1 = estimator failed);
// reset_counter is passed on (the controller's observer skips the jump when it changes).
// Errors: kNonFiniteInput (any NaN/Inf, or a quaternion far from unit norm),
// kInvalidArgument (a frame we do not convert). out is untouched on error.
template <typename S>
Status odometryToEstimate(const Odometry& msg, S stamp_s, StateEstimate<S>& out);

// StateEstimate -> ODOMETRY (LOCAL_NED / BODY_FRD, as PX4 sends it). For the fake estimator
// of the loopback test and for tests. Covariances NaN (unknown).
template <typename S>
Odometry estimateToOdometry(const StateEstimate<S>& est, std::uint64_t time_usec);

// PAMPC_POI (frame_id LOCAL_NED or LOCAL_FRD, as the odometry's) -> PoiMeasurement. valid = flags & kPoiFlagValid.
template <typename S>
Status poiToMeasurement(const PampcPoi& msg, S stamp_s, PoiMeasurement<S>& out);
template <typename S>
PampcPoi measurementToPoi(const PoiMeasurement<S>& poi, std::uint64_t time_usec);

// RateCommand -> SET_ATTITUDE_TARGET (body rates FRD, thrust normalised, attitude ignored).
// Errors: kNonFiniteInput, kInvalidArgument (thrust map invalid). out untouched on error.
template <typename S>
Status rateCommandToAttitudeTarget(const RateCommand<S>& cmd, const Px4ThrustMap<S>& map,
                                   std::uint32_t time_boot_ms, std::uint8_t target_system,
                                   std::uint8_t target_component, SetAttitudeTarget& out);

// The flight controller's reading of SET_ATTITUDE_TARGET (fake flight controller, tests):
// kInvalidArgument when the mask does not ask for body rates + thrust; the thrust is clamped to
// [0, 1] first, as PX4 does.
template <typename S>
Status attitudeTargetToRateCommand(const SetAttitudeTarget& msg, const Px4ThrustMap<S>& map,
                                   S stamp_s, RateCommand<S>& out);

// ---- PX4's vehicle mode (HEARTBEAT of the flight controller) --------------------------------
// PX4 fills HEARTBEAT.custom_mode from its union px4_custom_mode (PX4-Autopilot,
// src/modules/commander/px4_custom_mode.h): a uint16 "reserved", then uint8 main_mode, then uint8
// sub_mode, overlaid on one uint32 and sent as such by a little-endian autopilot. So main_mode is
// bits 16..23 and sub_mode bits 24..31 of custom_mode. Its enum PX4_CUSTOM_MAIN_MODE counts from
// MANUAL = 1: ALTCTL 2, POSCTL 3, AUTO 4, ACRO 5, OFFBOARD 6 (OFFBOARD has no sub mode). PX4
// always sets MAV_MODE_FLAG_CUSTOM_MODE_ENABLED in base_mode; without it custom_mode means
// nothing. (Looked up in PX4-Autopilot via the code search: the struct layout in the stored
// version of px4_custom_mode.h, the value of OFFBOARD in later copies of the same enum.)
constexpr std::uint8_t kPx4MainModePosctl = 3;
constexpr std::uint8_t kPx4MainModeOffboard = 6;

constexpr std::uint32_t px4CustomMode(std::uint8_t main_mode, std::uint8_t sub_mode) {
  return (static_cast<std::uint32_t>(main_mode) << 16) | (static_cast<std::uint32_t>(sub_mode) << 24);
}
constexpr std::uint8_t px4MainMode(std::uint32_t custom_mode) {
  return static_cast<std::uint8_t>((custom_mode >> 16) & 0xFFu);
}

struct Px4VehicleMode {
  bool armed = false;     // base_mode & MAV_MODE_FLAG_SAFETY_ARMED
  bool offboard = false;  // custom mode enabled and PX4 main mode OFFBOARD
};
// Reads base_mode and custom_mode as PX4 fills them. The caller passes the HEARTBEAT of the
// flight controller (autopilot MAV_AUTOPILOT_PX4); another autopilot's custom_mode is not
// PX4's and is not checked for here.
Px4VehicleMode px4VehicleMode(const Heartbeat& hb);
// A HEARTBEAT as PX4 sends it (for the fake vehicle and tests): type MAV_TYPE_QUADROTOR,
// autopilot MAV_AUTOPILOT_PX4, CUSTOM_MODE_ENABLED, SAFETY_ARMED when armed, main mode OFFBOARD
// or else POSCTL, system_status ACTIVE when armed, else STANDBY.
Heartbeat px4Heartbeat(bool armed, bool offboard);

// ---- The operator's hover goal (SET_POSITION_TARGET_LOCAL_NED) ------------------------------
template <typename S>
struct HoverGoal {
  Vec3<S> position_enu_m = Vec3<S>::Zero();  // m, world ENU (east, north, up)
  S yaw_enu_rad = S(0);      // rad, counter-clockwise from east, (-pi, pi]; used with hold_heading
  bool hold_heading = false; // true: fly to yaw_enu_rad; false: yaw ignored -> keep the current
};

// The type masks we accept: position set; velocity, acceleration and yaw rate ignored; yaw
// either used or ignored. We fly position goals only: a target asking for velocity,
// acceleration, force or yaw rate (or any reserved bit) is refused, not half-applied.
constexpr std::uint16_t kPositionGoalTypeMask =
    kPositionTypeMaskVxIgnore | kPositionTypeMaskVyIgnore | kPositionTypeMaskVzIgnore |
    kPositionTypeMaskAxIgnore | kPositionTypeMaskAyIgnore | kPositionTypeMaskAzIgnore |
    kPositionTypeMaskYawRateIgnore;  // 2552: position + yaw
constexpr std::uint16_t kPositionGoalNoYawTypeMask =
    kPositionGoalTypeMask | kPositionTypeMaskYawIgnore;  // 3576: position, heading kept

// SET_POSITION_TARGET_LOCAL_NED -> HoverGoal. position_enu = frames::nedToEnu(x, y, z);
// yaw_enu = pi/2 - yaw (PX4's heading north is our yaw +90 deg, as in the attitude conversion),
// wrapped to (-pi, pi]. Errors: kInvalidArgument (coordinate_frame not MAV_FRAME_LOCAL_NED, or a
// type_mask other than kPositionGoalTypeMask / kPositionGoalNoYawTypeMask), kNonFiniteInput
// (position, or the yaw when it is used). out is untouched on error.
template <typename S>
Status positionTargetToHoverGoal(const SetPositionTargetLocalNed& msg, HoverGoal<S>& out);

// HoverGoal -> SET_POSITION_TARGET_LOCAL_NED (the operator's side: tests, fake operator):
// LOCAL_NED, kPositionGoalTypeMask with hold_heading, else kPositionGoalNoYawTypeMask (yaw 0);
// velocity, acceleration and yaw rate zero. Errors: kNonFiniteInput (position, or the yaw when
// held). out is untouched on error.
template <typename S>
Status hoverGoalToPositionTarget(const HoverGoal<S>& goal, std::uint32_t time_boot_ms,
                                 std::uint8_t target_system, std::uint8_t target_component,
                                 SetPositionTargetLocalNed& out);

// The app's telemetry record -> PAMPC_TELEMETRY (plan positions ENU -> LOCAL_NED, board time in
// us). The link sends it; the tick benchmark encodes it the same way.
template <typename S>
PampcTelemetry telemetryToMessage(const hal::TelemetryRecord<S>& record);

}  // namespace mavlink
}  // namespace pampc
