// One row per control tick of a SIL run, the summary computed from those rows (the keys of the
// DESIGN.md contract), and their writers (log.csv, summary.json).
#pragma once

#include <array>
#include <cstdint>
#include <string>
#include <vector>

#include <Eigen/Core>
#include <Eigen/Geometry>

namespace pampc {
namespace sim {

struct TickRow {
  double t_s = 0;
  // truth
  Eigen::Vector3d p_m = Eigen::Vector3d::Zero();
  Eigen::Quaterniond q = Eigen::Quaterniond::Identity();
  Eigen::Vector3d v_m_s = Eigen::Vector3d::Zero();
  Eigen::Vector3d w_b_rad_s = Eigen::Vector3d::Zero();
  // reference
  Eigen::Vector3d ref_p_m = Eigen::Vector3d::Zero();
  double ref_yaw_rad = 0;
  bool ref_free_heading = false;
  // estimate as the firmware received it
  double est_stamp_s = 0;
  Eigen::Matrix<double, 10, 1> est_x = Eigen::Matrix<double, 10, 1>::Zero();
  bool est_valid = false;
  // command as sent
  double cmd_thrust_m_s2 = 0;
  Eigen::Vector3d cmd_rate_rad_s = Eigen::Vector3d::Zero();
  int cmd_source = 0;
  int fallback_reasons = 0;
  int solver_status = 0;
  int solver_layer = 0;  // StatusLayer that decided solver_status
  int qp_iterations = 0;  // working-set changes of this tick's QP (meaningful on PAMPC ticks)
  bool solver_usable = true;
  bool cmd_finite = true;
  bool cmd_in_bounds = true;
  bool cmd_clamped = false;  // the output edge clamped or replaced it
  bool fallback = false;
  // point of interest (the one the controller is told to look at) seen by the TRUE camera
  Eigen::Vector3d poi_w_m = Eigen::Vector3d::Zero();
  bool poi_exists = false;   // e.g. false when no feature is tracked (centroid undefined)
  bool poi_visible = false;  // in front of the camera and inside the image
  double poi_u_px = 0, poi_v_px = 0, poi_depth_m = 0;  // pixel coordinates (with cx, cy)
  double poi_reprojection_px = 0;  // distance from the principal point
  double poi_image_speed_px_s = 0;
  bool poi_speed_valid = false;
  // the point of interest as delivered to the controller this tick (estimator frame: with the
  // VIO drift, faults applied), so a replay (pampc-timing --replay) feeds what the firmware saw
  double poi_meas_stamp_s = 0;
  Eigen::Vector3d poi_meas_w_m = Eigen::Vector3d::Zero();
  Eigen::Vector3d poi_meas_v_m_s = Eigen::Vector3d::Zero();
  bool poi_meas_valid = false;
  int cmd_edge_flags = 0;                                         // OutputEdgeFlag bits
  Eigen::Vector3d disturbance_w_m_s2 = Eigen::Vector3d::Zero();  // the controller's observer
  double disturbance_thrust_scale = 1.0;  // the observer's thrust scale (1: off or world-frame form)
  Eigen::Vector3d cam_axis_w = Eigen::Vector3d::UnitX();  // optical axis in world (true camera)
  int tracked_features = 0;
  int landmarks_tracked = 0;  // landmarks with at least one tracked feature
  int landmarks_total = 0;    // landmarks with features
  double vio_drift_m = 0;
  // compute of the tick (wall clock, measured by the app with the HAL clock)
  double feedback_us = 0, prepare_us = 0, total_us = 0;
  bool init_tick = false;
  std::array<double, 4> motor_n{};
};

struct Stats {
  double mean = 0, std = 0, p50 = 0, p99 = 0, max = 0;
};

struct Summary {
  std::string scenario;
  bool perception = true;        // perception cost on (mode "on")
  std::string mode = "on";       // on | off | two-step (sil_runner.hpp PerceptionMode)
  std::string scalar = "double"; // the firmware's scalar in this SIL build (pampc-sil-float: float)
  bool completed = false, crashed = false, estimator_lost = false;
  std::string end_reason;
  double sim_time_s = 0, duration_s = 0;
  int ticks = 0;
  double poi_visible_fraction = 0, mean_reprojection_px = 0, mean_image_speed_px_s = 0;
  double first_visible_s = -1;               // time of the first tick with the point visible (-1: never)
  double visible_after_first_fraction = 0;   // visible fraction of the ticks from that one on
  double position_rmse_m = 0, final_position_error_m = 0, max_position_error_m = 0;
  double max_pitch_deg = 0, max_tilt_deg = 0, max_altitude_gain_m = 0;
  int solver_failures = 0;
  Stats rti_time_us;
  double qp_iterations_mean = 0;  // over the ticks PAMPC flew (not the initialising one)
  // before the output clamp (a figure that can fail); the ticks the clamp acted on
  int commands_non_finite = 0, commands_out_of_bounds = 0, fallback_ticks = 0;
  int output_clamped_ticks = 0;
  // the controller re-initialised from the estimate; estimator resets it was told of
  int reinitialisations = 0, estimator_resets = 0;
  double real_time_factor = 0;
  double mean_tracked_features = 0;
  int min_tracked_features = 0;
  // ticks with a tracked feature on every landmark (both spots, both piles), of all ticks
  double all_landmarks_tracked_fraction = 0;
  double final_vio_drift_m = 0;
  double wall_time_s = 0;
  int ticks_over_budget = 0;
  int image_width = 640, image_height = 480;
  bool controller_initialised = false;
  std::string controller_init_status = "ok";  // why the controller did not initialise, if it did not
  int controller_init_failures = 0;  // measured compute above the board's 8 ms budget (host timing)
};

// Contract metrics from the rows (init ticks excluded from the compute statistics: the
// controller solves to convergence once there).
Summary summarise(const std::vector<TickRow>& rows);
Stats statsOf(std::vector<double> values);

void writeLogCsv(const std::string& path, const std::vector<TickRow>& rows);
std::string summaryJson(const Summary& s);
void writeSummaryJson(const std::string& path, const Summary& s);

// Euler angles of a body->world quaternion: yaw-pitch-roll (Z-Y-X), radians.
Eigen::Vector3d rollPitchYaw(const Eigen::Quaterniond& q);

}  // namespace sim
}  // namespace pampc
