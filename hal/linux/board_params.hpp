// The board's parameter file (pampc-board --params FILE; example: toolchain/board/pampc.conf).
//
// Format, one setting per line:
//     # comment (from '#' to the end of the line, anywhere)
//     KEY = VALUE                 a number: 200, 0.1, -3e-2
//     KEY = V1, V2, V3            a vector (p_B_C: 3, q_B_C: 4 as w, x, y, z, ...)
// Blank lines are ignored; there are no sections and no quoting. Every key may appear once.
//
// Keys (units are in the names or in toolchain/board/pampc.conf):
//   controller  every name of setParameter() in firmware/control/controller_params.hpp
//               (Q_pos_xy ... max_thrust, horizon_s, dt_s, perception_enabled, fx, fy,
//               p_B_C.x / p_B_C.0, hover_hold.max_tilt_rad, ...) and the vectors p_B_C, q_B_C;
//               written into the controller's parameter store (ControllerParameterStore)
//   vehicle     the VehicleParams names: mass_kg, inertia_kg_m2 (3), arm_length_m,
//               rotor_torque_constant_m, motor_min_thrust_n, motor_max_thrust_n
//   PX4 link    hover_thrust_normalised: PX4's MPC_THR_HOVER of this vehicle, (0, 1]
//               (thrust map of hal/linux/mavlink/README.md)
//   stamps      stamp_source (ODOMETRY: 0 reception, 1 the sender's time_usec through
//               TIMESYNC, the default, at reception until synced), poi_stamp_source (PAMPC_POI:
//               0 reception, the default, 1 through TIMESYNC, 2 this board's CLOCK_MONOTONIC),
//               stamp_max_age_s (0.5), stamp_future_tolerance_s (0.005), timesync_max_rtt_s
//               (0.01): docs/px4-offboard.md "What a stamp means on the board"
//   operator    operator_modes (1, the default: engage when PX4 is armed in offboard, hold the
//               pose, take-off / goals / landing over MAVLink, the loss answers;
//               docs/px4-offboard.md; 0: fly the hover setpoint below from the first estimate),
//               operator_engage (0 PX4 offboard, 1 the first estimate: a bench without PX4),
//               gcs_system (the ground station's MAVLink system id, 0: none listened to),
//               ground_loss_answer (0 hold, 1 land) and the OperatorConfig names
//               (takeoff_height_m, move_speed_m_s, land_speed_m_s, estimate_loss_s, ...:
//               firmware/app/operator_modes.hpp, kOperatorRanges)
//   reference   hover_position_ned_m (n, e, d; m) and hover_heading_deg: the hover setpoint in
//               PX4's frame, local NED and the heading clockwise from north, as every other
//               number an operator of PX4 types (the firmware's world is ENU: hoverSetpointEnu
//               converts at this edge), flown with operator_modes = 0 (refused with the modes
//               on). Without them (and the modes off) the vehicle holds where it is at the first
//               estimate. The ENU keys of before (hover_position_m, hover_yaw_deg) are refused
//               with a reason: read as NED they would put the setpoint elsewhere, silently.
//
// Errors: every bad line is reported as "FILE:LINE: reason" (syntax, unknown key, duplicate
// key, not a number, wrong number of values, value out of range: the firmware's own range of the
// key, firmware/common/value_range.hpp, the tables validate() uses); then the complete set is
// checked for consistency (min_thrust < max_thrust, whole horizon nodes, unit q_B_C, ...).
// Reading works on a copy: on any error nothing is applied.
#pragma once

#include <string>
#include <vector>

#include "firmware/app/controller_parameter_store.hpp"
#include "firmware/app/operator_modes.hpp"
#include "firmware/common/types.hpp"
#include "firmware/control/vehicle_params.hpp"

namespace pampc {
namespace board {

// Bits of BoardSettings::hover_set.
enum : unsigned { kHoverX = 1u, kHoverY = 2u, kHoverZ = 4u, kHoverYaw = 8u, kHoverPosition = 7u };

template <typename S>
struct BoardSettings {
  app::ControllerParameterStore<S> controller;  // the controller's parameter store (staged set)
  VehicleParams<S> vehicle;
  double hover_thrust_normalised = 0.5;  // PX4 MPC_THR_HOVER
  double hover_position_ned_m[3] = {0.0, 0.0, 0.0};  // north, east, down (PX4 local NED)
  double hover_heading_deg = 0.0;                     // clockwise from north (PX4 yaw)
  unsigned hover_set = 0;  // which hover components were given (kHover* bits)
  bool operator_modes = true;            // docs/px4-offboard.md
  app::OperatorConfig<S> operator_config{};
  int gcs_system = 255;                  // QGroundControl's default system id; 0: none
  // Stamps (hal/linux/mavlink/stamp_map.hpp; the defaults of UdpLinkParams).
  int stamp_source = 1;                  // ODOMETRY: 0 reception, 1 time_usec via TIMESYNC
  int poi_stamp_source = 0;              // PAMPC_POI: 0 reception, 1 via TIMESYNC, 2 board CLOCK_MONOTONIC
  double stamp_max_age_s = 0.5;          // older mapped stamps are refused
  double stamp_future_tolerance_s = 0.005;  // mapped stamps further ahead are refused
  double timesync_max_rtt_s = 0.01;      // slower TIMESYNC answers are not used

  bool hasHoverReference() const { return hover_set != 0; }
};

// The hover setpoint in the firmware's world frame (ENU, yaw counter-clockwise from east): the
// NED of the settings through PX4's T_W (swap north and east, negate down;
// hal/linux/mavlink/px4_adapter.hpp) and yaw_enu = 90 deg - heading.
void hoverSetpointEnu(const double position_ned_m[3], double heading_deg, double position_enu_m[3],
                      double* yaw_enu_rad);

// Applies one setting (the file's KEY = VALUE, also pampc-board --set KEY=VALUE) to `s`.
// False with a reason ("unknown key 'Q_pos'", "'mass_kg' = -1 is out of range: must be > 0",
// ...); `s` is unchanged then. `components` (optional) receives the canonical names of the
// scalar slots written (p_B_C -> p_B_C.x, p_B_C.y, p_B_C.z), used to find duplicates.
template <typename S>
bool applySetting(BoardSettings<S>& s, const std::string& key, const std::string& value,
                  std::string& reason, std::vector<std::string>* components = nullptr);

// Consistency of the complete set (controller validate() with the app's horizon capacity,
// vehicle validate(), thrust map, hover reference complete). False with a reason.
template <typename S>
bool validateSettings(const BoardSettings<S>& s, std::string& reason);

// Parses a whole file's text (file_name is only used in the messages). On success `s` holds the
// result and `keys` (optional) the number of settings read; on failure `s` is untouched and
// `errors` has one "FILE:LINE: reason" per bad line (or "FILE: reason" for the complete set).
template <typename S>
bool parseSettings(const std::string& text, const std::string& file_name, BoardSettings<S>& s,
                   std::vector<std::string>& errors, int* keys = nullptr);

// Reads the file at `path` and parses it (a missing / unreadable file is an error too).
template <typename S>
bool readSettingsFile(const std::string& path, BoardSettings<S>& s, std::vector<std::string>& errors,
                      int* keys = nullptr);

extern template struct BoardSettings<float>;
extern template struct BoardSettings<double>;

}  // namespace board
}  // namespace pampc
