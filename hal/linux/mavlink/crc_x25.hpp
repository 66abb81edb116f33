// CRC-16/MCRF4XX ("X.25 CRC" in MAVLink's documents): polynomial 0x1021 bit-reflected (0x8408),
// initial value 0xFFFF, input and output reflected, no final xor. Check value of the ASCII
// string "123456789" is 0x6F91 (pinned in tests/mavlink/codec_test.cpp).
// constexpr so that the CRC_EXTRA of each message can be computed from its field list at
// compile time (see messages.hpp).
#pragma once

#include <cstddef>
#include <cstdint>

namespace pampc {
namespace mavlink {

constexpr std::uint16_t kCrcInit = 0xFFFF;

constexpr std::uint16_t crcAccumulate(std::uint8_t byte, std::uint16_t crc) {
  crc = static_cast<std::uint16_t>(crc ^ byte);
  for (int bit = 0; bit < 8; ++bit) {
    crc = (crc & 1u) ? static_cast<std::uint16_t>((crc >> 1) ^ 0x8408u)
                     : static_cast<std::uint16_t>(crc >> 1);
  }
  return crc;
}

constexpr std::uint16_t crcAccumulate(const std::uint8_t* data, std::size_t n, std::uint16_t crc) {
  for (std::size_t i = 0; i < n; ++i) crc = crcAccumulate(data[i], crc);
  return crc;
}

// Accumulates a NUL-terminated string (without the NUL).
constexpr std::uint16_t crcAccumulateString(const char* s, std::uint16_t crc) {
  for (; *s != '\0'; ++s) crc = crcAccumulate(static_cast<std::uint8_t>(*s), crc);
  return crc;
}

}  // namespace mavlink
}  // namespace pampc
