// The conservative fallback law: level the vehicle (optionally damping its velocity) at hover
// thrust, with bounded body rates. Used when neither the solver nor a fresh shifted solution
// can command.
//
// With a trusted attitude/velocity (finite, valid, fresh estimate):
//   a_des  = -k_v v                      (world, horizontal tilt limited to max_tilt_rad)
//   z_des  = (a_des + g e_z) / |.|       desired thrust axis, heading kept
//   w      = k_att * (tilt error as a body rotation vector), yaw rate 0 (heading held)
//   c      = (g + a_des_z) / (k z_des . z_body)   clamped to [min_thrust, max_thrust]
// Without one (estimate NaN / lost / stale): zero rates and hover thrust g / k: the rate loop
// then holds the current attitude; nothing here can tell which way is up.
// k is the disturbance observer's thrust scale (the vehicle's acceleration per commanded
// thrust, disturbance_observer.hpp): a vehicle 30 % heavier than the model has k = 0.77 and
// would sink at 2.3 m/s^2 on g alone. 1 (the default) is the model's thrust map.
#pragma once

#include <cmath>

#include "firmware/common/types.hpp"
#include "firmware/messages/controller_io.hpp"
#include "firmware/control/controller_params.hpp"
#include "firmware/model/quaternion.hpp"
#include "firmware/common/state_layout.hpp"

namespace pampc {

template <typename S>
struct HoverHoldOutput {
  S thrust_m_s2;
  Vec3<S> bodyrate_rad_s;
};

// x may be used only when attitude_trusted; the result is always finite and within the bounds
// of p (and |w_i| <= hover_hold.max_bodyrate_rad_s).
// A thrust_scale that is not finite and positive is taken as 1.
template <typename S>
HoverHoldOutput<S> hoverHoldLaw(const ControllerParams<S>& p, const Vec<S, kNx>& x,
                                bool attitude_trusted, S thrust_scale = S(1)) {
  const PampcBounds<S>& b = p.bounds;
  const HoverHoldGains<S>& h = p.hover_hold;
  const S g = p.gravity_m_s2;
  const S k = (std::isfinite(thrust_scale) && thrust_scale > S(0)) ? thrust_scale : S(1);
  HoverHoldOutput<S> out{g / k, Vec3<S>::Zero()};
  Vec4<S> q = x.template segment<4>(sx::kQuat);
  const Vec3<S> v = x.template segment<3>(sx::kVel);
  if (attitude_trusted && x.allFinite() && quat::normalise(q)) {
    // desired acceleration: damp the velocity, horizontal part bounded by the tilt limit
    Vec3<S> a_des = -h.velocity_gain_1_s * v;
    const S a_xy_max = g * std::tan(h.max_tilt_rad);
    const S a_xy = a_des.template head<2>().norm();
    if (a_xy > a_xy_max) a_des.template head<2>() *= a_xy_max / a_xy;
    a_des[2] = std::fmin(std::fmax(a_des[2], S(-0.5) * g), S(0.5) * g);
    Vec3<S> z_des = a_des + Vec3<S>(S(0), S(0), g);
    z_des.normalize();
    const Mat3<S> r = quat::toRotationMatrix(q);
    const Vec3<S> z_body = r.col(2);
    // rotation taking z_body onto z_des, expressed in the body frame
    const Vec3<S> axis_w = z_body.cross(z_des);
    const S sin_a = axis_w.norm();
    const S cos_a = z_body.dot(z_des);
    const S angle = std::atan2(sin_a, cos_a);
    Vec3<S> rot_b = Vec3<S>::Zero();
    if (sin_a > S(1e-9)) rot_b = r.transpose() * (axis_w / sin_a) * angle;
    out.bodyrate_rad_s = h.attitude_gain_1_s * rot_b;
    out.bodyrate_rad_s[2] = S(0);  // hold heading
    // collective: vertical acceleration at the current tilt, never more than 2x hover
    const S cos_tilt = std::fmax(z_body[2], S(0.5));
    out.thrust_m_s2 = (g + a_des[2]) / cos_tilt / k;
  }
  // output edge: finite and within bounds, whatever happened above
  const S rate_xy = std::fmin(h.max_bodyrate_rad_s, b.max_bodyrate_xy);
  const S rate_z = std::fmin(h.max_bodyrate_rad_s, b.max_bodyrate_z);
  if (!std::isfinite(out.thrust_m_s2)) out.thrust_m_s2 = g / k;
  if (!out.bodyrate_rad_s.allFinite()) out.bodyrate_rad_s.setZero();
  out.thrust_m_s2 = std::fmin(std::fmax(out.thrust_m_s2, b.min_thrust), b.max_thrust);
  out.bodyrate_rad_s[0] = std::fmin(std::fmax(out.bodyrate_rad_s[0], -rate_xy), rate_xy);
  out.bodyrate_rad_s[1] = std::fmin(std::fmax(out.bodyrate_rad_s[1], -rate_xy), rate_xy);
  out.bodyrate_rad_s[2] = std::fmin(std::fmax(out.bodyrate_rad_s[2], -rate_z), rate_z);
  return out;
}

}  // namespace pampc
