// pack / unpack of the board's messages. Offsets come from the field tables in messages.hpp
// (one source of truth for layout and CRC_EXTRA); field indices below follow those tables.
#include "hal/linux/mavlink/messages.hpp"

#include "hal/linux/mavlink/wire.hpp"

namespace pampc {
namespace mavlink {

namespace {

template <const auto& D, std::size_t I>
constexpr std::size_t kOff = D.offset(I);

constexpr MessageInfo infoOf(std::uint32_t id, std::uint8_t crc, std::size_t min_len,
                             std::size_t max_len) {
  return MessageInfo{id, crc, static_cast<std::uint8_t>(min_len), static_cast<std::uint8_t>(max_len)};
}

constexpr MessageInfo kKnown[] = {
    infoOf(kHeartbeatDef.id, kHeartbeatDef.crcExtra(), kHeartbeatDef.minLength(), kHeartbeatDef.maxLength()),
    infoOf(kSetAttitudeTargetDef.id, kSetAttitudeTargetDef.crcExtra(), kSetAttitudeTargetDef.minLength(),
           kSetAttitudeTargetDef.maxLength()),
    infoOf(kOdometryDef.id, kOdometryDef.crcExtra(), kOdometryDef.minLength(), kOdometryDef.maxLength()),
    infoOf(kPampcPoiDef.id, kPampcPoiDef.crcExtra(), kPampcPoiDef.minLength(), kPampcPoiDef.maxLength()),
    infoOf(kPampcTelemetryDef.id, kPampcTelemetryDef.crcExtra(), kPampcTelemetryDef.minLength(),
           kPampcTelemetryDef.maxLength()),
    infoOf(kPampcTrajectoryDef.id, kPampcTrajectoryDef.crcExtra(), kPampcTrajectoryDef.minLength(),
           kPampcTrajectoryDef.maxLength()),
    infoOf(kSetPositionTargetLocalNedDef.id, kSetPositionTargetLocalNedDef.crcExtra(),
           kSetPositionTargetLocalNedDef.minLength(), kSetPositionTargetLocalNedDef.maxLength()),
    infoOf(kCommandLongDef.id, kCommandLongDef.crcExtra(), kCommandLongDef.minLength(), kCommandLongDef.maxLength()),
    infoOf(kCommandAckDef.id, kCommandAckDef.crcExtra(), kCommandAckDef.minLength(), kCommandAckDef.maxLength()),
    infoOf(kStatusTextDef.id, kStatusTextDef.crcExtra(), kStatusTextDef.minLength(), kStatusTextDef.maxLength()),
    infoOf(kParamRequestReadDef.id, kParamRequestReadDef.crcExtra(), kParamRequestReadDef.minLength(),
           kParamRequestReadDef.maxLength()),
    infoOf(kParamRequestListDef.id, kParamRequestListDef.crcExtra(), kParamRequestListDef.minLength(),
           kParamRequestListDef.maxLength()),
    infoOf(kParamValueDef.id, kParamValueDef.crcExtra(), kParamValueDef.minLength(), kParamValueDef.maxLength()),
    infoOf(kParamSetDef.id, kParamSetDef.crcExtra(), kParamSetDef.minLength(), kParamSetDef.maxLength()),
    infoOf(kTimesyncDef.id, kTimesyncDef.crcExtra(), kTimesyncDef.minLength(), kTimesyncDef.maxLength()),
};
// Every table fits the parser's buffer and the uint8_t lengths above.
static_assert(kSetPositionTargetLocalNedDef.maxLength() <= kMaxPayload && kOdometryDef.maxLength() <= kMaxPayload &&
                  kStatusTextDef.maxLength() <= kMaxPayload, "payload longer than MAVLink v2 allows");

void putF32Array(std::uint8_t* p, std::size_t off, const float* v, int n) {
  for (int i = 0; i < n; ++i) wire::putF32(p, off + 4 * static_cast<std::size_t>(i), v[i]);
}
void getF32Array(const std::uint8_t* p, std::size_t off, float* v, int n) {
  for (int i = 0; i < n; ++i) v[i] = wire::getF32(p, off + 4 * static_cast<std::size_t>(i));
}
void putParamId(std::uint8_t* p, std::size_t off, const char (&id)[kParamIdLength]) {
  for (std::size_t i = 0; i < kParamIdLength; ++i) wire::putU8(p, off + i, static_cast<std::uint8_t>(id[i]));
}
void getParamId(const std::uint8_t* p, std::size_t off, char (&id)[kParamIdLength]) {
  for (std::size_t i = 0; i < kParamIdLength; ++i) id[i] = static_cast<char>(wire::getU8(p, off + i));
}

}  // namespace

const MessageInfo* findMessage(std::uint32_t id) {
  for (const MessageInfo& info : kKnown) {
    if (info.id == id) return &info;
  }
  return nullptr;
}

// ---- HEARTBEAT
std::size_t pack(const Heartbeat& m, std::uint8_t* p) {
  constexpr const auto& D = kHeartbeatDef;
  wire::putU32(p, kOff<D, 0>, m.custom_mode);
  wire::putU8(p, kOff<D, 1>, m.type);
  wire::putU8(p, kOff<D, 2>, m.autopilot);
  wire::putU8(p, kOff<D, 3>, m.base_mode);
  wire::putU8(p, kOff<D, 4>, m.system_status);
  wire::putU8(p, kOff<D, 5>, m.mavlink_version);
  return D.maxLength();
}
void unpack(const std::uint8_t* p, Heartbeat& m) {
  constexpr const auto& D = kHeartbeatDef;
  m.custom_mode = wire::getU32(p, kOff<D, 0>);
  m.type = wire::getU8(p, kOff<D, 1>);
  m.autopilot = wire::getU8(p, kOff<D, 2>);
  m.base_mode = wire::getU8(p, kOff<D, 3>);
  m.system_status = wire::getU8(p, kOff<D, 4>);
  m.mavlink_version = wire::getU8(p, kOff<D, 5>);
}

// ---- SET_ATTITUDE_TARGET
std::size_t pack(const SetAttitudeTarget& m, std::uint8_t* p) {
  constexpr const auto& D = kSetAttitudeTargetDef;
  wire::putU32(p, kOff<D, 0>, m.time_boot_ms);
  putF32Array(p, kOff<D, 1>, m.q, 4);
  wire::putF32(p, kOff<D, 2>, m.body_roll_rate);
  wire::putF32(p, kOff<D, 3>, m.body_pitch_rate);
  wire::putF32(p, kOff<D, 4>, m.body_yaw_rate);
  wire::putF32(p, kOff<D, 5>, m.thrust);
  wire::putU8(p, kOff<D, 6>, m.target_system);
  wire::putU8(p, kOff<D, 7>, m.target_component);
  wire::putU8(p, kOff<D, 8>, m.type_mask);
  putF32Array(p, kOff<D, 9>, m.thrust_body, 3);
  return D.maxLength();
}
void unpack(const std::uint8_t* p, SetAttitudeTarget& m) {
  constexpr const auto& D = kSetAttitudeTargetDef;
  m.time_boot_ms = wire::getU32(p, kOff<D, 0>);
  getF32Array(p, kOff<D, 1>, m.q, 4);
  m.body_roll_rate = wire::getF32(p, kOff<D, 2>);
  m.body_pitch_rate = wire::getF32(p, kOff<D, 3>);
  m.body_yaw_rate = wire::getF32(p, kOff<D, 4>);
  m.thrust = wire::getF32(p, kOff<D, 5>);
  m.target_system = wire::getU8(p, kOff<D, 6>);
  m.target_component = wire::getU8(p, kOff<D, 7>);
  m.type_mask = wire::getU8(p, kOff<D, 8>);
  getF32Array(p, kOff<D, 9>, m.thrust_body, 3);
}

// ---- ODOMETRY
std::size_t pack(const Odometry& m, std::uint8_t* p) {
  constexpr const auto& D = kOdometryDef;
  wire::putU64(p, kOff<D, 0>, m.time_usec);
  wire::putF32(p, kOff<D, 1>, m.x);
  wire::putF32(p, kOff<D, 2>, m.y);
  wire::putF32(p, kOff<D, 3>, m.z);
  putF32Array(p, kOff<D, 4>, m.q, 4);
  wire::putF32(p, kOff<D, 5>, m.vx);
  wire::putF32(p, kOff<D, 6>, m.vy);
  wire::putF32(p, kOff<D, 7>, m.vz);
  wire::putF32(p, kOff<D, 8>, m.rollspeed);
  wire::putF32(p, kOff<D, 9>, m.pitchspeed);
  wire::putF32(p, kOff<D, 10>, m.yawspeed);
  putF32Array(p, kOff<D, 11>, m.pose_covariance, 21);
  putF32Array(p, kOff<D, 12>, m.velocity_covariance, 21);
  wire::putU8(p, kOff<D, 13>, m.frame_id);
  wire::putU8(p, kOff<D, 14>, m.child_frame_id);
  wire::putU8(p, kOff<D, 15>, m.reset_counter);
  wire::putU8(p, kOff<D, 16>, m.estimator_type);
  wire::putU8(p, kOff<D, 17>, static_cast<std::uint8_t>(m.quality));
  return D.maxLength();
}
void unpack(const std::uint8_t* p, Odometry& m) {
  constexpr const auto& D = kOdometryDef;
  m.time_usec = wire::getU64(p, kOff<D, 0>);
  m.x = wire::getF32(p, kOff<D, 1>);
  m.y = wire::getF32(p, kOff<D, 2>);
  m.z = wire::getF32(p, kOff<D, 3>);
  getF32Array(p, kOff<D, 4>, m.q, 4);
  m.vx = wire::getF32(p, kOff<D, 5>);
  m.vy = wire::getF32(p, kOff<D, 6>);
  m.vz = wire::getF32(p, kOff<D, 7>);
  m.rollspeed = wire::getF32(p, kOff<D, 8>);
  m.pitchspeed = wire::getF32(p, kOff<D, 9>);
  m.yawspeed = wire::getF32(p, kOff<D, 10>);
  getF32Array(p, kOff<D, 11>, m.pose_covariance, 21);
  getF32Array(p, kOff<D, 12>, m.velocity_covariance, 21);
  m.frame_id = wire::getU8(p, kOff<D, 13>);
  m.child_frame_id = wire::getU8(p, kOff<D, 14>);
  m.reset_counter = wire::getU8(p, kOff<D, 15>);
  m.estimator_type = wire::getU8(p, kOff<D, 16>);
  m.quality = static_cast<std::int8_t>(wire::getU8(p, kOff<D, 17>));
}

// ---- PAMPC_POI
std::size_t pack(const PampcPoi& m, std::uint8_t* p) {
  constexpr const auto& D = kPampcPoiDef;
  wire::putU64(p, kOff<D, 0>, m.time_usec);
  wire::putF32(p, kOff<D, 1>, m.x);
  wire::putF32(p, kOff<D, 2>, m.y);
  wire::putF32(p, kOff<D, 3>, m.z);
  wire::putF32(p, kOff<D, 4>, m.vx);
  wire::putF32(p, kOff<D, 5>, m.vy);
  wire::putF32(p, kOff<D, 6>, m.vz);
  wire::putU16(p, kOff<D, 7>, m.tracked_features);
  wire::putU8(p, kOff<D, 8>, m.frame_id);
  wire::putU8(p, kOff<D, 9>, m.flags);
  return D.maxLength();
}
void unpack(const std::uint8_t* p, PampcPoi& m) {
  constexpr const auto& D = kPampcPoiDef;
  m.time_usec = wire::getU64(p, kOff<D, 0>);
  m.x = wire::getF32(p, kOff<D, 1>);
  m.y = wire::getF32(p, kOff<D, 2>);
  m.z = wire::getF32(p, kOff<D, 3>);
  m.vx = wire::getF32(p, kOff<D, 4>);
  m.vy = wire::getF32(p, kOff<D, 5>);
  m.vz = wire::getF32(p, kOff<D, 6>);
  m.tracked_features = wire::getU16(p, kOff<D, 7>);
  m.frame_id = wire::getU8(p, kOff<D, 8>);
  m.flags = wire::getU8(p, kOff<D, 9>);
}

// ---- PAMPC_TELEMETRY
std::size_t pack(const PampcTelemetry& m, std::uint8_t* p) {
  constexpr const auto& D = kPampcTelemetryDef;
  wire::putU64(p, kOff<D, 0>, m.time_usec);
  wire::putU32(p, kOff<D, 1>, m.tick);
  putF32Array(p, kOff<D, 2>, m.x, kTelemetryPlanPoints);
  putF32Array(p, kOff<D, 3>, m.y, kTelemetryPlanPoints);
  putF32Array(p, kOff<D, 4>, m.z, kTelemetryPlanPoints);
  putF32Array(p, kOff<D, 5>, m.poi_u, kTelemetryPlanPoints);
  putF32Array(p, kOff<D, 6>, m.poi_v, kTelemetryPlanPoints);
  wire::putF32(p, kOff<D, 7>, m.plan_dt);
  wire::putF32(p, kOff<D, 8>, m.feedback_us);
  wire::putF32(p, kOff<D, 9>, m.prepare_us);
  wire::putF32(p, kOff<D, 10>, m.total_us);
  wire::putU16(p, kOff<D, 11>, m.fallback_reasons);
  wire::putU16(p, kOff<D, 12>, m.qp_iterations);
  wire::putU8(p, kOff<D, 13>, m.operator_mode);
  wire::putU8(p, kOff<D, 14>, m.source);
  wire::putU8(p, kOff<D, 15>, m.solver_status);
  wire::putU8(p, kOff<D, 16>, m.solver_layer);
  wire::putU8(p, kOff<D, 17>, m.plan_points);
  return D.maxLength();
}
void unpack(const std::uint8_t* p, PampcTelemetry& m) {
  constexpr const auto& D = kPampcTelemetryDef;
  m.time_usec = wire::getU64(p, kOff<D, 0>);
  m.tick = wire::getU32(p, kOff<D, 1>);
  getF32Array(p, kOff<D, 2>, m.x, kTelemetryPlanPoints);
  getF32Array(p, kOff<D, 3>, m.y, kTelemetryPlanPoints);
  getF32Array(p, kOff<D, 4>, m.z, kTelemetryPlanPoints);
  getF32Array(p, kOff<D, 5>, m.poi_u, kTelemetryPlanPoints);
  getF32Array(p, kOff<D, 6>, m.poi_v, kTelemetryPlanPoints);
  m.plan_dt = wire::getF32(p, kOff<D, 7>);
  m.feedback_us = wire::getF32(p, kOff<D, 8>);
  m.prepare_us = wire::getF32(p, kOff<D, 9>);
  m.total_us = wire::getF32(p, kOff<D, 10>);
  m.fallback_reasons = wire::getU16(p, kOff<D, 11>);
  m.qp_iterations = wire::getU16(p, kOff<D, 12>);
  m.operator_mode = wire::getU8(p, kOff<D, 13>);
  m.source = wire::getU8(p, kOff<D, 14>);
  m.solver_status = wire::getU8(p, kOff<D, 15>);
  m.solver_layer = wire::getU8(p, kOff<D, 16>);
  m.plan_points = wire::getU8(p, kOff<D, 17>);
}

// ---- PAMPC_TRAJECTORY
std::size_t pack(const PampcTrajectory& m, std::uint8_t* p) {
  constexpr const auto& D = kPampcTrajectoryDef;
  putF32Array(p, kOff<D, 0>, m.x, kTrajectoryPoints);
  putF32Array(p, kOff<D, 1>, m.y, kTrajectoryPoints);
  putF32Array(p, kOff<D, 2>, m.z, kTrajectoryPoints);
  putF32Array(p, kOff<D, 3>, m.heading, kTrajectoryPoints);
  wire::putF32(p, kOff<D, 4>, m.speed);
  wire::putF32(p, kOff<D, 5>, m.radius);
  wire::putF32(p, kOff<D, 6>, m.laps);
  wire::putU8(p, kOff<D, 7>, m.target_system);
  wire::putU8(p, kOff<D, 8>, m.target_component);
  wire::putU8(p, kOff<D, 9>, m.kind);
  wire::putU8(p, kOff<D, 10>, m.count);
  wire::putU8(p, kOff<D, 11>, m.yaw_mode);
  return D.maxLength();
}
void unpack(const std::uint8_t* p, PampcTrajectory& m) {
  constexpr const auto& D = kPampcTrajectoryDef;
  getF32Array(p, kOff<D, 0>, m.x, kTrajectoryPoints);
  getF32Array(p, kOff<D, 1>, m.y, kTrajectoryPoints);
  getF32Array(p, kOff<D, 2>, m.z, kTrajectoryPoints);
  getF32Array(p, kOff<D, 3>, m.heading, kTrajectoryPoints);
  m.speed = wire::getF32(p, kOff<D, 4>);
  m.radius = wire::getF32(p, kOff<D, 5>);
  m.laps = wire::getF32(p, kOff<D, 6>);
  m.target_system = wire::getU8(p, kOff<D, 7>);
  m.target_component = wire::getU8(p, kOff<D, 8>);
  m.kind = wire::getU8(p, kOff<D, 9>);
  m.count = wire::getU8(p, kOff<D, 10>);
  m.yaw_mode = wire::getU8(p, kOff<D, 11>);
}

// ---- SET_POSITION_TARGET_LOCAL_NED
std::size_t pack(const SetPositionTargetLocalNed& m, std::uint8_t* p) {
  constexpr const auto& D = kSetPositionTargetLocalNedDef;
  wire::putU32(p, kOff<D, 0>, m.time_boot_ms);
  wire::putF32(p, kOff<D, 1>, m.x);
  wire::putF32(p, kOff<D, 2>, m.y);
  wire::putF32(p, kOff<D, 3>, m.z);
  wire::putF32(p, kOff<D, 4>, m.vx);
  wire::putF32(p, kOff<D, 5>, m.vy);
  wire::putF32(p, kOff<D, 6>, m.vz);
  wire::putF32(p, kOff<D, 7>, m.afx);
  wire::putF32(p, kOff<D, 8>, m.afy);
  wire::putF32(p, kOff<D, 9>, m.afz);
  wire::putF32(p, kOff<D, 10>, m.yaw);
  wire::putF32(p, kOff<D, 11>, m.yaw_rate);
  wire::putU16(p, kOff<D, 12>, m.type_mask);
  wire::putU8(p, kOff<D, 13>, m.target_system);
  wire::putU8(p, kOff<D, 14>, m.target_component);
  wire::putU8(p, kOff<D, 15>, m.coordinate_frame);
  return D.maxLength();
}
void unpack(const std::uint8_t* p, SetPositionTargetLocalNed& m) {
  constexpr const auto& D = kSetPositionTargetLocalNedDef;
  m.time_boot_ms = wire::getU32(p, kOff<D, 0>);
  m.x = wire::getF32(p, kOff<D, 1>);
  m.y = wire::getF32(p, kOff<D, 2>);
  m.z = wire::getF32(p, kOff<D, 3>);
  m.vx = wire::getF32(p, kOff<D, 4>);
  m.vy = wire::getF32(p, kOff<D, 5>);
  m.vz = wire::getF32(p, kOff<D, 6>);
  m.afx = wire::getF32(p, kOff<D, 7>);
  m.afy = wire::getF32(p, kOff<D, 8>);
  m.afz = wire::getF32(p, kOff<D, 9>);
  m.yaw = wire::getF32(p, kOff<D, 10>);
  m.yaw_rate = wire::getF32(p, kOff<D, 11>);
  m.type_mask = wire::getU16(p, kOff<D, 12>);
  m.target_system = wire::getU8(p, kOff<D, 13>);
  m.target_component = wire::getU8(p, kOff<D, 14>);
  m.coordinate_frame = wire::getU8(p, kOff<D, 15>);
}

// ---- COMMAND_LONG
std::size_t pack(const CommandLong& m, std::uint8_t* p) {
  constexpr const auto& D = kCommandLongDef;
  wire::putF32(p, kOff<D, 0>, m.param1);
  wire::putF32(p, kOff<D, 1>, m.param2);
  wire::putF32(p, kOff<D, 2>, m.param3);
  wire::putF32(p, kOff<D, 3>, m.param4);
  wire::putF32(p, kOff<D, 4>, m.param5);
  wire::putF32(p, kOff<D, 5>, m.param6);
  wire::putF32(p, kOff<D, 6>, m.param7);
  wire::putU16(p, kOff<D, 7>, m.command);
  wire::putU8(p, kOff<D, 8>, m.target_system);
  wire::putU8(p, kOff<D, 9>, m.target_component);
  wire::putU8(p, kOff<D, 10>, m.confirmation);
  return D.maxLength();
}
void unpack(const std::uint8_t* p, CommandLong& m) {
  constexpr const auto& D = kCommandLongDef;
  m.param1 = wire::getF32(p, kOff<D, 0>);
  m.param2 = wire::getF32(p, kOff<D, 1>);
  m.param3 = wire::getF32(p, kOff<D, 2>);
  m.param4 = wire::getF32(p, kOff<D, 3>);
  m.param5 = wire::getF32(p, kOff<D, 4>);
  m.param6 = wire::getF32(p, kOff<D, 5>);
  m.param7 = wire::getF32(p, kOff<D, 6>);
  m.command = wire::getU16(p, kOff<D, 7>);
  m.target_system = wire::getU8(p, kOff<D, 8>);
  m.target_component = wire::getU8(p, kOff<D, 9>);
  m.confirmation = wire::getU8(p, kOff<D, 10>);
}

// ---- COMMAND_ACK
std::size_t pack(const CommandAck& m, std::uint8_t* p) {
  constexpr const auto& D = kCommandAckDef;
  wire::putU16(p, kOff<D, 0>, m.command);
  wire::putU8(p, kOff<D, 1>, m.result);
  wire::putU8(p, kOff<D, 2>, m.progress);
  wire::putU32(p, kOff<D, 3>, static_cast<std::uint32_t>(m.result_param2));
  wire::putU8(p, kOff<D, 4>, m.target_system);
  wire::putU8(p, kOff<D, 5>, m.target_component);
  return D.maxLength();
}
void unpack(const std::uint8_t* p, CommandAck& m) {
  constexpr const auto& D = kCommandAckDef;
  m.command = wire::getU16(p, kOff<D, 0>);
  m.result = wire::getU8(p, kOff<D, 1>);
  m.progress = wire::getU8(p, kOff<D, 2>);
  m.result_param2 = static_cast<std::int32_t>(wire::getU32(p, kOff<D, 3>));
  m.target_system = wire::getU8(p, kOff<D, 4>);
  m.target_component = wire::getU8(p, kOff<D, 5>);
}

// ---- STATUSTEXT
std::size_t pack(const StatusText& m, std::uint8_t* p) {
  constexpr const auto& D = kStatusTextDef;
  wire::putU8(p, kOff<D, 0>, m.severity);
  for (std::size_t i = 0; i < kStatusTextLength; ++i) {
    wire::putU8(p, kOff<D, 1> + i, static_cast<std::uint8_t>(m.text[i]));
  }
  wire::putU16(p, kOff<D, 2>, m.id);
  wire::putU8(p, kOff<D, 3>, m.chunk_seq);
  return D.maxLength();
}
void unpack(const std::uint8_t* p, StatusText& m) {
  constexpr const auto& D = kStatusTextDef;
  m.severity = wire::getU8(p, kOff<D, 0>);
  for (std::size_t i = 0; i < kStatusTextLength; ++i) {
    m.text[i] = static_cast<char>(wire::getU8(p, kOff<D, 1> + i));
  }
  m.id = wire::getU16(p, kOff<D, 2>);
  m.chunk_seq = wire::getU8(p, kOff<D, 3>);
}

std::size_t setStatusText(StatusText& m, const char* text) {
  std::size_t n = 0;
  if (text != nullptr) {
    while (n < kStatusTextLength && text[n] != '\0') {
      m.text[n] = text[n];
      ++n;
    }
  }
  for (std::size_t i = n; i < kStatusTextLength; ++i) m.text[i] = '\0';
  return n;
}

std::size_t statusTextLength(const StatusText& m) {
  std::size_t n = 0;
  while (n < kStatusTextLength && m.text[n] != '\0') ++n;
  return n;
}

// ---- PARAM_REQUEST_READ
std::size_t pack(const ParamRequestRead& m, std::uint8_t* p) {
  constexpr const auto& D = kParamRequestReadDef;
  wire::putU16(p, kOff<D, 0>, static_cast<std::uint16_t>(m.param_index));
  wire::putU8(p, kOff<D, 1>, m.target_system);
  wire::putU8(p, kOff<D, 2>, m.target_component);
  putParamId(p, kOff<D, 3>, m.param_id);
  return D.maxLength();
}
void unpack(const std::uint8_t* p, ParamRequestRead& m) {
  constexpr const auto& D = kParamRequestReadDef;
  m.param_index = static_cast<std::int16_t>(wire::getU16(p, kOff<D, 0>));
  m.target_system = wire::getU8(p, kOff<D, 1>);
  m.target_component = wire::getU8(p, kOff<D, 2>);
  getParamId(p, kOff<D, 3>, m.param_id);
}

// ---- PARAM_REQUEST_LIST
std::size_t pack(const ParamRequestList& m, std::uint8_t* p) {
  constexpr const auto& D = kParamRequestListDef;
  wire::putU8(p, kOff<D, 0>, m.target_system);
  wire::putU8(p, kOff<D, 1>, m.target_component);
  return D.maxLength();
}
void unpack(const std::uint8_t* p, ParamRequestList& m) {
  constexpr const auto& D = kParamRequestListDef;
  m.target_system = wire::getU8(p, kOff<D, 0>);
  m.target_component = wire::getU8(p, kOff<D, 1>);
}

// ---- PARAM_VALUE
std::size_t pack(const ParamValue& m, std::uint8_t* p) {
  constexpr const auto& D = kParamValueDef;
  wire::putF32(p, kOff<D, 0>, m.param_value);
  wire::putU16(p, kOff<D, 1>, m.param_count);
  wire::putU16(p, kOff<D, 2>, m.param_index);
  putParamId(p, kOff<D, 3>, m.param_id);
  wire::putU8(p, kOff<D, 4>, m.param_type);
  return D.maxLength();
}
void unpack(const std::uint8_t* p, ParamValue& m) {
  constexpr const auto& D = kParamValueDef;
  m.param_value = wire::getF32(p, kOff<D, 0>);
  m.param_count = wire::getU16(p, kOff<D, 1>);
  m.param_index = wire::getU16(p, kOff<D, 2>);
  getParamId(p, kOff<D, 3>, m.param_id);
  m.param_type = wire::getU8(p, kOff<D, 4>);
}

// ---- PARAM_SET
std::size_t pack(const ParamSet& m, std::uint8_t* p) {
  constexpr const auto& D = kParamSetDef;
  wire::putF32(p, kOff<D, 0>, m.param_value);
  wire::putU8(p, kOff<D, 1>, m.target_system);
  wire::putU8(p, kOff<D, 2>, m.target_component);
  putParamId(p, kOff<D, 3>, m.param_id);
  wire::putU8(p, kOff<D, 4>, m.param_type);
  return D.maxLength();
}
void unpack(const std::uint8_t* p, ParamSet& m) {
  constexpr const auto& D = kParamSetDef;
  m.param_value = wire::getF32(p, kOff<D, 0>);
  m.target_system = wire::getU8(p, kOff<D, 1>);
  m.target_component = wire::getU8(p, kOff<D, 2>);
  getParamId(p, kOff<D, 3>, m.param_id);
  m.param_type = wire::getU8(p, kOff<D, 4>);
}

// ---- TIMESYNC (int64 on the wire: the same little-endian bytes as the uint64 of equal bits)
std::size_t pack(const Timesync& m, std::uint8_t* p) {
  constexpr const auto& D = kTimesyncDef;
  wire::putU64(p, kOff<D, 0>, static_cast<std::uint64_t>(m.tc1));
  wire::putU64(p, kOff<D, 1>, static_cast<std::uint64_t>(m.ts1));
  wire::putU8(p, kOff<D, 2>, m.target_system);
  wire::putU8(p, kOff<D, 3>, m.target_component);
  return D.maxLength();
}
void unpack(const std::uint8_t* p, Timesync& m) {
  constexpr const auto& D = kTimesyncDef;
  m.tc1 = static_cast<std::int64_t>(wire::getU64(p, kOff<D, 0>));
  m.ts1 = static_cast<std::int64_t>(wire::getU64(p, kOff<D, 1>));
  m.target_system = wire::getU8(p, kOff<D, 2>);
  m.target_component = wire::getU8(p, kOff<D, 3>);
}

std::size_t setParamId(char (&id)[kParamIdLength], const char* name) {
  std::size_t n = 0;
  if (name != nullptr) {
    while (n <= kParamIdLength && name[n] != '\0') ++n;  // stops one past 16: too long
  }
  if (n > kParamIdLength) n = 0;  // refused, not cut
  for (std::size_t i = 0; i < kParamIdLength; ++i) id[i] = i < n ? name[i] : '\0';
  return n;
}

std::size_t paramIdLength(const char (&id)[kParamIdLength]) {
  std::size_t n = 0;
  while (n < kParamIdLength && id[n] != '\0') ++n;
  return n;
}

bool paramIdEquals(const char (&id)[kParamIdLength], const char* name) {
  if (name == nullptr) name = "";
  const std::size_t n = paramIdLength(id);
  for (std::size_t i = 0; i < n; ++i) {
    if (name[i] != id[i]) return false;  // also stops at a shorter name's NUL
  }
  return name[n] == '\0';  // n == 16: a longer name has more bytes here
}

}  // namespace mavlink
}  // namespace pampc
