// Where the four rotors sit and which way they spin: must match the firmware's mixer
// (firmware/control/mixer.hpp). Kept in one place so the sim and a test can compare the two.
#pragma once

#include <array>

#include <Eigen/Core>

namespace pampc {
namespace sim {

struct RotorLayout {
  std::array<Eigen::Vector3d, 4> position_b_m;  // rotor hub in body frame (x fwd, y left, z up)
  // Sign of the rotor's reaction (drag) torque about body +z per unit thrust: +1 pushes the body
  // counter-clockwise seen from above. A rotor spinning clockwise seen from above gives +1.
  std::array<double, 4> yaw_torque_sign;
};

// arm_length_m: centre of mass to rotor axis (the mixer's VehicleParams::arm_length_m).
RotorLayout defaultRotorLayout(double arm_length_m);

}  // namespace sim
}  // namespace pampc
