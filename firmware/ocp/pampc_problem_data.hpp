// Plain data that defines one PAMPC optimal control problem: weights, bounds, camera, horizon,
// and the per-node references. The controller (firmware/control) validates and fills it; the
// OCP (firmware/ocp/pampc_ocp.hpp) turns it into residuals for the solver.
// Names follow the public reference implementation's parameter file where one exists.
// Units: thrust is MASS-NORMALISED (m/s^2) everywhere, never newtons.
#pragma once

#include <array>
#include <cstdint>

#include "firmware/common/types.hpp"
#include "firmware/common/state_layout.hpp"

namespace pampc {

// The unit of Q_perception and Q_perception_velocity (PampcOcp::setPerceptionWeightUnit).
// kNormalised (default): on normalised image coordinates u/fx, v/fy (1) and their rates (1/s),
//   as the public reference implementation, so its tunings keep their meaning.
// kPixel: on pixels (the rows scaled by fx, fy): 1/px^2 and s^2/px^2. A point the same number
//   of pixels off centre costs the same with any focal length, which is what keeps it away from
//   the border of an image of the same size: the tuning carries over to another camera.
//   An old tuning converts as Q_px = Q / (fx fy) (and likewise the velocity weight): 20 and 1
//   at the default f = 260 px are 2.96e-4 1/px^2 and 1.48e-5 s^2/px^2, the same problem.
enum class PerceptionWeightUnit : std::uint8_t { kNormalised = 0, kPixel = 1 };

template <typename S>
struct PampcWeights {
  S Q_pos_xy = S(200);             // 1/m^2
  S Q_pos_z = S(500);              // 1/m^2
  S Q_attitude = S(50);            // on the quaternion residual (dimensionless)
  S Q_velocity = S(10);            // s^2/m^2
  // Q_perception* in PerceptionWeightUnit (default normalised; see pampc_ocp.hpp)
  S Q_perception = S(20);          // on the image position (u/fx, v/fy); 1/px^2 in pixels
  S Q_perception_velocity = S(1);  // on the image velocity (1/s); s^2/px^2 in pixels
  // soft field-of-view constraint: on the sine of the angle by which the point lies outside the
  // image less PampcCamera::fov_margin_px (0 inside; pampc_ocp.hpp). 0 = off.
  // 20000 with margin 20 px, band 20 px: with them the point stays in view in every seed of
  // every evaluated scenario, where the plain bearing cost loses it in hover-to-hover
  // (docs/perception.md)
  S Q_field_of_view = S(20000);
  S R_thrust = S(1);               // s^4/m^2
  S R_pitchroll = S(1);            // s^2/rad^2
  S R_yaw = S(1);                  // s^2/rad^2
  // Optional exponential scaling of the stage weights along the horizon: W_i = W * exp(-decay * t_i).
  S state_cost_exponential = S(0);       // 1/s
  S perception_cost_exponential = S(0);  // 1/s
  S terminal_state_scale = S(1);   // terminal weight = stage state weight * this
};

template <typename S>
struct PampcBounds {
  S min_thrust = S(2.0);         // m/s^2 (mass-normalised)
  S max_thrust = S(19.62);       // m/s^2; thrust-to-weight 2 for the paper's vehicle
  S max_bodyrate_xy = S(6.0);    // rad/s
  S max_bodyrate_z = S(2.0);     // rad/s
  S max_velocity = S(6.0);       // m/s per world axis (soft bound)
  S velocity_slack_weight = S(1000);  // quadratic slack penalty of the soft velocity bound
};

template <typename S>
struct PampcCamera {
  Vec3<S> p_B_C = Vec3<S>::Zero();  // camera position in body frame (m)
  // camera orientation in body frame (w, x, y, z); default 45 deg pitched down (DESIGN.md frames)
  Vec4<S> q_B_C = Vec4<S>(S(0.2705981), S(-0.6532815), S(0.6532815), S(-0.2705981));
  S fx = S(260);  // px
  S fy = S(260);  // px
  S min_depth_m = S(0.1);  // projection denominator floor, see model/camera_projection.hpp
  // the image (for the field-of-view rows): size and principal point (px), and how far inside
  // its border the field-of-view constraint starts (px)
  S width_px = S(640);
  S height_px = S(480);
  S cx_px = S(320);
  S cy_px = S(240);
  S fov_margin_px = S(20);
  // a band this wide (px) inside the margin where the field-of-view rows cost nothing but keep
  // their Jacobian: the solver then resists moving the point towards the border before it
  // crosses the margin (0 = a plain hinge that the linearisation sees only once crossed)
  S fov_band_px = S(20);
  // how far outside the margin (deg; at most the edge's half-angle) the point, seen from the
  // current state, may be for the field-of-view rows to hold it; beyond, they are off and the
  // bearing rows alone bring it in (perception_residual.hpp, PampcOcp::holdFieldOfViewFrom)
  S fov_reach_deg = S(90);
};

// The point of interest at one node: world position and velocity (moving point), and the
// weight of each of up to K_MAX points (weights 0 switch a point off).
template <typename S, int K_MAX>
struct PoiSet {
  std::array<Vec3<S>, K_MAX> position_w{};    // m
  std::array<Vec3<S>, K_MAX> velocity_w{};    // m/s
  std::array<S, K_MAX> weight{};             // relative weight (multiplies Q_perception*)
  int count = 0;
};

// Reference for one shooting node (time t_i in the controller's own clock).
template <typename S>
struct NodeReference {
  Vec<S, kNx> x_ref = Vec<S, kNx>::Zero();  // position, attitude (unit q), velocity
  Vec<S, kNu> u_ref = Vec<S, kNu>::Zero();  // feed-forward thrust (m/s^2) and body rates
  bool free_heading = false;                // true: no yaw cost at this node
};

}  // namespace pampc
