#include "hal/linux/mavlink/frame.hpp"

#include <cstring>

#include "hal/linux/mavlink/crc_x25.hpp"

namespace pampc {
namespace mavlink {

std::size_t encodeFrame(std::uint8_t seq, std::uint8_t sysid, std::uint8_t compid,
                        std::uint32_t msgid, std::uint8_t crc_extra, const std::uint8_t* payload,
                        std::size_t payload_length, std::uint8_t* out, std::size_t out_capacity) {
  if (payload_length == 0 || payload_length > kMaxPayload || msgid > 0xFFFFFFu) return 0;
  // v2 truncation: drop trailing zeros, but the first payload byte always stays.
  std::size_t n = payload_length;
  while (n > 1 && payload[n - 1] == 0) --n;
  const std::size_t total = kHeaderLength + n + kChecksumLength;
  if (out_capacity < total) return 0;

  out[0] = kStxV2;
  out[1] = static_cast<std::uint8_t>(n);
  out[2] = 0;  // incompat_flags: unsigned
  out[3] = 0;  // compat_flags
  out[4] = seq;
  out[5] = sysid;
  out[6] = compid;
  out[7] = static_cast<std::uint8_t>(msgid);
  out[8] = static_cast<std::uint8_t>(msgid >> 8);
  out[9] = static_cast<std::uint8_t>(msgid >> 16);
  std::memcpy(out + kHeaderLength, payload, n);
  std::uint16_t crc = crcAccumulate(out + 1, kHeaderLength - 1 + n, kCrcInit);
  crc = crcAccumulate(crc_extra, crc);
  out[kHeaderLength + n] = static_cast<std::uint8_t>(crc);
  out[kHeaderLength + n + 1] = static_cast<std::uint8_t>(crc >> 8);
  return total;
}

void Parser::drop(std::size_t n) {
  if (n >= length_) {
    length_ = 0;
    return;
  }
  std::memmove(buffer_, buffer_ + n, length_ - n);
  length_ -= n;
}

void Parser::push(std::uint8_t byte) {
  if (length_ == kMaxFrameLength) {  // only if the caller skipped next(): keep the newest bytes
    drop(1);
    ++stats_.dropped_bytes;
  }
  buffer_[length_++] = byte;
}

bool Parser::next(Frame& out) {
  for (;;) {
    if (length_ == 0) return false;
    if (buffer_[0] != kStxV2) {  // skip to the next candidate start
      std::size_t k = 1;
      while (k < length_ && buffer_[k] != kStxV2) ++k;
      stats_.dropped_bytes += static_cast<std::uint32_t>(k);
      drop(k);
      continue;
    }
    if (length_ < kHeaderLength) return false;
    const std::uint8_t incompat = buffer_[2];
    if ((incompat & ~kIncompatFlagSigned) != 0) {
      ++stats_.bad_flags;
      drop(1);
      continue;
    }
    const std::size_t n = buffer_[1];
    const bool is_signed = (incompat & kIncompatFlagSigned) != 0;
    const std::size_t total = kHeaderLength + n + kChecksumLength + (is_signed ? kSignatureLength : 0);
    if (length_ < total) return false;

    const std::uint32_t msgid = static_cast<std::uint32_t>(buffer_[7]) |
                                (static_cast<std::uint32_t>(buffer_[8]) << 8) |
                                (static_cast<std::uint32_t>(buffer_[9]) << 16);
    const MessageInfo* info = findMessage(msgid);
    if (info == nullptr) {
      ++stats_.unknown_ids;
      drop(1);
      continue;
    }
    std::uint16_t crc = crcAccumulate(buffer_ + 1, kHeaderLength - 1 + n, kCrcInit);
    crc = crcAccumulate(info->crc_extra, crc);
    const std::uint16_t wire_crc = static_cast<std::uint16_t>(
        buffer_[kHeaderLength + n] | (buffer_[kHeaderLength + n + 1] << 8));
    if (crc != wire_crc) {
      ++stats_.crc_errors;
      drop(1);
      continue;
    }
    if (is_signed) {
      ++stats_.signed_rejected;
      drop(total);
      continue;
    }

    out.seq = buffer_[4];
    out.sysid = buffer_[5];
    out.compid = buffer_[6];
    out.incompat_flags = incompat;
    out.compat_flags = buffer_[3];
    out.msgid = msgid;
    out.wire_length = static_cast<std::uint8_t>(n);
    // A longer payload than we know (a newer message version with more extensions) is cut to
    // what we know; a shorter one (truncated zeros) is zero-extended.
    const std::size_t keep = n < info->max_length ? n : info->max_length;
    std::memcpy(out.payload, buffer_ + kHeaderLength, keep);
    std::memset(out.payload + keep, 0, kMaxPayload - keep);
    drop(total);
    ++stats_.frames;
    return true;
  }
}

}  // namespace mavlink
}  // namespace pampc
