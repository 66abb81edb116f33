// MAVLink v2 framing: the encoder and a streaming parser.
//
// Wire format (all little-endian):
//   [0] STX 0xFD  [1] payload length  [2] incompat_flags  [3] compat_flags  [4] seq
//   [5] sysid  [6] compid  [7..9] msgid (24 bit)  [10..] payload  then CRC (2 bytes)
//   then, if incompat_flags bit 0 (signed), a 13-byte signature.
// CRC-16/MCRF4XX over bytes [1 .. end of payload] followed by the message's CRC_EXTRA.
// v2 payload truncation: the sender drops trailing zero bytes (keeping at least one); the
// receiver zero-extends to the message's full length.
//
// The parser takes a byte stream (UDP datagrams may carry several frames, or garbage), and
// resynchronises: whenever a candidate frame is rejected (unknown incompat flags, unknown
// message id, bad CRC) it drops only the candidate's STX byte and scans on, so a real frame
// hidden behind a false STX is still found. Signed frames are rejected (we do not hold a key);
// MAVLink v1 frames (STX 0xFE) are treated as garbage. No heap: one fixed buffer per parser.
#pragma once

#include <cstddef>
#include <cstdint>

#include "hal/linux/mavlink/messages.hpp"

namespace pampc {
namespace mavlink {

constexpr std::uint8_t kStxV2 = 0xFD;
constexpr std::size_t kHeaderLength = 10;  // including STX
constexpr std::size_t kChecksumLength = 2;
constexpr std::size_t kSignatureLength = 13;
constexpr std::uint8_t kIncompatFlagSigned = 0x01;
constexpr std::size_t kMaxFrameLength = kHeaderLength + kMaxPayload + kChecksumLength + kSignatureLength;

struct Frame {
  std::uint8_t seq = 0;
  std::uint8_t sysid = 0;
  std::uint8_t compid = 0;
  std::uint8_t incompat_flags = 0;
  std::uint8_t compat_flags = 0;
  std::uint32_t msgid = 0;
  std::uint8_t wire_length = 0;          // payload bytes as received (after truncation)
  std::uint8_t payload[kMaxPayload]{};   // zero-extended to the message's full length
};

// Writes one unsigned v2 frame into out. Trailing zeros of the payload are truncated.
// Returns the frame length, or 0 when the payload is too long or out is too small.
std::size_t encodeFrame(std::uint8_t seq, std::uint8_t sysid, std::uint8_t compid,
                        std::uint32_t msgid, std::uint8_t crc_extra, const std::uint8_t* payload,
                        std::size_t payload_length, std::uint8_t* out, std::size_t out_capacity);

// Encodes messages of one sender (system / component id), counting the sequence number.
class Encoder {
 public:
  Encoder(std::uint8_t sysid, std::uint8_t compid) : sysid_(sysid), compid_(compid) {}

  template <class Msg>
  std::size_t encode(const Msg& msg, std::uint8_t* out, std::size_t out_capacity) {
    std::uint8_t payload[kMaxPayload]{};
    const std::size_t n = pack(msg, payload);
    const auto& def = MessageTraits<Msg>::def;
    const std::size_t written =
        encodeFrame(seq_, sysid_, compid_, def.id, def.crcExtra(), payload, n, out, out_capacity);
    if (written != 0) ++seq_;
    return written;
  }

  std::uint8_t sysid() const { return sysid_; }
  std::uint8_t compid() const { return compid_; }

 private:
  std::uint8_t sysid_;
  std::uint8_t compid_;
  std::uint8_t seq_ = 0;
};

struct ParserStats {
  std::uint32_t frames = 0;           // accepted frames
  std::uint32_t crc_errors = 0;       // candidate frames with a bad checksum
  std::uint32_t unknown_ids = 0;      // candidate frames whose id this codec does not know
  std::uint32_t bad_flags = 0;        // unknown incompat flags
  std::uint32_t signed_rejected = 0;  // valid CRC but signed: rejected
  std::uint32_t dropped_bytes = 0;    // bytes skipped while searching for STX
};

class Parser {
 public:
  // Appends one byte of the stream. Call next() until it returns false after each push (or
  // use parse()); the buffer then never holds more than one frame.
  void push(std::uint8_t byte);
  // Extracts the next accepted frame, if one is complete. Returns false when more bytes are
  // needed.
  bool next(Frame& out);

  // Feeds a buffer and calls on_frame(const Frame&) for every accepted frame.
  template <class OnFrame>
  void parse(const std::uint8_t* data, std::size_t n, OnFrame&& on_frame) {
    for (std::size_t i = 0; i < n; ++i) {
      push(data[i]);
      while (next(frame_)) on_frame(static_cast<const Frame&>(frame_));
    }
  }

  const ParserStats& stats() const { return stats_; }
  void reset() { length_ = 0; }

 private:
  void drop(std::size_t n);

  std::uint8_t buffer_[kMaxFrameLength]{};
  std::size_t length_ = 0;
  ParserStats stats_{};
  Frame frame_{};
};

// Decodes an accepted frame into Msg. False when the frame carries another message id.
template <class Msg>
bool decode(const Frame& frame, Msg& out) {
  if (frame.msgid != MessageTraits<Msg>::def.id) return false;
  unpack(frame.payload, out);
  return true;
}

}  // namespace mavlink
}  // namespace pampc
