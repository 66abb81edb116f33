// Single-value ranges of the OCP's parameters (PampcWeights, PampcBounds, PampcCamera, the RK4
// substeps), by the names of controller_params.hpp's setParameter(), the board file and the
// SIL's --set controller.X=v. One table, applied by PampcOcp's setters, by the controller's
// validate() and by the board's parameter file reader (each value on its own line). Relations
// (min_thrust <= max_thrust, the principal point inside the image, the field-of-view margin
// against the image edges, |q_B_C| = 1) are checked by their owners, not here.
#pragma once

#include <cstring>

#include "firmware/common/types.hpp"
#include "firmware/common/value_range.hpp"
#include "firmware/ocp/pampc_problem_data.hpp"

// The largest cost weight: float-safe. The Gauss-Newton blocks are w J^2 summed over the
// horizon, with |J| up to ~1e2; at 1e8 they stay ~1e13, far inside float. Beyond (1e20
// measured), the float solver could not even initialise and the controller held the fallback
// for good after configure() had said ok. (Much lower weights already fly badly: that is
// tuning, not this.) A macro so that the messages can write the number.
#define PAMPC_MAX_COST_WEIGHT 1e8

namespace pampc {

constexpr double kMaxCostWeight = PAMPC_MAX_COST_WEIGHT;

// A negative weight makes the cost non-convex (Gauss-Newton Hessian indefinite); R must be
// positive definite for the QP.
inline constexpr ValueRange kWeightRanges[] = {
    PAMPC_RANGE_CLOSED("Q_pos_xy", 0, PAMPC_MAX_COST_WEIGHT),
    PAMPC_RANGE_CLOSED("Q_pos_z", 0, PAMPC_MAX_COST_WEIGHT),
    PAMPC_RANGE_CLOSED("Q_attitude", 0, PAMPC_MAX_COST_WEIGHT),
    PAMPC_RANGE_CLOSED("Q_velocity", 0, PAMPC_MAX_COST_WEIGHT),
    PAMPC_RANGE_CLOSED("Q_perception", 0, PAMPC_MAX_COST_WEIGHT),
    PAMPC_RANGE_CLOSED("Q_perception_velocity", 0, PAMPC_MAX_COST_WEIGHT),
    PAMPC_RANGE_CLOSED("Q_field_of_view", 0, PAMPC_MAX_COST_WEIGHT),
    PAMPC_RANGE_LEFT_OPEN("R_thrust", 0, PAMPC_MAX_COST_WEIGHT),
    PAMPC_RANGE_LEFT_OPEN("R_pitchroll", 0, PAMPC_MAX_COST_WEIGHT),
    PAMPC_RANGE_LEFT_OPEN("R_yaw", 0, PAMPC_MAX_COST_WEIGHT),
    PAMPC_RANGE_CLOSED("state_cost_exponential", -10, 10),       // 1/s
    PAMPC_RANGE_CLOSED("perception_cost_exponential", -10, 10),  // 1/s
    // the terminal weight is the stage weight times it
    PAMPC_RANGE_CLOSED("terminal_state_scale", 0, 1e4),
};

inline constexpr ValueRange kBoundRanges[] = {
    PAMPC_RANGE_AT_LEAST("min_thrust", 0),  // m/s^2, mass-normalised
    PAMPC_RANGE_ABOVE("max_thrust", 0),     // m/s^2
    PAMPC_RANGE_ABOVE("max_bodyrate_xy", 0),
    PAMPC_RANGE_ABOVE("max_bodyrate_z", 0),
    PAMPC_RANGE_ABOVE("max_velocity", 0),
    PAMPC_RANGE_LEFT_OPEN("velocity_slack_weight", 0, PAMPC_MAX_COST_WEIGHT),
};

// p_B_C has no range (any finite offset).
inline constexpr ValueRange kCameraRanges[] = {
    PAMPC_RANGE_ABOVE("fx", 0),  // px
    PAMPC_RANGE_ABOVE("fy", 0),
    PAMPC_RANGE_ABOVE("min_depth_m", 0),
    PAMPC_RANGE_ABOVE("image_width_px", 0),
    PAMPC_RANGE_ABOVE("image_height_px", 0),
    PAMPC_RANGE_ABOVE("cx", 0),  // and < image_width_px (a relation)
    PAMPC_RANGE_ABOVE("cy", 0),
    PAMPC_RANGE_AT_LEAST("fov_margin_px", 0),
    PAMPC_RANGE_AT_LEAST("fov_band_px", 0),
    PAMPC_RANGE_LEFT_OPEN("fov_reach_deg", 0, 90),
    PAMPC_RANGE_CLOSED("q_B_C.w", -1, 1),  // each component of a unit quaternion
    PAMPC_RANGE_CLOSED("q_B_C.x", -1, 1),
    PAMPC_RANGE_CLOSED("q_B_C.y", -1, 1),
    PAMPC_RANGE_CLOSED("q_B_C.z", -1, 1),
};

// PampcOcp::setIntegratorSubsteps: RK4 steps per shooting interval.
inline constexpr ValueRange kOcpSettingRanges[] = {
    PAMPC_RANGE_INTEGER("integrator_substeps", 1, 16),
};

namespace detail {

// The member of a weight / bound / camera struct by its parameter name; nullptr if it has none.
// Camera: also p_B_C.x|y|z, q_B_C.w|x|y|z and the parameter store's index form p_B_C.0..2,
// q_B_C.0..3.
template <typename S>
S* weightSlot(PampcWeights<S>& w, const char* name) {
  struct Entry {
    const char* name;
    S* slot;
  };
  const Entry table[] = {
      {"Q_pos_xy", &w.Q_pos_xy},
      {"Q_pos_z", &w.Q_pos_z},
      {"Q_attitude", &w.Q_attitude},
      {"Q_velocity", &w.Q_velocity},
      {"Q_perception", &w.Q_perception},
      {"Q_perception_velocity", &w.Q_perception_velocity},
      {"Q_field_of_view", &w.Q_field_of_view},
      {"R_thrust", &w.R_thrust},
      {"R_pitchroll", &w.R_pitchroll},
      {"R_yaw", &w.R_yaw},
      {"state_cost_exponential", &w.state_cost_exponential},
      {"perception_cost_exponential", &w.perception_cost_exponential},
      {"terminal_state_scale", &w.terminal_state_scale},
  };
  for (const Entry& e : table)
    if (std::strcmp(e.name, name) == 0) return e.slot;
  return nullptr;
}

template <typename S>
S* boundSlot(PampcBounds<S>& b, const char* name) {
  struct Entry {
    const char* name;
    S* slot;
  };
  const Entry table[] = {
      {"min_thrust", &b.min_thrust},
      {"max_thrust", &b.max_thrust},
      {"max_bodyrate_xy", &b.max_bodyrate_xy},
      {"max_bodyrate_z", &b.max_bodyrate_z},
      {"max_velocity", &b.max_velocity},
      {"velocity_slack_weight", &b.velocity_slack_weight},
  };
  for (const Entry& e : table)
    if (std::strcmp(e.name, name) == 0) return e.slot;
  return nullptr;
}

template <typename S>
S* cameraSlot(PampcCamera<S>& c, const char* name) {
  struct Entry {
    const char* name;
    S* slot;
  };
  const Entry table[] = {
      {"fx", &c.fx},
      {"fy", &c.fy},
      {"min_depth_m", &c.min_depth_m},
      {"image_width_px", &c.width_px},
      {"image_height_px", &c.height_px},
      {"cx", &c.cx_px},
      {"cy", &c.cy_px},
      {"fov_margin_px", &c.fov_margin_px},
      {"fov_band_px", &c.fov_band_px},
      {"fov_reach_deg", &c.fov_reach_deg},
      {"p_B_C.x", &c.p_B_C[0]},
      {"p_B_C.y", &c.p_B_C[1]},
      {"p_B_C.z", &c.p_B_C[2]},
      {"q_B_C.w", &c.q_B_C[0]},
      {"q_B_C.x", &c.q_B_C[1]},
      {"q_B_C.y", &c.q_B_C[2]},
      {"q_B_C.z", &c.q_B_C[3]},
      // the parameter store's index form (hal/interfaces/parameter_store.hpp)
      {"p_B_C.0", &c.p_B_C[0]},
      {"p_B_C.1", &c.p_B_C[1]},
      {"p_B_C.2", &c.p_B_C[2]},
      {"q_B_C.0", &c.q_B_C[0]},
      {"q_B_C.1", &c.q_B_C[1]},
      {"q_B_C.2", &c.q_B_C[2]},
      {"q_B_C.3", &c.q_B_C[3]},
  };
  for (const Entry& e : table)
    if (std::strcmp(e.name, name) == 0) return e.slot;
  return nullptr;
}

}  // namespace detail

// The first entry of the table that the set violates, nullptr when none (NaN is outside).
template <typename S>
const ValueRange* outOfRange(const PampcWeights<S>& w) {
  return firstOutside<S>(kWeightRanges, detail::SlotReader<S, PampcWeights<S>, &detail::weightSlot<S>>{w});
}
template <typename S>
const ValueRange* outOfRange(const PampcBounds<S>& b) {
  return firstOutside<S>(kBoundRanges, detail::SlotReader<S, PampcBounds<S>, &detail::boundSlot<S>>{b});
}
template <typename S>
const ValueRange* outOfRange(const PampcCamera<S>& c) {
  return firstOutside<S>(kCameraRanges, detail::SlotReader<S, PampcCamera<S>, &detail::cameraSlot<S>>{c});
}

}  // namespace pampc
