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
#pragma once

#include <cstdint>

#include "firmware/common/status.hpp"
#include "firmware/messages/controller_io.hpp"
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

}  // namespace mavlink
}  // namespace pampc
