// Four rotor thrusts to the motors (ESCs on a board, the simulated motors in the SIL).
#pragma once

#include "firmware/common/status.hpp"
#include "firmware/messages/controller_io.hpp"

namespace pampc {
namespace hal {

template <typename S>
class MotorOutput {
 public:
  // Writes one set of rotor thrusts (N, motor order of firmware/control/mixer.hpp). Called once
  // per rate tick from the loop thread; must not block.
  virtual Status writeMotors(const MotorCommand<S>& cmd) = 0;

 protected:
  ~MotorOutput() = default;
};

}  // namespace hal
}  // namespace pampc
