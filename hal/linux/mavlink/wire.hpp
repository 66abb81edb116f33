// Little-endian field access on a payload buffer (MAVLink is little-endian on the wire).
// Byte-wise, so it is correct on any host and needs no alignment.
#pragma once

#include <cstdint>
#include <cstring>

namespace pampc {
namespace mavlink {
namespace wire {

inline void putU8(std::uint8_t* p, std::size_t off, std::uint8_t v) { p[off] = v; }
inline void putU16(std::uint8_t* p, std::size_t off, std::uint16_t v) {
  p[off] = static_cast<std::uint8_t>(v);
  p[off + 1] = static_cast<std::uint8_t>(v >> 8);
}
inline void putU32(std::uint8_t* p, std::size_t off, std::uint32_t v) {
  for (int i = 0; i < 4; ++i) p[off + i] = static_cast<std::uint8_t>(v >> (8 * i));
}
inline void putU64(std::uint8_t* p, std::size_t off, std::uint64_t v) {
  for (int i = 0; i < 8; ++i) p[off + i] = static_cast<std::uint8_t>(v >> (8 * i));
}
inline void putF32(std::uint8_t* p, std::size_t off, float v) {
  std::uint32_t bits = 0;
  std::memcpy(&bits, &v, sizeof bits);
  putU32(p, off, bits);
}

inline std::uint8_t getU8(const std::uint8_t* p, std::size_t off) { return p[off]; }
inline std::uint16_t getU16(const std::uint8_t* p, std::size_t off) {
  return static_cast<std::uint16_t>(p[off] | (p[off + 1] << 8));
}
inline std::uint32_t getU32(const std::uint8_t* p, std::size_t off) {
  std::uint32_t v = 0;
  for (int i = 0; i < 4; ++i) v |= static_cast<std::uint32_t>(p[off + i]) << (8 * i);
  return v;
}
inline std::uint64_t getU64(const std::uint8_t* p, std::size_t off) {
  std::uint64_t v = 0;
  for (int i = 0; i < 8; ++i) v |= static_cast<std::uint64_t>(p[off + i]) << (8 * i);
  return v;
}
inline float getF32(const std::uint8_t* p, std::size_t off) {
  const std::uint32_t bits = getU32(p, off);
  float v = 0.0f;
  std::memcpy(&v, &bits, sizeof v);
  return v;
}

}  // namespace wire
}  // namespace mavlink
}  // namespace pampc
