// The operator's side of the app: requests (take off, land, hold, a hover goal), the flight
// controller's mode (engagement), and where the app's answers and mode changes go. On the board
// it is the MAVLink link (COMMAND_LONG / SET_POSITION_TARGET_LOCAL_NED in, COMMAND_ACK /
// STATUSTEXT out, PX4's HEARTBEAT for its mode); tests script it. Optional: an app without one
// flies the hover reference it was given, as before (the SIL).
#pragma once

#include "firmware/common/status.hpp"
#include "firmware/messages/operator_io.hpp"

namespace pampc {
namespace hal {

template <typename S>
class OperatorLink {
 public:
  // The next request that arrived, oldest first; false when there is none. Called from the loop
  // thread at the start of a control tick until it returns false (the link bounds the queue).
  virtual bool nextRequest(OperatorRequest<S>& out) = 0;
  // The flight controller's mode as last reported.
  virtual VehicleModeReport vehicleMode() const = 0;
  // The app's answer to a request: kOk accepted, else refused with a static reason.
  virtual void answerRequest(const OperatorRequest<S>& request, Status result, const char* reason) = 0;
  // A change of operator mode, with a static reason (logged and sent to the ground).
  virtual void announceMode(OperatorMode from, OperatorMode to, const char* reason) = 0;

 protected:
  ~OperatorLink() = default;
};

}  // namespace hal
}  // namespace pampc
