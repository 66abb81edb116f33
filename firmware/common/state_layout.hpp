// Layout of the quadrotor state and input vectors (paper Eq. 3).
//   x = [p (3, m, world), q = (qw, qx, qy, qz) (4, body->world, Hamilton), v (3, m/s, world)]
//   u = [c (mass-normalised collective thrust, m/s^2), wx, wy, wz (body rates, rad/s, body frame)]
// Frames: world and body are x forward, y left, z up; gravity is (0, 0, -g).
#pragma once

namespace pampc {

constexpr int kNx = 10;
constexpr int kNu = 4;

namespace sx {  // state indices
constexpr int kPos = 0;
constexpr int kQuat = 3;  // qw at kQuat, then qx, qy, qz
constexpr int kVel = 7;
}  // namespace sx

namespace su {  // input indices
constexpr int kThrust = 0;   // m/s^2
constexpr int kRate = 1;     // wx at kRate, then wy, wz (rad/s)
}  // namespace su

}  // namespace pampc
