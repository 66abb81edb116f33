// The two-step heading (paper Sec. VI, "Drawbacks of a two-step approach"): instead of a
// perception cost, the heading reference of each node is turned so that the horizontal
// projection of the camera's optical axis points at the point of interest. It is what a user
// without PAMPC would fly (plain MPC + "yaw at the target"), and the baseline PAMPC is measured
// against; with PAMPC on it also gives the perception cost a heading to start from.
//
//   aimed = aimHeadingAt(ref, poi_w, camera_yaw_offset_rad)
//
// The tilt of the reference (its thrust axis) is kept; only the yaw about it changes, so the
// acceleration the reference asks for is unchanged. The node's heading becomes tracked
// (free_heading = false). Nothing changes when the point is within min_distance_m of the
// reference position horizontally (the bearing is undefined there).
#pragma once

#include <cmath>

#include "firmware/common/types.hpp"
#include "firmware/model/quaternion.hpp"
#include "firmware/common/state_layout.hpp"
#include "firmware/ocp/pampc_problem_data.hpp"

namespace pampc {

// Yaw of the camera's optical axis relative to the body x axis, in the horizontal plane of a
// level body: atan2 of the axis' body y, x components. false when the axis is within ~3 deg of
// vertical (a down- or up-looking camera: heading cannot aim it).
template <typename S>
bool cameraYawOffset(const Vec4<S>& q_B_C, S& offset_rad) {
  const Vec3<S> axis_b = quat::rotate(q_B_C, Vec3<S>(S(0), S(0), S(1)));
  const S horizontal = axis_b.template head<2>().norm();
  if (!(horizontal > S(0.05))) return false;
  offset_rad = std::atan2(axis_b[1], axis_b[0]);
  return true;
}

// Returns true when ref was aimed at poi_w. The yaw starts from the level-body answer and is
// corrected for the tilt by a few fixed-point steps on the azimuth of the tilted optical axis
// (q_B_C: the camera's orientation in the body).
template <typename S>
bool aimHeadingAt(NodeReference<S>& ref, const Vec3<S>& poi_w, const Vec4<S>& q_B_C,
                  S camera_yaw_offset_rad, S min_distance_m = S(0.2)) {
  const Vec3<S> p = ref.x_ref.template segment<3>(sx::kPos);
  const Vec2<S> d = (poi_w - p).template head<2>();
  if (!d.allFinite() || !(d.norm() > min_distance_m)) return false;
  const S bearing = std::atan2(d[1], d[0]);
  const Vec4<S> q_ref = ref.x_ref.template segment<4>(sx::kQuat);
  const Vec3<S> thrust_axis = quat::toRotationMatrix(q_ref).col(2);
  const Vec3<S> axis_b = quat::rotate(q_B_C, Vec3<S>(S(0), S(0), S(1)));
  const S two_pi = S(6.283185307179586);
  // error of the optical axis azimuth against the bearing for a yaw; false: axis near vertical
  auto azimuthError = [&](S yaw, Vec4<S>& q, S& err) {
    q = quat::fromThrustAxisAndYaw(thrust_axis, yaw);
    const Vec3<S> axis_w = quat::rotate(q, axis_b);
    if (!(axis_w.template head<2>().norm() > S(0.05))) return false;
    err = std::remainder(bearing - std::atan2(axis_w[1], axis_w[0]), two_pi);
    return true;
  };
  S yaw = bearing - camera_yaw_offset_rad;
  Vec4<S> q;
  S err = S(0);
  bool ok = azimuthError(yaw, q, err);
  S prev_yaw = yaw, prev_err = err;
  for (int it = 0; ok && it < 6 && std::fabs(err) > S(1e-4); ++it) {
    // secant step on err(yaw) (the first step assumes d err / d yaw = -1, exact when level)
    const S slope = (it == 0) ? S(-1) : (err - prev_err) / (yaw - prev_yaw);
    if (!(std::fabs(slope) > S(1e-3))) break;
    prev_yaw = yaw;
    prev_err = err;
    yaw -= err / slope;
    Vec4<S> q_next;
    S err_next;
    if (!azimuthError(yaw, q_next, err_next)) break;
    q = q_next;
    err = err_next;
  }
  if (!ok) q = quat::fromThrustAxisAndYaw(thrust_axis, bearing - camera_yaw_offset_rad);
  ref.x_ref.template segment<4>(sx::kQuat) = quat::alignHemisphere(q, q_ref);
  ref.free_heading = false;
  return true;
}

}  // namespace pampc
