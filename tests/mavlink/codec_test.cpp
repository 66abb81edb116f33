// MAVLink v2 codec: CRC, CRC_EXTRA, framing, truncation and the streaming parser.
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <random>
#include <utility>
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

// ---- The operator link (issue 13): SET_POSITION_TARGET_LOCAL_NED, COMMAND_LONG, COMMAND_ACK,
// STATUSTEXT. Official values: mavlink/mavlink's generated C headers (MAVLINK_MSG_ID_*_CRC,
// *_MIN_LEN, *_LEN and the field offsets of MAVLINK_MESSAGE_INFO_*).

TEST(MavlinkCrcExtra, OperatorLinkMessagesHaveTheOfficialValuesAndLengths) {
  struct Expected { std::uint32_t id; std::uint8_t crc, min_len, max_len; };
  const Expected expected[] = {{84, 143, 53, 53}, {76, 152, 33, 33}, {77, 143, 3, 10}, {253, 83, 51, 54}};
  for (const Expected& e : expected) {
    SCOPED_TRACE(e.id);
    const MessageInfo* info = findMessage(e.id);
    ASSERT_NE(info, nullptr);
    EXPECT_EQ(info->crc_extra, e.crc);
    EXPECT_EQ(info->min_length, e.min_len);
    EXPECT_EQ(info->max_length, e.max_len);
  }
  EXPECT_EQ(kSetPositionTargetLocalNedDef.crcExtra(), 143);
  EXPECT_EQ(kCommandLongDef.crcExtra(), 152);
  EXPECT_EQ(kCommandAckDef.crcExtra(), 143);
  EXPECT_EQ(kStatusTextDef.crcExtra(), 83);
}

TEST(MavlinkCrcExtra, CharArraysEnterAsCharWithTheirLength) {
  MessageDef<4> changed = kStatusTextDef;
  changed.fields[1].type = "uint8_t";  // the same bytes, another type name: another CRC_EXTRA
  EXPECT_NE(changed.crcExtra(), 83);
  changed = kStatusTextDef;
  changed.fields[1].count = 49;
  EXPECT_NE(changed.crcExtra(), 83);
  changed = kStatusTextDef;
  changed.fields[3].name = "chunk";  // extension: no effect
  EXPECT_EQ(changed.crcExtra(), 83);
}

TEST(MavlinkFrame, OperatorLinkFieldsSitAtTheOfficialOffsets) {
  std::uint8_t p[kMaxPayload]{};
  SetPositionTargetLocalNed pt;
  pt.time_boot_ms = 0x01020304u;
  pt.yaw_rate = 1.0f;  // 0x3F800000
  pt.type_mask = 0xABCD;
  pt.target_system = 0x11; pt.target_component = 0x22; pt.coordinate_frame = 0x33;
  ASSERT_EQ(pack(pt, p), 53u);
  EXPECT_EQ(p[0], 0x04); EXPECT_EQ(p[3], 0x01);
  EXPECT_EQ(p[47], 0x3F);  // yaw_rate at 44..47
  EXPECT_EQ(p[48], 0xCD); EXPECT_EQ(p[49], 0xAB);
  EXPECT_EQ(p[50], 0x11); EXPECT_EQ(p[51], 0x22); EXPECT_EQ(p[52], 0x33);

  std::memset(p, 0, sizeof p);
  CommandLong cl;
  cl.param7 = -2.0f;  // 0xC0000000
  cl.command = 0x0116; cl.target_system = 7; cl.target_component = 8; cl.confirmation = 9;
  ASSERT_EQ(pack(cl, p), 33u);
  EXPECT_EQ(p[27], 0xC0);  // param7 at 24..27
  EXPECT_EQ(p[28], 0x16); EXPECT_EQ(p[29], 0x01);
  EXPECT_EQ(p[30], 7); EXPECT_EQ(p[31], 8); EXPECT_EQ(p[32], 9);

  std::memset(p, 0, sizeof p);
  CommandAck ack;
  ack.command = 0x1234; ack.result = 4; ack.progress = 99; ack.result_param2 = -2;
  ack.target_system = 5; ack.target_component = 6;
  ASSERT_EQ(pack(ack, p), 10u);
  EXPECT_EQ(p[0], 0x34); EXPECT_EQ(p[1], 0x12); EXPECT_EQ(p[2], 4); EXPECT_EQ(p[3], 99);
  EXPECT_EQ(p[4], 0xFE); EXPECT_EQ(p[7], 0xFF);  // int32 -2, little-endian, at 4..7
  EXPECT_EQ(p[8], 5); EXPECT_EQ(p[9], 6);

  std::memset(p, 0, sizeof p);
  StatusText st;
  st.severity = 2;
  ASSERT_EQ(setStatusText(st, "AB"), 2u);
  st.id = 0x0102; st.chunk_seq = 3;
  ASSERT_EQ(pack(st, p), 54u);
  EXPECT_EQ(p[0], 2); EXPECT_EQ(p[1], 'A'); EXPECT_EQ(p[2], 'B'); EXPECT_EQ(p[3], 0);
  EXPECT_EQ(p[51], 0x02); EXPECT_EQ(p[52], 0x01); EXPECT_EQ(p[53], 3);
}

TEST(MavlinkFrame, PositionTargetAndCommandLongRoundTripThroughTheParser) {
  std::mt19937 rng(13);
  std::uniform_real_distribution<float> u(-100.0f, 100.0f);
  Encoder enc(255, 190);
  Parser parser;
  for (int k = 0; k < 100; ++k) {
    SetPositionTargetLocalNed pt;
    pt.time_boot_ms = rng();
    pt.x = u(rng); pt.y = u(rng); pt.z = u(rng);
    pt.vx = u(rng); pt.vy = u(rng); pt.vz = u(rng);
    pt.afx = u(rng); pt.afy = u(rng); pt.afz = u(rng);
    pt.yaw = u(rng); pt.yaw_rate = u(rng);
    pt.type_mask = static_cast<std::uint16_t>(rng());
    pt.target_system = static_cast<std::uint8_t>(rng());
    pt.target_component = static_cast<std::uint8_t>(rng());
    pt.coordinate_frame = static_cast<std::uint8_t>(rng());
    CommandLong cl;
    cl.param1 = u(rng); cl.param2 = u(rng); cl.param3 = u(rng); cl.param4 = u(rng);
    cl.param5 = u(rng); cl.param6 = u(rng); cl.param7 = u(rng);
    cl.command = static_cast<std::uint16_t>(rng());
    cl.target_system = static_cast<std::uint8_t>(rng());
    cl.target_component = static_cast<std::uint8_t>(rng());
    cl.confirmation = static_cast<std::uint8_t>(rng());

    auto bytes = encodeOne(enc, pt);
    const auto more = encodeOne(enc, cl);
    bytes.insert(bytes.end(), more.begin(), more.end());
    const auto frames = parseAll(parser, bytes);
    ASSERT_EQ(frames.size(), 2u);
    EXPECT_EQ(frames[0].sysid, 255);
    EXPECT_EQ(frames[0].compid, 190);
    SetPositionTargetLocalNed pt2;
    CommandLong cl2;
    EXPECT_FALSE(decode(frames[0], cl2));
    ASSERT_TRUE(decode(frames[0], pt2));
    ASSERT_TRUE(decode(frames[1], cl2));
    EXPECT_EQ(pt2.time_boot_ms, pt.time_boot_ms);
    EXPECT_EQ(pt2.x, pt.x); EXPECT_EQ(pt2.y, pt.y); EXPECT_EQ(pt2.z, pt.z);
    EXPECT_EQ(pt2.vx, pt.vx); EXPECT_EQ(pt2.vy, pt.vy); EXPECT_EQ(pt2.vz, pt.vz);
    EXPECT_EQ(pt2.afx, pt.afx); EXPECT_EQ(pt2.afy, pt.afy); EXPECT_EQ(pt2.afz, pt.afz);
    EXPECT_EQ(pt2.yaw, pt.yaw); EXPECT_EQ(pt2.yaw_rate, pt.yaw_rate);
    EXPECT_EQ(pt2.type_mask, pt.type_mask);
    EXPECT_EQ(pt2.target_system, pt.target_system);
    EXPECT_EQ(pt2.target_component, pt.target_component);
    EXPECT_EQ(pt2.coordinate_frame, pt.coordinate_frame);
    EXPECT_EQ(cl2.param1, cl.param1); EXPECT_EQ(cl2.param2, cl.param2);
    EXPECT_EQ(cl2.param3, cl.param3); EXPECT_EQ(cl2.param4, cl.param4);
    EXPECT_EQ(cl2.param5, cl.param5); EXPECT_EQ(cl2.param6, cl.param6);
    EXPECT_EQ(cl2.param7, cl.param7);
    EXPECT_EQ(cl2.command, cl.command);
    EXPECT_EQ(cl2.target_system, cl.target_system);
    EXPECT_EQ(cl2.target_component, cl.target_component);
    EXPECT_EQ(cl2.confirmation, cl.confirmation);
  }
  EXPECT_EQ(parser.stats().crc_errors, 0u);
}

TEST(MavlinkFrame, CommandAckExtensionsRoundTripAndTruncateAway) {
  Encoder enc(1, 191);
  Parser parser;
  CommandAck full;
  full.command = kMavCmdNavTakeoff;
  full.result = kMavResultInProgress;
  full.progress = 40;
  full.result_param2 = -123456;
  full.target_system = 255;
  full.target_component = 190;
  const auto a = encodeOne(enc, full);
  EXPECT_EQ(a[1], 10u);  // nothing to truncate: target_component is the last byte
  auto frames = parseAll(parser, a);
  ASSERT_EQ(frames.size(), 1u);
  CommandAck got;
  ASSERT_TRUE(decode(frames[0], got));
  EXPECT_EQ(got.command, kMavCmdNavTakeoff);
  EXPECT_EQ(got.result, kMavResultInProgress);
  EXPECT_EQ(got.progress, 40);
  EXPECT_EQ(got.result_param2, -123456);
  EXPECT_EQ(got.target_system, 255);
  EXPECT_EQ(got.target_component, 190);

  // Base fields only, result ACCEPTED (0): everything after the command's low byte is zero.
  CommandAck base;
  base.command = kMavCmdNavTakeoff;
  base.result = kMavResultAccepted;
  const auto b = encodeOne(enc, base);
  EXPECT_EQ(b[1], 1u);  // shorter than the base length (3): legal in v2, zero-extended
  frames = parseAll(parser, b);
  ASSERT_EQ(frames.size(), 1u);
  EXPECT_EQ(frames[0].wire_length, 1u);
  ASSERT_TRUE(decode(frames[0], got));  // got still holds the full ack: every field is overwritten
  EXPECT_EQ(got.command, kMavCmdNavTakeoff);
  EXPECT_EQ(got.result, kMavResultAccepted);
  EXPECT_EQ(got.progress, 0);
  EXPECT_EQ(got.result_param2, 0);
  EXPECT_EQ(got.target_system, 0);
  EXPECT_EQ(got.target_component, 0);

  // A sender without the extensions (3-byte payload, as MAVLink v1 defined the message).
  std::uint8_t payload[3] = {21, 0, kMavResultDenied};
  std::uint8_t out[kMaxFrameLength];
  const std::size_t n = encodeFrame(0, 1, 1, 77, 143, payload, sizeof payload, out, sizeof out);
  frames = parseAll(parser, std::vector<std::uint8_t>(out, out + n));
  ASSERT_EQ(frames.size(), 1u);
  ASSERT_TRUE(decode(frames[0], got));
  EXPECT_EQ(got.command, kMavCmdNavLand);
  EXPECT_EQ(got.result, kMavResultDenied);
  EXPECT_EQ(got.progress, 0);
}

TEST(MavlinkFrame, StatusTextKeepsAFullTextAndTruncatesAShortOne) {
  Encoder enc(1, 191);
  Parser parser;
  const char* fifty = "01234567890123456789012345678901234567890123456789";
  const char* longer = "01234567890123456789012345678901234567890123456789-cut";
  StatusText full;
  full.severity = kMavSeverityWarning;
  EXPECT_EQ(setStatusText(full, longer), kStatusTextLength);  // cut at 50
  EXPECT_EQ(std::memcmp(full.text, fifty, 50), 0);
  EXPECT_EQ(statusTextLength(full), 50u);
  full.id = 0x1234;
  full.chunk_seq = 2;
  auto frames = parseAll(parser, encodeOne(enc, full));
  ASSERT_EQ(frames.size(), 1u);
  EXPECT_EQ(frames[0].wire_length, 54u);
  StatusText got;
  ASSERT_TRUE(decode(frames[0], got));
  EXPECT_EQ(got.severity, kMavSeverityWarning);
  EXPECT_EQ(std::memcmp(got.text, fifty, 50), 0);  // no terminating NUL on the wire
  EXPECT_EQ(got.id, 0x1234);
  EXPECT_EQ(got.chunk_seq, 2);

  StatusText shortText;
  shortText.severity = kMavSeverityInfo;
  EXPECT_EQ(setStatusText(shortText, "hover goal accepted"), 19u);
  const auto bytes = encodeOne(enc, shortText);
  EXPECT_EQ(bytes[1], 1u + 19u);  // severity + the text; the NUL padding and extensions truncated
  frames = parseAll(parser, bytes);
  ASSERT_EQ(frames.size(), 1u);
  ASSERT_TRUE(decode(frames[0], got));  // over the full text: restored NULs, zero extensions
  EXPECT_EQ(got.severity, kMavSeverityInfo);
  EXPECT_EQ(statusTextLength(got), 19u);
  EXPECT_STREQ(got.text, "hover goal accepted");
  for (std::size_t i = 19; i < kStatusTextLength; ++i) EXPECT_EQ(got.text[i], '\0');
  EXPECT_EQ(got.id, 0);
  EXPECT_EQ(got.chunk_seq, 0);

  EXPECT_EQ(setStatusText(shortText, nullptr), 0u);
  EXPECT_EQ(statusTextLength(shortText), 0u);
}

TEST(MavlinkParser, FindsOperatorLinkFramesAmongTheOthersInOneStream) {
  Encoder enc(1, 1);
  std::vector<std::uint8_t> stream;
  auto add = [&](const std::vector<std::uint8_t>& f) { stream.insert(stream.end(), f.begin(), f.end()); };
  add(encodeOne(enc, Heartbeat{}));
  add(encodeOne(enc, SetPositionTargetLocalNed{}));
  stream.push_back(0xFD);  // a false start byte
  add(encodeOne(enc, CommandLong{}));
  add(encodeOne(enc, CommandAck{}));
  add(encodeOne(enc, StatusText{}));
  add(encodeOne(enc, PampcPoi{}));
  Parser parser;
  const auto frames = parseAll(parser, stream);
  ASSERT_EQ(frames.size(), 6u);
  const std::uint32_t ids[] = {0, 84, 76, 77, 253, 44100};
  for (std::size_t i = 0; i < 6; ++i) EXPECT_EQ(frames[i].msgid, ids[i]);
}

// ---- The parameter protocol: PARAM_REQUEST_READ, PARAM_REQUEST_LIST, PARAM_VALUE, PARAM_SET.
// Official values: mavlink/mavlink's generated C headers (MAVLINK_MSG_ID_*_CRC, *_LEN, *_MIN_LEN
// and the offsets of MAVLINK_MESSAGE_INFO_*).

TEST(MavlinkCrcExtra, ParameterMessagesHaveTheOfficialValuesAndLengths) {
  struct Expected { std::uint32_t id; std::uint8_t crc, min_len, max_len; };
  const Expected expected[] = {{20, 214, 20, 20}, {21, 159, 2, 2}, {22, 220, 25, 25}, {23, 168, 23, 23}};
  for (const Expected& e : expected) {
    SCOPED_TRACE(e.id);
    const MessageInfo* info = findMessage(e.id);
    ASSERT_NE(info, nullptr);
    EXPECT_EQ(info->crc_extra, e.crc);
    EXPECT_EQ(info->min_length, e.min_len);
    EXPECT_EQ(info->max_length, e.max_len);
  }
  EXPECT_EQ(kParamRequestReadDef.crcExtra(), 214);
  EXPECT_EQ(kParamRequestListDef.crcExtra(), 159);
  EXPECT_EQ(kParamValueDef.crcExtra(), 220);
  EXPECT_EQ(kParamSetDef.crcExtra(), 168);
  // param_id enters as "char" with its length 16: another type name or length is another value.
  MessageDef<5> changed = kParamValueDef;
  changed.fields[3].type = "uint8_t";
  EXPECT_NE(changed.crcExtra(), 220);
  changed = kParamValueDef;
  changed.fields[3].count = 15;
  EXPECT_NE(changed.crcExtra(), 220);
  EXPECT_EQ(kMavParamTypeUint8, 1);
  EXPECT_EQ(kMavParamTypeInt32, 6);
  EXPECT_EQ(kMavParamTypeReal32, 9);
  EXPECT_EQ(kMavParamTypeReal64, 10);
}

TEST(MavlinkFrame, ParameterFieldsSitAtTheOfficialOffsets) {
  std::uint8_t p[kMaxPayload]{};
  ParamRequestRead rr;
  rr.param_index = -2;  // 0xFFFE
  rr.target_system = 0x11; rr.target_component = 0x22;
  ASSERT_EQ(setParamId(rr.param_id, "AB"), 2u);
  ASSERT_EQ(pack(rr, p), 20u);
  EXPECT_EQ(p[0], 0xFE); EXPECT_EQ(p[1], 0xFF);  // int16 at 0..1
  EXPECT_EQ(p[2], 0x11); EXPECT_EQ(p[3], 0x22);
  EXPECT_EQ(p[4], 'A'); EXPECT_EQ(p[5], 'B'); EXPECT_EQ(p[6], 0);  // param_id at 4..19

  std::memset(p, 0, sizeof p);
  ParamRequestList rl;
  rl.target_system = 0x33; rl.target_component = 0x44;
  ASSERT_EQ(pack(rl, p), 2u);
  EXPECT_EQ(p[0], 0x33); EXPECT_EQ(p[1], 0x44);

  std::memset(p, 0, sizeof p);
  ParamValue pv;
  pv.param_value = -2.0f;  // 0xC0000000
  pv.param_count = 0x0102; pv.param_index = 0x0304;
  ASSERT_EQ(setParamId(pv.param_id, "XY"), 2u);
  pv.param_type = kMavParamTypeInt32;
  ASSERT_EQ(pack(pv, p), 25u);
  EXPECT_EQ(p[3], 0xC0);
  EXPECT_EQ(p[4], 0x02); EXPECT_EQ(p[5], 0x01);  // param_count at 4..5
  EXPECT_EQ(p[6], 0x04); EXPECT_EQ(p[7], 0x03);  // param_index at 6..7
  EXPECT_EQ(p[8], 'X'); EXPECT_EQ(p[9], 'Y'); EXPECT_EQ(p[10], 0);  // param_id at 8..23
  EXPECT_EQ(p[24], kMavParamTypeInt32);

  std::memset(p, 0, sizeof p);
  ParamSet ps;
  ps.param_value = 1.0f;  // 0x3F800000
  ps.target_system = 5; ps.target_component = 6;
  ASSERT_EQ(setParamId(ps.param_id, "Q"), 1u);
  ps.param_type = kMavParamTypeUint8;
  ASSERT_EQ(pack(ps, p), 23u);
  EXPECT_EQ(p[3], 0x3F);
  EXPECT_EQ(p[4], 5); EXPECT_EQ(p[5], 6);
  EXPECT_EQ(p[6], 'Q'); EXPECT_EQ(p[7], 0);  // param_id at 6..21
  EXPECT_EQ(p[22], kMavParamTypeUint8);
}

TEST(MavlinkFrame, ParamIdHelpersHandleFullShortAndTooLongNames) {
  char id[kParamIdLength];
  std::memset(id, 'x', sizeof id);
  EXPECT_EQ(setParamId(id, "MPC_THR_HOVER"), 13u);
  EXPECT_EQ(std::memcmp(id, "MPC_THR_HOVER", 13), 0);
  for (std::size_t i = 13; i < kParamIdLength; ++i) EXPECT_EQ(id[i], '\0');  // NUL-padded
  EXPECT_EQ(paramIdLength(id), 13u);
  EXPECT_TRUE(paramIdEquals(id, "MPC_THR_HOVER"));
  EXPECT_FALSE(paramIdEquals(id, "MPC_THR_HOVE"));
  EXPECT_FALSE(paramIdEquals(id, "MPC_THR_HOVER2"));
  EXPECT_FALSE(paramIdEquals(id, ""));

  // Exactly 16 bytes: all of id, no NUL.
  const char* sixteen = "PAMPC_MAX_THRUST";
  ASSERT_EQ(std::strlen(sixteen), kParamIdLength);
  EXPECT_EQ(setParamId(id, sixteen), 16u);
  EXPECT_EQ(std::memcmp(id, sixteen, 16), 0);
  EXPECT_EQ(paramIdLength(id), 16u);
  EXPECT_TRUE(paramIdEquals(id, sixteen));
  EXPECT_FALSE(paramIdEquals(id, "PAMPC_MAX_THRUST_"));  // one more byte: not the same name
  EXPECT_FALSE(paramIdEquals(id, "PAMPC_MAX_THRUS"));

  // 17 bytes: refused, not cut to a 16-byte name that could be another parameter.
  EXPECT_EQ(setParamId(id, "PAMPC_MAX_THRUST2"), 0u);
  for (std::size_t i = 0; i < kParamIdLength; ++i) EXPECT_EQ(id[i], '\0');
  EXPECT_EQ(paramIdLength(id), 0u);
  EXPECT_FALSE(paramIdEquals(id, "PAMPC_MAX_THRUST"));
  EXPECT_TRUE(paramIdEquals(id, ""));
  EXPECT_EQ(setParamId(id, "a name much longer than sixteen bytes"), 0u);
  EXPECT_EQ(paramIdLength(id), 0u);

  EXPECT_EQ(setParamId(id, "A"), 1u);
  EXPECT_EQ(setParamId(id, nullptr), 0u);
  EXPECT_EQ(paramIdLength(id), 0u);
  EXPECT_TRUE(paramIdEquals(id, nullptr));
  EXPECT_EQ(setParamId(id, ""), 0u);
  EXPECT_TRUE(paramIdEquals(id, ""));
}

TEST(MavlinkFrame, ParameterMessagesRoundTripThroughTheParser) {
  std::mt19937 rng(23);
  std::uniform_real_distribution<float> u(-1000.0f, 1000.0f);
  const char* names[] = {"", "A", "MPC_THR_HOVER", "PAMPC_HOVER_THR", "PAMPC_MAX_THRUST"};  // 0..16 bytes
  Encoder enc(255, 190);
  Parser parser;
  for (int k = 0; k < 100; ++k) {
    const char* name = names[k % 5];
    ParamRequestRead rr;
    rr.param_index = static_cast<std::int16_t>(rng());
    rr.target_system = static_cast<std::uint8_t>(rng());
    rr.target_component = static_cast<std::uint8_t>(rng());
    setParamId(rr.param_id, name);
    ParamRequestList rl;
    rl.target_system = static_cast<std::uint8_t>(rng());
    rl.target_component = static_cast<std::uint8_t>(rng());
    ParamValue pv;
    pv.param_value = u(rng);
    pv.param_count = static_cast<std::uint16_t>(rng());
    pv.param_index = static_cast<std::uint16_t>(rng());
    setParamId(pv.param_id, name);
    pv.param_type = static_cast<std::uint8_t>(1 + rng() % 10);
    ParamSet ps;
    ps.param_value = u(rng);
    ps.target_system = static_cast<std::uint8_t>(rng());
    ps.target_component = static_cast<std::uint8_t>(rng());
    setParamId(ps.param_id, name);
    ps.param_type = static_cast<std::uint8_t>(1 + rng() % 10);

    auto bytes = encodeOne(enc, rr);
    for (const auto& f : {encodeOne(enc, rl), encodeOne(enc, pv), encodeOne(enc, ps)}) {
      bytes.insert(bytes.end(), f.begin(), f.end());
    }
    const auto frames = parseAll(parser, bytes);
    ASSERT_EQ(frames.size(), 4u);
    EXPECT_EQ(frames[0].sysid, 255);
    EXPECT_EQ(frames[0].compid, 190);
    ParamRequestRead rr2;
    ParamRequestList rl2;
    ParamValue pv2;
    ParamSet ps2;
    std::memset(rr2.param_id, 'x', kParamIdLength);  // decode overwrites every byte
    std::memset(pv2.param_id, 'x', kParamIdLength);
    std::memset(ps2.param_id, 'x', kParamIdLength);
    EXPECT_FALSE(decode(frames[0], pv2));
    ASSERT_TRUE(decode(frames[0], rr2));
    ASSERT_TRUE(decode(frames[1], rl2));
    ASSERT_TRUE(decode(frames[2], pv2));
    ASSERT_TRUE(decode(frames[3], ps2));
    EXPECT_EQ(rr2.param_index, rr.param_index);
    EXPECT_EQ(rr2.target_system, rr.target_system);
    EXPECT_EQ(rr2.target_component, rr.target_component);
    EXPECT_EQ(std::memcmp(rr2.param_id, rr.param_id, kParamIdLength), 0);
    EXPECT_TRUE(paramIdEquals(rr2.param_id, name));
    EXPECT_EQ(rl2.target_system, rl.target_system);
    EXPECT_EQ(rl2.target_component, rl.target_component);
    EXPECT_EQ(pv2.param_value, pv.param_value);
    EXPECT_EQ(pv2.param_count, pv.param_count);
    EXPECT_EQ(pv2.param_index, pv.param_index);
    EXPECT_EQ(std::memcmp(pv2.param_id, pv.param_id, kParamIdLength), 0);
    EXPECT_TRUE(paramIdEquals(pv2.param_id, name));
    EXPECT_EQ(pv2.param_type, pv.param_type);
    EXPECT_EQ(ps2.param_value, ps.param_value);
    EXPECT_EQ(ps2.target_system, ps.target_system);
    EXPECT_EQ(ps2.target_component, ps.target_component);
    EXPECT_EQ(std::memcmp(ps2.param_id, ps.param_id, kParamIdLength), 0);
    EXPECT_TRUE(paramIdEquals(ps2.param_id, name));
    EXPECT_EQ(ps2.param_type, ps.param_type);
  }
  EXPECT_EQ(parser.stats().crc_errors, 0u);
}

TEST(MavlinkFrame, ParamIdOfSixteenBytesTravelsWithoutANul) {
  Encoder enc(1, 1);
  Parser parser;
  ParamValue pv;
  pv.param_value = 19.62f;
  pv.param_count = 42;
  pv.param_index = 7;
  ASSERT_EQ(setParamId(pv.param_id, "PAMPC_MAX_THRUST"), 16u);
  pv.param_type = kMavParamTypeReal32;
  const auto bytes = encodeOne(enc, pv);
  EXPECT_EQ(bytes[1], 25u);  // param_type is the last byte: nothing to truncate
  EXPECT_EQ(std::memcmp(bytes.data() + kHeaderLength + 8, "PAMPC_MAX_THRUST", 16), 0);
  EXPECT_EQ(bytes[kHeaderLength + 24], kMavParamTypeReal32);  // right behind the id, no NUL between
  const auto frames = parseAll(parser, bytes);
  ASSERT_EQ(frames.size(), 1u);
  ParamValue got;
  ASSERT_TRUE(decode(frames[0], got));
  EXPECT_EQ(paramIdLength(got.param_id), 16u);
  EXPECT_TRUE(paramIdEquals(got.param_id, "PAMPC_MAX_THRUST"));
  EXPECT_EQ(got.param_value, 19.62f);
  EXPECT_EQ(got.param_count, 42);
  EXPECT_EQ(got.param_index, 7);
  EXPECT_EQ(got.param_type, kMavParamTypeReal32);
}

TEST(MavlinkFrame, ParameterRequestsTruncateTrailingZerosAndAreRestored) {
  Encoder enc(255, 190);
  Parser parser;
  // PARAM_REQUEST_READ by name: the id's NUL padding is the end of the payload.
  ParamRequestRead byName;
  byName.param_index = kParamIndexById;
  ASSERT_EQ(setParamId(byName.param_id, "MPC_THR_HOVER"), 13u);
  auto bytes = encodeOne(enc, byName);
  EXPECT_EQ(bytes[1], 4u + 13u);
  auto frames = parseAll(parser, bytes);
  ASSERT_EQ(frames.size(), 1u);
  EXPECT_EQ(frames[0].wire_length, 17u);
  ParamRequestRead got;
  std::memset(got.param_id, 'x', kParamIdLength);
  ASSERT_TRUE(decode(frames[0], got));
  EXPECT_EQ(got.param_index, -1);
  EXPECT_EQ(got.target_system, 1);
  EXPECT_EQ(got.target_component, 1);
  EXPECT_TRUE(paramIdEquals(got.param_id, "MPC_THR_HOVER"));
  for (std::size_t i = 13; i < kParamIdLength; ++i) EXPECT_EQ(got.param_id[i], '\0');

  // By index with an empty id: only the index and the targets remain.
  ParamRequestRead byIndex;
  byIndex.param_index = 3;
  bytes = encodeOne(enc, byIndex);
  EXPECT_EQ(bytes[1], 4u);
  frames = parseAll(parser, bytes);
  ASSERT_EQ(frames.size(), 1u);
  ASSERT_TRUE(decode(frames[0], got));  // got held a name: every byte is overwritten
  EXPECT_EQ(got.param_index, 3);
  EXPECT_EQ(paramIdLength(got.param_id), 0u);

  // PARAM_REQUEST_LIST to every component (target_component 0): one byte on the wire.
  ParamRequestList all;
  all.target_system = 1;
  all.target_component = 0;
  bytes = encodeOne(enc, all);
  EXPECT_EQ(bytes[1], 1u);
  frames = parseAll(parser, bytes);
  ASSERT_EQ(frames.size(), 1u);
  ParamRequestList gotList;
  gotList.target_component = 77;
  ASSERT_TRUE(decode(frames[0], gotList));
  EXPECT_EQ(gotList.target_system, 1);
  EXPECT_EQ(gotList.target_component, 0);

  // PARAM_SET of the value 0 (its four bytes zero): param_type is the last byte and non-zero,
  // so nothing is truncated and all 23 bytes go out.
  ParamSet set;
  set.param_value = 0.0f;
  ASSERT_EQ(setParamId(set.param_id, "PAMPC_OP_MODES"), 14u);
  set.param_type = kMavParamTypeUint8;
  bytes = encodeOne(enc, set);
  EXPECT_EQ(bytes[1], 23u);
  EXPECT_EQ(parser.stats().crc_errors, 0u);
}

TEST(MavlinkParser, FindsParameterFramesAmongTheOthersInOneStream) {
  Encoder enc(1, 1);
  std::vector<std::uint8_t> stream;
  auto add = [&](const std::vector<std::uint8_t>& f) { stream.insert(stream.end(), f.begin(), f.end()); };
  add(encodeOne(enc, Heartbeat{}));
  add(encodeOne(enc, ParamRequestList{}));
  stream.push_back(0xFD);  // a false start byte
  add(encodeOne(enc, ParamRequestRead{}));
  add(encodeOne(enc, ParamValue{}));
  add(encodeOne(enc, CommandAck{}));
  add(encodeOne(enc, ParamSet{}));
  add(encodeOne(enc, StatusText{}));
  Parser parser;
  const auto frames = parseAll(parser, stream);
  ASSERT_EQ(frames.size(), 7u);
  const std::uint32_t ids[] = {0, 21, 20, 22, 77, 23, 253};
  for (std::size_t i = 0; i < 7; ++i) EXPECT_EQ(frames[i].msgid, ids[i]);
}

// ---- PAMPC_TELEMETRY (44101), ours (pampc.xml). CRC_EXTRA 129 as mavlink-mappings-gen computes
// it from pampc.xml (MavlinkCrosscheck.AgainstNodeMavlink); offsets by the MAVLink wire order.

std::uint32_t floatBits(float v) {
  std::uint32_t b = 0;
  std::memcpy(&b, &v, sizeof b);
  return b;
}
float bitsFloat(std::uint32_t b) {
  float v = 0.0f;
  std::memcpy(&v, &b, sizeof v);
  return v;
}
std::uint64_t le(const std::uint8_t* p, std::size_t off, int bytes) {
  std::uint64_t v = 0;
  for (int i = bytes - 1; i >= 0; --i) v = (v << 8) | p[off + static_cast<std::size_t>(i)];
  return v;
}

TEST(MavlinkCrcExtra, PampcTelemetryHasItsCrcExtraAndLengths) {
  const MessageInfo* info = findMessage(44101);
  ASSERT_NE(info, nullptr);
  EXPECT_EQ(info->crc_extra, 129);
  EXPECT_EQ(info->min_length, 197);  // no extensions
  EXPECT_EQ(info->max_length, 197);
  EXPECT_EQ(kPampcTelemetryDef.crcExtra(), 129);
  // The five float[8] enter CRC_EXTRA with their length byte.
  MessageDef<18> changed = kPampcTelemetryDef;
  changed.fields[6].count = 7;
  EXPECT_NE(changed.crcExtra(), 129);
  changed = kPampcTelemetryDef;
  changed.fields[5].name = "poi_v";  // poi_u renamed
  EXPECT_NE(changed.crcExtra(), 129);
}

TEST(MavlinkFrame, PampcTelemetryFieldsSitAtTheirOffsets) {
  // The table's wire order: the uint64, then every 4-byte field (the float arrays by their
  // element size) in XML order, the uint16s, the uint8s.
  struct Expected { const char* name; std::size_t offset; };
  const Expected expected[] = {
      {"time_usec", 0}, {"tick", 8}, {"x", 12}, {"y", 44}, {"z", 76}, {"poi_u", 108},
      {"poi_v", 140}, {"plan_dt", 172}, {"feedback_us", 176}, {"prepare_us", 180},
      {"total_us", 184}, {"fallback_reasons", 188}, {"qp_iterations", 190}, {"operator_mode", 192},
      {"source", 193}, {"solver_status", 194}, {"solver_layer", 195}, {"plan_points", 196}};
  static_assert(sizeof expected / sizeof expected[0] == kPampcTelemetryDef.kFieldCount, "");
  for (std::size_t i = 0; i < kPampcTelemetryDef.kFieldCount; ++i) {
    SCOPED_TRACE(expected[i].name);
    EXPECT_STREQ(kPampcTelemetryDef.fields[i].name, expected[i].name);
    EXPECT_EQ(kPampcTelemetryDef.offset(i), expected[i].offset);
  }

  // pack puts every field there: a distinct bit pattern per float element.
  PampcTelemetry m;
  m.time_usec = 0x0102030405060708ull;
  m.tick = 0x0A0B0C0Du;
  float* arrays[] = {m.x, m.y, m.z, m.poi_u, m.poi_v};
  const std::size_t array_offsets[] = {12, 44, 76, 108, 140};
  auto elementBits = [](std::uint32_t a, std::uint32_t i) { return 0x41000000u | (a << 16) | (i << 8) | 0x5Au; };
  for (std::uint32_t a = 0; a < 5; ++a) {
    for (std::uint32_t i = 0; i < kTelemetryPlanPoints; ++i) arrays[a][i] = bitsFloat(elementBits(a, i));
  }
  m.plan_dt = bitsFloat(0x3E000001u);
  m.feedback_us = bitsFloat(0x43000002u);
  m.prepare_us = bitsFloat(0x44000003u);
  m.total_us = bitsFloat(0x45000004u);
  m.fallback_reasons = 0xA1B2; m.qp_iterations = 0xC3D4;
  m.operator_mode = 0x11; m.source = 0x22; m.solver_status = 0x33; m.solver_layer = 0x44;
  m.plan_points = 0x55;
  std::uint8_t p[kMaxPayload]{};
  ASSERT_EQ(pack(m, p), 197u);
  EXPECT_EQ(le(p, 0, 8), 0x0102030405060708ull);
  EXPECT_EQ(le(p, 8, 4), 0x0A0B0C0Du);
  for (std::uint32_t a = 0; a < 5; ++a) {
    for (std::uint32_t i = 0; i < kTelemetryPlanPoints; ++i) {
      EXPECT_EQ(le(p, array_offsets[a] + 4 * i, 4), elementBits(a, i)) << "array " << a << " [" << i << "]";
    }
  }
  EXPECT_EQ(le(p, 172, 4), 0x3E000001u);
  EXPECT_EQ(le(p, 176, 4), 0x43000002u);
  EXPECT_EQ(le(p, 180, 4), 0x44000003u);
  EXPECT_EQ(le(p, 184, 4), 0x45000004u);
  EXPECT_EQ(le(p, 188, 2), 0xA1B2u);
  EXPECT_EQ(le(p, 190, 2), 0xC3D4u);
  EXPECT_EQ(p[192], 0x11); EXPECT_EQ(p[193], 0x22); EXPECT_EQ(p[194], 0x33);
  EXPECT_EQ(p[195], 0x44); EXPECT_EQ(p[196], 0x55);
}

TEST(MavlinkFrame, PampcTelemetryRoundTripsThroughTheParserWithNanBitsKept) {
  PampcTelemetry sent;
  sent.time_usec = 9876543210987ull;
  sent.tick = 123456u;
  for (int i = 0; i < kTelemetryPlanPoints; ++i) {
    sent.x[i] = 1.25f + 0.5f * float(i);
    sent.y[i] = -0.375f - 0.25f * float(i);
    sent.z[i] = -3.0625f - 0.125f * float(i);
    sent.poi_u[i] = 12.5f + 16.0f * float(i);
    sent.poi_v[i] = -7.75f + 9.0f * float(i);
  }
  // "No point" at some plan points: NaNs of different bits (quiet, negative, with a payload).
  // Quiet NaNs only: a signalling one may be quieted by a float copy on some ABIs.
  const std::uint32_t nans[] = {0x7FC00000u, 0xFFC00000u, 0x7FC0BEEFu, 0x7FFFFFFFu};
  sent.poi_u[2] = bitsFloat(nans[0]);
  sent.poi_u[7] = bitsFloat(nans[1]);
  sent.poi_v[0] = bitsFloat(nans[2]);
  sent.poi_v[5] = bitsFloat(nans[3]);
  sent.plan_dt = 0.125f;
  sent.feedback_us = 321.5f; sent.prepare_us = 1234.25f; sent.total_us = 1789.75f;
  sent.fallback_reasons = 0x0105; sent.qp_iterations = 17;
  sent.operator_mode = 4; sent.source = 1; sent.solver_status = 2; sent.solver_layer = 3;
  sent.plan_points = 8;

  Encoder enc(1, 191);
  const auto bytes = encodeOne(enc, sent);
  ASSERT_EQ(bytes.size(), kHeaderLength + 197 + kChecksumLength);
  EXPECT_EQ(bytes[1], 197u);
  EXPECT_EQ(bytes[7] | (bytes[8] << 8) | (bytes[9] << 16), 44101);
  EXPECT_EQ(le(bytes.data(), kHeaderLength + 108 + 4 * 2, 4), nans[0]);
  EXPECT_EQ(le(bytes.data(), kHeaderLength + 140 + 4 * 5, 4), nans[3]);

  Parser parser;
  const auto frames = parseAll(parser, bytes);
  ASSERT_EQ(frames.size(), 1u);
  EXPECT_EQ(frames[0].wire_length, 197u);
  PampcTelemetry got;
  ASSERT_TRUE(decode(frames[0], got));
  EXPECT_EQ(got.time_usec, sent.time_usec);
  EXPECT_EQ(got.tick, sent.tick);
  for (int i = 0; i < kTelemetryPlanPoints; ++i) {
    SCOPED_TRACE(i);
    EXPECT_EQ(floatBits(got.x[i]), floatBits(sent.x[i]));
    EXPECT_EQ(floatBits(got.y[i]), floatBits(sent.y[i]));
    EXPECT_EQ(floatBits(got.z[i]), floatBits(sent.z[i]));
    EXPECT_EQ(floatBits(got.poi_u[i]), floatBits(sent.poi_u[i]));
    EXPECT_EQ(floatBits(got.poi_v[i]), floatBits(sent.poi_v[i]));
  }
  EXPECT_TRUE(std::isnan(got.poi_u[2]) && std::isnan(got.poi_u[7]) && std::isnan(got.poi_v[0]) &&
              std::isnan(got.poi_v[5]));
  EXPECT_EQ(floatBits(got.poi_u[7]), 0xFFC00000u);  // the sign of the NaN too
  EXPECT_EQ(got.poi_u[3], 60.5f);
  EXPECT_EQ(got.plan_dt, 0.125f);
  EXPECT_EQ(got.feedback_us, 321.5f);
  EXPECT_EQ(got.prepare_us, 1234.25f);
  EXPECT_EQ(got.total_us, 1789.75f);
  EXPECT_EQ(got.fallback_reasons, 0x0105);
  EXPECT_EQ(got.qp_iterations, 17);
  EXPECT_EQ(got.operator_mode, 4);
  EXPECT_EQ(got.source, 1);
  EXPECT_EQ(got.solver_status, 2);
  EXPECT_EQ(got.solver_layer, 3);
  EXPECT_EQ(got.plan_points, 8);
  EXPECT_EQ(parser.stats().crc_errors, 0u);
}

TEST(MavlinkFrame, PampcTelemetryTruncatesTrailingZerosAndIsRestored) {
  Encoder enc(1, 191);
  Parser parser;
  // No plan yet: every field after total_us zero -> the payload ends with total_us (188 bytes).
  PampcTelemetry noPlan;
  noPlan.time_usec = 5000;
  noPlan.tick = 7;
  for (int i = 0; i < kTelemetryPlanPoints; ++i) {
    noPlan.poi_u[i] = std::nanf("");
    noPlan.poi_v[i] = std::nanf("");
  }
  noPlan.plan_dt = 0.0625f;
  noPlan.feedback_us = 250.5f;
  noPlan.total_us = 1500.0f;  // 0x44BB8000: its last byte is non-zero
  noPlan.operator_mode = 0;
  auto bytes = encodeOne(enc, noPlan);
  EXPECT_EQ(bytes[1], 188u);
  auto frames = parseAll(parser, bytes);
  ASSERT_EQ(frames.size(), 1u);
  EXPECT_EQ(frames[0].wire_length, 188u);
  PampcTelemetry got;
  got.fallback_reasons = 1; got.qp_iterations = 2; got.operator_mode = 3; got.source = 4;
  got.solver_status = 5; got.solver_layer = 6; got.plan_points = 7; got.x[7] = 9.0f;
  ASSERT_TRUE(decode(frames[0], got));
  EXPECT_EQ(got.time_usec, 5000u);
  EXPECT_EQ(got.tick, 7u);
  EXPECT_EQ(got.x[7], 0.0f);
  EXPECT_TRUE(std::isnan(got.poi_u[0]) && std::isnan(got.poi_v[7]));
  EXPECT_EQ(got.plan_dt, 0.0625f);
  EXPECT_EQ(got.total_us, 1500.0f);
  EXPECT_EQ(got.fallback_reasons, 0);
  EXPECT_EQ(got.qp_iterations, 0);
  EXPECT_EQ(got.operator_mode, 0);
  EXPECT_EQ(got.source, 0);
  EXPECT_EQ(got.solver_status, 0);
  EXPECT_EQ(got.solver_layer, 0);
  EXPECT_EQ(got.plan_points, 0);

  // Only plan_points zero: one byte goes.
  PampcTelemetry partly = noPlan;
  partly.solver_layer = 2;
  bytes = encodeOne(enc, partly);
  EXPECT_EQ(bytes[1], 196u);
  frames = parseAll(parser, bytes);
  ASSERT_EQ(frames.size(), 1u);
  got.plan_points = 9;
  ASSERT_TRUE(decode(frames[0], got));
  EXPECT_EQ(got.solver_layer, 2);
  EXPECT_EQ(got.plan_points, 0);

  // A default message (operator_mode 255: the modes are off, zeros after it): 193 bytes.
  bytes = encodeOne(enc, PampcTelemetry{});
  EXPECT_EQ(bytes[1], 193u);
  frames = parseAll(parser, bytes);
  ASSERT_EQ(frames.size(), 1u);
  ASSERT_TRUE(decode(frames[0], got));
  EXPECT_EQ(got.operator_mode, 255);
  EXPECT_EQ(got.total_us, 0.0f);
  EXPECT_EQ(got.plan_points, 0);
  EXPECT_EQ(parser.stats().crc_errors, 0u);
}

TEST(MavlinkParser, FindsTelemetryFramesAmongTheOthersInOneStream) {
  Encoder enc(1, 1);
  std::vector<std::uint8_t> stream;
  auto add = [&](const std::vector<std::uint8_t>& f) { stream.insert(stream.end(), f.begin(), f.end()); };
  PampcTelemetry t;
  t.plan_points = 8;
  add(encodeOne(enc, Heartbeat{}));
  add(encodeOne(enc, t));
  stream.push_back(0xFD);  // a false start byte
  add(encodeOne(enc, PampcPoi{}));
  add(encodeOne(enc, PampcTelemetry{}));
  add(encodeOne(enc, StatusText{}));
  Parser parser;
  const auto frames = parseAll(parser, stream);
  ASSERT_EQ(frames.size(), 5u);
  const std::uint32_t ids[] = {0, 44101, 44100, 44101, 253};
  for (std::size_t i = 0; i < 5; ++i) EXPECT_EQ(frames[i].msgid, ids[i]);
  EXPECT_EQ(frames[1].wire_length, 197u);
}

// ---- PAMPC_TRAJECTORY (44102), ours (pampc.xml). CRC_EXTRA 102 and 145 bytes as
// mavlink-mappings-gen computes them from pampc.xml (MavlinkCrosscheck.AgainstNodeMavlink);
// offsets by the MAVLink wire order (as the generator's: the float arrays and floats in XML
// order, then the uint8s).

TEST(MavlinkCrcExtra, PampcTrajectoryHasItsCrcExtraAndLengths) {
  const MessageInfo* info = findMessage(44102);
  ASSERT_NE(info, nullptr);
  EXPECT_EQ(info->crc_extra, 102);
  EXPECT_EQ(info->min_length, 145);  // no extensions
  EXPECT_EQ(info->max_length, 145);
  EXPECT_EQ(kPampcTrajectoryDef.crcExtra(), 102);
  EXPECT_EQ(kPampcTrajectoryDef.id, 44102u);
  EXPECT_STREQ(kPampcTrajectoryDef.name, "PAMPC_TRAJECTORY");
  // The four float[8] enter CRC_EXTRA with their length byte; names and order enter too.
  MessageDef<12> changed = kPampcTrajectoryDef;
  changed.fields[3].count = 7;  // heading[7]
  EXPECT_NE(changed.crcExtra(), 102);
  changed = kPampcTrajectoryDef;
  changed.fields[3].name = "yaw";  // heading renamed
  EXPECT_NE(changed.crcExtra(), 102);
  changed = kPampcTrajectoryDef;
  std::swap(changed.fields[9], changed.fields[10]);  // count before kind
  EXPECT_NE(changed.crcExtra(), 102);
}

TEST(MavlinkFrame, PampcTrajectoryFieldsSitAtTheirOffsets) {
  struct Expected { const char* name; std::size_t offset; };
  const Expected expected[] = {
      {"x", 0}, {"y", 32}, {"z", 64}, {"heading", 96}, {"speed", 128}, {"radius", 132},
      {"laps", 136}, {"target_system", 140}, {"target_component", 141}, {"kind", 142},
      {"count", 143}, {"yaw_mode", 144}};
  static_assert(sizeof expected / sizeof expected[0] == kPampcTrajectoryDef.kFieldCount, "");
  for (std::size_t i = 0; i < kPampcTrajectoryDef.kFieldCount; ++i) {
    SCOPED_TRACE(expected[i].name);
    EXPECT_STREQ(kPampcTrajectoryDef.fields[i].name, expected[i].name);
    EXPECT_EQ(kPampcTrajectoryDef.offset(i), expected[i].offset);
  }

  // pack puts every field there: a distinct bit pattern per float element and per byte.
  PampcTrajectory m;
  float* arrays[] = {m.x, m.y, m.z, m.heading};
  const std::size_t array_offsets[] = {0, 32, 64, 96};
  auto elementBits = [](std::uint32_t a, std::uint32_t i) { return 0x40000000u | (a << 16) | (i << 8) | 0xA5u; };
  for (std::uint32_t a = 0; a < 4; ++a) {
    for (std::uint32_t i = 0; i < kTrajectoryPoints; ++i) arrays[a][i] = bitsFloat(elementBits(a, i));
  }
  m.speed = bitsFloat(0x3F000011u);
  m.radius = bitsFloat(0x40000022u);
  m.laps = bitsFloat(0x41000033u);
  m.target_system = 0x61; m.target_component = 0x72; m.kind = 0x83; m.count = 0x94;
  m.yaw_mode = 0xA5;
  std::uint8_t p[kMaxPayload]{};
  ASSERT_EQ(pack(m, p), 145u);
  for (std::uint32_t a = 0; a < 4; ++a) {
    for (std::uint32_t i = 0; i < kTrajectoryPoints; ++i) {
      EXPECT_EQ(le(p, array_offsets[a] + 4 * i, 4), elementBits(a, i)) << "array " << a << " [" << i << "]";
    }
  }
  EXPECT_EQ(le(p, 128, 4), 0x3F000011u);
  EXPECT_EQ(le(p, 132, 4), 0x40000022u);
  EXPECT_EQ(le(p, 136, 4), 0x41000033u);
  EXPECT_EQ(p[140], 0x61); EXPECT_EQ(p[141], 0x72); EXPECT_EQ(p[142], 0x83);
  EXPECT_EQ(p[143], 0x94); EXPECT_EQ(p[144], 0xA5);
  for (std::size_t i = 145; i < kMaxPayload; ++i) ASSERT_EQ(p[i], 0) << "pack wrote past 145 at " << i;

  // unpack reads them from there.
  PampcTrajectory back;
  unpack(p, back);
  for (int i = 0; i < kTrajectoryPoints; ++i) {
    SCOPED_TRACE(i);
    EXPECT_EQ(floatBits(back.x[i]), floatBits(m.x[i]));
    EXPECT_EQ(floatBits(back.y[i]), floatBits(m.y[i]));
    EXPECT_EQ(floatBits(back.z[i]), floatBits(m.z[i]));
    EXPECT_EQ(floatBits(back.heading[i]), floatBits(m.heading[i]));
  }
  EXPECT_EQ(floatBits(back.speed), 0x3F000011u);
  EXPECT_EQ(floatBits(back.radius), 0x40000022u);
  EXPECT_EQ(floatBits(back.laps), 0x41000033u);
  EXPECT_EQ(back.target_system, 0x61); EXPECT_EQ(back.target_component, 0x72);
  EXPECT_EQ(back.kind, 0x83); EXPECT_EQ(back.count, 0x94); EXPECT_EQ(back.yaw_mode, 0xA5);
}

TEST(MavlinkFrame, PampcTrajectoryRoundTripsThroughTheParserWithNanBitsKept) {
  // Eight waypoints, a distinct value everywhere; "keep the heading" (NaN) at some of them, with
  // different bits (quiet, negative, with a payload; quiet only: a signalling NaN may be quieted
  // by a float copy on some ABIs).
  PampcTrajectory sent;
  for (int i = 0; i < kTrajectoryPoints; ++i) {
    sent.x[i] = 0.5f + float(i);
    sent.y[i] = -0.25f - float(i);
    sent.z[i] = -1.0625f - 0.0625f * float(i);
    sent.heading[i] = 0.125f + 0.25f * float(i);
  }
  const std::uint32_t nans[] = {0x7FC00000u, 0xFFC00000u, 0x7FC0BEEFu};
  sent.heading[0] = bitsFloat(nans[0]);
  sent.heading[3] = bitsFloat(nans[1]);
  sent.heading[7] = bitsFloat(nans[2]);
  sent.speed = 0.75f;
  sent.radius = 0.0f;
  sent.laps = 0.0f;
  sent.target_system = 1;
  sent.target_component = 191;
  sent.kind = kTrajectoryKindWaypoints;
  sent.count = 8;
  sent.yaw_mode = 1;  // the last byte non-zero: no truncation

  Encoder enc(255, 190);
  const auto bytes = encodeOne(enc, sent);
  ASSERT_EQ(bytes.size(), kHeaderLength + 145 + kChecksumLength);
  EXPECT_EQ(bytes[1], 145u);
  EXPECT_EQ(bytes[7] | (bytes[8] << 8) | (bytes[9] << 16), 44102);
  EXPECT_EQ(le(bytes.data(), kHeaderLength + 96 + 4 * 0, 4), nans[0]);
  EXPECT_EQ(le(bytes.data(), kHeaderLength + 96 + 4 * 3, 4), nans[1]);
  EXPECT_EQ(le(bytes.data(), kHeaderLength + 96 + 4 * 7, 4), nans[2]);

  Parser parser;
  const auto frames = parseAll(parser, bytes);
  ASSERT_EQ(frames.size(), 1u);
  EXPECT_EQ(frames[0].msgid, 44102u);
  EXPECT_EQ(frames[0].wire_length, 145u);
  EXPECT_EQ(frames[0].sysid, 255u);
  EXPECT_EQ(frames[0].compid, 190u);
  PampcTrajectory got;
  ASSERT_TRUE(decode(frames[0], got));
  for (int i = 0; i < kTrajectoryPoints; ++i) {
    SCOPED_TRACE(i);
    EXPECT_EQ(floatBits(got.x[i]), floatBits(sent.x[i]));
    EXPECT_EQ(floatBits(got.y[i]), floatBits(sent.y[i]));
    EXPECT_EQ(floatBits(got.z[i]), floatBits(sent.z[i]));
    EXPECT_EQ(floatBits(got.heading[i]), floatBits(sent.heading[i]));
  }
  EXPECT_TRUE(std::isnan(got.heading[0]) && std::isnan(got.heading[3]) && std::isnan(got.heading[7]));
  EXPECT_EQ(floatBits(got.heading[3]), 0xFFC00000u);  // the sign of the NaN too
  EXPECT_EQ(floatBits(got.heading[7]), 0x7FC0BEEFu);  // and its payload
  EXPECT_EQ(got.heading[1], 0.375f);
  EXPECT_EQ(got.x[7], 7.5f);
  EXPECT_EQ(got.z[7], -1.5f);
  EXPECT_EQ(got.speed, 0.75f);
  EXPECT_EQ(got.radius, 0.0f);
  EXPECT_EQ(got.laps, 0.0f);
  EXPECT_EQ(got.target_system, 1);
  EXPECT_EQ(got.target_component, 191);
  EXPECT_EQ(got.kind, kTrajectoryKindWaypoints);
  EXPECT_EQ(got.count, 8);
  EXPECT_EQ(got.yaw_mode, 1);
  // Not another message of the same bytes.
  PampcTelemetry other;
  EXPECT_FALSE(decode(frames[0], other));
  EXPECT_EQ(parser.stats().crc_errors, 0u);
}

TEST(MavlinkFrame, PampcTrajectoryTruncatesTrailingZerosAndIsRestored) {
  Encoder enc(255, 190);
  Parser parser;
  // Waypoints: yaw_mode (a circle's only) 0 -> the last byte goes (144).
  PampcTrajectory waypoints;
  for (int i = 0; i < kTrajectoryPoints; ++i) {
    waypoints.x[i] = 1.0f + float(i);
    waypoints.heading[i] = std::nanf("");
  }
  waypoints.speed = 0.5f;
  waypoints.kind = kTrajectoryKindWaypoints;
  waypoints.count = 8;
  waypoints.yaw_mode = 0;
  auto bytes = encodeOne(enc, waypoints);
  EXPECT_EQ(bytes[1], 144u);
  auto frames = parseAll(parser, bytes);
  ASSERT_EQ(frames.size(), 1u);
  EXPECT_EQ(frames[0].wire_length, 144u);
  PampcTrajectory got;
  got.yaw_mode = 9;
  ASSERT_TRUE(decode(frames[0], got));
  EXPECT_EQ(got.count, 8);
  EXPECT_EQ(got.yaw_mode, 0);
  EXPECT_TRUE(std::isnan(got.heading[0]) && std::isnan(got.heading[7]));
  EXPECT_EQ(got.x[7], 8.0f);

  // A circle facing the centre: count and yaw_mode 0 -> the payload ends with kind (143).
  PampcTrajectory circle;
  circle.x[0] = -0.5f; circle.y[0] = 0.75f; circle.z[0] = -1.75f;
  circle.speed = 0.875f; circle.radius = 1.125f; circle.laps = 1.0f;
  circle.kind = kTrajectoryKindCircle;
  bytes = encodeOne(enc, circle);
  EXPECT_EQ(bytes[1], 143u);
  frames = parseAll(parser, bytes);
  ASSERT_EQ(frames.size(), 1u);
  got.count = 5; got.yaw_mode = 9;
  ASSERT_TRUE(decode(frames[0], got));
  EXPECT_EQ(got.kind, kTrajectoryKindCircle);
  EXPECT_EQ(got.count, 0);
  EXPECT_EQ(got.yaw_mode, 0);
  EXPECT_EQ(got.laps, 1.0f);
  EXPECT_EQ(got.x[0], -0.5f);
  EXPECT_EQ(got.x[1], 0.0f);  // the waypoints decoded before are overwritten, NaN headings too
  EXPECT_EQ(floatBits(got.heading[0]), 0u);

  // A default message (to 1 / 191, kind 0): the payload ends with target_component (142).
  bytes = encodeOne(enc, PampcTrajectory{});
  EXPECT_EQ(bytes[1], 142u);
  frames = parseAll(parser, bytes);
  ASSERT_EQ(frames.size(), 1u);
  got.kind = 7;
  ASSERT_TRUE(decode(frames[0], got));
  EXPECT_EQ(got.target_system, 1);
  EXPECT_EQ(got.target_component, 191);
  EXPECT_EQ(got.kind, 0);
  EXPECT_EQ(got.speed, 0.0f);

  // Everything zero after x[0] = 1 (0x3F800000, its last byte non-zero): 4 bytes on the wire,
  // 141 zero bytes restored.
  PampcTrajectory first;
  first.x[0] = 1.0f;
  first.target_system = 0;
  first.target_component = 0;
  bytes = encodeOne(enc, first);
  EXPECT_EQ(bytes[1], 4u);
  frames = parseAll(parser, bytes);
  ASSERT_EQ(frames.size(), 1u);
  EXPECT_EQ(frames[0].wire_length, 4u);
  got = waypoints;
  ASSERT_TRUE(decode(frames[0], got));
  EXPECT_EQ(got.x[0], 1.0f);
  for (int i = 1; i < kTrajectoryPoints; ++i) EXPECT_EQ(got.x[i], 0.0f) << i;
  for (int i = 0; i < kTrajectoryPoints; ++i) EXPECT_EQ(floatBits(got.heading[i]), 0u) << i;
  EXPECT_EQ(got.speed, 0.0f);
  EXPECT_EQ(got.target_system, 0);
  EXPECT_EQ(got.target_component, 0);
  EXPECT_EQ(got.kind, 0);
  EXPECT_EQ(got.count, 0);
  EXPECT_EQ(parser.stats().crc_errors, 0u);
}

TEST(MavlinkParser, FindsTrajectoryFramesAmongTheOthersInOneStream) {
  Encoder enc(255, 190);
  std::vector<std::uint8_t> stream;
  auto add = [&](const std::vector<std::uint8_t>& f) { stream.insert(stream.end(), f.begin(), f.end()); };
  PampcTrajectory circle;
  circle.kind = kTrajectoryKindCircle;
  circle.yaw_mode = 1;
  add(encodeOne(enc, Heartbeat{}));
  add(encodeOne(enc, circle));
  stream.push_back(0xFD);  // a false start byte
  add(encodeOne(enc, PampcTelemetry{}));
  add(encodeOne(enc, PampcTrajectory{}));
  add(encodeOne(enc, CommandLong{}));
  Parser parser;
  const auto frames = parseAll(parser, stream);
  ASSERT_EQ(frames.size(), 5u);
  const std::uint32_t ids[] = {0, 44102, 44101, 44102, 76};
  for (std::size_t i = 0; i < 5; ++i) EXPECT_EQ(frames[i].msgid, ids[i]);
  EXPECT_EQ(frames[1].wire_length, 145u);
  EXPECT_EQ(frames[3].wire_length, 142u);
  PampcTrajectory got;
  ASSERT_TRUE(decode(frames[1], got));
  EXPECT_EQ(got.kind, kTrajectoryKindCircle);
  EXPECT_EQ(got.yaw_mode, 1);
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
