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
// (HEARTBEAT 50, SET_ATTITUDE_TARGET 49, ODOMETRY 91, SET_POSITION_TARGET_LOCAL_NED 143,
// COMMAND_LONG 152, COMMAND_ACK 143, STATUSTEXT 83, PARAM_REQUEST_READ 214, PARAM_REQUEST_LIST
// 159, PARAM_VALUE 220, PARAM_SET 168, TIMESYNC 34), so a reordered or misspelt field fails
// the build. The project's own PAMPC_POI, PAMPC_TELEMETRY and PAMPC_TRAJECTORY messages have no
// official constant; their CRC_EXTRA is checked at test time against node's mavlink-mappings-gen
// run on hal/linux/mavlink/pampc.xml (and pinned here by the values it gave, 204, 129 and 102).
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
// MAV_TYPE, MAV_AUTOPILOT and MAV_MODE_FLAG values (minimal.xml) that the board reads or sends.
constexpr std::uint8_t kMavTypeQuadrotor = 2;
constexpr std::uint8_t kMavTypeOnboardController = 18;
constexpr std::uint8_t kMavAutopilotPx4 = 12;
constexpr std::uint8_t kMavAutopilotInvalid = 8;
constexpr std::uint8_t kMavModeFlagCustomModeEnabled = 1;  // custom_mode is meaningful
constexpr std::uint8_t kMavModeFlagSafetyArmed = 128;      // motors armed
constexpr std::uint8_t kMavStateStandby = 3;
constexpr std::uint8_t kMavStateActive = 4;

struct Heartbeat {
  std::uint32_t custom_mode = 0;
  std::uint8_t type = kMavTypeOnboardController;
  std::uint8_t autopilot = kMavAutopilotInvalid;  // not an autopilot
  std::uint8_t base_mode = 0;
  std::uint8_t system_status = kMavStateActive;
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

// ---- SET_POSITION_TARGET_LOCAL_NED (84), common.xml -----------------------------------------
// type_mask bits (POSITION_TARGET_TYPEMASK): a set bit means "ignore this dimension", except
// 512, which says afx/afy/afz are a force instead of an acceleration.
constexpr std::uint16_t kPositionTypeMaskXIgnore = 1;
constexpr std::uint16_t kPositionTypeMaskYIgnore = 2;
constexpr std::uint16_t kPositionTypeMaskZIgnore = 4;
constexpr std::uint16_t kPositionTypeMaskVxIgnore = 8;
constexpr std::uint16_t kPositionTypeMaskVyIgnore = 16;
constexpr std::uint16_t kPositionTypeMaskVzIgnore = 32;
constexpr std::uint16_t kPositionTypeMaskAxIgnore = 64;
constexpr std::uint16_t kPositionTypeMaskAyIgnore = 128;
constexpr std::uint16_t kPositionTypeMaskAzIgnore = 256;
constexpr std::uint16_t kPositionTypeMaskForceSet = 512;
constexpr std::uint16_t kPositionTypeMaskYawIgnore = 1024;
constexpr std::uint16_t kPositionTypeMaskYawRateIgnore = 2048;

struct SetPositionTargetLocalNed {
  std::uint32_t time_boot_ms = 0;           // ms, sender's clock
  float x = 0.0f, y = 0.0f, z = 0.0f;       // m, coordinate_frame (north, east, down)
  float vx = 0.0f, vy = 0.0f, vz = 0.0f;    // m/s
  float afx = 0.0f, afy = 0.0f, afz = 0.0f; // m/s^2 (or N with kPositionTypeMaskForceSet)
  float yaw = 0.0f;                         // rad, clockwise from north (PX4 heading)
  float yaw_rate = 0.0f;                    // rad/s
  std::uint16_t type_mask = 0;              // kPositionTypeMask* (ignore bits)
  std::uint8_t target_system = 1;
  std::uint8_t target_component = 1;
  std::uint8_t coordinate_frame = kMavFrameLocalNed;  // MAV_FRAME
};
constexpr MessageDef<16> kSetPositionTargetLocalNedDef{"SET_POSITION_TARGET_LOCAL_NED", 84, {
    {"uint32_t", "time_boot_ms", 4, 0, false},
    {"float", "x", 4, 0, false},
    {"float", "y", 4, 0, false},
    {"float", "z", 4, 0, false},
    {"float", "vx", 4, 0, false},
    {"float", "vy", 4, 0, false},
    {"float", "vz", 4, 0, false},
    {"float", "afx", 4, 0, false},
    {"float", "afy", 4, 0, false},
    {"float", "afz", 4, 0, false},
    {"float", "yaw", 4, 0, false},
    {"float", "yaw_rate", 4, 0, false},
    {"uint16_t", "type_mask", 2, 0, false},
    {"uint8_t", "target_system", 1, 0, false},
    {"uint8_t", "target_component", 1, 0, false},
    {"uint8_t", "coordinate_frame", 1, 0, false},
}};

// ---- COMMAND_LONG (76), common.xml ----------------------------------------------------------
// The MAV_CMD values the board acts on (common.xml). For NAV_TAKEOFF, param7 is the altitude
// (m); for NAV_LAND and NAV_LOITER_UNLIM ("hold here") the position params are ignored by us.
constexpr std::uint16_t kMavCmdNavLoiterUnlim = 17;
constexpr std::uint16_t kMavCmdNavLand = 21;
constexpr std::uint16_t kMavCmdNavTakeoff = 22;

struct CommandLong {
  float param1 = 0.0f, param2 = 0.0f, param3 = 0.0f, param4 = 0.0f;  // command-specific
  float param5 = 0.0f, param6 = 0.0f, param7 = 0.0f;
  std::uint16_t command = 0;         // MAV_CMD
  std::uint8_t target_system = 1;
  std::uint8_t target_component = 1;
  std::uint8_t confirmation = 0;     // 0: first transmission; 1..255: retransmissions
};
constexpr MessageDef<11> kCommandLongDef{"COMMAND_LONG", 76, {
    {"float", "param1", 4, 0, false},
    {"float", "param2", 4, 0, false},
    {"float", "param3", 4, 0, false},
    {"float", "param4", 4, 0, false},
    {"float", "param5", 4, 0, false},
    {"float", "param6", 4, 0, false},
    {"float", "param7", 4, 0, false},
    {"uint16_t", "command", 2, 0, false},
    {"uint8_t", "target_system", 1, 0, false},
    {"uint8_t", "target_component", 1, 0, false},
    {"uint8_t", "confirmation", 1, 0, false},
}};

// ---- COMMAND_ACK (77), common.xml -----------------------------------------------------------
// MAV_RESULT values (common.xml).
constexpr std::uint8_t kMavResultAccepted = 0;
constexpr std::uint8_t kMavResultTemporarilyRejected = 1;
constexpr std::uint8_t kMavResultDenied = 2;
constexpr std::uint8_t kMavResultUnsupported = 3;
constexpr std::uint8_t kMavResultFailed = 4;
constexpr std::uint8_t kMavResultInProgress = 5;

struct CommandAck {
  std::uint16_t command = 0;          // MAV_CMD acknowledged
  std::uint8_t result = kMavResultAccepted;  // MAV_RESULT
  std::uint8_t progress = 0;          // extension, %: with IN_PROGRESS (255 = unknown)
  std::int32_t result_param2 = 0;     // extension, command-specific detail
  std::uint8_t target_system = 0;     // extension: the sender of the command
  std::uint8_t target_component = 0;  // extension
};
// Wire order: command and result are the only base fields; the extensions follow in XML order
// (unsorted: result_param2, an int32, sits at offset 4 behind the uint8 progress).
constexpr MessageDef<6> kCommandAckDef{"COMMAND_ACK", 77, {
    {"uint16_t", "command", 2, 0, false},
    {"uint8_t", "result", 1, 0, false},
    {"uint8_t", "progress", 1, 0, true},
    {"int32_t", "result_param2", 4, 0, true},
    {"uint8_t", "target_system", 1, 0, true},
    {"uint8_t", "target_component", 1, 0, true},
}};

// ---- STATUSTEXT (253), common.xml -----------------------------------------------------------
// MAV_SEVERITY values (common.xml, RFC 5424).
constexpr std::uint8_t kMavSeverityEmergency = 0;
constexpr std::uint8_t kMavSeverityAlert = 1;
constexpr std::uint8_t kMavSeverityCritical = 2;
constexpr std::uint8_t kMavSeverityError = 3;
constexpr std::uint8_t kMavSeverityWarning = 4;
constexpr std::uint8_t kMavSeverityNotice = 5;
constexpr std::uint8_t kMavSeverityInfo = 6;
constexpr std::uint8_t kMavSeverityDebug = 7;

constexpr std::size_t kStatusTextLength = 50;

struct StatusText {
  std::uint8_t severity = kMavSeverityInfo;  // MAV_SEVERITY
  // Not NUL-terminated when all 50 bytes are used (MAVLink); shorter texts are NUL-padded.
  char text[kStatusTextLength] = {};
  std::uint16_t id = 0;         // extension: chunk group id; 0 = a single-chunk message
  std::uint8_t chunk_seq = 0;   // extension: chunk index within id
};
// "char" enters CRC_EXTRA as its type name, and the array length (50) as one byte.
constexpr MessageDef<4> kStatusTextDef{"STATUSTEXT", 253, {
    {"uint8_t", "severity", 1, 0, false},
    {"char", "text", 1, kStatusTextLength, false},
    {"uint16_t", "id", 2, 0, true},
    {"uint8_t", "chunk_seq", 1, 0, true},
}};

// Copies a NUL-terminated string into m.text and NUL-pads the rest; a longer string is cut at
// 50 bytes. Returns the number of bytes copied. nullptr counts as "".
std::size_t setStatusText(StatusText& m, const char* text);
// The length of m.text (up to the first NUL, at most 50).
std::size_t statusTextLength(const StatusText& m);

// ---- The parameter protocol: PARAM_REQUEST_READ (20), PARAM_REQUEST_LIST (21), PARAM_VALUE
// (22), PARAM_SET (23), common.xml (https://mavlink.io/en/services/parameter.html) -----------
// MAV_PARAM_TYPE values (common.xml): the type a parameter has on the vehicle. param_value is a
// float on the wire whatever the type; how an integer is carried in it (bytewise or cast) is
// the sender's MAV_PROTOCOL_CAPABILITY_PARAM_ENCODE_* choice, not the codec's.
constexpr std::uint8_t kMavParamTypeUint8 = 1;
constexpr std::uint8_t kMavParamTypeInt8 = 2;
constexpr std::uint8_t kMavParamTypeUint16 = 3;
constexpr std::uint8_t kMavParamTypeInt16 = 4;
constexpr std::uint8_t kMavParamTypeUint32 = 5;
constexpr std::uint8_t kMavParamTypeInt32 = 6;
constexpr std::uint8_t kMavParamTypeUint64 = 7;
constexpr std::uint8_t kMavParamTypeInt64 = 8;
constexpr std::uint8_t kMavParamTypeReal32 = 9;
constexpr std::uint8_t kMavParamTypeReal64 = 10;

// param_id is a char[16]: NUL-padded when shorter, NOT NUL-terminated when all 16 bytes are used.
constexpr std::size_t kParamIdLength = 16;
// PARAM_REQUEST_READ.param_index: -1 = look the parameter up by param_id (else param_id is ignored).
constexpr std::int16_t kParamIndexById = -1;

struct ParamRequestRead {
  std::int16_t param_index = kParamIndexById;
  std::uint8_t target_system = 1;
  std::uint8_t target_component = 1;
  char param_id[kParamIdLength] = {};  // setParamId / paramIdLength / paramIdEquals
};
// Wire order: the int16 first, then the uint8s and the char array (element size 1) in XML order.
constexpr MessageDef<4> kParamRequestReadDef{"PARAM_REQUEST_READ", 20, {
    {"int16_t", "param_index", 2, 0, false},
    {"uint8_t", "target_system", 1, 0, false},
    {"uint8_t", "target_component", 1, 0, false},
    {"char", "param_id", 1, kParamIdLength, false},
}};

struct ParamRequestList {
  std::uint8_t target_system = 1;
  std::uint8_t target_component = 1;  // 0 (MAV_COMP_ID_ALL): every component of the system
};
constexpr MessageDef<2> kParamRequestListDef{"PARAM_REQUEST_LIST", 21, {
    {"uint8_t", "target_system", 1, 0, false},
    {"uint8_t", "target_component", 1, 0, false},
}};

struct ParamValue {
  float param_value = 0.0f;
  std::uint16_t param_count = 0;       // parameters the component has
  std::uint16_t param_index = 0;       // index of this one (0 .. param_count - 1)
  char param_id[kParamIdLength] = {};
  std::uint8_t param_type = kMavParamTypeReal32;  // MAV_PARAM_TYPE
};
constexpr MessageDef<5> kParamValueDef{"PARAM_VALUE", 22, {
    {"float", "param_value", 4, 0, false},
    {"uint16_t", "param_count", 2, 0, false},
    {"uint16_t", "param_index", 2, 0, false},
    {"char", "param_id", 1, kParamIdLength, false},
    {"uint8_t", "param_type", 1, 0, false},
}};

struct ParamSet {
  float param_value = 0.0f;
  std::uint8_t target_system = 1;
  std::uint8_t target_component = 1;
  char param_id[kParamIdLength] = {};
  std::uint8_t param_type = kMavParamTypeReal32;  // MAV_PARAM_TYPE
};
constexpr MessageDef<5> kParamSetDef{"PARAM_SET", 23, {
    {"float", "param_value", 4, 0, false},
    {"uint8_t", "target_system", 1, 0, false},
    {"uint8_t", "target_component", 1, 0, false},
    {"char", "param_id", 1, kParamIdLength, false},
    {"uint8_t", "param_type", 1, 0, false},
}};

// Writes a NUL-terminated name into id and NUL-pads the rest. A name of exactly 16 bytes fills
// id without a NUL. A name longer than 16 bytes is refused, not cut (a cut name could be another
// parameter): id is then all NUL and 0 is returned. Returns the length written; nullptr counts
// as "" (0, an empty id).
std::size_t setParamId(char (&id)[kParamIdLength], const char* name);
// The length of id (up to the first NUL, at most 16).
std::size_t paramIdLength(const char (&id)[kParamIdLength]);
// True when id holds exactly name (same length, same bytes); a name longer than 16 bytes never
// matches. nullptr counts as "".
bool paramIdEquals(const char (&id)[kParamIdLength], const char* name);

// ---- TIMESYNC (111), common.xml ------------------------------------------------------------
// One message for both directions (mavlink.io/en/services/timesync.html): a request has tc1 = 0
// and ts1 = the requester's time (ns); the answer echoes ts1 unchanged, puts the responder's
// time (ns) in tc1 and addresses the requester (target_system / target_component). PX4 uses its
// boot time (hrt_absolute_time() * 1000) on both sides of the exchange; hal/linux/mavlink/time_sync.hpp.
struct Timesync {
  std::int64_t tc1 = 0;               // ns: 0 in a request; the responder's time in an answer
  std::int64_t ts1 = 0;               // ns: the requester's time (echoed in the answer)
  std::uint8_t target_system = 0;     // extension: request 0 (all) or a system; answer: the requester
  std::uint8_t target_component = 0;  // extension
};
constexpr MessageDef<4> kTimesyncDef{"TIMESYNC", 111, {
    {"int64_t", "tc1", 8, 0, false},
    {"int64_t", "ts1", 8, 0, false},
    {"uint8_t", "target_system", 1, 0, true},
    {"uint8_t", "target_component", 1, 0, true},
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

// ---- PAMPC_TELEMETRY (44101), the project's own: what the MPC plans (issue 13) --------------
// Sent to the ground station every FlightAppConfig::telemetry_every_ticks: the solution's
// positions at 8 nodes spread over the horizon (LOCAL_NED), the point of interest's image
// position at each (px from the principal point, u right, v down; NaN: none / not in front of
// the camera), the solver and the tick's compute times. hal/linux/mavlink/pampc.xml.
constexpr int kTelemetryPlanPoints = 8;

struct PampcTelemetry {
  std::uint64_t time_usec = 0;             // us, board time of the tick
  std::uint32_t tick = 0;                  // control tick index
  float x[kTelemetryPlanPoints] = {};      // m, north
  float y[kTelemetryPlanPoints] = {};      // m, east
  float z[kTelemetryPlanPoints] = {};      // m, down
  float poi_u[kTelemetryPlanPoints] = {};  // px
  float poi_v[kTelemetryPlanPoints] = {};  // px
  float plan_dt = 0.0f;                    // s between two plan points
  float feedback_us = 0.0f, prepare_us = 0.0f, total_us = 0.0f;  // us, this tick's compute
  std::uint16_t fallback_reasons = 0;      // FallbackReason bits
  std::uint16_t qp_iterations = 0;
  std::uint8_t operator_mode = 255;        // OperatorMode (255: off)
  std::uint8_t source = 0;                 // CommandSource
  std::uint8_t solver_status = 0;          // Status
  std::uint8_t solver_layer = 0;           // StatusLayer
  std::uint8_t plan_points = 0;            // valid plan entries (0: no plan)
};
// Wire order: the uint64, the 4-byte fields and float arrays in XML order, the uint16s, the uint8s.
constexpr MessageDef<18> kPampcTelemetryDef{"PAMPC_TELEMETRY", 44101, {
    {"uint64_t", "time_usec", 8, 0, false},
    {"uint32_t", "tick", 4, 0, false},
    {"float", "x", 4, kTelemetryPlanPoints, false},
    {"float", "y", 4, kTelemetryPlanPoints, false},
    {"float", "z", 4, kTelemetryPlanPoints, false},
    {"float", "poi_u", 4, kTelemetryPlanPoints, false},
    {"float", "poi_v", 4, kTelemetryPlanPoints, false},
    {"float", "plan_dt", 4, 0, false},
    {"float", "feedback_us", 4, 0, false},
    {"float", "prepare_us", 4, 0, false},
    {"float", "total_us", 4, 0, false},
    {"uint16_t", "fallback_reasons", 2, 0, false},
    {"uint16_t", "qp_iterations", 2, 0, false},
    {"uint8_t", "operator_mode", 1, 0, false},
    {"uint8_t", "source", 1, 0, false},
    {"uint8_t", "solver_status", 1, 0, false},
    {"uint8_t", "solver_layer", 1, 0, false},
    {"uint8_t", "plan_points", 1, 0, false},
}};

// ---- PAMPC_TRAJECTORY (44102), the project's own: a trajectory for the operator modes -------
// From the ground station (issue 13; docs/px4-offboard.md), flown from hold or goal:
//   kind 1 (circle): centre (x[0], y[0], z[0]) LOCAL_NED, radius, laps, speed (the top speed of
//     a smooth rest-to-rest run around it, starting and ending at the point east of the centre);
//     yaw_mode 0: face the centre, 1: along the path.
//   kind 2 (waypoints): count points (x[i], y[i], z[i]) LOCAL_NED with heading[i] (rad,
//     clockwise from north; NaN: keep), flown as rest-to-rest moves at speed, in order.
constexpr int kTrajectoryPoints = 8;
constexpr std::uint8_t kTrajectoryKindCircle = 1;
constexpr std::uint8_t kTrajectoryKindWaypoints = 2;

struct PampcTrajectory {
  float x[kTrajectoryPoints] = {};        // m, north
  float y[kTrajectoryPoints] = {};        // m, east
  float z[kTrajectoryPoints] = {};        // m, down
  float heading[kTrajectoryPoints] = {};  // rad, clockwise from north; NaN: keep
  float speed = 0.0f;                     // m/s
  float radius = 0.0f;                    // m (circle)
  float laps = 0.0f;                      // (circle)
  std::uint8_t target_system = 1;
  std::uint8_t target_component = 191;
  std::uint8_t kind = 0;                  // kTrajectoryKind*
  std::uint8_t count = 0;                 // waypoints used
  std::uint8_t yaw_mode = 0;              // circle: 0 face the centre, 1 along the path
};
constexpr MessageDef<12> kPampcTrajectoryDef{"PAMPC_TRAJECTORY", 44102, {
    {"float", "x", 4, kTrajectoryPoints, false},
    {"float", "y", 4, kTrajectoryPoints, false},
    {"float", "z", 4, kTrajectoryPoints, false},
    {"float", "heading", 4, kTrajectoryPoints, false},
    {"float", "speed", 4, 0, false},
    {"float", "radius", 4, 0, false},
    {"float", "laps", 4, 0, false},
    {"uint8_t", "target_system", 1, 0, false},
    {"uint8_t", "target_component", 1, 0, false},
    {"uint8_t", "kind", 1, 0, false},
    {"uint8_t", "count", 1, 0, false},
    {"uint8_t", "yaw_mode", 1, 0, false},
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
// PAMPC_TELEMETRY: 129, as mavlink-mappings-gen computes it from pampc.xml (the cross-check).
static_assert(kPampcTelemetryDef.crcExtra() == 129, "PAMPC_TELEMETRY field table (see pampc.xml)");
// PAMPC_TRAJECTORY: 102 and 145 bytes, as mavlink-mappings-gen computes them from pampc.xml (the
// cross-check).
static_assert(kPampcTrajectoryDef.crcExtra() == 102, "PAMPC_TRAJECTORY field table (see pampc.xml)");
static_assert(kPampcTrajectoryDef.maxLength() == 145 && kPampcTrajectoryDef.minLength() == 145, "PAMPC_TRAJECTORY length");
static_assert(kPampcTelemetryDef.maxLength() == 197 && kPampcTelemetryDef.minLength() == 197, "PAMPC_TELEMETRY length");
// common.xml messages of the operator link (issue 13): CRC_EXTRA as in mavlink/mavlink's
// generated C headers (MAVLINK_MSG_ID_<NAME>_CRC) and as mavlink-mappings has them (test
// MavlinkCrosscheck.AgainstNodeMavlink); lengths MAVLINK_MSG_ID_<NAME>_MIN_LEN / _LEN.
static_assert(kSetPositionTargetLocalNedDef.crcExtra() == 143, "SET_POSITION_TARGET_LOCAL_NED field table");
static_assert(kCommandLongDef.crcExtra() == 152, "COMMAND_LONG field table");
static_assert(kCommandAckDef.crcExtra() == 143, "COMMAND_ACK field table");
static_assert(kStatusTextDef.crcExtra() == 83, "STATUSTEXT field table");
static_assert(kSetPositionTargetLocalNedDef.minLength() == 53 &&
              kSetPositionTargetLocalNedDef.maxLength() == 53, "SET_POSITION_TARGET_LOCAL_NED length");
static_assert(kCommandLongDef.minLength() == 33 && kCommandLongDef.maxLength() == 33, "COMMAND_LONG length");
static_assert(kCommandAckDef.minLength() == 3 && kCommandAckDef.maxLength() == 10, "COMMAND_ACK length");
static_assert(kStatusTextDef.minLength() == 51 && kStatusTextDef.maxLength() == 54, "STATUSTEXT length");
static_assert(kCommandAckDef.offset(3) == 4 && kStatusTextDef.offset(2) == 51, "extension offsets");
// The parameter protocol: MAVLINK_MSG_ID_<NAME>_CRC and _LEN (= _MIN_LEN: no extensions) of
// mavlink/mavlink's generated C headers, and mavlink-mappings' (test MavlinkCrosscheck.*).
static_assert(kParamRequestReadDef.crcExtra() == 214, "PARAM_REQUEST_READ field table");
static_assert(kParamRequestListDef.crcExtra() == 159, "PARAM_REQUEST_LIST field table");
static_assert(kParamValueDef.crcExtra() == 220, "PARAM_VALUE field table");
static_assert(kParamSetDef.crcExtra() == 168, "PARAM_SET field table");
static_assert(kParamRequestReadDef.minLength() == 20 && kParamRequestReadDef.maxLength() == 20, "PARAM_REQUEST_READ length");
static_assert(kParamRequestListDef.minLength() == 2 && kParamRequestListDef.maxLength() == 2, "PARAM_REQUEST_LIST length");
static_assert(kParamValueDef.minLength() == 25 && kParamValueDef.maxLength() == 25, "PARAM_VALUE length");
static_assert(kParamSetDef.minLength() == 23 && kParamSetDef.maxLength() == 23, "PARAM_SET length");
// param_id offsets of the official headers' MAVLINK_MESSAGE_INFO_* (4, 8, 6).
// TIMESYNC: MAVLINK_MSG_ID_TIMESYNC_CRC 34, _MIN_LEN 16, _LEN 18 (the two target extensions), as
// mavlink-mappings' TimeSync has them (test MavlinkCrosscheck.*).
static_assert(kTimesyncDef.crcExtra() == 34, "TIMESYNC field table");
static_assert(kTimesyncDef.minLength() == 16 && kTimesyncDef.maxLength() == 18, "TIMESYNC length");
static_assert(kParamRequestReadDef.offset(3) == 4 && kParamValueDef.offset(3) == 8 &&
              kParamSetDef.offset(3) == 6, "param_id offsets");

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
std::size_t pack(const PampcTelemetry& m, std::uint8_t* payload);
std::size_t pack(const PampcTrajectory& m, std::uint8_t* payload);
std::size_t pack(const SetPositionTargetLocalNed& m, std::uint8_t* payload);
std::size_t pack(const CommandLong& m, std::uint8_t* payload);
std::size_t pack(const CommandAck& m, std::uint8_t* payload);
std::size_t pack(const StatusText& m, std::uint8_t* payload);
std::size_t pack(const ParamRequestRead& m, std::uint8_t* payload);
std::size_t pack(const ParamRequestList& m, std::uint8_t* payload);
std::size_t pack(const ParamValue& m, std::uint8_t* payload);
std::size_t pack(const ParamSet& m, std::uint8_t* payload);
std::size_t pack(const Timesync& m, std::uint8_t* payload);
void unpack(const std::uint8_t* payload, Heartbeat& m);
void unpack(const std::uint8_t* payload, SetAttitudeTarget& m);
void unpack(const std::uint8_t* payload, Odometry& m);
void unpack(const std::uint8_t* payload, PampcPoi& m);
void unpack(const std::uint8_t* payload, PampcTelemetry& m);
void unpack(const std::uint8_t* payload, PampcTrajectory& m);
void unpack(const std::uint8_t* payload, SetPositionTargetLocalNed& m);
void unpack(const std::uint8_t* payload, CommandLong& m);
void unpack(const std::uint8_t* payload, CommandAck& m);
void unpack(const std::uint8_t* payload, StatusText& m);
void unpack(const std::uint8_t* payload, ParamRequestRead& m);
void unpack(const std::uint8_t* payload, ParamRequestList& m);
void unpack(const std::uint8_t* payload, ParamValue& m);
void unpack(const std::uint8_t* payload, ParamSet& m);
void unpack(const std::uint8_t* payload, Timesync& m);

template <class Msg> struct MessageTraits;
template <> struct MessageTraits<Heartbeat> { static constexpr const auto& def = kHeartbeatDef; };
template <> struct MessageTraits<SetAttitudeTarget> { static constexpr const auto& def = kSetAttitudeTargetDef; };
template <> struct MessageTraits<Odometry> { static constexpr const auto& def = kOdometryDef; };
template <> struct MessageTraits<PampcPoi> { static constexpr const auto& def = kPampcPoiDef; };
template <> struct MessageTraits<PampcTelemetry> { static constexpr const auto& def = kPampcTelemetryDef; };
template <> struct MessageTraits<PampcTrajectory> { static constexpr const auto& def = kPampcTrajectoryDef; };
template <> struct MessageTraits<SetPositionTargetLocalNed> { static constexpr const auto& def = kSetPositionTargetLocalNedDef; };
template <> struct MessageTraits<CommandLong> { static constexpr const auto& def = kCommandLongDef; };
template <> struct MessageTraits<CommandAck> { static constexpr const auto& def = kCommandAckDef; };
template <> struct MessageTraits<StatusText> { static constexpr const auto& def = kStatusTextDef; };
template <> struct MessageTraits<ParamRequestRead> { static constexpr const auto& def = kParamRequestReadDef; };
template <> struct MessageTraits<ParamRequestList> { static constexpr const auto& def = kParamRequestListDef; };
template <> struct MessageTraits<ParamValue> { static constexpr const auto& def = kParamValueDef; };
template <> struct MessageTraits<ParamSet> { static constexpr const auto& def = kParamSetDef; };
template <> struct MessageTraits<Timesync> { static constexpr const auto& def = kTimesyncDef; };

}  // namespace mavlink
}  // namespace pampc
