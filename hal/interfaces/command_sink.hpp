// Where the collective-thrust + body-rate command goes: to an external flight controller (PX4
// offboard, over MAVLink) or to the on-board body-rate loop (the app's own rate controller).
#pragma once

#include "firmware/common/status.hpp"
#include "firmware/messages/controller_io.hpp"

namespace pampc {
namespace hal {

template <typename S>
class CommandSink {
 public:
  // Sends one command (finite, within bounds: the app guarantees it). Called once per control
  // tick, right after the feedback phase, from the loop thread; must not block. The stream of
  // these calls is the proof of life for an external flight controller.
  virtual Status sendCommand(const RateCommand<S>& cmd) = 0;

  // True when an external flight controller closes the body-rate loop itself: the app then
  // skips its own rate loop and motor output.
  virtual bool closesRateLoop() const = 0;

 protected:
  ~CommandSink() = default;
};

}  // namespace hal
}  // namespace pampc
