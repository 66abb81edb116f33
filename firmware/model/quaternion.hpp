// Unit-quaternion algebra on plain 4-vectors stored (w, x, y, z), Hamilton convention.
// q rotates body-frame vectors into the world frame: v_W = rotate(q, v_B) = R(q) v_B.
// (The paper prints the transpose of R(q) as "Q"; we use the standard R(q) and test it.)
#pragma once

#include <cmath>

#include "firmware/common/types.hpp"

namespace pampc {
namespace quat {

template <typename S>
Vec4<S> identity() {
  return Vec4<S>(S(1), S(0), S(0), S(0));
}

template <typename S>
Vec4<S> multiply(const Vec4<S>& a, const Vec4<S>& b) {
  return Vec4<S>(a[0] * b[0] - a[1] * b[1] - a[2] * b[2] - a[3] * b[3],
                 a[0] * b[1] + a[1] * b[0] + a[2] * b[3] - a[3] * b[2],
                 a[0] * b[2] - a[1] * b[3] + a[2] * b[0] + a[3] * b[1],
                 a[0] * b[3] + a[1] * b[2] - a[2] * b[1] + a[3] * b[0]);
}

template <typename S>
Vec4<S> conjugate(const Vec4<S>& q) {
  return Vec4<S>(q[0], -q[1], -q[2], -q[3]);
}

// R(q) e_z: the body z axis (the thrust direction) in the world frame, the third column of
// toRotationMatrix(q), which takes it from here. Polynomial in q: defined (and smooth) off unit
// norm too.
template <typename S>
Vec3<S> bodyZAxisInWorld(const Vec4<S>& q) {
  const S w = q[0], x = q[1], y = q[2], z = q[3];
  return Vec3<S>(S(2) * (w * y + x * z), S(2) * (y * z - w * x), S(1) - S(2) * (x * x + y * y));
}

// d (s R(q) e_z) / dq (3x4, columns w, x, y, z) for a scalar s that does not depend on q:
// s = 1 is the Jacobian of bodyZAxisInWorld; the dynamics pass the thrust c (dv'/dq). s is
// folded into the entries (2s, -2s, -4s times one component), so it costs nothing at s = 1.
template <typename S>
Mat<S, 3, 4> bodyZAxisInWorldJacobian(const Vec4<S>& q, S s = S(1)) {
  const S w = q[0], x = q[1], y = q[2], z = q[3];
  const S s2 = S(2) * s;
  Mat<S, 3, 4> j;
  j << s2 * y, s2 * z, s2 * w, s2 * x,
       -s2 * x, -s2 * w, s2 * z, s2 * y,
       S(0), -S(2) * s2 * x, -S(2) * s2 * y, S(0);
  return j;
}

// Rotation matrix R(q) (body -> world) of a unit quaternion.
template <typename S>
Mat3<S> toRotationMatrix(const Vec4<S>& q) {
  const S w = q[0], x = q[1], y = q[2], z = q[3];
  const Vec3<S> z_b = bodyZAxisInWorld(q);
  Mat3<S> r;
  r << S(1) - S(2) * (y * y + z * z), S(2) * (x * y - w * z), z_b[0],
      S(2) * (x * y + w * z), S(1) - S(2) * (x * x + z * z), z_b[1],
      S(2) * (x * z - w * y), S(2) * (y * z + w * x), z_b[2];
  return r;
}

template <typename S>
Vec3<S> rotate(const Vec4<S>& q, const Vec3<S>& v) {
  return toRotationMatrix(q) * v;
}

// Returns false (and leaves q unchanged) when the norm is not finite or is too small to trust.
template <typename S>
bool normalise(Vec4<S>& q) {
  const S n = q.norm();
  if (!(n > S(1e-6)) || !std::isfinite(n)) return false;
  q /= n;
  return true;
}

// q and -q are the same attitude. Returns the representative of q in the hemisphere of ref
// (non-negative dot product), so differences against ref are small.
template <typename S>
Vec4<S> alignHemisphere(const Vec4<S>& q, const Vec4<S>& ref) {
  return (q.dot(ref) < S(0)) ? Vec4<S>(-q) : q;
}

// Quaternion from yaw about world z (rad).
template <typename S>
Vec4<S> fromYaw(S yaw_rad) {
  return Vec4<S>(std::cos(yaw_rad / S(2)), S(0), S(0), std::sin(yaw_rad / S(2)));
}

// Quaternion from an axis-angle rotation vector (rad).
template <typename S>
Vec4<S> fromRotationVector(const Vec3<S>& rv) {
  const S angle = rv.norm();
  if (angle < S(1e-12)) return Vec4<S>(S(1), rv[0] / S(2), rv[1] / S(2), rv[2] / S(2)).normalized();
  const S s = std::sin(angle / S(2)) / angle;
  return Vec4<S>(std::cos(angle / S(2)), rv[0] * s, rv[1] * s, rv[2] * s);
}

// Attitude whose body z axis is thrust_axis_w (world, any length > 0) and whose body x axis
// points along yaw_rad as far as the tilt allows (differential flatness: x_b is the yaw
// direction projected onto the plane normal to z_b). A thrust axis that is zero, non-finite,
// horizontal or pointing down, or parallel to the yaw direction, gives the level attitude
// fromYaw(yaw_rad). The result is in the hemisphere of fromYaw(yaw_rad).
template <typename S>
Vec4<S> fromThrustAxisAndYaw(const Vec3<S>& thrust_axis_w, S yaw_rad) {
  const Vec4<S> level = fromYaw(yaw_rad);
  if (!thrust_axis_w.allFinite() || !(thrust_axis_w.norm() > S(1e-3)) || thrust_axis_w[2] <= S(0))
    return level;
  const Vec3<S> z_b = thrust_axis_w.normalized();
  const Vec3<S> x_c(std::cos(yaw_rad), std::sin(yaw_rad), S(0));
  Vec3<S> y_b = z_b.cross(x_c);
  if (!(y_b.norm() > S(1e-6))) return level;
  y_b.normalize();
  const Vec3<S> x_b = y_b.cross(z_b);
  Mat3<S> r;
  r.col(0) = x_b;
  r.col(1) = y_b;
  r.col(2) = z_b;
  const Eigen::Quaternion<S> eq(r);
  Vec4<S> q(eq.w(), eq.x(), eq.y(), eq.z());
  if (!normalise(q)) return level;
  return alignHemisphere(q, level);
}

}  // namespace quat
}  // namespace pampc
