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
};

void putF32Array(std::uint8_t* p, std::size_t off, const float* v, int n) {
  for (int i = 0; i < n; ++i) wire::putF32(p, off + 4 * static_cast<std::size_t>(i), v[i]);
}
void getF32Array(const std::uint8_t* p, std::size_t off, float* v, int n) {
  for (int i = 0; i < n; ++i) v[i] = wire::getF32(p, off + 4 * static_cast<std::size_t>(i));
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

}  // namespace mavlink
}  // namespace pampc
