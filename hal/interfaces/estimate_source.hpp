// Where the state estimate comes from (VIO on the board, the simulated VIO model in the SIL).
#pragma once

#include "firmware/messages/controller_io.hpp"

namespace pampc {
namespace hal {

template <typename S>
class EstimateSource {
 public:
  // The most recent estimate received, as it was received: stamp_s is its time of validity on
  // the HAL clock's time base, `valid` is false while nothing was received or the estimator
  // reports it is lost. Staleness (an old stamp) is for the controller to judge, not the
  // source. Called once per control tick from the loop thread; must not block.
  virtual StateEstimate<S> latestEstimate() = 0;

 protected:
  ~EstimateSource() = default;
};

}  // namespace hal
}  // namespace pampc
