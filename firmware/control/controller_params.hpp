// Parameters of the PAMPC controller, their defaults and units, and their validation.
//
//   ControllerParams<S> p;                       // documented defaults (the paper's vehicle)
//   Status s = setParameter(p, "Q_perception", 30.0);   // by the DESIGN.md name
//   const char* why = nullptr;
//   if (validate(p, &why) != Status::kOk) { ... why is a static, readable string ... }
//
// Thrust is MASS-NORMALISED (m/s^2) everywhere in this file, never newtons.
#pragma once

#include <cmath>
#include <cstring>

#include "firmware/common/status.hpp"
#include "firmware/common/types.hpp"
#include "firmware/common/value_range.hpp"
#include "firmware/control/disturbance_observer.hpp"
#include "firmware/ocp/pampc_param_ranges.hpp"
#include "firmware/ocp/pampc_problem_data.hpp"

namespace pampc {

// The conservative fallback law (hover / attitude hold), see hover_hold_law.hpp.
template <typename S>
struct HoverHoldGains {
  S attitude_gain_1_s = S(4.0);     // body rate per rad of tilt error (1/s)
  S velocity_gain_1_s = S(1.0);     // damping of the measured velocity (m/s^2 per m/s); 0 = pure attitude hold
  S max_tilt_rad = S(0.35);         // tilt the damping term may request (~20 deg)
  S max_bodyrate_rad_s = S(2.0);    // |w| per axis of the fallback command (also <= the bounds)
};

template <typename S>
struct ControllerParams {
  PampcWeights<S> weights;  // cost weights, names as the public reference parameter file
  PampcBounds<S> bounds;    // thrust (m/s^2) and body-rate (rad/s) limits, soft velocity bound
  PampcCamera<S> camera;    // extrinsics p_B_C (m), q_B_C (w,x,y,z), focal lengths (px)

  S horizon_s = S(2.0);  // prediction horizon t_h (s); horizon_s / dt_s nodes, <= N_MAX
  S dt_s = S(0.1);       // shooting interval (s)
  S control_period_s = S(0.01);  // tick period of the caller (s): the solution is shifted by
                                 // round(control_period_s / dt_s) nodes per tick (0 at 100 Hz, dt 0.1)
  bool perception_enabled = true;  // false: no image-position / image-velocity cost at all
  // true: each node's heading reference points the camera's optical axis (horizontally) at the
  // point of interest (the last known one while none is delivered); see poi_heading.hpp. With
  // perception_enabled = false this is the two-step baseline (plain MPC + yaw at the target).
  bool heading_to_poi = false;
  // Perception residual (model/perception_residual.hpp): 1 = bearing (default: its only
  // minimum is the point on the optical axis in front of the camera), 0 = the paper's image
  // coordinates (Eq. 5-6; a false minimum with the point straight behind), for comparison.
  int perception_residual = 1;
  // The unit of Q_perception and Q_perception_velocity (ocp/pampc_problem_data.hpp): 0 =
  // normalised image coordinates (default, the reference implementation's), 1 = pixels
  // (a tuning that carries over between cameras; convert an old one as Q / (fx fy)).
  int perception_weight_unit = 0;
  int integrator_substeps = 1;     // RK4 steps per shooting interval, [1, 16]

  S gravity_m_s2 = S(9.81);  // the hover thrust (m/s^2) of the mass-normalised model

  // Latency compensation, latency_mode 0 (constant): the estimate is predicted forward over this
  // time with the model and the last command held before it is embedded, and node 0 stands for
  // the tick's time plus this (s). 0 = off. Must be 0 with latency_mode 1.
  S latency_compensation_s = S(0.0);
  // How the estimate is brought to the time the command acts (latency_prediction.hpp):
  //   0 = constant: latency_compensation_s as above, whatever the estimate's age (default: the
  //       behaviour every shipped flight was tuned with);
  //   1 = from the time of validity: the estimate (stamp_s = its time of validity, controller
  //       clock) is predicted from its stamp to t_now + actuation_delay_s, the time the tick's
  //       command takes effect, with the commands in effect over that interval (each sent one
  //       acts actuation_delay_s after its tick); the horizon is clamped to
  //       [0, estimate_stale_timeout_s + actuation_delay_s]; node 0 stands for t_now +
  //       actuation_delay_s, in feedback and in prepare alike.
  int latency_mode = 0;
  // latency_mode 1: from the tick's time t_now (the time given to feedback) to the moment its
  // command acts on the vehicle (s): the feedback's compute, the link to the flight controller
  // and its own delay, all of it. Configured, not measured: the firmware reads no clock, and
  // prepare() must place node 0 before the next feedback has run.
  S actuation_delay_s = S(0.0);
  // When no usable point of interest arrives, the last usable one (a world point: it stays where
  // it was when the features left the image) keeps the perception terms for this long after its
  // stamp, so the controller can bring it back into view (s). 0 = drop the terms at once.
  S poi_hold_s = S(1.0);
  // A point of interest older than this (t_now - stamp), or stamped as far in the future, is
  // unusable: as a non-finite one, the last usable one stands in (poi_hold_s) (s).
  S poi_stale_timeout_s = S(0.2);
  // An estimate older than this (t_now - stamp) is stale: fallback (s).
  S estimate_stale_timeout_s = S(0.05);
  // The last valid solution is replayed (shifted in time) while younger than this (s); after it
  // the hover / attitude-hold law commands and the solver is re-initialised on recovery.
  S shifted_solution_max_age_s = S(0.2);
  // |q| of the estimate may differ from 1 by this much before the estimate is refused.
  S estimate_quaternion_norm_tolerance = S(0.1);

  // Offset-free tracking (disturbance_observer.hpp): estimate the acceleration the model misses
  // (mass, thrust map, drag, wind) and give it to the model and the references. 0 = off.
  // On by default: 3x lower tracking RMSE on the nominal circles and holds the heavy, windy
  // vehicle (docs/offset-free.md).
  bool disturbance_observer = true;
  // 1: the observer takes the vertical part of what the model misses as a thrust-scale error
  // (mass, thrust map: it turns with the thrust axis) and the rest as a horizontal acceleration;
  // 0: one world-frame acceleration for all of it (disturbance_observer.hpp). On by default: the
  // heavy, windy 3 m/s circle tracks 0.108 m against 0.520 m with the world-frame form, the
  // nominal vehicle within the seeded spread of it (docs/offset-free.md).
  bool disturbance_thrust_scale = true;
  // 1: on a trajectory reference, every node's body-rate reference is the rate that carries its
  // reference attitude to the next node's (rate_feedforward.hpp), so R does not pull the rates a
  // turn needs towards 0; 0: the trajectory's own rates (0 unless its samples give them).
  bool rate_feedforward = false;
  DisturbanceObserverParams<S> disturbance;

  // Warm start of each preparation: 0 = shift the last solution by round(control_period_s /
  // dt_s) whole nodes (0 at 100 Hz with 0.1 s nodes: never moved in time); 1 = shift it by the
  // time that really elapsed since its node 0, whole nodes and the rest interpolated
  // (SqpRti::shiftByFraction), for any ratio of tick period to node spacing.
  bool warm_start_time_shift = false;

  // initialise(): SQP iterations and tolerance of the solve to convergence.
  int init_max_iterations = 20;
  S init_tolerance = S(1e-4);

  HoverHoldGains<S> hover_hold;
};

namespace detail {
template <typename S>
bool finite(S v) {
  return std::isfinite(v);
}
template <typename S, int R>
bool finite(const Vec<S, R>& v) {
  return v.allFinite();
}
}  // namespace detail

// Number of shooting nodes of p (rounded); -1 when horizon_s / dt_s is not an integer.
template <typename S>
int horizonNodes(const ControllerParams<S>& p) {
  if (!(p.dt_s > S(0)) || !std::isfinite(p.horizon_s / p.dt_s)) return -1;
  const S ratio = p.horizon_s / p.dt_s;
  const S rounded = std::round(ratio);
  // 1e-4 relative: float holds 2.0 / 0.1 = 20.000002
  if (std::fabs(ratio - rounded) > S(1e-4) * (S(1) + rounded)) return -1;
  if (rounded > S(1e6)) return -1;
  return static_cast<int>(rounded);
}

// ---- Single-value ranges ------------------------------------------------------------------
// Every scalar parameter's range, by its setParameter() name: the OCP's weights, bounds, camera
// and substeps (firmware/ocp/pampc_param_ranges.hpp), the disturbance observer's
// (disturbance_observer.hpp) and the controller's own below. validate(), the OCP setters and
// the board file's line check (hal/linux/board_params.cpp) all read these tables; a range is
// written nowhere else. Relations between values stay explicit checks in validate().
inline constexpr ValueRange kControllerRanges[] = {
    // Upper bounds of the times too: a stale timeout of 1e30 s passed and switched the
    // stale-estimate check off; a control period of hours shifted the warm start past its end.
    PAMPC_RANGE_LEFT_OPEN("horizon_s", 0, 20),      // s; and whole nodes of dt_s, <= N_MAX
    PAMPC_RANGE_CLOSED("dt_s", 0.005, 1),           // s
    PAMPC_RANGE_CLOSED("control_period_s", 0.001, 1),  // s
    PAMPC_RANGE_FLAG("perception_enabled"),
    PAMPC_RANGE_FLAG("heading_to_poi"),
    PAMPC_RANGE_FLAG("perception_residual"),        // 0 image plane, 1 bearing
    PAMPC_RANGE_FLAG("perception_weight_unit"),     // 0 normalised, 1 pixel
    PAMPC_RANGE_ABOVE("gravity_m_s2", 0),           // and below max_thrust / 1.05
    PAMPC_RANGE_AT_LEAST("latency_compensation_s", 0),  // s; and <= dt_s
    PAMPC_RANGE_FLAG("latency_mode"),               // 0 constant, 1 from the time of validity
    PAMPC_RANGE_CLOSED("actuation_delay_s", 0, 0.1),  // s
    PAMPC_RANGE_CLOSED("poi_hold_s", 0, 10),        // s
    PAMPC_RANGE_LEFT_OPEN("poi_stale_timeout_s", 0, 10),  // s
    PAMPC_RANGE_LEFT_OPEN("estimate_stale_timeout_s", 0, 1),  // s
    PAMPC_RANGE_AT_LEAST("shifted_solution_max_age_s", 0),  // s; and <= horizon_s
    PAMPC_RANGE_LEFT_OPEN("estimate_quaternion_norm_tolerance", 0, 0.5),
    PAMPC_RANGE_FLAG("disturbance_observer"),
    PAMPC_RANGE_FLAG("disturbance_thrust_scale"),
    PAMPC_RANGE_FLAG("rate_feedforward"),
    PAMPC_RANGE_FLAG("warm_start_time_shift"),
    PAMPC_RANGE_INTEGER("init_max_iterations", 1, 1000),
    PAMPC_RANGE_ABOVE("init_tolerance", 0),
    PAMPC_RANGE_AT_LEAST("hover_hold.attitude_gain_1_s", 0),
    PAMPC_RANGE_AT_LEAST("hover_hold.velocity_gain_1_s", 0),
    PAMPC_RANGE_LEFT_OPEN("hover_hold.max_tilt_rad", 0, 1.2),  // rad
    PAMPC_RANGE_ABOVE("hover_hold.max_bodyrate_rad_s", 0),     // rad/s
};

// The range of a controller parameter by name (any of the tables above), nullptr when it has
// none (p_B_C.*, or not a parameter). Index forms (q_B_C.0) are not looked up: use the letters.
inline const ValueRange* findControllerRange(const char* name) {
  if (const ValueRange* r = findRange(kWeightRanges, name)) return r;
  if (const ValueRange* r = findRange(kBoundRanges, name)) return r;
  if (const ValueRange* r = findRange(kCameraRanges, name)) return r;
  if (const ValueRange* r = findRange(kOcpSettingRanges, name)) return r;
  if (const ValueRange* r = findRange(kDisturbanceRanges, name)) return r;
  return findRange(kControllerRanges, name);
}

// ---- Name-based access (SIL `--set controller.X=v`, parameter store) ----------------------
// Scalar names: every PampcWeights / PampcBounds member by its own name, camera fx, fy,
// min_depth_m, image_width_px, image_height_px, cx, cy, fov_margin_px, fov_band_px, fov_reach_deg,
// and horizon_s, dt_s, control_period_s, perception_enabled (0 / 1),
// heading_to_poi (0 / 1), perception_residual (0 image plane / 1 bearing),
// perception_weight_unit (0 normalised / 1 pixel),
// integrator_substeps, gravity_m_s2, disturbance_observer (0 / 1), warm_start_time_shift (0 / 1),
// disturbance_thrust_scale (0 / 1), rate_feedforward (0 / 1), disturbance_time_constant_s,
// disturbance_max_m_s2, disturbance_max_rate_m_s3,
// latency_compensation_s, latency_mode (0 constant / 1 from the time of validity),
// actuation_delay_s, poi_hold_s, poi_stale_timeout_s, estimate_stale_timeout_s, shifted_solution_max_age_s,
// estimate_quaternion_norm_tolerance, init_max_iterations, init_tolerance,
// hover_hold.attitude_gain_1_s, hover_hold.velocity_gain_1_s,
// hover_hold.max_tilt_rad, hover_hold.max_bodyrate_rad_s; components p_B_C.x|y|z and
// q_B_C.w|x|y|z, or by index p_B_C.0..2, q_B_C.0..3 (the parameter store's form). Vectors: p_B_C (3), q_B_C (4) through setParameterVector().
// Setters do not validate (a value may only be consistent with the next one): call
// validate() / PampcController::configure() on the complete set.
namespace detail {

template <typename S>
S* scalarSlot(ControllerParams<S>& p, const char* name) {
  // the OCP's and the observer's own names (firmware/ocp/pampc_param_ranges.hpp, disturbance_observer.hpp)
  if (S* s = weightSlot(p.weights, name)) return s;
  if (S* s = boundSlot(p.bounds, name)) return s;
  if (S* s = cameraSlot(p.camera, name)) return s;
  if (S* s = disturbanceSlot(p.disturbance, name)) return s;
  struct Entry {
    const char* name;
    S* slot;
  };
  HoverHoldGains<S>& h = p.hover_hold;
  const Entry table[] = {
      {"horizon_s", &p.horizon_s},
      {"dt_s", &p.dt_s},
      {"control_period_s", &p.control_period_s},
      {"gravity_m_s2", &p.gravity_m_s2},
      {"latency_compensation_s", &p.latency_compensation_s},
      {"actuation_delay_s", &p.actuation_delay_s},
      {"poi_hold_s", &p.poi_hold_s},
      {"poi_stale_timeout_s", &p.poi_stale_timeout_s},
      {"estimate_stale_timeout_s", &p.estimate_stale_timeout_s},
      {"shifted_solution_max_age_s", &p.shifted_solution_max_age_s},
      {"estimate_quaternion_norm_tolerance", &p.estimate_quaternion_norm_tolerance},
      {"init_tolerance", &p.init_tolerance},
      {"hover_hold.attitude_gain_1_s", &h.attitude_gain_1_s},
      {"hover_hold.velocity_gain_1_s", &h.velocity_gain_1_s},
      {"hover_hold.max_tilt_rad", &h.max_tilt_rad},
      {"hover_hold.max_bodyrate_rad_s", &h.max_bodyrate_rad_s},
  };
  for (const Entry& e : table) {
    if (std::strcmp(e.name, name) == 0) return e.slot;
  }
  return nullptr;
}

}  // namespace detail

// Sets one scalar parameter by name. kInvalidArgument for an unknown name, kNonFiniteInput for
// NaN/Inf (the set is left unchanged in both cases). The switches and counts (an integer
// range: perception_enabled, integrator_substeps, ...) cannot hold another value and are
// checked against their range here too (kInvalidArgument); every other range is validate()'s.
template <typename S>
Status setParameter(ControllerParams<S>& p, const char* name, double value) {
  if (name == nullptr) return Status::kInvalidArgument;
  if (!std::isfinite(value)) return Status::kNonFiniteInput;
  {
    const ValueRange* r = findControllerRange(name);
    if (r != nullptr && r->integer && !contains(*r, value)) return Status::kInvalidArgument;
  }
  if (std::strcmp(name, "perception_enabled") == 0) {
    p.perception_enabled = (value != 0.0);
    return Status::kOk;
  }
  if (std::strcmp(name, "heading_to_poi") == 0) {
    p.heading_to_poi = (value != 0.0);
    return Status::kOk;
  }
  if (std::strcmp(name, "disturbance_observer") == 0) {
    p.disturbance_observer = (value != 0.0);
    return Status::kOk;
  }
  if (std::strcmp(name, "warm_start_time_shift") == 0) {
    p.warm_start_time_shift = (value != 0.0);
    return Status::kOk;
  }
  if (std::strcmp(name, "disturbance_thrust_scale") == 0) {
    p.disturbance_thrust_scale = (value != 0.0);
    return Status::kOk;
  }
  if (std::strcmp(name, "rate_feedforward") == 0) {
    p.rate_feedforward = (value != 0.0);
    return Status::kOk;
  }
  if (std::strcmp(name, "perception_residual") == 0) {
    p.perception_residual = static_cast<int>(value);
    return Status::kOk;
  }
  if (std::strcmp(name, "perception_weight_unit") == 0) {
    p.perception_weight_unit = static_cast<int>(value);
    return Status::kOk;
  }
  if (std::strcmp(name, "latency_mode") == 0) {
    p.latency_mode = static_cast<int>(value);
    return Status::kOk;
  }
  if (std::strcmp(name, "integrator_substeps") == 0) {
    p.integrator_substeps = static_cast<int>(value);
    return Status::kOk;
  }
  if (std::strcmp(name, "init_max_iterations") == 0) {
    p.init_max_iterations = static_cast<int>(value);
    return Status::kOk;
  }
  S* slot = detail::scalarSlot(p, name);
  if (slot == nullptr) return Status::kInvalidArgument;
  *slot = static_cast<S>(value);
  return Status::kOk;
}

// Reads one scalar parameter by name (same names as setParameter). False for an unknown name.
template <typename S>
bool getParameter(const ControllerParams<S>& p, const char* name, double* value) {
  if (name == nullptr || value == nullptr) return false;
  if (std::strcmp(name, "perception_enabled") == 0) {
    *value = p.perception_enabled ? 1.0 : 0.0;
    return true;
  }
  if (std::strcmp(name, "heading_to_poi") == 0) {
    *value = p.heading_to_poi ? 1.0 : 0.0;
    return true;
  }
  if (std::strcmp(name, "disturbance_observer") == 0) {
    *value = p.disturbance_observer ? 1.0 : 0.0;
    return true;
  }
  if (std::strcmp(name, "warm_start_time_shift") == 0) {
    *value = p.warm_start_time_shift ? 1.0 : 0.0;
    return true;
  }
  if (std::strcmp(name, "disturbance_thrust_scale") == 0) {
    *value = p.disturbance_thrust_scale ? 1.0 : 0.0;
    return true;
  }
  if (std::strcmp(name, "rate_feedforward") == 0) {
    *value = p.rate_feedforward ? 1.0 : 0.0;
    return true;
  }
  if (std::strcmp(name, "perception_residual") == 0) {
    *value = static_cast<double>(p.perception_residual);
    return true;
  }
  if (std::strcmp(name, "perception_weight_unit") == 0) {
    *value = static_cast<double>(p.perception_weight_unit);
    return true;
  }
  if (std::strcmp(name, "latency_mode") == 0) {
    *value = static_cast<double>(p.latency_mode);
    return true;
  }
  if (std::strcmp(name, "integrator_substeps") == 0) {
    *value = static_cast<double>(p.integrator_substeps);
    return true;
  }
  if (std::strcmp(name, "init_max_iterations") == 0) {
    *value = static_cast<double>(p.init_max_iterations);
    return true;
  }
  S* slot = detail::scalarSlot(const_cast<ControllerParams<S>&>(p), name);
  if (slot == nullptr) return false;
  *value = static_cast<double>(*slot);
  return true;
}

// Sets a vector parameter: "p_B_C" (3 values, m) or "q_B_C" (4 values, w x y z).
template <typename S>
Status setParameterVector(ControllerParams<S>& p, const char* name, const double* values,
                          int count) {
  if (name == nullptr || values == nullptr) return Status::kInvalidArgument;
  for (int i = 0; i < count; ++i) {
    if (!std::isfinite(values[i])) return Status::kNonFiniteInput;
  }
  if (std::strcmp(name, "p_B_C") == 0 && count == 3) {
    for (int i = 0; i < 3; ++i) p.camera.p_B_C[i] = static_cast<S>(values[i]);
    return Status::kOk;
  }
  if (std::strcmp(name, "q_B_C") == 0 && count == 4) {
    for (int i = 0; i < 4; ++i) p.camera.q_B_C[i] = static_cast<S>(values[i]);
    return Status::kOk;
  }
  return Status::kInvalidArgument;
}

// ---- Validation of the complete set ------------------------------------------------------

// The first range entry that p violates (NaN violates every range), nullptr when none.
template <typename S>
const ValueRange* outOfRange(const ControllerParams<S>& p) {
  if (const ValueRange* r = outOfRange(p.weights)) return r;
  if (const ValueRange* r = outOfRange(p.bounds)) return r;
  if (const ValueRange* r = outOfRange(p.camera)) return r;
  // by name, compared in S (getParameter's double holds an S or an int exactly)
  const auto read = [&p](const char* key, S* v) {
    double d = 0.0;
    if (!getParameter(p, key, &d)) return false;
    *v = static_cast<S>(d);
    return true;
  };
  if (const ValueRange* r = firstOutside<S>(kOcpSettingRanges, read)) return r;
  if (const ValueRange* r = firstOutside<S>(kDisturbanceRanges, read)) return r;
  return firstOutside<S>(kControllerRanges, read);
}

// Checks every parameter. Returns kOk, or kNonFiniteInput / kInvalidArgument with *reason set to
// a static string naming the first bad parameter (reason may be null):
//   1. finiteness of everything (kNonFiniteInput), first, so later comparisons never see NaN;
//   2. each value on its own against its range (the tables above); the reason is the entry's
//      message, e.g. "dt_s must lie in [0.005, 1]", "R_yaw must lie in (0, 1e8]";
//   3. the relations between values.
template <typename S>
Status validate(const ControllerParams<S>& p, int n_max, const char** reason) {
  const char* dummy = nullptr;
  const char** why = reason ? reason : &dummy;
  *why = "ok";
  using detail::finite;
  const PampcWeights<S>& w = p.weights;
  const PampcBounds<S>& b = p.bounds;
  const PampcCamera<S>& c = p.camera;
  const HoverHoldGains<S>& h = p.hover_hold;

  // 1. Finiteness of everything, first, so later comparisons never see NaN.
  const S scalars[] = {w.Q_pos_xy, w.Q_pos_z, w.Q_attitude, w.Q_velocity, w.Q_perception,
                       w.Q_perception_velocity, w.R_thrust, w.R_pitchroll, w.R_yaw,
                       w.state_cost_exponential, w.perception_cost_exponential,
                       w.terminal_state_scale, w.Q_field_of_view, c.width_px, c.height_px,
                       c.cx_px, c.cy_px, c.fov_margin_px, c.fov_band_px, c.fov_reach_deg, b.min_thrust, b.max_thrust, b.max_bodyrate_xy,
                       b.max_bodyrate_z, b.max_velocity, b.velocity_slack_weight, c.fx, c.fy,
                       c.min_depth_m, p.horizon_s, p.dt_s, p.control_period_s, p.gravity_m_s2,
                       p.latency_compensation_s, p.actuation_delay_s, p.poi_hold_s, p.poi_stale_timeout_s, p.estimate_stale_timeout_s,
                       p.shifted_solution_max_age_s, p.estimate_quaternion_norm_tolerance,
                       p.init_tolerance, p.disturbance.time_constant_s, p.disturbance.max_accel_m_s2,
                       p.disturbance.max_rate_m_s3, h.attitude_gain_1_s,
                       h.velocity_gain_1_s, h.max_tilt_rad, h.max_bodyrate_rad_s};
  for (S v : scalars) {
    if (!finite(v)) {
      *why = "a parameter is NaN or infinite";
      return Status::kNonFiniteInput;
    }
  }
  if (!finite(c.p_B_C) || !finite(c.q_B_C)) {
    *why = "camera extrinsics p_B_C / q_B_C are NaN or infinite";
    return Status::kNonFiniteInput;
  }

  // 2. Each value on its own.
  if (const ValueRange* bad = outOfRange(p)) {
    *why = bad->message;
    return Status::kInvalidArgument;
  }

  // 3. Relations. Thrust bounds against each other and the hover thrust.
  if (b.min_thrust > b.max_thrust) {
    *why = "min_thrust must not exceed max_thrust";
    return Status::kInvalidArgument;
  }
  if (!(b.max_thrust > p.gravity_m_s2 * S(1.05))) {
    *why = "max_thrust must exceed the hover thrust (gravity) by at least 5%";
    return Status::kInvalidArgument;
  }
  if (!(b.min_thrust < p.gravity_m_s2)) {
    *why = "min_thrust must be below the hover thrust (gravity)";
    return Status::kInvalidArgument;
  }

  // The camera: the principal point inside the image, the field-of-view margin and band inside
  // it, a unit q_B_C.
  if (!(c.cx_px < c.width_px) || !(c.cy_px < c.height_px)) {
    *why = "the principal point cx, cy must lie inside the image (cx < image_width_px, cy < image_height_px)";
    return Status::kInvalidArgument;
  }
  {
    const S edge_px = std::fmin(std::fmin(c.cx_px, c.width_px - c.cx_px), std::fmin(c.cy_px, c.height_px - c.cy_px));
    if (!(c.fov_margin_px < edge_px)) {
      *why = "fov_margin_px must be smaller than the principal point's distance to every image edge";
      return Status::kInvalidArgument;
    }
    if (!(c.fov_margin_px + c.fov_band_px < edge_px)) {
      *why = "fov_margin_px + fov_band_px must be smaller than the principal point's distance to every image edge";
      return Status::kInvalidArgument;
    }
  }
  if (std::fabs(c.q_B_C.norm() - S(1)) > S(1e-3)) {
    *why = "q_B_C must be a unit quaternion (|q| within 1e-3 of 1)";
    return Status::kInvalidArgument;
  }

  // Horizon and timing.
  const int nodes = horizonNodes(p);
  if (nodes < 0) {
    *why = "horizon_s / dt_s must be an integer number of nodes";
    return Status::kInvalidArgument;
  }
  if (nodes < 1 || nodes > n_max) {
    *why = "horizon_s / dt_s nodes must lie in [1, N_MAX]";
    return Status::kInvalidArgument;
  }
  if (p.latency_compensation_s > p.dt_s) {
    *why = "latency_compensation_s must lie in [0, dt_s]";
    return Status::kInvalidArgument;
  }
  if (p.latency_mode == 1 && p.latency_compensation_s != S(0)) {
    // the two would not add up: mode 1 measures the estimate's age instead of assuming one
    *why = "latency_compensation_s must be 0 with latency_mode 1 (the prediction runs from the estimate's stamp)";
    return Status::kInvalidArgument;
  }
  if (p.shifted_solution_max_age_s > p.horizon_s) {
    *why = "shifted_solution_max_age_s must lie in [0, horizon_s]";
    return Status::kInvalidArgument;
  }
  if (p.perception_weight_unit == 1) {
    // the weights the OCP uses are Q * fx^2 (ocp/pampc_ocp.hpp): they must stay finite
    const S f2 = std::fmax(p.camera.fx * p.camera.fx, p.camera.fy * p.camera.fy);
    if (!std::isfinite(p.weights.Q_perception * f2) || !std::isfinite(p.weights.Q_perception_velocity * f2)) {
      *why = "Q_perception, Q_perception_velocity per pixel times fx^2, fy^2 overflow";
      return Status::kInvalidArgument;
    }
  }
  return Status::kOk;
}

// The default horizon capacity of PampcController (N_MAX = 40).
constexpr int kDefaultHorizonCapacity = 40;

template <typename S>
Status validate(const ControllerParams<S>& p, const char** reason) {
  return validate(p, kDefaultHorizonCapacity, reason);
}

}  // namespace pampc
