// Monotonic clock of the HAL. Used by the app to measure its own compute time; the tick time
// itself is handed to the app as an argument (t_now_s), so the SIL can drive it in simulated
// time while this clock still measures real (or modelled) compute.
//
// Epoch: whatever the implementation chose at construction (the linux clock uses the moment
// it was created), so that seconds stay small enough for a float scalar.
#pragma once

#include <cstdint>

namespace pampc {
namespace hal {

class Clock {
 public:
  // Nanoseconds since the clock's epoch; never decreases.
  virtual std::int64_t now_ns() const = 0;
  // Seconds since the clock's epoch (double: 1 ns resolution for ~100 days).
  double now_s() const { return static_cast<double>(now_ns()) * 1e-9; }

 protected:
  ~Clock() = default;  // not owned through this interface: no virtual destructor needed
};

}  // namespace hal
}  // namespace pampc
