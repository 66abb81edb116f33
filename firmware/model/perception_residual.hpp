// The perception residual of one point of interest: what the OCP drives to zero to keep the
// point near the image centre (3 position rows) and slow in the image (2 velocity rows), with
// the Jacobians the Gauss-Newton blocks need. Two forms, selected per controller:
//
// kBearing (default): the unit bearing of the point, with a smooth norm that is never zero,
//   rho = sqrt(|p_c|^2 + a^2),  b = p_c / rho,          a = min_depth_m (camera_projection.hpp)
//   position rows  (b_x, b_y, 1 - b_z)
//   velocity rows  (b_dot_x, b_dot_y),  b_dot = (I - p_c p_c^T / rho^2) p_c_dot / rho
//   |r_pos|^2 = k^2 + 1 - 2 k cos(theta), k = |p_c| / rho < 1, theta = angle from the optical
//   axis: its ONLY minimum is the point on the axis in front of the camera, its only maximum
//   the point straight behind, and d/dtheta = 2 k sin(theta) pulls towards the front from
//   everywhere else (179 deg included). Near the axis (b_x, b_y) = normalised image
//   coordinates to first order, so Q_perception means the same as in the paper's form.
// kImagePlane (paper Eq. 5-6, kept for comparison): position rows (u/fx, v/fy, 0) of the
//   projection with the C1 depth floor, velocity rows their time derivative. Behind the camera
//   s -> 0 as well: a false minimum with the point straight behind (the reason for kBearing).
//
// Field of view (both forms, 2 rows, position-type): how far the bearing lies outside the image
// shrunk by a margin, from the sines of the angles to the edge planes through the camera centre.
// Edge planes, with tan_* = (edge distance from the principal point - margin) / f:
//   right  g_r = (b_x - tan_right b_z) / sqrt(1 + tan_right^2),  left  g_l = (-b_x - tan_left b_z) / ...
//   down   g_d = (b_y - tan_down b_z) / sqrt(1 + tan_down^2),    up    g_u = (-b_y - tan_up b_z) / ...
//   fov_x = max(0, g_r) + max(0, g_l),  fov_y likewise
// A one-sided (hinge) residual: zero cost and zero gradient inside, so with a large weight it
// acts as a soft constraint that leaves the flight alone until the point nears the border.
// Why the sum: behind the camera both planes of a pair are positive. Their max would have a
// ridge there that a Gauss-Newton step overshoots from side to side (it tilted the hover 60 deg
// to move a point behind the camera across the image's vertical midline), and it would pull
// away from the image: n.b is the sine of the angle to a plane, which peaks 90 deg outside the
// edge and falls beyond it. Along the great circle from b to the optical axis c, d(n.b) is
// proportional to n.c - (b.c)(n.b) = -sin(alpha) - b_z (n.b): with one plane outside that is
// <= 0 everywhere the other is not, and for the sum of a symmetric pair it is
// -2 sin(alpha) (1 - b_z^2) <= 0. So no row ever pulls the point away from the image.
// Reach: while the point, seen from the current state, lies more than fov_reach_deg (at most
// the pair's smaller edge half-angle) outside the margin (fov_within_reach false), the OCP
// switches the rows off (pampc_ocp.hpp) and the bearing rows alone turn the camera. The
// constraint holds a point in view; it does not bring one in: on from far away, its weight made
// the plan somersault the vehicle (pitch rates 6 rad/s against 2 for yaw) to reach the image
// sooner. (Capping the rows at the reach instead lost the point in hover-to-hover, whose first
// plans pitch it more than alpha outside.)
// Optional band (ImageBounds::has_band): within it, inside the margin, the row stays 0 but keeps
// the Jacobian of the nearest edge plane. In Gauss-Newton that adds w (d g)^2, a damping of the
// point's motion across the band and nothing to the gradient: the converged solution is that of
// the plain hinge, but a real-time iteration, which linearises once per tick, sees the border
// before the point crosses it instead of one tick after (then off again, then on: the hinge
// alone makes it flip between an aggressive and a gentle plan). Its rows are a damping term,
// not a derivative of the residual: the finite-difference tests exclude the band.
//
// Rows are in normalised units (fx = fy = 1 in the camera model the OCP holds).
#pragma once

#include <cmath>
#include <cstdint>

#include "firmware/common/types.hpp"
#include "firmware/model/camera_projection.hpp"
#include "firmware/common/state_layout.hpp"

namespace pampc {

enum class PerceptionResidualForm : std::uint8_t { kImagePlane = 0, kBearing = 1 };

namespace detail {
// Unit normal of the edge plane sx b_x + sy b_y - tan_edge b_z = 0 (outward: positive outside).
template <typename S>
Vec3<S> edgeNormal(S sx, S sy, S tan_edge) {
  return Vec3<S>(sx, sy, -tan_edge) / std::sqrt(S(1) + tan_edge * tan_edge);
}
}  // namespace detail

// The image less its margin: the four edge planes through the camera centre as unit normals in
// the camera frame, computed once when the camera is set (not per residual evaluation).
template <typename S>
struct ImageBounds {
  // default: a 640 x 480 image, f = 260 px, principal point in the middle, 40 px margin
  Vec3<S> n_right = detail::edgeNormal(S(1), S(0), S(280) / S(260));
  Vec3<S> n_left = detail::edgeNormal(S(-1), S(0), S(280) / S(260));
  Vec3<S> n_down = detail::edgeNormal(S(0), S(1), S(200) / S(260));
  Vec3<S> n_up = detail::edgeNormal(S(0), S(-1), S(200) / S(260));
  // the reach (c above), left-right and up-down pairs: sin(reach) <= sin(alpha)
  S reach_x = -n_right[2];  // (the default image is symmetric)
  S reach_y = -n_down[2];
  // the band's inner edge planes (margin + band), used only when has_band
  bool has_band = false;
  Vec3<S> band_right = n_right, band_left = n_left, band_down = n_down, band_up = n_up;

  // tan_* = (edge distance from the principal point - margin) / focal length, all > 0.
  static ImageBounds fromTangents(S tan_right, S tan_left, S tan_down, S tan_up) {
    ImageBounds b;
    b.n_right = detail::edgeNormal(S(1), S(0), tan_right);
    b.n_left = detail::edgeNormal(S(-1), S(0), tan_left);
    b.n_down = detail::edgeNormal(S(0), S(1), tan_down);
    b.n_up = detail::edgeNormal(S(0), S(-1), tan_up);
    b.band_right = b.n_right;
    b.band_left = b.n_left;
    b.band_down = b.n_down;
    b.band_up = b.n_up;
    b.reach_x = std::fmin(-b.n_right[2], -b.n_left[2]);  // sin of the half-angles: the largest reach
    b.reach_y = std::fmin(-b.n_down[2], -b.n_up[2]);
    return b;
  }

  // How far outside the margin a point is within reach (PerceptionRows::fov_within_reach): sin of
  // the reach angle (0 < sin_reach), never beyond the edge half-angles (the bound within which
  // the rows never pull away from the image).
  void setReach(S sin_reach) {
    reach_x = std::fmin(sin_reach, std::fmin(-n_right[2], -n_left[2]));
    reach_y = std::fmin(sin_reach, std::fmin(-n_down[2], -n_up[2]));
  }

  // Adds the band: tangents of its inner edges (smaller than those of the margin, all > 0).
  void setBand(S tan_right, S tan_left, S tan_down, S tan_up) {
    band_right = detail::edgeNormal(S(1), S(0), tan_right);
    band_left = detail::edgeNormal(S(-1), S(0), tan_left);
    band_down = detail::edgeNormal(S(0), S(1), tan_down);
    band_up = detail::edgeNormal(S(0), S(-1), tan_up);
    has_band = true;
  }
};

template <typename S>
struct PerceptionRows {
  // position-type rows (on p and q only): [b_x, b_y, 1 - b_z | fov_x, fov_y] (bearing form) or
  // [u/fx, v/fy, 0 | fov_x, fov_y] (image-plane form)
  Vec<S, 5> r_pq = Vec<S, 5>::Zero();
  Vec2<S> r_vel = Vec2<S>::Zero();   // velocity rows (1/s)
  Mat<S, 5, 7> dpq;                  // d r_pq / d (p, q); r_pq depends on neither v nor u
  Mat<S, 2, kNx> dvel_dx;            // d r_vel / d x
  Mat<S, 2, 3> dvel_dw;              // d r_vel / d (wx, wy, wz); not on thrust
  bool in_front = false;             // p_cz > 0
  bool fov_active = false;           // a field-of-view row or its Jacobian is non-zero
  bool fov_within_reach = true;      // both field-of-view rows below the reach (or not evaluated)
};

namespace detail {
// One field-of-view row from two opposite edge planes (normals n1, n2 in the camera frame,
// unit length): max(0, n1.b) + max(0, n2.b); 0 when the bearing is inside both. Writes the
// row, its d/d b and whether it has reached c (beyond reach); inside the band (inner planes m1,
// m2, when has_band), the row is 0 and d_db the nearer edge's normal.
// Returns false (d_db untouched, row 0) when the row has no Jacobian: deep inside the image.
template <typename S>
bool fovRow(const Vec3<S>& b, const Vec3<S>& n1, const Vec3<S>& n2, S c, bool has_band, const Vec3<S>& m1,
            const Vec3<S>& m2, S& row, Vec3<S>& d_db, bool& beyond_reach) {
  const S g1 = n1.dot(b), g2 = n2.dot(b);
  row = S(0);
  beyond_reach = false;
  const bool out1 = g1 > S(0), out2 = g2 > S(0);
  if (!out1 && !out2) {
    if (!has_band) return false;
    const S h1 = m1.dot(b), h2 = m2.dot(b);
    if (!(h1 > S(0)) && !(h2 > S(0))) return false;
    d_db = (h1 >= h2) ? n1 : n2;
    return true;
  }
  d_db.setZero();
  // both outside only behind the camera
  S r = S(0);
  if (out1) {
    r += g1;
    d_db += n1;
  }
  if (out2) {
    r += g2;
    d_db += n2;
  }
  beyond_reach = r >= c;
  row = r;
  return true;
}
}  // namespace detail

template <typename S>
void perceptionRows(const CameraModel<S>& camera, PerceptionResidualForm form,
                    const ImageBounds<S>& image, const Vec<S, kNx>& x, const Vec<S, kNu>& u,
                    const Vec3<S>& p_f_w, const Vec3<S>& v_f_w, PerceptionRows<S>& out,
                    bool field_of_view = true) {
  CameraKinematics<S> t;
  CameraProjection<S> proj;
  camera.kinematics(x, u, p_f_w, v_f_w, t, proj);
  out.in_front = proj.in_front;
  Mat<S, 5, 3> g;   // d r_pq / d p_c
  Mat<S, 2, 3> gv;  // d r_vel / d p_c_dot
  Mat<S, 2, 3> hv;  // d r_vel / d p_c

  // the smoothed bearing (both forms need it for the field of view)
  const Vec3<S>& p = proj.p_c;
  const S a = camera.minDepth();
  const S inv_rho = S(1) / std::sqrt(p.squaredNorm() + a * a);
  const S inv_rho2 = inv_rho * inv_rho;
  const Vec3<S> b = p * inv_rho;
  // d b / d p_c = (I - p p^T / rho^2) / rho
  const Mat3<S> db_dp = (Mat3<S>::Identity() - p * p.transpose() * inv_rho2) * inv_rho;

  // field of view: skipped (rows and Jacobian 0) when the OCP does not weight it
  out.r_pq.template tail<2>().setZero();
  g.template bottomRows<2>().setZero();
  if (field_of_view) {
    Vec3<S> d_db;
    bool beyond_x = false, beyond_y = false;
    // the Jacobian rows only where they are not zero (deep inside: neither; no work)
    if (detail::fovRow(b, image.n_right, image.n_left, image.reach_x, image.has_band, image.band_right,
                       image.band_left, out.r_pq[3], d_db, beyond_x)) {
      g.row(3) = d_db.transpose() * db_dp;
      out.fov_active = true;
    }
    if (detail::fovRow(b, image.n_down, image.n_up, image.reach_y, image.has_band, image.band_down,
                       image.band_up, out.r_pq[4], d_db, beyond_y)) {
      g.row(4) = d_db.transpose() * db_dp;
      out.fov_active = true;
    }
    out.fov_within_reach = !beyond_x && !beyond_y;
  }

  if (form == PerceptionResidualForm::kImagePlane) {
    Mat<S, 2, 3> ds_dpc, dsdot_dpc;
    camera.imagePlane(proj, &ds_dpc, &dsdot_dpc);
    out.r_pq.template head<3>() << proj.s[0], proj.s[1], S(0);
    out.r_vel = proj.s_dot;
    g.template topRows<2>() = ds_dpc;
    g.row(2).setZero();
    gv = ds_dpc;
    hv = dsdot_dpc;
  } else {
    const Vec3<S>& pd = proj.p_c_dot;
    const S p_pd = p.dot(pd);
    const Vec3<S> bd = (pd - p * (p_pd * inv_rho2)) * inv_rho;
    out.r_pq.template head<3>() << b[0], b[1], S(1) - b[2];
    out.r_vel = bd.template head<2>();
    g.template topRows<2>() = db_dp.template topRows<2>();
    g.row(2) = -db_dp.row(2);
    gv = db_dp.template topRows<2>();
    // d b_dot / d p_c = -(pd p^T + (p.pd) I + p pd^T) / rho^3 + 3 (p.pd) p p^T / rho^5
    const S inv_rho3 = inv_rho2 * inv_rho;
    const Mat3<S> dbd_dp = -(pd * p.transpose() + p_pd * Mat3<S>::Identity() + p * pd.transpose()) *
                               inv_rho3 +
                           (S(3) * p_pd * inv_rho3 * inv_rho2) * (p * p.transpose());
    hv = dbd_dp.template topRows<2>();
  }
  if (out.fov_active) {
    camera.template pullBack<5, 2>(t, x, u, g, gv, hv, out.dpq, out.dvel_dx, out.dvel_dw);
    return;
  }
  // no field-of-view Jacobian: pull back the three bearing rows only
  const Mat3<S> g3 = g.template topRows<3>();
  Mat<S, 3, 7> dpq3;
  camera.template pullBack<3, 2>(t, x, u, g3, gv, hv, dpq3, out.dvel_dx, out.dvel_dw);
  out.dpq.template topRows<3>() = dpq3;
  out.dpq.template bottomRows<2>().setZero();
}

}  // namespace pampc
