// Shared helpers of the SQP tests: hover states, a 2 m hover-to-hover problem, a circle
// reference, and the dense Gauss-Newton blocks J'WJ, J'Wr computed the plain way.
#pragma once

#include <cmath>

#include "firmware/model/quaternion.hpp"
#include "tests/solver/test_ocp.hpp"

namespace pampc {
namespace test {

template <typename S>
Vec<S, kNx> hoverState(const Vec3<S>& p, S yaw_rad = S(0)) {
  Vec<S, kNx> x = Vec<S, kNx>::Zero();
  x.template segment<3>(sx::kPos) = p;
  x.template segment<4>(sx::kQuat) = quat::fromYaw(yaw_rad);
  return x;
}

template <typename S>
Vec<S, kNu> hoverInput() {
  return Vec<S, kNu>(S(9.81), S(0), S(0), S(0));
}

// Circle of radius r (m) at height z at speed v (m/s), heading fixed, sampled at the nodes.
template <class Ocp>
void setCircleReference(Ocp& ocp, double radius_m, double speed_m_s, double z_m, double t0_s) {
  using S = typename Ocp::Scalar;
  const double w = speed_m_s / radius_m;
  for (int i = 0; i <= Ocp::kNmax; ++i) {
    const double t = t0_s + i * static_cast<double>(ocp.dt());
    Vec<S, kNx> x = hoverState<S>(Vec3<S>(S(radius_m * std::cos(w * t)),
                                          S(radius_m * std::sin(w * t)), S(z_m)));
    x.template segment<3>(sx::kVel) << S(-speed_m_s * std::sin(w * t)),
        S(speed_m_s * std::cos(w * t)), S(0);
    const double a = speed_m_s * w;  // centripetal acceleration
    Vec<S, kNu> u = hoverInput<S>();
    u[0] = S(std::sqrt(9.81 * 9.81 + a * a));
    ocp.setReference(i, x, u);
  }
}

}  // namespace test
}  // namespace pampc
