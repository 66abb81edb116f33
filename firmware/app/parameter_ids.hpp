// The controller's parameters as the MAVLink parameter protocol names them (issue 13): the
// parameter file's name where it fits MAVLink's 16-character param_id, else a short id of its
// own, listed here once (docs/px4-offboard.md prints the table). The index of an entry is its
// PARAM_VALUE param_index: new entries go at the end, so that a ground station's cache by index
// stays right. `in_flight` false: the parameter shapes the solver (its horizon, its
// time grid, its model) and is refused over the link once the controller runs; set it in the
// parameter file.
#pragma once

#include <cstddef>
#include <cstring>

namespace pampc {
namespace app {

struct ParamId {
  const char* name;    // the parameter file's / setParameter()'s name
  const char* mav_id;  // MAVLink param_id, at most 16 characters
  bool in_flight;      // may change while the controller runs
};

inline constexpr ParamId kParamIds[] = {
    // cost weights
    {"Q_pos_xy", "Q_pos_xy", true}, {"Q_pos_z", "Q_pos_z", true}, {"Q_attitude", "Q_attitude", true},
    {"Q_velocity", "Q_velocity", true}, {"Q_perception", "Q_perception", true},
    {"Q_perception_velocity", "Q_perc_vel", true}, {"Q_field_of_view", "Q_field_of_view", true},
    {"R_thrust", "R_thrust", true}, {"R_pitchroll", "R_pitchroll", true}, {"R_yaw", "R_yaw", true},
    {"perception_cost_exponential", "perc_cost_exp", true}, {"state_cost_exponential", "state_cost_exp", true},
    {"terminal_state_scale", "terminal_scale", true}, {"velocity_slack_weight", "vel_slack_weight", true},
    // bounds
    {"min_thrust", "min_thrust", true}, {"max_thrust", "max_thrust", true},
    {"max_bodyrate_xy", "max_bodyrate_xy", true}, {"max_bodyrate_z", "max_bodyrate_z", true},
    {"max_velocity", "max_velocity", true},
    // camera
    {"fx", "fx", true}, {"fy", "fy", true}, {"cx", "cx", true}, {"cy", "cy", true},
    {"image_width_px", "image_width_px", true}, {"image_height_px", "image_height_px", true},
    {"min_depth_m", "min_depth_m", true}, {"fov_margin_px", "fov_margin_px", true},
    {"fov_band_px", "fov_band_px", true}, {"fov_reach_deg", "fov_reach_deg", true},
    {"p_B_C.x", "p_B_C.x", true}, {"p_B_C.y", "p_B_C.y", true}, {"p_B_C.z", "p_B_C.z", true},
    {"q_B_C.w", "q_B_C.w", true}, {"q_B_C.x", "q_B_C.x", true}, {"q_B_C.y", "q_B_C.y", true},
    {"q_B_C.z", "q_B_C.z", true},
    // switches
    {"perception_enabled", "perception_on", true}, {"perception_residual", "perc_residual", true},
    {"perception_weight_unit", "perc_weight_unit", true}, {"heading_to_poi", "heading_to_poi", true},
    {"warm_start_time_shift", "warm_shift", true},
    // disturbance observer
    {"disturbance_observer", "dob_enabled", true}, {"disturbance_time_constant_s", "dob_tau_s", true},
    {"disturbance_max_m_s2", "dob_max_m_s2", true}, {"disturbance_max_rate_m_s3", "dob_max_rate", true},
    // timing and policies
    {"horizon_s", "horizon_s", false}, {"dt_s", "dt_s", false}, {"control_period_s", "control_period_s", false},
    {"gravity_m_s2", "gravity_m_s2", false}, {"integrator_substeps", "rk4_substeps", false},
    {"latency_compensation_s", "latency_comp_s", true}, {"latency_mode", "latency_mode", true},
    {"actuation_delay_s", "actuation_delay", true}, {"poi_hold_s", "poi_hold_s", true},
    {"poi_stale_timeout_s", "poi_stale_s", true}, {"estimate_stale_timeout_s", "est_stale_s", true},
    {"shifted_solution_max_age_s", "replay_max_age_s", true},
    {"estimate_quaternion_norm_tolerance", "est_q_norm_tol", true},
    {"init_tolerance", "init_tolerance", true}, {"init_max_iterations", "init_max_iter", true},
    // the attitude-hold fallback
    {"hover_hold.attitude_gain_1_s", "hh_att_gain", true}, {"hover_hold.velocity_gain_1_s", "hh_vel_gain", true},
    {"hover_hold.max_tilt_rad", "hh_max_tilt", true}, {"hover_hold.max_bodyrate_rad_s", "hh_max_rate", true},
    // added after the table was first published: appended, so every earlier param_index stays
    {"disturbance_thrust_scale", "dob_thrust_scl", true}, {"rate_feedforward", "rate_feedforward", true},
};

inline constexpr int kParamCount = static_cast<int>(sizeof(kParamIds) / sizeof(kParamIds[0]));

constexpr bool fitsParamId(const char* s) {
  std::size_t n = 0;
  while (s[n] != '\0') ++n;
  return n >= 1 && n <= 16;
}
constexpr bool allParamIdsFit() {
  for (const ParamId& p : kParamIds)
    if (!fitsParamId(p.mav_id)) return false;
  return true;
}
static_assert(allParamIdsFit(), "a MAVLink param_id is 1 to 16 characters");

// The entry of a MAVLink param_id (given with its length, as it need not be NUL-terminated),
// nullptr when there is none; `index` receives its param_index.
inline const ParamId* findParamByMavId(const char* id, std::size_t length, int* index = nullptr) {
  for (int i = 0; i < kParamCount; ++i) {
    const char* m = kParamIds[i].mav_id;
    if (std::strlen(m) == length && std::strncmp(m, id, length) == 0) {
      if (index != nullptr) *index = i;
      return &kParamIds[i];
    }
  }
  return nullptr;
}

}  // namespace app
}  // namespace pampc
