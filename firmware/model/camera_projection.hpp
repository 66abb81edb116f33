// The perception chain of paper Eq. 4-6: a point of interest seen by the body-mounted camera.
//
//   p_c     = R_CB (R(q)^T (p_f - p) - p_B_C)                       (Eq. 4; R_CB = R(q_B_C)^T)
//   s       = (fx p_cx / z_eff(p_cz), fy p_cy / z_eff(p_cz))        (Eq. 5 with a depth floor)
//   p_c_dot = -w_c x p_c - v_c + R_CW v_f                           (replaces the loose Eq. 8-9)
//             with w_c = R_CB w (camera angular velocity, camera frame) and
//             v_c = R_CB (R^T v + w x p_B_C) (camera linear velocity, camera frame)
//   s_dot   = d s / d t, the exact time derivative of s above (chain rule through z_eff)
//
// Frames (DESIGN.md): world and body x forward, y left, z up; camera z along the optical axis,
// x to the image's right, y to the image's bottom. q_B_C rotates camera vectors into the body.
//
// Depth floor (deliberate decision, replaces the reference code's "p_cz + 0.1" bias, which is
// singular 0.1 m behind the camera and flips sign beyond):
//   z_eff(z) = z                 for z >= 2a
//            = a + z^2 / (4a)    for 0 <= z < 2a
//            = a                 for z < 0,          a = min_depth_m > 0
// z_eff is C1 and >= a everywhere, so s and s_dot are finite, continuous and never singular for
// any point; in front at depth >= 2a it is exactly the pinhole model. Behind the camera s keeps
// the sign of (p_cx, p_cy) (no flip) with |s| <= f |p_c,xy| / a. `in_front` (p_cz > 0) is
// reported for visibility checks; it does not change the residual.
// Limitation to know: behind the camera d s / d p_cz = 0, so the projection alone gives no
// gradient that turns the camera towards a point straight behind it.
//
// The quaternion need not be unit: R(q) is the polynomial formula of quat::toRotationMatrix, so
// p_c and s are smooth in q (what finite differences see). p_c_dot assumes the kinematics of a
// unit quaternion (R' = R [w]x), which the dynamics preserve.
//
// Focal lengths are parameters: fx = fy = 1 gives normalised image coordinates (the OCP's choice).
#pragma once

#include <cmath>

#include "firmware/common/status.hpp"
#include "firmware/common/types.hpp"
#include "firmware/model/quaternion.hpp"
#include "firmware/common/state_layout.hpp"

namespace pampc {

// z_eff and its first two derivatives (C1 depth floor, see the file comment).
template <typename S>
struct DepthFloor {
  S value;
  S d1;  // d z_eff / d z (continuous)
  S d2;  // d^2 z_eff / d z^2 (piecewise constant)
};

template <typename S>
DepthFloor<S> depthFloor(S z_m, S min_depth_m) {
  const S a = min_depth_m;
  if (z_m >= S(2) * a) return {z_m, S(1), S(0)};
  if (z_m >= S(0)) return {a + z_m * z_m / (S(4) * a), z_m / (S(2) * a), S(1) / (S(2) * a)};
  return {a, S(0), S(0)};
}

template <typename S>
Mat3<S> skew(const Vec3<S>& a) {
  Mat3<S> m;
  m << S(0), -a[2], a[1], a[2], S(0), -a[0], -a[1], a[0], S(0);
  return m;
}

template <typename S>
struct CameraProjection {
  Vec3<S> p_c = Vec3<S>::Zero();      // point in camera frame (m)
  Vec3<S> p_c_dot = Vec3<S>::Zero();  // its time derivative (m/s)
  Vec2<S> s = Vec2<S>::Zero();        // image position relative to the principal point (px, or normalised)
  Vec2<S> s_dot = Vec2<S>::Zero();    // image velocity (px/s, or 1/s)
  S depth_eff_m = S(0);               // z_eff(p_cz)
  bool in_front = false;              // p_cz > 0
};

// The image-plane Jacobians (what the OCP needs), see projectImageWithJacobians.
template <typename S>
struct ImageJacobians {
  Mat<S, 2, 7> ds_dpq;      // d s / d (p, q); s depends on neither v nor u
  Mat<S, 2, kNx> dsdot_dx;
  Mat<S, 2, 3> dsdot_dw;    // d s_dot / d (wx, wy, wz); s_dot does not depend on thrust
};

// g^T d (R(q)^T y) / d q for each row g of A (M x 3), without forming the 3x4 Jacobian. With
// v = (qx, qy, qz): R(q)^T y = y - 2 w (v x y) + 2 v x (v x y) (the polynomial R of quat::).
template <typename S, int M>
Mat<S, M, 4> rowsTimesRotateTransposeJacobian(const Vec4<S>& q, const Vec3<S>& y,
                                              const Mat<S, M, 3>& a) {
  const S w = q[0];
  const Vec3<S> v = q.template tail<3>();
  const Vec3<S> vxy = v.cross(y);
  const S vy = v.dot(y);
  Mat<S, M, 4> out;
  for (int r = 0; r < M; ++r) {
    const Vec3<S> g = a.row(r).transpose();
    out(r, 0) = S(-2) * g.dot(vxy);
    out.row(r).template tail<3>() =
        (S(2) * (w * g.cross(y) + vy * g + g.dot(v) * y - S(2) * g.dot(y) * v)).transpose();
  }
  return out;
}

// Where a camera sees a point: the exact pinhole of Eq. 4-5, no depth floor. What the app logs
// and what the SIL's camera measures; the OCP's project() is the floored form of the same
// formula (equal for depth >= 2 min_depth_m).
template <typename S>
struct CameraView {
  Vec3<S> p_c = Vec3<S>::Zero();  // point in camera frame (m); p_c[2] is its depth
  Vec2<S> s = Vec2<S>::Zero();    // image position relative to the principal point (px); 0 unless in_front
  bool in_front = false;          // depth > the caller's minimum: s is valid
};

// The frames and relative motion behind one projection (CameraModel::kinematics).
template <typename S>
struct CameraKinematics {
  Mat3<S> R_BW;       // world -> body, R(q)^T
  Mat3<S> R_CW;       // world -> camera
  Vec3<S> d_w;        // p_f - p (world)
  Vec3<S> e_b;        // R^T d: point relative to the body origin, body frame
  Vec3<S> rel_vel_w;  // v_f - v (world)
};

template <typename S>
class CameraModel {
 public:
  using State = Vec<S, kNx>;
  using Input = Vec<S, kNu>;

  CameraModel() { setRotation(Vec4<S>(S(1), S(0), S(0), S(0))); }

  // q_B_C must be finite and unit within 1e-3 (it is renormalised); p_B_C finite.
  Status setExtrinsics(const Vec3<S>& p_B_C_m, const Vec4<S>& q_B_C) {
    if (!p_B_C_m.allFinite() || !q_B_C.allFinite()) return Status::kNonFiniteInput;
    if (std::abs(q_B_C.norm() - S(1)) > S(1e-3)) return Status::kInvalidArgument;
    p_B_C_m_ = p_B_C_m;
    setRotation(q_B_C.normalized());
    return Status::kOk;
  }

  // fx = fy = 1: normalised image coordinates.
  Status setFocalLengths(S fx_px, S fy_px) {
    if (!std::isfinite(fx_px) || !std::isfinite(fy_px)) return Status::kNonFiniteInput;
    if (!(fx_px > S(0)) || !(fy_px > S(0))) return Status::kInvalidArgument;
    fx_ = fx_px;
    fy_ = fy_px;
    return Status::kOk;
  }

  Status setMinDepth(S min_depth_m) {
    if (!std::isfinite(min_depth_m)) return Status::kNonFiniteInput;
    if (!(min_depth_m > S(0))) return Status::kInvalidArgument;
    min_depth_m_ = min_depth_m;
    return Status::kOk;
  }

  const Vec3<S>& p_B_C() const { return p_B_C_m_; }
  const Vec4<S>& q_B_C() const { return q_B_C_; }
  const Mat3<S>& R_CB() const { return R_CB_; }  // body -> camera, R(q_B_C)^T
  S fx() const { return fx_; }
  S fy() const { return fy_; }
  S minDepth() const { return min_depth_m_; }

  // The camera's view of p_f_w from a body at p_w_m with attitude R_WB (body -> world).
  CameraView<S> view(const Mat3<S>& R_WB, const Vec3<S>& p_w_m, const Vec3<S>& p_f_w,
                     S min_visible_depth_m) const {
    CameraView<S> out;
    out.p_c = cameraFromBody(R_WB.transpose() * (p_f_w - p_w_m));
    out.in_front = out.p_c[2] > min_visible_depth_m;
    if (out.in_front) out.s = pinhole(out.p_c[0], out.p_c[1], S(1) / out.p_c[2]);
    return out;
  }

  void project(const State& x, const Input& u, const Vec3<S>& p_f_w, const Vec3<S>& v_f_w,
               CameraProjection<S>& out) const {
    CameraKinematics<S> t;
    kinematics(x, u, p_f_w, v_f_w, t, out);
    imagePlane(out, nullptr, nullptr);
  }

  // s, s_dot and the Jacobians of the image rows (what the OCP needs), chained from the left
  // (2x3 row blocks pulled back into the body frame) instead of through 3x10 matrices:
  //   Gb = (d s / d p_c) R_CB,  Hb = (d s_dot / d p_c) R_CB,  M = Hb - Gb [w]x
  //   d s / d p = -Gb R^T,  d s / d q = Gb dR^T d/dq
  //   d s_dot / d p = -M R^T,  d s_dot / d q = M dR^T d/dq + Gb dR^T (v_f - v)/dq,
  //   d s_dot / d v = -Gb R^T,  d s_dot / d w = Gb [e]x
  void projectImageWithJacobians(const State& x, const Input& u, const Vec3<S>& p_f_w,
                                 const Vec3<S>& v_f_w, CameraProjection<S>& out,
                                 ImageJacobians<S>& jac) const {
    CameraKinematics<S> t;
    kinematics(x, u, p_f_w, v_f_w, t, out);
    Mat<S, 2, 3> ds_dpc, dsdot_dpc;
    imagePlane(out, &ds_dpc, &dsdot_dpc);
    pullBack<2, 2>(t, x, u, ds_dpc, ds_dpc, dsdot_dpc, jac.ds_dpq, jac.dsdot_dx, jac.dsdot_dw);
  }

  // p_c, p_c_dot (and in_front) of the point, and the terms pullBack needs.
  void kinematics(const State& x, const Input& u, const Vec3<S>& p_f_w, const Vec3<S>& v_f_w,
                  CameraKinematics<S>& t, CameraProjection<S>& out) const {
    const Vec4<S> q = x.template segment<4>(sx::kQuat);
    t.R_BW = quat::toRotationMatrix(q).transpose();
    const Mat3<S>& R_BW = t.R_BW;
    const Vec3<S> w = u.template segment<3>(su::kRate);
    t.R_CW = R_CB_ * R_BW;
    t.d_w = p_f_w - x.template segment<3>(sx::kPos);
    t.rel_vel_w = v_f_w - x.template segment<3>(sx::kVel);
    t.e_b = R_BW * t.d_w;
    out.p_c = cameraFromBody(t.e_b);
    out.p_c_dot = R_CB_ * (t.e_b.cross(w) + R_BW * t.rel_vel_w);
    out.in_front = out.p_c[2] > S(0);
  }

  // Jacobians of residual rows defined on the camera point, chained from the left (row blocks
  // pulled back into the body frame) instead of through 3x10 matrices:
  //   position rows r(p_c), G = d r / d p_c (P x 3):            Gb = G R_CB
  //     d r / d p = -Gb R^T,  d r / d q = Gb dR^T d / dq        (r depends on neither v nor u)
  //   velocity rows r'(p_c, p_c_dot), Gv = d r' / d p_c_dot, Hv = d r' / d p_c (V x 3):
  //     Gvb = Gv R_CB,  M = Hv R_CB - Gvb [w]x
  //     d r' / d p = -M R^T,  d r' / d q = M dR^T d / dq + Gvb dR^T (v_f - v) / dq,
  //     d r' / d v = -Gvb R^T,  d r' / d w = Gvb [e]x           (r' does not depend on thrust)
  template <int P, int V>
  void pullBack(const CameraKinematics<S>& t, const State& x, const Input& u,
                const Mat<S, P, 3>& G, const Mat<S, V, 3>& Gv, const Mat<S, V, 3>& Hv,
                Mat<S, P, 7>& dpos_dpq, Mat<S, V, kNx>& dvel_dx, Mat<S, V, 3>& dvel_dw) const {
    const Vec4<S> q = x.template segment<4>(sx::kQuat);
    const Vec3<S> w = u.template segment<3>(su::kRate);
    const Mat<S, P, 3> gb = G * R_CB_;
    const Mat<S, V, 3> gvb = Gv * R_CB_;
    Mat<S, V, 3> m = Hv * R_CB_;
    for (int r = 0; r < V; ++r) {
      const Vec3<S> g = gvb.row(r).transpose();
      m.row(r) -= g.cross(w).transpose();
      dvel_dw.row(r) = g.cross(t.e_b).transpose();
    }
    dpos_dpq.template leftCols<3>() = -gb * t.R_BW;
    dpos_dpq.template rightCols<4>() = rowsTimesRotateTransposeJacobian<S, P>(q, t.d_w, gb);
    dvel_dx.template leftCols<3>() = -m * t.R_BW;
    dvel_dx.template block<V, 4>(0, sx::kQuat) =
        rowsTimesRotateTransposeJacobian<S, V>(q, t.d_w, m) +
        rowsTimesRotateTransposeJacobian<S, V>(q, t.rel_vel_w, gvb);
    dvel_dx.template rightCols<3>() = -gvb * t.R_BW;
  }

  // s, s_dot from p_c, p_c_dot; optionally d s / d p_c (= d s_dot / d p_c_dot) and d s_dot / d p_c.
  void imagePlane(CameraProjection<S>& out, Mat<S, 2, 3>* ds_dpc,
                  Mat<S, 2, 3>* dsdot_dpc) const {
    const DepthFloor<S> h = depthFloor(out.p_c[2], min_depth_m_);
    const S inv_h = S(1) / h.value;
    const S px = out.p_c[0], py = out.p_c[1], pz_dot = out.p_c_dot[2];
    const S hz_dot = h.d1 * pz_dot;  // d z_eff / dt
    out.depth_eff_m = h.value;
    out.s = pinhole(px, py, inv_h);
    out.s_dot[0] = fx_ * (out.p_c_dot[0] - px * hz_dot * inv_h) * inv_h;
    out.s_dot[1] = fy_ * (out.p_c_dot[1] - py * hz_dot * inv_h) * inv_h;
    if (ds_dpc == nullptr) return;
    const S inv_h2 = inv_h * inv_h;
    *ds_dpc << fx_ * inv_h, S(0), -fx_ * px * h.d1 * inv_h2,
               S(0), fy_ * inv_h, -fy_ * py * h.d1 * inv_h2;
    // s_dot_x = fx (pxdot / h - px h' pzdot / h^2)
    //   d/dpx = -fx h' pzdot / h^2
    //   d/dpz = fx (-pxdot h' / h^2 - px pzdot (h'' / h^2 - 2 h'^2 / h^3))
    const S k_pz = pz_dot * (h.d2 * inv_h2 - S(2) * h.d1 * h.d1 * inv_h2 * inv_h);
    *dsdot_dpc << -fx_ * hz_dot * inv_h2, S(0),
                  fx_ * (-out.p_c_dot[0] * h.d1 * inv_h2 - px * k_pz),
                  S(0), -fy_ * hz_dot * inv_h2,
                  fy_ * (-out.p_c_dot[1] * h.d1 * inv_h2 - py * k_pz);
  }

 private:
  // Eq. 4 from e_b = R(q)^T (p_f - p), the point relative to the body origin in body frame.
  Vec3<S> cameraFromBody(const Vec3<S>& e_b) const { return R_CB_ * (e_b - p_B_C_m_); }

  // Eq. 5: image position of a camera-frame point (px, py) at inverse depth inv_depth.
  Vec2<S> pinhole(S px, S py, S inv_depth) const {
    return Vec2<S>(fx_ * px * inv_depth, fy_ * py * inv_depth);
  }

  void setRotation(const Vec4<S>& q_B_C) {
    q_B_C_ = q_B_C;
    R_CB_ = quat::toRotationMatrix(q_B_C).transpose();
  }

  Vec3<S> p_B_C_m_ = Vec3<S>::Zero();
  Vec4<S> q_B_C_;
  Mat3<S> R_CB_;  // body -> camera, R(q_B_C)^T
  S fx_ = S(1);
  S fy_ = S(1);
  S min_depth_m_ = S(0.1);
};

}  // namespace pampc
