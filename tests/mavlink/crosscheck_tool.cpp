// Helper of the node-mavlink cross-check (tests/mavlink/crosscheck.js).
//   mavlink_crosscheck_tool encode OUT.bin [SYSID COMPID]
//                                               writes our frames of the reference messages
//                                               (default sender 42 / 191; sequence from 0)
//   mavlink_crosscheck_tool decode IN.bin       parses frames (node-mavlink's) and prints every
//                                               field as JSON lines, for the script to compare
//   mavlink_crosscheck_tool info                prints, as JSON, every message id findMessage()
//                                               knows with its CRC_EXTRA and payload lengths
// The reference messages (values) are fixed here and repeated in crosscheck.js; the script
// checks what node decodes against its own copy, field by field.
#include <cinttypes>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <limits>
#include <vector>

#include "hal/linux/mavlink/frame.hpp"

using namespace pampc::mavlink;

namespace {

Heartbeat refHeartbeat() {
  Heartbeat m;
  m.custom_mode = 0x01020304u;
  m.type = 18;
  m.autopilot = 8;
  m.base_mode = 0x81;
  m.system_status = 4;
  m.mavlink_version = 3;
  return m;
}

Odometry refOdometry() {
  Odometry m;
  m.time_usec = 1234567890123ull;
  m.x = 1.5f; m.y = -2.25f; m.z = -3.125f;
  m.q[0] = 0.5f; m.q[1] = -0.5f; m.q[2] = 0.5f; m.q[3] = -0.5f;
  m.vx = 0.75f; m.vy = -0.375f; m.vz = 0.1875f;
  m.rollspeed = 0.01f; m.pitchspeed = -0.02f; m.yawspeed = 0.03f;
  for (int i = 0; i < 21; ++i) {
    m.pose_covariance[i] = 0.001f * float(i + 1);
    m.velocity_covariance[i] = -0.002f * float(i + 1);
  }
  m.frame_id = 1; m.child_frame_id = 12;
  m.reset_counter = 7; m.estimator_type = 3; m.quality = 87;
  return m;
}

SetAttitudeTarget refSetAttitudeTarget() {
  SetAttitudeTarget m;
  m.time_boot_ms = 987654u;
  m.q[0] = 1.0f; m.q[1] = 0.0f; m.q[2] = 0.0f; m.q[3] = 0.0f;
  m.body_roll_rate = 0.25f; m.body_pitch_rate = -0.5f; m.body_yaw_rate = 1.25f;
  m.thrust = 0.4375f;
  m.target_system = 1; m.target_component = 1; m.type_mask = 128;
  m.thrust_body[0] = 0.0f; m.thrust_body[1] = 0.0f; m.thrust_body[2] = 0.0f;
  return m;
}

// The operator link (issue 13); values as in crosscheck.js.
SetPositionTargetLocalNed refPositionTarget() {
  SetPositionTargetLocalNed m;
  m.time_boot_ms = 4242u;
  m.x = 1.5f; m.y = -2.25f; m.z = -3.0f;
  m.vx = 0.125f; m.vy = -0.25f; m.vz = 0.5f;
  m.afx = -1.0f; m.afy = 2.0f; m.afz = -4.0f;
  m.yaw = float(M_PI / 2);
  m.yaw_rate = -0.75f;
  m.type_mask = 2552;
  m.target_system = 1; m.target_component = 1; m.coordinate_frame = 1;
  return m;
}

CommandLong refCommandLong() {
  CommandLong m;
  m.param1 = -1.0f; m.param2 = 0.5f; m.param3 = 0.0f; m.param4 = float(M_PI);
  m.param5 = 47.25f; m.param6 = -122.5f; m.param7 = 2.5f;
  m.command = 22;
  m.target_system = 1; m.target_component = 191; m.confirmation = 3;
  return m;
}

CommandAck refCommandAckFull() {
  CommandAck m;
  m.command = 22; m.result = 5; m.progress = 40; m.result_param2 = -123456;
  m.target_system = 255; m.target_component = 190;
  return m;
}

CommandAck refCommandAckBase() {
  CommandAck m;
  m.command = 22; m.result = 0;
  return m;
}

StatusText refStatusTextFull() {
  StatusText m;
  m.severity = 4;
  setStatusText(m, "PAMPC: estimate lost, holding position (50 chars).");
  m.id = 0x1234; m.chunk_seq = 2;
  return m;
}

StatusText refStatusTextShort() {
  StatusText m;
  m.severity = 6;
  setStatusText(m, "offboard goal accepted");
  return m;
}

// The parameter protocol; values as in crosscheck.js. A read by name (13 bytes: the NUL padding
// truncates away) and one by index with a full 16-byte id (no NUL on the wire) ...
ParamRequestRead refParamRequestReadByName() {
  ParamRequestRead m;
  m.param_index = kParamIndexById;
  m.target_system = 1; m.target_component = 1;
  setParamId(m.param_id, "MPC_THR_HOVER");
  return m;
}

ParamRequestRead refParamRequestReadByIndex() {
  ParamRequestRead m;
  m.param_index = 7;
  m.target_system = 1; m.target_component = 191;
  setParamId(m.param_id, "PAMPC_MAX_THRUST");
  return m;
}

// ... a list request to every component of system 1 (target_component 0: one byte) ...
ParamRequestList refParamRequestList() {
  ParamRequestList m;
  m.target_system = 1; m.target_component = 0;
  return m;
}

// ... two values (16-byte id as REAL32, a short id as INT32) and a set.
ParamValue refParamValueFull() {
  ParamValue m;
  m.param_value = 19.62f;
  m.param_count = 42; m.param_index = 7;
  setParamId(m.param_id, "PAMPC_MAX_THRUST");
  m.param_type = kMavParamTypeReal32;
  return m;
}

ParamValue refParamValueShort() {
  ParamValue m;
  m.param_value = 1.0f;
  m.param_count = 42; m.param_index = 41;
  setParamId(m.param_id, "PAMPC_OP_MODES");
  m.param_type = kMavParamTypeInt32;
  return m;
}

ParamSet refParamSet() {
  ParamSet m;
  m.param_value = 0.4375f;
  m.target_system = 1; m.target_component = 191;
  setParamId(m.param_id, "PAMPC_HOVER_THR");
  m.param_type = kMavParamTypeReal32;
  return m;
}

// TIMESYNC; values as in crosscheck.js. A request (tc1 0; the target extensions 0 truncate away:
// 16 bytes, ts1's top byte non-zero) and an answer to system 1 / component 191 with a negative
// tc1 (int64: a remote clock need not be positive here) ...
Timesync refTimesyncRequest() {
  Timesync m;
  m.tc1 = 0;
  m.ts1 = 0x0102030405060708ll;
  return m;
}

Timesync refTimesyncAnswer() {
  Timesync m;
  m.tc1 = -1234567890123456789ll;
  m.ts1 = 987654321012ll;
  m.target_system = 1; m.target_component = 191;
  return m;
}

PampcPoi refPoi() {
  PampcPoi m;
  m.time_usec = 42424242ull;
  m.x = 3.0f; m.y = 0.5f; m.z = -0.25f;
  m.vx = -0.125f; m.vy = 0.0625f; m.vz = 0.0f;
  m.tracked_features = 313;
  m.frame_id = 1;
  m.flags = 1;
  return m;
}

// PAMPC_TELEMETRY (ours, pampc.xml); values as in crosscheck.js. A full plan with a distinct
// value in every array element and one NaN (the point behind the camera) in poi_u and in poi_v ...
PampcTelemetry refTelemetryFull() {
  const float nan = std::numeric_limits<float>::quiet_NaN();
  PampcTelemetry m;
  m.time_usec = 9876543210987ull;
  m.tick = 123456u;
  const float x[] = {1.25f, 1.75f, 2.25f, 2.75f, 3.25f, 3.75f, 4.25f, 4.75f};
  const float y[] = {-0.375f, -0.625f, -0.875f, -1.125f, -1.375f, -1.625f, -1.875f, -2.125f};
  const float z[] = {-3.0625f, -3.1875f, -3.3125f, -3.4375f, -3.5625f, -3.6875f, -3.8125f, -3.9375f};
  const float u[] = {12.5f, 28.5f, 44.5f, 60.5f, 76.5f, nan, 108.5f, 124.5f};
  const float v[] = {-7.75f, 1.25f, 10.25f, 19.25f, 28.25f, 37.25f, nan, 55.25f};
  for (int i = 0; i < kTelemetryPlanPoints; ++i) {
    m.x[i] = x[i]; m.y[i] = y[i]; m.z[i] = z[i]; m.poi_u[i] = u[i]; m.poi_v[i] = v[i];
  }
  m.plan_dt = 0.125f;
  m.feedback_us = 321.5f; m.prepare_us = 1234.25f; m.total_us = 1789.75f;
  m.fallback_reasons = 0x0105; m.qp_iterations = 17;
  m.operator_mode = 4; m.source = 1; m.solver_status = 2; m.solver_layer = 3; m.plan_points = 8;
  return m;
}

// ... and a tick without a plan: positions zero, no point (NaN), everything after total_us zero
// (the payload truncates to 188 bytes).
PampcTelemetry refTelemetryNoPlan() {
  PampcTelemetry m;
  m.time_usec = 5000ull;
  m.tick = 7u;
  for (int i = 0; i < kTelemetryPlanPoints; ++i) {
    m.poi_u[i] = std::numeric_limits<float>::quiet_NaN();
    m.poi_v[i] = std::numeric_limits<float>::quiet_NaN();
  }
  m.plan_dt = 0.0625f;
  m.feedback_us = 250.5f; m.prepare_us = 0.0f; m.total_us = 1500.0f;
  m.operator_mode = 0; m.source = 0; m.solver_status = 0; m.solver_layer = 0; m.plan_points = 0;
  return m;
}

// PAMPC_TRAJECTORY (ours, pampc.xml); values as in crosscheck.js. A circle flown along the path
// (yaw_mode 1, the last byte, non-zero: all 145 bytes go out; count 0 inside stays) ...
PampcTrajectory refTrajectoryCircle() {
  PampcTrajectory m;
  m.x[0] = 3.75f; m.y[0] = -1.5f; m.z[0] = -2.5f;
  m.speed = 1.5f; m.radius = 2.25f; m.laps = 2.5f;
  m.target_system = 1; m.target_component = 191;
  m.kind = kTrajectoryKindCircle; m.count = 0; m.yaw_mode = 1;
  return m;
}

// ... eight waypoints with a distinct value in every array element and one NaN heading (keep the
// heading at waypoint 3); yaw_mode 0 (a circle's only): the payload truncates to 144 bytes ...
PampcTrajectory refTrajectoryWaypoints() {
  const float nan = std::numeric_limits<float>::quiet_NaN();
  PampcTrajectory m;
  const float x[] = {0.5f, 1.5f, 2.5f, 3.5f, 4.5f, 5.5f, 6.5f, 7.5f};
  const float y[] = {-0.25f, -1.25f, -2.25f, -3.25f, -4.25f, -5.25f, -6.25f, -7.25f};
  const float z[] = {-1.0625f, -1.125f, -1.1875f, -1.25f, -1.3125f, -1.375f, -1.4375f, -1.5625f};
  const float h[] = {0.125f, 0.375f, 0.625f, nan, -0.875f, 1.625f, -2.375f, 3.125f};
  for (int i = 0; i < kTrajectoryPoints; ++i) {
    m.x[i] = x[i]; m.y[i] = y[i]; m.z[i] = z[i]; m.heading[i] = h[i];
  }
  m.speed = 0.75f; m.radius = 0.0f; m.laps = 0.0f;
  m.target_system = 1; m.target_component = 191;
  m.kind = kTrajectoryKindWaypoints; m.count = 8; m.yaw_mode = 0;
  return m;
}

// ... and a circle facing the centre (yaw_mode 0, count 0: the payload ends with kind, 143 bytes).
PampcTrajectory refTrajectoryCircleFacing() {
  PampcTrajectory m;
  m.x[0] = -0.5f; m.y[0] = 0.75f; m.z[0] = -1.75f;
  m.speed = 0.875f; m.radius = 1.125f; m.laps = 1.0f;
  m.target_system = 1; m.target_component = 191;
  m.kind = kTrajectoryKindCircle; m.count = 0; m.yaw_mode = 0;
  return m;
}

// A float as JSON: NaN (which JSON lacks) as the string "NaN"; the script compares it NaN-aware.
void printFloat(float v) {
  if (std::isnan(v)) {
    std::printf("\"NaN\"");
  } else {
    std::printf("%.9g", double(v));
  }
}

void printFloats(const float* v, int n) {
  std::printf("[");
  for (int i = 0; i < n; ++i) {
    if (i) std::printf(",");
    printFloat(v[i]);
  }
  std::printf("]");
}

// A JSON string of the text up to its first NUL (at most n bytes), escaping what JSON requires.
void printJsonText(const char* text, std::size_t n) {
  std::printf("\"");
  for (std::size_t i = 0; i < n && text[i] != '\0'; ++i) {
    const unsigned char c = static_cast<unsigned char>(text[i]);
    if (c == '"' || c == '\\') {
      std::printf("\\%c", c);
    } else if (c < 0x20 || c >= 0x7F) {
      std::printf("\\u%04x", c);
    } else {
      std::printf("%c", c);
    }
  }
  std::printf("\"");
}

void print(const Frame& f) {
  std::printf("{\"msgid\":%" PRIu32 ",\"sysid\":%u,\"compid\":%u,\"seq\":%u,\"fields\":{", f.msgid,
              f.sysid, f.compid, f.seq);
  Heartbeat hb; Odometry od; SetAttitudeTarget sp; PampcPoi poi;
  SetPositionTargetLocalNed pt; CommandLong cl; CommandAck ack; StatusText st;
  ParamRequestRead rr; ParamRequestList rl; ParamValue pv; ParamSet ps; PampcTelemetry tm;
  PampcTrajectory tj; Timesync ts;
  if (decode(f, hb)) {
    std::printf("\"custom_mode\":%" PRIu32 ",\"type\":%u,\"autopilot\":%u,\"base_mode\":%u,"
                "\"system_status\":%u,\"mavlink_version\":%u",
                hb.custom_mode, hb.type, hb.autopilot, hb.base_mode, hb.system_status, hb.mavlink_version);
  } else if (decode(f, od)) {
    std::printf("\"time_usec\":\"%" PRIu64 "\",\"x\":%.9g,\"y\":%.9g,\"z\":%.9g,\"q\":", od.time_usec,
                double(od.x), double(od.y), double(od.z));
    printFloats(od.q, 4);
    std::printf(",\"vx\":%.9g,\"vy\":%.9g,\"vz\":%.9g,\"rollspeed\":%.9g,\"pitchspeed\":%.9g,"
                "\"yawspeed\":%.9g,\"pose_covariance\":",
                double(od.vx), double(od.vy), double(od.vz), double(od.rollspeed),
                double(od.pitchspeed), double(od.yawspeed));
    printFloats(od.pose_covariance, 21);
    std::printf(",\"velocity_covariance\":");
    printFloats(od.velocity_covariance, 21);
    std::printf(",\"frame_id\":%u,\"child_frame_id\":%u,\"reset_counter\":%u,\"estimator_type\":%u,"
                "\"quality\":%d",
                od.frame_id, od.child_frame_id, od.reset_counter, od.estimator_type, od.quality);
  } else if (decode(f, sp)) {
    std::printf("\"time_boot_ms\":%" PRIu32 ",\"q\":", sp.time_boot_ms);
    printFloats(sp.q, 4);
    std::printf(",\"body_roll_rate\":%.9g,\"body_pitch_rate\":%.9g,\"body_yaw_rate\":%.9g,"
                "\"thrust\":%.9g,\"target_system\":%u,\"target_component\":%u,\"type_mask\":%u,"
                "\"thrust_body\":",
                double(sp.body_roll_rate), double(sp.body_pitch_rate), double(sp.body_yaw_rate),
                double(sp.thrust), sp.target_system, sp.target_component, sp.type_mask);
    printFloats(sp.thrust_body, 3);
  } else if (decode(f, poi)) {
    std::printf("\"time_usec\":\"%" PRIu64 "\",\"x\":%.9g,\"y\":%.9g,\"z\":%.9g,\"vx\":%.9g,"
                "\"vy\":%.9g,\"vz\":%.9g,\"tracked_features\":%u,\"frame_id\":%u,\"flags\":%u",
                poi.time_usec, double(poi.x), double(poi.y), double(poi.z), double(poi.vx),
                double(poi.vy), double(poi.vz), poi.tracked_features, poi.frame_id, poi.flags);
  } else if (decode(f, pt)) {
    std::printf("\"time_boot_ms\":%" PRIu32 ",\"x\":%.9g,\"y\":%.9g,\"z\":%.9g,\"vx\":%.9g,"
                "\"vy\":%.9g,\"vz\":%.9g,\"afx\":%.9g,\"afy\":%.9g,\"afz\":%.9g,\"yaw\":%.9g,"
                "\"yaw_rate\":%.9g,\"type_mask\":%u,\"target_system\":%u,\"target_component\":%u,"
                "\"coordinate_frame\":%u",
                pt.time_boot_ms, double(pt.x), double(pt.y), double(pt.z), double(pt.vx), double(pt.vy),
                double(pt.vz), double(pt.afx), double(pt.afy), double(pt.afz), double(pt.yaw),
                double(pt.yaw_rate), pt.type_mask, pt.target_system, pt.target_component,
                pt.coordinate_frame);
  } else if (decode(f, cl)) {
    std::printf("\"param1\":%.9g,\"param2\":%.9g,\"param3\":%.9g,\"param4\":%.9g,\"param5\":%.9g,"
                "\"param6\":%.9g,\"param7\":%.9g,\"command\":%u,\"target_system\":%u,"
                "\"target_component\":%u,\"confirmation\":%u",
                double(cl.param1), double(cl.param2), double(cl.param3), double(cl.param4),
                double(cl.param5), double(cl.param6), double(cl.param7), cl.command, cl.target_system,
                cl.target_component, cl.confirmation);
  } else if (decode(f, ack)) {
    std::printf("\"command\":%u,\"result\":%u,\"progress\":%u,\"result_param2\":%" PRId32 ","
                "\"target_system\":%u,\"target_component\":%u",
                ack.command, ack.result, ack.progress, ack.result_param2, ack.target_system,
                ack.target_component);
  } else if (decode(f, st)) {
    std::printf("\"severity\":%u,\"text\":", st.severity);
    printJsonText(st.text, kStatusTextLength);
    std::printf(",\"id\":%u,\"chunk_seq\":%u", st.id, st.chunk_seq);
  } else if (decode(f, rr)) {
    std::printf("\"param_index\":%d,\"target_system\":%u,\"target_component\":%u,\"param_id\":",
                rr.param_index, rr.target_system, rr.target_component);
    printJsonText(rr.param_id, kParamIdLength);
  } else if (decode(f, rl)) {
    std::printf("\"target_system\":%u,\"target_component\":%u", rl.target_system, rl.target_component);
  } else if (decode(f, pv)) {
    std::printf("\"param_value\":%.9g,\"param_count\":%u,\"param_index\":%u,\"param_id\":",
                double(pv.param_value), pv.param_count, pv.param_index);
    printJsonText(pv.param_id, kParamIdLength);
    std::printf(",\"param_type\":%u", pv.param_type);
  } else if (decode(f, ps)) {
    std::printf("\"param_value\":%.9g,\"target_system\":%u,\"target_component\":%u,\"param_id\":",
                double(ps.param_value), ps.target_system, ps.target_component);
    printJsonText(ps.param_id, kParamIdLength);
    std::printf(",\"param_type\":%u", ps.param_type);
  } else if (decode(f, ts)) {
    std::printf("\"tc1\":\"%" PRId64 "\",\"ts1\":\"%" PRId64 "\",\"target_system\":%u,\"target_component\":%u",
                ts.tc1, ts.ts1, ts.target_system, ts.target_component);
  } else if (decode(f, tm)) {
    std::printf("\"time_usec\":\"%" PRIu64 "\",\"tick\":%" PRIu32, tm.time_usec, tm.tick);
    const struct { const char* name; const float* v; } arrays[] = {
        {"x", tm.x}, {"y", tm.y}, {"z", tm.z}, {"poi_u", tm.poi_u}, {"poi_v", tm.poi_v}};
    for (const auto& a : arrays) {
      std::printf(",\"%s\":", a.name);
      printFloats(a.v, kTelemetryPlanPoints);
    }
    const struct { const char* name; float v; } scalars[] = {
        {"plan_dt", tm.plan_dt}, {"feedback_us", tm.feedback_us}, {"prepare_us", tm.prepare_us},
        {"total_us", tm.total_us}};
    for (const auto& s : scalars) {
      std::printf(",\"%s\":", s.name);
      printFloat(s.v);
    }
    std::printf(",\"fallback_reasons\":%u,\"qp_iterations\":%u,\"operator_mode\":%u,\"source\":%u,"
                "\"solver_status\":%u,\"solver_layer\":%u,\"plan_points\":%u",
                tm.fallback_reasons, tm.qp_iterations, tm.operator_mode, tm.source, tm.solver_status,
                tm.solver_layer, tm.plan_points);
  } else if (decode(f, tj)) {
    const struct { const char* name; const float* v; } arrays[] = {
        {"x", tj.x}, {"y", tj.y}, {"z", tj.z}, {"heading", tj.heading}};
    for (std::size_t i = 0; i < sizeof arrays / sizeof arrays[0]; ++i) {
      std::printf("%s\"%s\":", i ? "," : "", arrays[i].name);
      printFloats(arrays[i].v, kTrajectoryPoints);
    }
    const struct { const char* name; float v; } scalars[] = {
        {"speed", tj.speed}, {"radius", tj.radius}, {"laps", tj.laps}};
    for (const auto& s : scalars) {
      std::printf(",\"%s\":", s.name);
      printFloat(s.v);
    }
    std::printf(",\"target_system\":%u,\"target_component\":%u,\"kind\":%u,\"count\":%u,"
                "\"yaw_mode\":%u",
                tj.target_system, tj.target_component, tj.kind, tj.count, tj.yaw_mode);
  }
  std::printf("}}\n");
}

}  // namespace

int main(int argc, char** argv) {
  if (argc == 2 && std::strcmp(argv[1], "info") == 0) {
    // Every id of the 24-bit space: what the parser accepts, without a second list to drift.
    std::printf("[");
    int printed = 0;
    for (std::uint32_t id = 0; id <= 0xFFFFFFu; ++id) {
      const MessageInfo* info = findMessage(id);
      if (info == nullptr) continue;
      std::printf("%s{\"id\":%" PRIu32 ",\"crc_extra\":%u,\"min_length\":%u,\"max_length\":%u}",
                  printed++ ? "," : "", info->id, info->crc_extra, info->min_length, info->max_length);
    }
    std::printf("]\n");
    return 0;
  }
  const bool encode_ids = argc == 5 && std::strcmp(argv[1], "encode") == 0;
  if (argc != 3 && !encode_ids) {
    std::fprintf(stderr, "usage: %s encode FILE [SYSID COMPID] | decode FILE | info\n", argv[0]);
    return 2;
  }
  if (std::strcmp(argv[1], "encode") == 0) {
    const int sysid = encode_ids ? std::atoi(argv[3]) : 42;
    const int compid = encode_ids ? std::atoi(argv[4]) : 191;
    if (sysid < 0 || sysid > 255 || compid < 0 || compid > 255) return 2;
    Encoder enc(static_cast<std::uint8_t>(sysid), static_cast<std::uint8_t>(compid));
    std::vector<std::uint8_t> out;
    std::uint8_t buf[kMaxFrameLength];
    auto add = [&](std::size_t n) { out.insert(out.end(), buf, buf + n); };
    add(enc.encode(refHeartbeat(), buf, sizeof buf));
    add(enc.encode(refOdometry(), buf, sizeof buf));
    add(enc.encode(refSetAttitudeTarget(), buf, sizeof buf));
    add(enc.encode(refPoi(), buf, sizeof buf));
    add(enc.encode(refPositionTarget(), buf, sizeof buf));
    add(enc.encode(refCommandLong(), buf, sizeof buf));
    add(enc.encode(refCommandAckFull(), buf, sizeof buf));
    add(enc.encode(refCommandAckBase(), buf, sizeof buf));
    add(enc.encode(refStatusTextFull(), buf, sizeof buf));
    add(enc.encode(refStatusTextShort(), buf, sizeof buf));
    add(enc.encode(refParamRequestReadByName(), buf, sizeof buf));
    add(enc.encode(refParamRequestReadByIndex(), buf, sizeof buf));
    add(enc.encode(refParamRequestList(), buf, sizeof buf));
    add(enc.encode(refParamValueFull(), buf, sizeof buf));
    add(enc.encode(refParamValueShort(), buf, sizeof buf));
    add(enc.encode(refParamSet(), buf, sizeof buf));
    add(enc.encode(refTelemetryFull(), buf, sizeof buf));
    add(enc.encode(refTelemetryNoPlan(), buf, sizeof buf));
    add(enc.encode(refTrajectoryCircle(), buf, sizeof buf));
    add(enc.encode(refTrajectoryWaypoints(), buf, sizeof buf));
    add(enc.encode(refTrajectoryCircleFacing(), buf, sizeof buf));
    add(enc.encode(refTimesyncRequest(), buf, sizeof buf));
    add(enc.encode(refTimesyncAnswer(), buf, sizeof buf));
    std::FILE* f = std::fopen(argv[2], "wb");
    if (!f || std::fwrite(out.data(), 1, out.size(), f) != out.size()) return 1;
    std::fclose(f);
    return 0;
  }
  if (std::strcmp(argv[1], "decode") == 0) {
    std::FILE* f = std::fopen(argv[2], "rb");
    if (!f) return 1;
    std::vector<std::uint8_t> in;
    std::uint8_t buf[4096];
    std::size_t n;
    while ((n = std::fread(buf, 1, sizeof buf, f)) > 0) in.insert(in.end(), buf, buf + n);
    std::fclose(f);
    Parser parser;
    int frames = 0;
    parser.parse(in.data(), in.size(), [&](const Frame& fr) {
      print(fr);
      ++frames;
    });
    const ParserStats& s = parser.stats();
    std::fprintf(stderr, "frames=%d crc_errors=%u unknown_ids=%u\n", frames, s.crc_errors, s.unknown_ids);
    return 0;
  }
  return 2;
}
