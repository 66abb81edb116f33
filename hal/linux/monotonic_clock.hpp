// The linux HAL clock: CLOCK_MONOTONIC, with its epoch at construction so that tick times in
// seconds stay small (a float scalar keeps sub-millisecond resolution for hours).
#pragma once

#include <cstdint>

#include "hal/interfaces/clock.hpp"

namespace pampc {
namespace hal {
namespace rt {

class MonotonicClock final : public Clock {
 public:
  MonotonicClock();
  std::int64_t now_ns() const override { return rawNowNs() - epoch_ns_; }

  // CLOCK_MONOTONIC itself (ns), the time base of clock_nanosleep(TIMER_ABSTIME).
  static std::int64_t rawNowNs();
  std::int64_t epochRawNs() const { return epoch_ns_; }
  std::int64_t toRawNs(std::int64_t clock_ns) const { return clock_ns + epoch_ns_; }

 private:
  std::int64_t epoch_ns_;
};

}  // namespace rt
}  // namespace hal
}  // namespace pampc
