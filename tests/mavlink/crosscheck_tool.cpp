// Helper of the node-mavlink cross-check (tests/mavlink/crosscheck.js).
//   mavlink_crosscheck_tool encode OUT.bin      writes our frames of the reference messages
//   mavlink_crosscheck_tool decode IN.bin       parses frames (node-mavlink's) and prints every
//                                               field as JSON lines, for the script to compare
// The reference messages (values) are fixed here and repeated in crosscheck.js; the script
// checks what node decodes against its own copy, field by field.
#include <cinttypes>
#include <cmath>
#include <cstdio>
#include <cstring>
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

void printFloats(const float* v, int n) {
  std::printf("[");
  for (int i = 0; i < n; ++i) std::printf("%s%.9g", i ? "," : "", double(v[i]));
  std::printf("]");
}

void print(const Frame& f) {
  std::printf("{\"msgid\":%" PRIu32 ",\"sysid\":%u,\"compid\":%u,\"seq\":%u,\"fields\":{", f.msgid,
              f.sysid, f.compid, f.seq);
  Heartbeat hb; Odometry od; SetAttitudeTarget sp; PampcPoi poi;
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
  }
  std::printf("}}\n");
}

}  // namespace

int main(int argc, char** argv) {
  if (argc != 3) {
    std::fprintf(stderr, "usage: %s encode|decode FILE\n", argv[0]);
    return 2;
  }
  if (std::strcmp(argv[1], "encode") == 0) {
    Encoder enc(42, 191);
    std::vector<std::uint8_t> out;
    std::uint8_t buf[kMaxFrameLength];
    auto add = [&](std::size_t n) { out.insert(out.end(), buf, buf + n); };
    add(enc.encode(refHeartbeat(), buf, sizeof buf));
    add(enc.encode(refOdometry(), buf, sizeof buf));
    add(enc.encode(refSetAttitudeTarget(), buf, sizeof buf));
    add(enc.encode(refPoi(), buf, sizeof buf));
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
