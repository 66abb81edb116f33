// Frame and thrust conversions between PX4's MAVLink messages and the controller's messages.
// Explicitly instantiated for float and double at the end of this file.
#include "hal/linux/mavlink/px4_adapter.hpp"

#include <cmath>

#include "firmware/model/quaternion.hpp"

namespace pampc {
namespace mavlink {

namespace {

template <typename S>
bool finite3(const Vec3<S>& v) {
  return std::isfinite(v[0]) && std::isfinite(v[1]) && std::isfinite(v[2]);
}

template <typename S>
S clamp01(S v) {
  return v < S(0) ? S(0) : (v > S(1) ? S(1) : v);
}

template <typename S>
Vec4<S> qWorld() {  // R(q_W) = T_W
  const S s = S(0.70710678118654752440);
  return Vec4<S>(S(0), s, s, S(0));
}
template <typename S>
Vec4<S> qBody() {  // R(q_B) = T_B
  return Vec4<S>(S(0), S(1), S(0), S(0));
}

// Sign convention for outputs: w >= 0 (q and -q are the same attitude).
template <typename S>
Vec4<S> positiveW(const Vec4<S>& q) {
  return q[0] < S(0) ? Vec4<S>(-q) : q;
}

// An angle in (-pi, pi]. std::remainder gives [-pi, pi]; -pi is moved to +pi.
template <typename S>
S wrapPi(S a) {
  const S pi = S(3.14159265358979323846);
  S r = std::remainder(a, S(2) * pi);
  if (r <= -pi) r += S(2) * pi;
  return r;
}

// PX4 heading (clockwise from north) <-> our yaw (counter-clockwise from east): each is
// pi/2 minus the other.
template <typename S>
S headingNedToYawEnu(S yaw_ned) {
  return wrapPi(S(1.57079632679489661923) - yaw_ned);
}

}  // namespace

template <typename S>
bool Px4ThrustMap<S>::isValid() const {
  return std::isfinite(hover_thrust_normalised) && std::isfinite(gravity_m_s2) &&
         hover_thrust_normalised > S(0) && hover_thrust_normalised <= S(1) && gravity_m_s2 > S(0);
}
template <typename S>
S Px4ThrustMap<S>::toNormalised(S thrust_m_s2) const {
  return clamp01(thrust_m_s2 / gravity_m_s2 * hover_thrust_normalised);
}
template <typename S>
S Px4ThrustMap<S>::toMassNormalised(S thrust_normalised) const {
  return thrust_normalised / hover_thrust_normalised * gravity_m_s2;
}

namespace frames {
template <typename S>
S headingToYawEnu(S heading_rad) {
  return headingNedToYawEnu(heading_rad);
}

template <typename S>
Vec3<S> nedToEnu(const Vec3<S>& v) {
  return Vec3<S>(v[1], v[0], -v[2]);
}
template <typename S>
Vec3<S> frdToFlu(const Vec3<S>& v) {
  return Vec3<S>(v[0], -v[1], -v[2]);
}
template <typename S>
Vec4<S> attitudeNedFrdToEnuFlu(const Vec4<S>& q_ned_frd) {
  return positiveW(quat::multiply(quat::multiply(qWorld<S>(), q_ned_frd), qBody<S>()));
}
template <typename S>
Vec4<S> attitudeEnuFluToNedFrd(const Vec4<S>& q_enu_flu) {
  // q_ned_frd = q_W^-1 (x) q_enu_flu (x) q_B^-1
  return positiveW(quat::multiply(quat::multiply(quat::conjugate(qWorld<S>()), q_enu_flu),
                                  quat::conjugate(qBody<S>())));
}
}  // namespace frames

template <typename S>
Status odometryToEstimate(const Odometry& msg, S stamp_s, StateEstimate<S>& out) {
  const Vec3<S> p_ned(S(msg.x), S(msg.y), S(msg.z));
  Vec4<S> q_ned(S(msg.q[0]), S(msg.q[1]), S(msg.q[2]), S(msg.q[3]));
  const Vec3<S> v_msg(S(msg.vx), S(msg.vy), S(msg.vz));
  const Vec3<S> w_frd(S(msg.rollspeed), S(msg.pitchspeed), S(msg.yawspeed));
  if (!finite3(p_ned) || !finite3(v_msg) || !finite3(w_frd) || !std::isfinite(stamp_s) ||
      !std::isfinite(q_ned.sum())) {
    return Status::kNonFiniteInput;
  }
  if (msg.frame_id != kMavFrameLocalNed && msg.frame_id != kMavFrameLocalFrd) {
    return Status::kInvalidArgument;
  }
  if (msg.child_frame_id != kMavFrameBodyFrd && msg.child_frame_id != msg.frame_id) {
    return Status::kInvalidArgument;
  }
  // A float-encoded unit quaternion is within ~1e-6 of norm 1; far off means a broken sender.
  const S n = q_ned.norm();
  if (!(std::fabs(n - S(1)) < S(0.05))) return Status::kNonFiniteInput;
  q_ned /= n;

  const Vec4<S> q_enu = frames::attitudeNedFrdToEnuFlu(q_ned);
  Vec3<S> v_enu;
  if (msg.child_frame_id == kMavFrameBodyFrd) {
    v_enu = quat::rotate(q_enu, frames::frdToFlu(v_msg));
  } else {
    v_enu = frames::nedToEnu(v_msg);
  }
  out.stamp_s = stamp_s;
  out.x.template segment<3>(sx::kPos) = frames::nedToEnu(p_ned);
  out.x.template segment<4>(sx::kQuat) = q_enu;
  out.x.template segment<3>(sx::kVel) = v_enu;
  out.bodyrate_rad_s = frames::frdToFlu(w_frd);
  out.valid = msg.quality >= 0;
  out.reset_counter = msg.reset_counter;
  return Status::kOk;
}

template <typename S>
Odometry estimateToOdometry(const StateEstimate<S>& est, std::uint64_t time_usec) {
  Odometry m;
  m.time_usec = time_usec;
  const Vec3<S> p_ned = frames::nedToEnu(Vec3<S>(est.x.template segment<3>(sx::kPos)));
  const Vec4<S> q_enu = est.x.template segment<4>(sx::kQuat);
  const Vec4<S> q_ned = frames::attitudeEnuFluToNedFrd(q_enu);
  const Vec3<S> v_enu = est.x.template segment<3>(sx::kVel);
  const Vec3<S> v_frd = frames::frdToFlu(Vec3<S>(quat::rotate(quat::conjugate(q_enu), v_enu)));
  const Vec3<S> w_frd = frames::frdToFlu(est.bodyrate_rad_s);
  m.x = float(p_ned[0]);
  m.y = float(p_ned[1]);
  m.z = float(p_ned[2]);
  for (int i = 0; i < 4; ++i) m.q[i] = float(q_ned[i]);
  m.vx = float(v_frd[0]);
  m.vy = float(v_frd[1]);
  m.vz = float(v_frd[2]);
  m.rollspeed = float(w_frd[0]);
  m.pitchspeed = float(w_frd[1]);
  m.yawspeed = float(w_frd[2]);
  for (int i = 0; i < 21; ++i) {
    m.pose_covariance[i] = i == 0 ? NAN : 0.0f;
    m.velocity_covariance[i] = i == 0 ? NAN : 0.0f;
  }
  m.frame_id = kMavFrameLocalNed;
  m.child_frame_id = kMavFrameBodyFrd;
  m.estimator_type = 3;  // MAV_ESTIMATOR_TYPE_VIO
  m.quality = est.valid ? 100 : -1;
  m.reset_counter = est.reset_counter;
  return m;
}

template <typename S>
Status poiToMeasurement(const PampcPoi& msg, S stamp_s, PoiMeasurement<S>& out) {
  const Vec3<S> p_ned(S(msg.x), S(msg.y), S(msg.z));
  const Vec3<S> v_ned(S(msg.vx), S(msg.vy), S(msg.vz));
  if (!finite3(p_ned) || !finite3(v_ned) || !std::isfinite(stamp_s)) return Status::kNonFiniteInput;
  if (msg.frame_id != kMavFrameLocalNed && msg.frame_id != kMavFrameLocalFrd) {
    return Status::kInvalidArgument;
  }
  out.stamp_s = stamp_s;
  out.position_w = frames::nedToEnu(p_ned);
  out.velocity_w = frames::nedToEnu(v_ned);
  out.tracked_features = msg.tracked_features;
  out.valid = (msg.flags & kPoiFlagValid) != 0;
  return Status::kOk;
}

template <typename S>
PampcPoi measurementToPoi(const PoiMeasurement<S>& poi, std::uint64_t time_usec) {
  PampcPoi m;
  m.time_usec = time_usec;
  const Vec3<S> p = frames::nedToEnu(poi.position_w);
  const Vec3<S> v = frames::nedToEnu(poi.velocity_w);
  m.x = float(p[0]);
  m.y = float(p[1]);
  m.z = float(p[2]);
  m.vx = float(v[0]);
  m.vy = float(v[1]);
  m.vz = float(v[2]);
  m.tracked_features = poi.tracked_features;
  m.frame_id = kMavFrameLocalNed;
  m.flags = poi.valid ? kPoiFlagValid : 0;
  return m;
}

template <typename S>
Status rateCommandToAttitudeTarget(const RateCommand<S>& cmd, const Px4ThrustMap<S>& map,
                                   std::uint32_t time_boot_ms, std::uint8_t target_system,
                                   std::uint8_t target_component, SetAttitudeTarget& out) {
  if (!std::isfinite(cmd.thrust_m_s2) || !finite3(cmd.bodyrate_rad_s)) return Status::kNonFiniteInput;
  if (!map.isValid()) return Status::kInvalidArgument;
  const Vec3<S> w_frd = frames::frdToFlu(cmd.bodyrate_rad_s);
  SetAttitudeTarget m;
  m.time_boot_ms = time_boot_ms;
  m.q[0] = 1.0f;  // ignored (ATTITUDE_IGNORE); a unit quaternion rather than zeros
  m.q[1] = m.q[2] = m.q[3] = 0.0f;
  m.body_roll_rate = float(w_frd[0]);
  m.body_pitch_rate = float(w_frd[1]);
  m.body_yaw_rate = float(w_frd[2]);
  m.thrust = float(map.toNormalised(cmd.thrust_m_s2));
  m.target_system = target_system;
  m.target_component = target_component;
  m.type_mask = kTypeMaskAttitudeIgnore;
  out = m;
  return Status::kOk;
}

template <typename S>
Status attitudeTargetToRateCommand(const SetAttitudeTarget& msg, const Px4ThrustMap<S>& map,
                                   S stamp_s, RateCommand<S>& out) {
  constexpr std::uint8_t kRateBits =
      kTypeMaskBodyRollRateIgnore | kTypeMaskBodyPitchRateIgnore | kTypeMaskBodyYawRateIgnore;
  if ((msg.type_mask & kRateBits) != 0 || (msg.type_mask & kTypeMaskThrustIgnore) != 0) {
    return Status::kInvalidArgument;
  }
  if (!map.isValid()) return Status::kInvalidArgument;
  const Vec3<S> w_frd(S(msg.body_roll_rate), S(msg.body_pitch_rate), S(msg.body_yaw_rate));
  if (!finite3(w_frd) || !std::isfinite(msg.thrust)) return Status::kNonFiniteInput;
  out.stamp_s = stamp_s;
  // PX4 clamps the normalised thrust to [0, 1]; so does its stand-in (a thrust of 3e38 read as
  // is overflowed to Inf: found by fuzz_mavlink).
  out.thrust_m_s2 = map.toMassNormalised(clamp01(S(msg.thrust)));
  out.bodyrate_rad_s = frames::frdToFlu(w_frd);
  return Status::kOk;
}

Px4VehicleMode px4VehicleMode(const Heartbeat& hb) {
  Px4VehicleMode mode;
  mode.armed = (hb.base_mode & kMavModeFlagSafetyArmed) != 0;
  mode.offboard = (hb.base_mode & kMavModeFlagCustomModeEnabled) != 0 &&
                  px4MainMode(hb.custom_mode) == kPx4MainModeOffboard;
  return mode;
}

Heartbeat px4Heartbeat(bool armed, bool offboard) {
  Heartbeat hb;
  hb.type = kMavTypeQuadrotor;
  hb.autopilot = kMavAutopilotPx4;
  hb.base_mode = static_cast<std::uint8_t>(kMavModeFlagCustomModeEnabled | (armed ? kMavModeFlagSafetyArmed : 0));
  hb.custom_mode = px4CustomMode(offboard ? kPx4MainModeOffboard : kPx4MainModePosctl, 0);
  hb.system_status = armed ? kMavStateActive : kMavStateStandby;
  hb.mavlink_version = 3;
  return hb;
}

template <typename S>
Status positionTargetToHoverGoal(const SetPositionTargetLocalNed& msg, HoverGoal<S>& out) {
  if (msg.coordinate_frame != kMavFrameLocalNed) return Status::kInvalidArgument;
  if (msg.type_mask != kPositionGoalTypeMask && msg.type_mask != kPositionGoalNoYawTypeMask) {
    return Status::kInvalidArgument;
  }
  const bool hold_heading = (msg.type_mask & kPositionTypeMaskYawIgnore) == 0;
  const Vec3<S> p_ned(S(msg.x), S(msg.y), S(msg.z));
  if (!finite3(p_ned)) return Status::kNonFiniteInput;
  if (hold_heading && !std::isfinite(msg.yaw)) return Status::kNonFiniteInput;
  out.position_enu_m = frames::nedToEnu(p_ned);
  out.yaw_enu_rad = hold_heading ? headingNedToYawEnu(S(msg.yaw)) : S(0);
  out.hold_heading = hold_heading;
  return Status::kOk;
}

template <typename S>
Status hoverGoalToPositionTarget(const HoverGoal<S>& goal, std::uint32_t time_boot_ms,
                                 std::uint8_t target_system, std::uint8_t target_component,
                                 SetPositionTargetLocalNed& out) {
  if (!finite3(goal.position_enu_m)) return Status::kNonFiniteInput;
  if (goal.hold_heading && !std::isfinite(goal.yaw_enu_rad)) return Status::kNonFiniteInput;
  const Vec3<S> p_ned = frames::nedToEnu(goal.position_enu_m);  // the map is its own inverse
  SetPositionTargetLocalNed m;
  m.time_boot_ms = time_boot_ms;
  m.x = float(p_ned[0]);
  m.y = float(p_ned[1]);
  m.z = float(p_ned[2]);
  m.yaw = goal.hold_heading ? float(headingNedToYawEnu(goal.yaw_enu_rad)) : 0.0f;  // also its own inverse
  m.type_mask = goal.hold_heading ? kPositionGoalTypeMask : kPositionGoalNoYawTypeMask;
  m.target_system = target_system;
  m.target_component = target_component;
  m.coordinate_frame = kMavFrameLocalNed;
  out = m;
  return Status::kOk;
}

template <typename S>
PampcTelemetry telemetryToMessage(const hal::TelemetryRecord<S>& r) {
  PampcTelemetry m;
  m.time_usec = r.t_s > S(0) ? static_cast<std::uint64_t>(static_cast<double>(r.t_s) * 1e6) : 0u;
  m.tick = r.tick_index;
  for (int k = 0; k < kTelemetryPlanPoints; ++k) {
    const Vec3<S> enu(r.plan_position_m[k][0], r.plan_position_m[k][1], r.plan_position_m[k][2]);
    const Vec3<S> ned = frames::nedToEnu(enu);  // its own inverse: ENU -> NED
    m.x[k] = static_cast<float>(ned[0]);
    m.y[k] = static_cast<float>(ned[1]);
    m.z[k] = static_cast<float>(ned[2]);
    m.poi_u[k] = static_cast<float>(r.plan_poi_u_px[k]);
    m.poi_v[k] = static_cast<float>(r.plan_poi_v_px[k]);
  }
  m.plan_dt = static_cast<float>(r.plan_dt_s);
  m.feedback_us = r.feedback_us;
  m.prepare_us = r.prepare_us;
  m.total_us = r.total_us;
  m.fallback_reasons = r.fallback_reasons;
  m.qp_iterations = r.qp_iterations;
  m.operator_mode = r.operator_mode;
  m.source = r.cmd_source;
  m.solver_status = r.solver_status;
  m.solver_layer = r.solver_layer;
  m.plan_points = r.plan_points;
  return m;
}

#define PAMPC_MAVLINK_INSTANTIATE(S)                                                            \
  template struct Px4ThrustMap<S>;                                                               \
  template Vec3<S> frames::nedToEnu<S>(const Vec3<S>&);                                          \
  template S frames::headingToYawEnu<S>(S);                                                       \
  template PampcTelemetry telemetryToMessage<S>(const hal::TelemetryRecord<S>&);                  \
  template Vec3<S> frames::frdToFlu<S>(const Vec3<S>&);                                          \
  template Vec4<S> frames::attitudeNedFrdToEnuFlu<S>(const Vec4<S>&);                            \
  template Vec4<S> frames::attitudeEnuFluToNedFrd<S>(const Vec4<S>&);                            \
  template Status odometryToEstimate<S>(const Odometry&, S, StateEstimate<S>&);                  \
  template Odometry estimateToOdometry<S>(const StateEstimate<S>&, std::uint64_t);               \
  template Status poiToMeasurement<S>(const PampcPoi&, S, PoiMeasurement<S>&);                   \
  template PampcPoi measurementToPoi<S>(const PoiMeasurement<S>&, std::uint64_t);                \
  template Status rateCommandToAttitudeTarget<S>(const RateCommand<S>&, const Px4ThrustMap<S>&, \
                                                 std::uint32_t, std::uint8_t, std::uint8_t,      \
                                                 SetAttitudeTarget&);                            \
  template Status attitudeTargetToRateCommand<S>(const SetAttitudeTarget&,                       \
                                                 const Px4ThrustMap<S>&, S, RateCommand<S>&);   \
  template Status positionTargetToHoverGoal<S>(const SetPositionTargetLocalNed&, HoverGoal<S>&); \
  template Status hoverGoalToPositionTarget<S>(const HoverGoal<S>&, std::uint32_t, std::uint8_t, \
                                               std::uint8_t, SetPositionTargetLocalNed&);

PAMPC_MAVLINK_INSTANTIATE(float)
PAMPC_MAVLINK_INSTANTIATE(double)
#undef PAMPC_MAVLINK_INSTANTIATE

}  // namespace mavlink
}  // namespace pampc
