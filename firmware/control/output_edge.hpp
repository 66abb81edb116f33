// The output edge (PX4 style): nothing non-finite or out of bounds leaves the controller. What it
// had to do is reported (OutputEdgeFlag bits) so it is counted before the clamp hides it.
#pragma once

#include <cmath>
#include <cstdint>

#include "firmware/common/types.hpp"
#include "firmware/messages/controller_io.hpp"
#include "firmware/ocp/pampc_problem_data.hpp"

namespace pampc {

struct OutputEdgeResult {
  std::uint8_t flags = kEdgeNone;  // what the command was before the edge
  bool clamped = false;            // the edge changed the command
};

// Replaces a non-finite thrust by hover (gravity_m_s2) and a non-finite rate or angular
// acceleration by 0, clamps thrust and rates to the bounds and the angular acceleration to the
// full rate range per shooting interval (dt_s). Sets cmd.edge_flags.
template <typename S>
OutputEdgeResult applyOutputEdge(const PampcBounds<S>& b, S gravity_m_s2, S dt_s,
                                 RateCommand<S>& cmd) {
  // beyond rounding: a bound respected by the QP may come out a few ulps outside
  auto outside = [](S value, S lo, S hi) {
    const S tol = S(1e-4) * (S(1) + std::fmax(std::fabs(lo), std::fabs(hi)));
    return value < lo - tol || value > hi + tol;
  };
  OutputEdgeResult out;
  if (!std::isfinite(cmd.thrust_m_s2)) {
    cmd.thrust_m_s2 = gravity_m_s2;
    out.flags |= kEdgeNonFinite;
  } else if (outside(cmd.thrust_m_s2, b.min_thrust, b.max_thrust)) {
    out.flags |= kEdgeOutOfBounds;
  }
  const Vec3<S> lim(b.max_bodyrate_xy, b.max_bodyrate_xy, b.max_bodyrate_z);
  for (int i = 0; i < 3; ++i) {
    S w = cmd.bodyrate_rad_s[i];
    if (!std::isfinite(w)) {
      w = S(0);
      out.flags |= kEdgeNonFinite;
    } else if (outside(w, -lim[i], lim[i])) {
      out.flags |= kEdgeOutOfBounds;
    }
    const S wc = std::fmin(std::fmax(w, -lim[i]), lim[i]);
    out.clamped = out.clamped || (wc != w);
    cmd.bodyrate_rad_s[i] = wc;
    S a = cmd.angular_accel_rad_s2[i];
    if (!std::isfinite(a)) a = S(0);
    const S a_lim = S(2) * lim[i] / dt_s;
    cmd.angular_accel_rad_s2[i] = std::fmin(std::fmax(a, -a_lim), a_lim);
  }
  const S tc = std::fmin(std::fmax(cmd.thrust_m_s2, b.min_thrust), b.max_thrust);
  out.clamped = out.clamped || (tc != cmd.thrust_m_s2) || (out.flags & kEdgeNonFinite) != 0;
  cmd.thrust_m_s2 = tc;
  cmd.edge_flags = out.flags;
  return out;
}

// Is every planned input finite and within the bounds, with 5 % of slack (the QP's bounds hold
// to its tolerance; beyond that the plan is not the QP's)? input_at(i), i in [0, nodes).
template <typename S, typename InputAt>
bool planWithinBounds(const PampcBounds<S>& b, const InputAt& input_at, int nodes) {
  const S tol = S(1e-3);
  for (int i = 0; i < nodes; ++i) {
    const Vec<S, kNu>& u = input_at(i);
    if (!u.allFinite()) return false;
    if (u[0] < b.min_thrust - S(0.05) * b.max_thrust || u[0] > b.max_thrust * S(1.05)) return false;
    if (u.template segment<2>(1).cwiseAbs().maxCoeff() > b.max_bodyrate_xy * S(1.05) + tol) return false;
    if (std::fabs(u[3]) > b.max_bodyrate_z * S(1.05) + tol) return false;
  }
  return true;
}

}  // namespace pampc
