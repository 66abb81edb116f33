// The MAVLink v2 messages the board speaks, as plain structs, with their wire layout.
//
// Each message has one field table in WIRE order (MAVLink sorts the base fields by type size,
// largest first, stable w.r.t. the XML order; extension fields follow in XML order, unsorted).
// From that one table we derive (a) every field's payload offset, used by pack/unpack, and
// (b) the message's CRC_EXTRA, computed at compile time exactly as MAVLink defines it:
//   crc = X.25 over  "<MSG_NAME> "  then, for every BASE field in wire order,
//         "<type> " "<name> "  and, for an array, one byte holding its length;
//   CRC_EXTRA = (crc & 0xFF) ^ (crc >> 8)
// (type is the C type without array suffix; HEARTBEAT's uint8_t_mavlink_version counts as
// "uint8_t"; extension fields do not enter CRC_EXTRA). The static_asserts below pin the
// computed values against the official constants of mavlink/mavlink's generated headers
// (HEARTBEAT 50, SET_ATTITUDE_TARGET 49, ODOMETRY 91), so a reordered or misspelt field fails
// the build. The project's own PAMPC_POI message has no official constant; its CRC_EXTRA is
// checked at test time against node's mavlink-mappings-gen run on hal/linux/mavlink/pampc.xml.
//
// Heap-free, exception-free: pack/unpack write to / read from caller-owned buffers.
#pragma once

#include <cstddef>
#include <cstdint>

#include "hal/linux/mavlink/crc_x25.hpp"

namespace pampc {
namespace mavlink {

struct FieldDef {
  const char* type;      // C type as in the XML, without array suffix
  const char* name;      // field name as in the XML
  std::uint8_t size;     // bytes of one element
  std::uint8_t count;    // array length; 0 for a scalar
  bool extension;        // declared after <extensions/>
};

template <std::size_t N>
struct MessageDef {
  const char* name;
  std::uint32_t id;
  FieldDef fields[N];

  static constexpr std::size_t kFieldCount = N;

  constexpr std::size_t offset(std::size_t index) const {
    std::size_t off = 0;
    for (std::size_t i = 0; i < index; ++i) off += fields[i].size * (fields[i].count ? fields[i].count : 1u);
    return off;
  }
  // Payload length with every field (the "max" length) and with base fields only ("min").
  constexpr std::size_t maxLength() const { return offset(N); }
  constexpr std::size_t minLength() const {
    std::size_t n = 0;
    while (n < N && !fields[n].extension) ++n;
    return offset(n);
  }
  constexpr std::uint8_t crcExtra() const {
    std::uint16_t crc = crcAccumulateString(name, kCrcInit);
    crc = crcAccumulate(static_cast<std::uint8_t>(' '), crc);
    for (std::size_t i = 0; i < N; ++i) {
      if (fields[i].extension) continue;
      crc = crcAccumulateString(fields[i].type, crc);
      crc = crcAccumulate(static_cast<std::uint8_t>(' '), crc);
      crc = crcAccumulateString(fields[i].name, crc);
      crc = crcAccumulate(static_cast<std::uint8_t>(' '), crc);
      if (fields[i].count != 0) crc = crcAccumulate(fields[i].count, crc);
    }
    return static_cast<std::uint8_t>((crc & 0xFFu) ^ (crc >> 8));
  }
};

// ---- HEARTBEAT (0), minimal.xml -------------------------------------------------------------
struct Heartbeat {
  std::uint32_t custom_mode = 0;
  std::uint8_t type = 18;            // MAV_TYPE_ONBOARD_CONTROLLER
  std::uint8_t autopilot = 8;        // MAV_AUTOPILOT_INVALID (not an autopilot)
  std::uint8_t base_mode = 0;
  std::uint8_t system_status = 4;    // MAV_STATE_ACTIVE
  std::uint8_t mavlink_version = 3;  // set by the protocol
};
constexpr MessageDef<6> kHeartbeatDef{"HEARTBEAT", 0, {
    {"uint32_t", "custom_mode", 4, 0, false},
    {"uint8_t", "type", 1, 0, false},
    {"uint8_t", "autopilot", 1, 0, false},
    {"uint8_t", "base_mode", 1, 0, false},
    {"uint8_t", "system_status", 1, 0, false},
    {"uint8_t", "mavlink_version", 1, 0, false},
}};

// ---- SET_ATTITUDE_TARGET (82), common.xml ---------------------------------------------------
// type_mask bits (ATTITUDE_TARGET_TYPEMASK): 1 roll rate, 2 pitch rate, 4 yaw rate ignore,
// 32 thrust_body set, 64 thrust ignore, 128 attitude ignore.
constexpr std::uint8_t kTypeMaskBodyRollRateIgnore = 1;
constexpr std::uint8_t kTypeMaskBodyPitchRateIgnore = 2;
constexpr std::uint8_t kTypeMaskBodyYawRateIgnore = 4;
constexpr std::uint8_t kTypeMaskThrustIgnore = 64;
constexpr std::uint8_t kTypeMaskAttitudeIgnore = 128;

struct SetAttitudeTarget {
  std::uint32_t time_boot_ms = 0;              // ms
  float q[4] = {1.0f, 0.0f, 0.0f, 0.0f};       // w, x, y, z (NED <- FRD); ignored by our mask
  float body_roll_rate = 0.0f;                 // rad/s, FRD
  float body_pitch_rate = 0.0f;                // rad/s, FRD
  float body_yaw_rate = 0.0f;                  // rad/s, FRD
  float thrust = 0.0f;                         // normalised 0..1 (PX4)
  std::uint8_t target_system = 1;
  std::uint8_t target_component = 1;
  std::uint8_t type_mask = 0;
  float thrust_body[3] = {0.0f, 0.0f, 0.0f};   // extension, unused by us (zeros: truncated)
};
constexpr MessageDef<10> kSetAttitudeTargetDef{"SET_ATTITUDE_TARGET", 82, {
    {"uint32_t", "time_boot_ms", 4, 0, false},
    {"float", "q", 4, 4, false},
    {"float", "body_roll_rate", 4, 0, false},
    {"float", "body_pitch_rate", 4, 0, false},
    {"float", "body_yaw_rate", 4, 0, false},
    {"float", "thrust", 4, 0, false},
    {"uint8_t", "target_system", 1, 0, false},
    {"uint8_t", "target_component", 1, 0, false},
    {"uint8_t", "type_mask", 1, 0, false},
    {"float", "thrust_body", 4, 3, true},
}};

// ---- ODOMETRY (331), common.xml -------------------------------------------------------------
constexpr std::uint8_t kMavFrameLocalNed = 1;
constexpr std::uint8_t kMavFrameBodyFrd = 12;
// A local frame whose x axis is the vehicle's heading at the estimator's start (forward, right,
// down): what a VIO without a compass gives, and what PX4 accepts for external vision. It is
// converted as LOCAL_NED is (both are right-handed and z down); our world frame is then its FLU
// twin, and setpoints and the point of interest must be in the same frame.
constexpr std::uint8_t kMavFrameLocalFrd = 20;

struct Odometry {
  std::uint64_t time_usec = 0;                 // us, sender's clock
  float x = 0.0f, y = 0.0f, z = 0.0f;          // m, frame_id (LOCAL_NED)
  float q[4] = {1.0f, 0.0f, 0.0f, 0.0f};       // w, x, y, z: FRD body -> frame_id
  float vx = 0.0f, vy = 0.0f, vz = 0.0f;       // m/s, child_frame_id
  float rollspeed = 0.0f, pitchspeed = 0.0f, yawspeed = 0.0f;  // rad/s, FRD body
  float pose_covariance[21] = {};              // upper triangle; NaN first element = unknown
  float velocity_covariance[21] = {};
  std::uint8_t frame_id = kMavFrameLocalNed;
  std::uint8_t child_frame_id = kMavFrameBodyFrd;
  std::uint8_t reset_counter = 0;              // extension
  std::uint8_t estimator_type = 0;             // extension, MAV_ESTIMATOR_TYPE
  std::int8_t quality = 0;                     // extension, %: -1 failed, 0 unknown, 1..100
};
constexpr MessageDef<18> kOdometryDef{"ODOMETRY", 331, {
    {"uint64_t", "time_usec", 8, 0, false},
    {"float", "x", 4, 0, false},
    {"float", "y", 4, 0, false},
    {"float", "z", 4, 0, false},
    {"float", "q", 4, 4, false},
    {"float", "vx", 4, 0, false},
    {"float", "vy", 4, 0, false},
    {"float", "vz", 4, 0, false},
    {"float", "rollspeed", 4, 0, false},
    {"float", "pitchspeed", 4, 0, false},
    {"float", "yawspeed", 4, 0, false},
    {"float", "pose_covariance", 4, 21, false},
    {"float", "velocity_covariance", 4, 21, false},
    {"uint8_t", "frame_id", 1, 0, false},
    {"uint8_t", "child_frame_id", 1, 0, false},
    {"uint8_t", "reset_counter", 1, 0, true},
    {"uint8_t", "estimator_type", 1, 0, true},
    {"int8_t", "quality", 1, 0, true},
}};

// ---- PAMPC_POI (44100), the project's own: hal/linux/mavlink/pampc.xml, README.md ----------
// The point of interest of the perception front end (the centroid of the tracked features, or
// a fixed / moving point) in the same local frame as ODOMETRY. Id 44100 lies in a range that no
// dialect of mavlink/mavlink claims (common: 0-299 and 300-10000, uAvionix 10001-10999,
// ardupilotmega 11000-11999, icarous 42000-42999, storm32 60000-60049).
constexpr std::uint8_t kPoiFlagValid = 1;  // bit 0: a point of interest is present

struct PampcPoi {
  std::uint64_t time_usec = 0;          // us, sender's clock (time of validity)
  float x = 0.0f, y = 0.0f, z = 0.0f;   // m, position in frame_id (LOCAL_NED)
  float vx = 0.0f, vy = 0.0f, vz = 0.0f;  // m/s, velocity in frame_id
  std::uint16_t tracked_features = 0;   // features the front end tracks now
  std::uint8_t frame_id = kMavFrameLocalNed;
  std::uint8_t flags = 0;               // kPoiFlagValid
};
constexpr MessageDef<10> kPampcPoiDef{"PAMPC_POI", 44100, {
    {"uint64_t", "time_usec", 8, 0, false},
    {"float", "x", 4, 0, false},
    {"float", "y", 4, 0, false},
    {"float", "z", 4, 0, false},
    {"float", "vx", 4, 0, false},
    {"float", "vy", 4, 0, false},
    {"float", "vz", 4, 0, false},
    {"uint16_t", "tracked_features", 2, 0, false},
    {"uint8_t", "frame_id", 1, 0, false},
    {"uint8_t", "flags", 1, 0, false},
}};

// Official CRC_EXTRA values (mavlink/mavlink generated C headers, MAVLINK_MSG_ID_*_CRC) and
// payload lengths; a mismatch means the field table above is wrong.
static_assert(kHeartbeatDef.crcExtra() == 50, "HEARTBEAT field table");
static_assert(kSetAttitudeTargetDef.crcExtra() == 49, "SET_ATTITUDE_TARGET field table");
static_assert(kOdometryDef.crcExtra() == 91, "ODOMETRY field table");
// PAMPC_POI: 204, as mavlink-mappings-gen computes it from hal/linux/mavlink/pampc.xml (test
// MavlinkCrosscheck.AgainstNodeMavlink); pinned here so the table cannot drift from the XML.
static_assert(kPampcPoiDef.crcExtra() == 204, "PAMPC_POI field table (see pampc.xml)");
static_assert(kHeartbeatDef.maxLength() == 9, "HEARTBEAT length");
static_assert(kSetAttitudeTargetDef.minLength() == 39 && kSetAttitudeTargetDef.maxLength() == 51, "");
static_assert(kOdometryDef.minLength() == 230 && kOdometryDef.maxLength() == 233, "ODOMETRY length");
static_assert(kPampcPoiDef.maxLength() == 36, "PAMPC_POI length");

constexpr std::size_t kMaxPayload = 255;

// What the decoder knows about a message id: CRC_EXTRA and payload lengths.
struct MessageInfo {
  std::uint32_t id;
  std::uint8_t crc_extra;
  std::uint8_t min_length;
  std::uint8_t max_length;
};
// nullptr for an id this codec does not know (such frames are rejected: without CRC_EXTRA
// their CRC cannot be checked).
const MessageInfo* findMessage(std::uint32_t id);

// pack: writes the full (untruncated) payload, returns its length. unpack: reads a payload that
// the parser has zero-extended to max_length (MAVLink v2 truncation), always succeeds.
std::size_t pack(const Heartbeat& m, std::uint8_t* payload);
std::size_t pack(const SetAttitudeTarget& m, std::uint8_t* payload);
std::size_t pack(const Odometry& m, std::uint8_t* payload);
std::size_t pack(const PampcPoi& m, std::uint8_t* payload);
void unpack(const std::uint8_t* payload, Heartbeat& m);
void unpack(const std::uint8_t* payload, SetAttitudeTarget& m);
void unpack(const std::uint8_t* payload, Odometry& m);
void unpack(const std::uint8_t* payload, PampcPoi& m);

template <class Msg> struct MessageTraits;
template <> struct MessageTraits<Heartbeat> { static constexpr const auto& def = kHeartbeatDef; };
template <> struct MessageTraits<SetAttitudeTarget> { static constexpr const auto& def = kSetAttitudeTargetDef; };
template <> struct MessageTraits<Odometry> { static constexpr const auto& def = kOdometryDef; };
template <> struct MessageTraits<PampcPoi> { static constexpr const auto& def = kPampcPoiDef; };

}  // namespace mavlink
}  // namespace pampc
