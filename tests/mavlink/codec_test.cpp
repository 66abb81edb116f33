// MAVLink v2 codec: CRC, CRC_EXTRA, framing, truncation and the streaming parser.
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <random>
#include <vector>

#include "hal/linux/mavlink/frame.hpp"
#include "tests/support/allocation_counter.hpp"

namespace pampc {
namespace mavlink {
namespace {

template <class Msg>
std::vector<std::uint8_t> encodeOne(Encoder& enc, const Msg& msg) {
  std::vector<std::uint8_t> out(kMaxFrameLength);
  out.resize(enc.encode(msg, out.data(), out.size()));
  return out;
}

std::vector<Frame> parseAll(Parser& parser, const std::vector<std::uint8_t>& bytes) {
  std::vector<Frame> frames;
  parser.parse(bytes.data(), bytes.size(), [&](const Frame& f) { frames.push_back(f); });
  return frames;
}

Odometry randomOdometry(std::mt19937& rng) {
  std::uniform_real_distribution<float> u(-10.0f, 10.0f);
  Odometry m;
  m.time_usec = (static_cast<std::uint64_t>(rng()) << 32) | rng();
  m.x = u(rng); m.y = u(rng); m.z = u(rng);
  for (float& q : m.q) q = u(rng);
  m.vx = u(rng); m.vy = u(rng); m.vz = u(rng);
  m.rollspeed = u(rng); m.pitchspeed = u(rng); m.yawspeed = u(rng);
  for (float& c : m.pose_covariance) c = u(rng);
  for (float& c : m.velocity_covariance) c = u(rng);
  m.frame_id = 1; m.child_frame_id = 12;
  m.reset_counter = static_cast<std::uint8_t>(rng());
  m.estimator_type = static_cast<std::uint8_t>(rng() % 9);
  m.quality = static_cast<std::int8_t>(static_cast<int>(rng() % 102) - 1);
  return m;
}

void expectEqual(const Odometry& a, const Odometry& b) {
  EXPECT_EQ(a.time_usec, b.time_usec);
  EXPECT_EQ(a.x, b.x); EXPECT_EQ(a.y, b.y); EXPECT_EQ(a.z, b.z);
  for (int i = 0; i < 4; ++i) EXPECT_EQ(a.q[i], b.q[i]);
  EXPECT_EQ(a.vx, b.vx); EXPECT_EQ(a.vy, b.vy); EXPECT_EQ(a.vz, b.vz);
  EXPECT_EQ(a.rollspeed, b.rollspeed); EXPECT_EQ(a.pitchspeed, b.pitchspeed);
  EXPECT_EQ(a.yawspeed, b.yawspeed);
  for (int i = 0; i < 21; ++i) EXPECT_EQ(a.pose_covariance[i], b.pose_covariance[i]);
  for (int i = 0; i < 21; ++i) EXPECT_EQ(a.velocity_covariance[i], b.velocity_covariance[i]);
  EXPECT_EQ(a.frame_id, b.frame_id); EXPECT_EQ(a.child_frame_id, b.child_frame_id);
  EXPECT_EQ(a.reset_counter, b.reset_counter); EXPECT_EQ(a.estimator_type, b.estimator_type);
  EXPECT_EQ(a.quality, b.quality);
}

TEST(MavlinkCrc, MatchesTheMcrf4xxCheckValue) {
  const char* check = "123456789";
  EXPECT_EQ(crcAccumulate(reinterpret_cast<const std::uint8_t*>(check), 9, kCrcInit), 0x6F91);
}

TEST(MavlinkCrcExtra, ReproducesOfficialValuesOfMessagesOutsideOurTables) {
  // The algorithm alone, on two common.xml messages we do not use, against the official
  // MAVLINK_MSG_ID_*_CRC constants (ATTITUDE = 39, LOCAL_POSITION_NED = 185).
  constexpr MessageDef<7> attitude{"ATTITUDE", 30, {
      {"uint32_t", "time_boot_ms", 4, 0, false}, {"float", "roll", 4, 0, false},
      {"float", "pitch", 4, 0, false}, {"float", "yaw", 4, 0, false},
      {"float", "rollspeed", 4, 0, false}, {"float", "pitchspeed", 4, 0, false},
      {"float", "yawspeed", 4, 0, false}}};
  constexpr MessageDef<7> local_position{"LOCAL_POSITION_NED", 32, {
      {"uint32_t", "time_boot_ms", 4, 0, false}, {"float", "x", 4, 0, false},
      {"float", "y", 4, 0, false}, {"float", "z", 4, 0, false}, {"float", "vx", 4, 0, false},
      {"float", "vy", 4, 0, false}, {"float", "vz", 4, 0, false}}};
  EXPECT_EQ(attitude.crcExtra(), 39);
  EXPECT_EQ(local_position.crcExtra(), 185);
}

TEST(MavlinkCrcExtra, IgnoresExtensionFieldsAndCountsArrayLengths) {
  EXPECT_EQ(kSetAttitudeTargetDef.crcExtra(), 49);
  MessageDef<10> changed = kSetAttitudeTargetDef;
  changed.fields[9].count = 4;  // extension: no effect
  EXPECT_EQ(changed.crcExtra(), 49);
  changed.fields[1].count = 3;  // base array length: changes it
  EXPECT_NE(changed.crcExtra(), 49);
}

TEST(MavlinkFrame, HeaderCarriesIdsSequenceAnd24BitMessageId) {
  Encoder enc(42, 191);
  PampcPoi poi;
  poi.x = 1.0f;
  const auto a = encodeOne(enc, poi);
  const auto b = encodeOne(enc, poi);
  ASSERT_GE(a.size(), kHeaderLength + 3);
  EXPECT_EQ(a[0], 0xFD);
  EXPECT_EQ(a[2], 0);  // incompat
  EXPECT_EQ(a[3], 0);  // compat
  EXPECT_EQ(a[4], 0);
  EXPECT_EQ(b[4], 1);  // sequence counts
  EXPECT_EQ(a[5], 42);
  EXPECT_EQ(a[6], 191);
  const std::uint32_t id = a[7] | (a[8] << 8) | (a[9] << 16);
  EXPECT_EQ(id, 44100u);
  EXPECT_EQ(a.size(), kHeaderLength + a[1] + kChecksumLength);
}

TEST(MavlinkFrame, OdometryRoundTripsFieldForFieldThroughTheParser) {
  std::mt19937 rng(7);
  Encoder enc(1, 1);
  Parser parser;
  for (int k = 0; k < 200; ++k) {
    const Odometry sent = randomOdometry(rng);
    const auto frames = parseAll(parser, encodeOne(enc, sent));
    ASSERT_EQ(frames.size(), 1u);
    Odometry got;
    ASSERT_TRUE(decode(frames[0], got));
    expectEqual(sent, got);
  }
}

TEST(MavlinkFrame, TrailingZerosAreTruncatedOnTheWireAndRestoredOnDecode) {
  Encoder enc(1, 1);
  SetAttitudeTarget sp;
  sp.thrust = 0.5f;
  sp.type_mask = 0;  // last base byte zero, thrust_body zero: truncated back to the thrust field
  sp.target_system = 0;
  sp.target_component = 0;
  const auto bytes = encodeOne(enc, sp);
  EXPECT_EQ(bytes[1], 36u);  // payload ends with the last non-zero byte of thrust (offset 32..35)
  Parser parser;
  const auto frames = parseAll(parser, bytes);
  ASSERT_EQ(frames.size(), 1u);
  SetAttitudeTarget got;
  got.type_mask = 77;
  got.thrust_body[2] = 3.0f;
  ASSERT_TRUE(decode(frames[0], got));
  EXPECT_EQ(got.thrust, 0.5f);
  EXPECT_EQ(got.type_mask, 0);
  EXPECT_EQ(got.thrust_body[2], 0.0f);

  Heartbeat zero{};
  zero.type = 0; zero.autopilot = 0; zero.system_status = 0; zero.mavlink_version = 0;
  const auto hb = encodeOne(enc, zero);
  EXPECT_EQ(hb[1], 1u);  // an all-zero payload keeps its first byte
}

TEST(MavlinkParser, FindsEveryFrameInGarbageFullOfFalseStartBytes) {
  std::mt19937 rng(3);
  Encoder enc(1, 1);
  std::vector<std::uint8_t> stream;
  std::vector<Odometry> sent;
  for (int k = 0; k < 50; ++k) {
    const int garbage = static_cast<int>(rng() % 40);
    for (int i = 0; i < garbage; ++i) {
      stream.push_back((rng() % 4 == 0) ? 0xFD : static_cast<std::uint8_t>(rng()));
    }
    sent.push_back(randomOdometry(rng));
    const auto f = encodeOne(enc, sent.back());
    stream.insert(stream.end(), f.begin(), f.end());
  }
  Parser parser;
  std::vector<Frame> frames;
  for (std::uint8_t b : stream) {  // byte by byte: frames split anywhere
    parser.push(b);
    Frame f;
    while (parser.next(f)) frames.push_back(f);
  }
  ASSERT_EQ(frames.size(), sent.size());
  for (std::size_t i = 0; i < sent.size(); ++i) {
    Odometry got;
    ASSERT_TRUE(decode(frames[i], got));
    expectEqual(sent[i], got);
  }
  EXPECT_GT(parser.stats().dropped_bytes, 0u);
}

TEST(MavlinkParser, RejectsACorruptedFrameAndKeepsTheNextOne) {
  Encoder enc(1, 1);
  Heartbeat hb;
  auto bad = encodeOne(enc, hb);
  bad[kHeaderLength + 1] ^= 0x10;  // one payload bit
  const auto good = encodeOne(enc, hb);
  std::vector<std::uint8_t> stream = bad;
  stream.insert(stream.end(), good.begin(), good.end());
  Parser parser;
  const auto frames = parseAll(parser, stream);
  ASSERT_EQ(frames.size(), 1u);
  EXPECT_EQ(frames[0].seq, 1);
  EXPECT_GE(parser.stats().crc_errors, 1u);
}

TEST(MavlinkParser, RejectsUnknownMessageIdsAndSignedFrames) {
  // A well-formed frame of ATTITUDE (30): unknown to us, so its CRC cannot be checked.
  std::uint8_t payload[28] = {1};
  std::uint8_t out[kMaxFrameLength];
  const std::size_t n = encodeFrame(0, 1, 1, 30, 39, payload, sizeof payload, out, sizeof out);
  Parser parser;
  std::vector<std::uint8_t> stream(out, out + n);
  EXPECT_TRUE(parseAll(parser, stream).empty());
  EXPECT_GE(parser.stats().unknown_ids, 1u);

  // A HEARTBEAT with the signed flag and a 13-byte signature: valid CRC, still rejected.
  Encoder enc(1, 1);
  auto hb = encodeOne(enc, Heartbeat{});
  hb[2] = kIncompatFlagSigned;
  const std::size_t len = hb[1];
  std::uint16_t crc = crcAccumulate(hb.data() + 1, kHeaderLength - 1 + len, kCrcInit);
  crc = crcAccumulate(kHeartbeatDef.crcExtra(), crc);
  hb[kHeaderLength + len] = static_cast<std::uint8_t>(crc);
  hb[kHeaderLength + len + 1] = static_cast<std::uint8_t>(crc >> 8);
  hb.insert(hb.end(), kSignatureLength, 0xAB);
  Parser p2;
  EXPECT_TRUE(parseAll(p2, hb).empty());
  EXPECT_EQ(p2.stats().signed_rejected, 1u);

  // Unknown incompat flag bits: rejected.
  auto hb2 = encodeOne(enc, Heartbeat{});
  hb2[2] = 0x02;
  Parser p3;
  EXPECT_TRUE(parseAll(p3, hb2).empty());
  EXPECT_GE(p3.stats().bad_flags, 1u);
}

TEST(MavlinkParser, AcceptsALongerPayloadOfANewerMessageVersion) {
  Encoder enc(1, 1);
  std::uint8_t payload[kMaxPayload]{};
  PampcPoi poi;
  poi.x = 2.5f;
  poi.flags = kPoiFlagValid;
  const std::size_t n = pack(poi, payload);
  payload[n] = 0x55;  // one byte of a future extension field
  std::uint8_t out[kMaxFrameLength];
  const std::size_t len = encodeFrame(0, 1, 1, kPampcPoiDef.id, kPampcPoiDef.crcExtra(), payload,
                                      n + 1, out, sizeof out);
  Parser parser;
  const auto frames = parseAll(parser, std::vector<std::uint8_t>(out, out + len));
  ASSERT_EQ(frames.size(), 1u);
  PampcPoi got;
  ASSERT_TRUE(decode(frames[0], got));
  EXPECT_EQ(got.x, 2.5f);
  EXPECT_EQ(got.flags, kPoiFlagValid);
}

TEST(MavlinkParser, EncodingAndParsingAllocateNothing) {
  Encoder enc(1, 1);
  Parser parser;
  std::mt19937 rng(1);
  const Odometry m = randomOdometry(rng);
  std::uint8_t out[kMaxFrameLength];
  int frames = 0;
  test::AllocationScope scope;
  for (int k = 0; k < 100; ++k) {
    const std::size_t n = enc.encode(m, out, sizeof out);
    parser.parse(out, n, [&](const Frame&) { ++frames; });
  }
  EXPECT_EQ(scope.allocations(), 0u);
  EXPECT_EQ(frames, 100);
}

}  // namespace
}  // namespace mavlink
}  // namespace pampc
