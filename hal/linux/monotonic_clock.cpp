#include "hal/linux/monotonic_clock.hpp"

#include <time.h>

namespace pampc {
namespace hal {
namespace rt {

MonotonicClock::MonotonicClock() : epoch_ns_(rawNowNs()) {}

std::int64_t MonotonicClock::rawNowNs() {
  timespec ts{};
  clock_gettime(CLOCK_MONOTONIC, &ts);
  return static_cast<std::int64_t>(ts.tv_sec) * 1000000000LL + ts.tv_nsec;
}

}  // namespace rt
}  // namespace hal
}  // namespace pampc
