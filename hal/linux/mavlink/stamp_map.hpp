// What a received time_usec means on the board, and whether it is believable (issue 12: the
// SIL stamps an estimate with its time of validity; the board must mean the same).
// Pure: the offset and "now" are arguments. UdpBoardIo calls it for ODOMETRY and PAMPC_POI.
//
//   board_ns = time_usec * 1000 - offset_ns        (offset: sender's clock minus the HAL clock)
//
// The offset comes from TIMESYNC (time_sync.hpp) for a sender on the flight controller's clock,
// or is CLOCK_MONOTONIC at the HAL clock's epoch for a sender on this board's CLOCK_MONOTONIC
// (the HAL clock is CLOCK_MONOTONIC minus that epoch: hal/linux/monotonic_clock.hpp).
// Refused, with a defined answer (the frame is dropped and counted; the last estimate ages out
// through estimate_timeout_s as if the frame had not come):
//   time_usec == 0                   the sender has no time (MAVLink gives 0 no other meaning)
//   board_ns > now + future_tol      from the future: a wrong offset or a wrong clock
//   board_ns < now - max_age         too old to fly on (or a wrong offset)
#pragma once

#include <cstdint>

namespace pampc {
namespace mavlink {

// The parameter file's stamp_source / poi_stamp_source values.
enum class StampSource : std::uint8_t {
  kReception = 0,       // the HAL clock when the frame was read (the behaviour before issue 12)
  kSenderTimesync = 1,  // the sender's time_usec on the flight controller's clock, via TIMESYNC
  kBoardMonotonic = 2,  // the sender's time_usec on this board's CLOCK_MONOTONIC (PAMPC_POI only)
};

enum class StampVerdict : std::uint8_t { kMapped, kZero, kFuture, kStale };

struct StampLimits {
  std::int64_t future_tolerance_ns = 5'000'000;  // 5 ms beyond the sync's own error bound (UdpBoardIo adds rtt / 2)
  std::int64_t max_age_ns = 500'000'000;         // 0.5 s: older than any latency we can fly with
};

// Maps time_usec to HAL-clock ns in board_ns (set only when kMapped).
inline StampVerdict mapStamp(std::uint64_t time_usec, std::int64_t offset_ns, std::int64_t now_ns,
                             const StampLimits& limits, std::int64_t& board_ns) {
  if (time_usec == 0) return StampVerdict::kZero;
  // Beyond ~292 years of microseconds the ns count does not fit: certainly not a time of ours.
  constexpr std::uint64_t kMaxUsec = static_cast<std::uint64_t>(INT64_MAX / 1000) - 1;
  if (time_usec > kMaxUsec) return StampVerdict::kFuture;
  const std::int64_t sender_ns = static_cast<std::int64_t>(time_usec) * 1000;
  // Overflow-checked: time_usec comes off the wire, the offset from the sync (a sum that does not
  // fit is no time of ours either way: future when the sender's count is the larger).
  std::int64_t t = 0, ahead_ns = 0;
  if (__builtin_sub_overflow(sender_ns, offset_ns, &t)) return offset_ns < 0 ? StampVerdict::kFuture : StampVerdict::kStale;
  if (__builtin_sub_overflow(t, now_ns, &ahead_ns)) return t > now_ns ? StampVerdict::kFuture : StampVerdict::kStale;
  if (ahead_ns > limits.future_tolerance_ns) return StampVerdict::kFuture;
  if (ahead_ns < -limits.max_age_ns) return StampVerdict::kStale;
  board_ns = t;
  return StampVerdict::kMapped;
}

}  // namespace mavlink
}  // namespace pampc
