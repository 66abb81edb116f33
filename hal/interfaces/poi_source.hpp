// Where the point of interest comes from: the perception front end's tracked features
// (their centroid in world frame, with the count), or a fixed / moving point.
#pragma once

#include "firmware/messages/controller_io.hpp"

namespace pampc {
namespace hal {

template <typename S>
class PoiSource {
 public:
  // The most recent point of interest; valid = false when there is none (no features tracked).
  // Called once per control tick from the loop thread; must not block.
  virtual PoiMeasurement<S> latestPoi() = 0;

 protected:
  ~PoiSource() = default;
};

}  // namespace hal
}  // namespace pampc
