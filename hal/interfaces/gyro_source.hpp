// Measured body rates for the fast body-rate loop (IMU gyro). Optional: without one the rate
// loop uses the body rate carried by the latest state estimate.
#pragma once

#include "firmware/common/types.hpp"

namespace pampc {
namespace hal {

template <typename S>
struct GyroSample {
  S stamp_s = S(0);
  Vec3<S> rate_rad_s = Vec3<S>::Zero();  // body frame (x forward, y left, z up)
  bool valid = false;
};

template <typename S>
class GyroSource {
 public:
  // The most recent gyro sample; called once per rate tick; must not block.
  virtual GyroSample<S> latestGyro() = 0;

 protected:
  ~GyroSource() = default;
};

}  // namespace hal
}  // namespace pampc
