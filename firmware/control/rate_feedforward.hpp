// Body-rate feed-forward from the reference attitudes of consecutive nodes (differential
// flatness, discretely): the input of a node is held over its interval (zero-order hold), so the
// rates that carry the reference attitude of node i to that of node i + 1 in dt are the rates
// the trajectory needs there. Without them the input cost R pulls the rates towards 0 and the
// vehicle lags every turn of its thrust axis (a 3 m/s circle of 2 m turns it at 1.5 rad/s).
//
// Two forms:
//   bodyRatesBetween: the whole rotation q_i -> q_{i+1} in the body frame of q_i,
//     w = 2 vec(conj(q_i) (x) q_{i+1}) / dt (the small-angle form of the rotation vector: at
//     0.15 rad per node its error is below 0.1 %), for nodes whose heading is a reference;
//   tiltRatesBetween: only the turn of the thrust axis z_i -> z_{i+1}, in the body axes of the
//     attitude the vehicle is predicted to have (a free heading: the reference's yaw means
//     nothing there). From z' = R (w x e_z) = R [w_y, -w_x, 0]': w_x = -y_b . z', w_y = x_b . z',
//     w_z = 0 (the heading's rate is the MPC's choice).
// Both are clamped to the rate bounds (a reference the inputs cannot follow is no help).
#pragma once

#include <cmath>

#include "firmware/common/types.hpp"
#include "firmware/model/quaternion.hpp"

namespace pampc {

template <typename S>
Vec3<S> clampRates(const Vec3<S>& w, S max_xy_rad_s, S max_z_rad_s) {
  Vec3<S> c;
  c[0] = std::fmax(-max_xy_rad_s, std::fmin(w[0], max_xy_rad_s));
  c[1] = std::fmax(-max_xy_rad_s, std::fmin(w[1], max_xy_rad_s));
  c[2] = std::fmax(-max_z_rad_s, std::fmin(w[2], max_z_rad_s));
  return c;
}

// q0, q1 unit quaternions (w, x, y, z) body -> world; dt_s > 0.
template <typename S>
Vec3<S> bodyRatesBetween(const Vec4<S>& q0, const Vec4<S>& q1, S dt_s) {
  const Vec4<S> d = quat::multiply<S>(quat::conjugate<S>(q0), quat::alignHemisphere<S>(q1, q0));
  return (S(2) / dt_s) * d.template segment<3>(1);
}

// q_ref0, q_ref1: the reference attitudes (only their thrust axes are read); q_body: the attitude
// whose body axes express the rates.
template <typename S>
Vec3<S> tiltRatesBetween(const Vec4<S>& q_ref0, const Vec4<S>& q_ref1, const Vec4<S>& q_body, S dt_s) {
  const Vec3<S> z_rate = (quat::bodyZAxisInWorld<S>(q_ref1) - quat::bodyZAxisInWorld<S>(q_ref0)) / dt_s;
  const Vec3<S> x_b = quat::rotate<S>(q_body, Vec3<S>::UnitX());
  const Vec3<S> y_b = quat::rotate<S>(q_body, Vec3<S>::UnitY());
  return Vec3<S>(-y_b.dot(z_rate), x_b.dot(z_rate), S(0));
}

}  // namespace pampc
