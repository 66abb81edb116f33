#include "sim/rotor_layout.hpp"

#include <cmath>

namespace pampc {
namespace sim {

// Same order, positions and spins as firmware/control/mixer.hpp (QuadXMixer):
//   0 front-left CW, 1 rear-left CCW, 2 rear-right CW, 3 front-right CCW (seen from above);
//   a CW rotor's drag torque pushes the body counter-clockwise (+z).
RotorLayout defaultRotorLayout(double arm_length_m) {
  const double d = arm_length_m / std::sqrt(2.0);
  RotorLayout l;
  l.position_b_m = {Eigen::Vector3d(d, d, 0), Eigen::Vector3d(-d, d, 0), Eigen::Vector3d(-d, -d, 0),
                    Eigen::Vector3d(d, -d, 0)};
  l.yaw_torque_sign = {+1.0, -1.0, +1.0, -1.0};
  return l;
}

}  // namespace sim
}  // namespace pampc
