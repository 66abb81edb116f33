// Fuzz target: the board's MAVLink input path on an arbitrary byte stream: the v2 frame parser
// (resynchronisation, truncation, CRC), the message decoders and the PX4 adapter's conversions,
// as UdpBoardIo::handleFrame runs them on every datagram.
// Contract: no crash, no sanitizer report; every conversion that reports kOk gives finite
// values (a unit quaternion for an estimate, a bounded command for a setpoint).
#include <algorithm>
#include <cmath>
#include <cstddef>
#include <cstdint>

#include "hal/linux/mavlink/frame.hpp"
#include "hal/linux/mavlink/px4_adapter.hpp"
#include "tests/fuzz/fuzz_check.hpp"

namespace {

using pampc::Status;
namespace ml = pampc::mavlink;

template <typename S>
void convert(const ml::Frame& frame) {
  ml::Odometry odo;
  ml::PampcPoi poi;
  ml::SetAttitudeTarget target;
  if (ml::decode(frame, odo)) {
    pampc::StateEstimate<S> est;
    if (ml::odometryToEstimate(odo, S(1), est) == Status::kOk) {
      PAMPC_FUZZ_CHECK(est.x.allFinite() && est.bodyrate_rad_s.allFinite(), "estimate finite");
      const S qn = est.x.template segment<4>(3).norm();
      PAMPC_FUZZ_CHECK(std::fabs(qn - S(1)) < S(1e-3), "estimate quaternion of unit norm");
    }
  } else if (ml::decode(frame, poi)) {
    pampc::PoiMeasurement<S> m;
    if (ml::poiToMeasurement(poi, S(1), m) == Status::kOk) {
      PAMPC_FUZZ_CHECK(m.position_w.allFinite() && m.velocity_w.allFinite(), "point finite");
    }
  } else if (ml::decode(frame, target)) {
    ml::Px4ThrustMap<S> map;
    pampc::RateCommand<S> cmd;
    if (ml::attitudeTargetToRateCommand(target, map, S(1), cmd) == Status::kOk) {
      PAMPC_FUZZ_CHECK(std::isfinite(cmd.thrust_m_s2) && cmd.bodyrate_rad_s.allFinite(),
                       "setpoint finite");
    }
  }
}

// Inputs whose first byte has its top bit set are turned into valid frames first: [id selector]
// then payloads, each with a correct CRC, so that the decoders and conversions see arbitrary
// payloads (a mutated frame almost never passes its CRC).
std::size_t framesFromPayloads(const std::uint8_t* data, std::size_t size, std::uint8_t* out,
                               std::size_t capacity) {
  struct Def {
    std::uint32_t id;
    std::uint8_t crc_extra;
    std::size_t max_length;
  };
  static constexpr Def defs[] = {
      {ml::kOdometryDef.id, ml::kOdometryDef.crcExtra(), ml::kOdometryDef.maxLength()},
      {ml::kPampcPoiDef.id, ml::kPampcPoiDef.crcExtra(), ml::kPampcPoiDef.maxLength()},
      {ml::kSetAttitudeTargetDef.id, ml::kSetAttitudeTargetDef.crcExtra(),
       ml::kSetAttitudeTargetDef.maxLength()},
      {ml::kHeartbeatDef.id, ml::kHeartbeatDef.crcExtra(), ml::kHeartbeatDef.maxLength()}};
  std::size_t written = 0;
  std::uint8_t seq = 0;
  for (std::size_t at = 1; at < size;) {
    const Def& def = defs[data[at] % 4];
    ++at;
    const std::size_t n = std::min<std::size_t>(def.max_length, size - at);
    const std::size_t w = ml::encodeFrame(seq++, 1, 1, def.id, def.crc_extra, data + at, n,
                                          out + written, capacity - written);
    if (w == 0) break;
    written += w;
    at += n;
  }
  return written;
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  static std::uint8_t frames_buffer[1 << 16];
  if (size > 0 && (data[0] & 0x80) != 0) {
    size = framesFromPayloads(data, size, frames_buffer, sizeof frames_buffer);
    data = frames_buffer;
  }
  // One parser across the input, fed in chunks whose sizes come from the first byte, as
  // datagrams of different lengths would be.
  ml::Parser parser;
  const std::size_t chunk = size > 0 ? 1 + data[0] : 1;
  std::uint32_t frames = 0;
  for (std::size_t at = 0; at < size; at += chunk) {
    const std::size_t n = size - at < chunk ? size - at : chunk;
    parser.parse(data + at, n, [&](const ml::Frame& f) {
      ++frames;
      convert<float>(f);
      convert<double>(f);
    });
  }
  PAMPC_FUZZ_CHECK(parser.stats().frames == frames, "every accepted frame is counted once");
  return 0;
}
