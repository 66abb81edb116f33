#include "sim/run_log.hpp"

#include "firmware/messages/controller_io.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <sstream>
#include <stdexcept>

namespace pampc {
namespace sim {

Eigen::Vector3d rollPitchYaw(const Eigen::Quaterniond& qn) {
  const Eigen::Quaterniond q = qn.normalized();
  const double w = q.w(), x = q.x(), y = q.y(), z = q.z();
  const double roll = std::atan2(2 * (w * x + y * z), 1 - 2 * (x * x + y * y));
  const double pitch = std::asin(std::clamp(2 * (w * y - z * x), -1.0, 1.0));
  const double yaw = std::atan2(2 * (w * z + x * y), 1 - 2 * (y * y + z * z));
  return {roll, pitch, yaw};
}

Stats statsOf(std::vector<double> v) {
  Stats s;
  if (v.empty()) return s;
  double sum = 0;
  for (double x : v) sum += x;
  s.mean = sum / v.size();
  double var = 0;
  for (double x : v) var += (x - s.mean) * (x - s.mean);
  s.std = v.size() > 1 ? std::sqrt(var / (v.size() - 1)) : 0.0;
  std::sort(v.begin(), v.end());
  const std::size_t i99 = static_cast<std::size_t>(std::ceil(0.99 * v.size())) - 1;
  s.p99 = v[std::min(i99, v.size() - 1)];
  s.max = v.back();
  s.p50 = v[v.size() / 2];
  return s;
}

Summary summarise(const std::vector<TickRow>& rows) {
  Summary s;
  s.ticks = static_cast<int>(rows.size());
  if (rows.empty()) return s;
  int all_landmarks = 0;
  int visible = 0, speed_n = 0, min_feat = rows.front().tracked_features, since_first = 0;
  double reproj = 0, speed = 0, se = 0, feats = 0;
  std::vector<double> rti;
  double qp_iter = 0;
  int qp_ticks = 0;
  for (const TickRow& r : rows) {
    if (r.poi_visible) {
      ++visible;
      reproj += r.poi_reprojection_px;
      if (s.first_visible_s < 0) s.first_visible_s = r.t_s;
    }
    if (s.first_visible_s >= 0) ++since_first;
    if (r.poi_speed_valid) {
      ++speed_n;
      speed += r.poi_image_speed_px_s;
    }
    const double e = (r.p_m - r.ref_p_m).norm();
    se += e * e;
    s.max_position_error_m = std::max(s.max_position_error_m, e);
    const Eigen::Vector3d rpy = rollPitchYaw(r.q);
    s.max_pitch_deg = std::max(s.max_pitch_deg, std::abs(rpy.y()) * 180 / M_PI);
    const double tilt = std::acos(std::clamp((r.q.normalized() * Eigen::Vector3d::UnitZ()).z(), -1.0, 1.0));
    s.max_tilt_deg = std::max(s.max_tilt_deg, tilt * 180 / M_PI);
    s.max_altitude_gain_m = std::max(s.max_altitude_gain_m, r.p_m.z() - r.ref_p_m.z());
    if (!r.solver_usable) ++s.solver_failures;
    if (!r.cmd_finite) ++s.commands_non_finite;
    if (!r.cmd_in_bounds) ++s.commands_out_of_bounds;
    if (r.fallback) ++s.fallback_ticks;
    if (!r.init_tick) rti.push_back(r.total_us);
    if (!r.init_tick && r.cmd_source == static_cast<int>(CommandSource::kPampc)) {
      qp_iter += r.qp_iterations;
      ++qp_ticks;
    }
    feats += r.tracked_features;
    if (r.landmarks_total > 0 && r.landmarks_tracked == r.landmarks_total) ++all_landmarks;
    min_feat = std::min(min_feat, r.tracked_features);
  }
  s.poi_visible_fraction = static_cast<double>(visible) / rows.size();
  s.visible_after_first_fraction = since_first ? static_cast<double>(visible) / since_first : 0.0;
  s.mean_reprojection_px = visible ? reproj / visible : 0.0;
  s.mean_image_speed_px_s = speed_n ? speed / speed_n : 0.0;
  s.position_rmse_m = std::sqrt(se / rows.size());
  s.final_position_error_m = (rows.back().p_m - rows.back().ref_p_m).norm();
  s.rti_time_us = statsOf(rti);
  s.qp_iterations_mean = qp_ticks ? qp_iter / qp_ticks : 0.0;
  s.mean_tracked_features = feats / rows.size();
  s.min_tracked_features = min_feat;
  s.all_landmarks_tracked_fraction = static_cast<double>(all_landmarks) / rows.size();
  s.final_vio_drift_m = rows.back().vio_drift_m;
  s.sim_time_s = rows.back().t_s;
  return s;
}

void writeLogCsv(const std::string& path, const std::vector<TickRow>& rows) {
  std::FILE* f = std::fopen(path.c_str(), "w");
  if (!f) throw std::runtime_error("cannot write '" + path + "'");
  std::fprintf(f,
               "t_s,px,py,pz,qw,qx,qy,qz,vx,vy,vz,wx,wy,wz,roll_deg,pitch_deg,yaw_deg,"
               "ref_px,ref_py,ref_pz,ref_yaw_deg,ref_free_heading,"
               "est_stamp_s,est_px,est_py,est_pz,est_qw,est_qx,est_qy,est_qz,est_vx,est_vy,est_vz,est_valid,"
               "cmd_thrust_m_s2,cmd_wx,cmd_wy,cmd_wz,cmd_source,fallback_reasons,solver_status,solver_usable,"
               "poi_x,poi_y,poi_z,poi_exists,poi_visible,poi_u_px,poi_v_px,poi_depth_m,poi_reprojection_px,"
               "poi_image_speed_px_s,tracked_features,vio_drift_m,feedback_us,prepare_us,total_us,init_tick,"
               "motor0_n,motor1_n,motor2_n,motor3_n,cam_axis_x,cam_axis_y,cam_axis_z,"
               "poi_meas_stamp_s,poi_meas_x,poi_meas_y,poi_meas_z,poi_meas_vx,poi_meas_vy,poi_meas_vz,"
               "poi_meas_valid,cmd_edge_flags,dist_ax,dist_ay,dist_az,landmarks_tracked,solver_layer,qp_iterations,dist_thrust_scale\n");
  for (const TickRow& r : rows) {
    const Eigen::Vector3d rpy = rollPitchYaw(r.q) * 180 / M_PI;
    std::fprintf(f, "%.4f,%.5f,%.5f,%.5f,%.6f,%.6f,%.6f,%.6f,%.5f,%.5f,%.5f,%.5f,%.5f,%.5f,%.3f,%.3f,%.3f,",
                 r.t_s, r.p_m.x(), r.p_m.y(), r.p_m.z(), r.q.w(), r.q.x(), r.q.y(), r.q.z(), r.v_m_s.x(),
                 r.v_m_s.y(), r.v_m_s.z(), r.w_b_rad_s.x(), r.w_b_rad_s.y(), r.w_b_rad_s.z(), rpy.x(), rpy.y(),
                 rpy.z());
    std::fprintf(f, "%.5f,%.5f,%.5f,%.3f,%d,", r.ref_p_m.x(), r.ref_p_m.y(), r.ref_p_m.z(),
                 r.ref_yaw_rad * 180 / M_PI, r.ref_free_heading ? 1 : 0);
    std::fprintf(f, "%.4f", r.est_stamp_s);
    for (int i = 0; i < 10; ++i) std::fprintf(f, ",%.6g", r.est_x[i]);
    std::fprintf(f, ",%d,", r.est_valid ? 1 : 0);
    std::fprintf(f, "%.5f,%.5f,%.5f,%.5f,%d,%d,%d,%d,", r.cmd_thrust_m_s2, r.cmd_rate_rad_s.x(),
                 r.cmd_rate_rad_s.y(), r.cmd_rate_rad_s.z(), r.cmd_source, r.fallback_reasons, r.solver_status,
                 r.solver_usable ? 1 : 0);
    std::fprintf(f, "%.5f,%.5f,%.5f,%d,%d,%.3f,%.3f,%.4f,%.3f,%.3f,%d,%.5f,%.2f,%.2f,%.2f,%d,",
                 r.poi_w_m.x(), r.poi_w_m.y(), r.poi_w_m.z(), r.poi_exists ? 1 : 0, r.poi_visible ? 1 : 0,
                 r.poi_u_px, r.poi_v_px, r.poi_depth_m, r.poi_reprojection_px, r.poi_image_speed_px_s,
                 r.tracked_features, r.vio_drift_m, r.feedback_us, r.prepare_us, r.total_us, r.init_tick ? 1 : 0);
    std::fprintf(f, "%.5f,%.5f,%.5f,%.5f,%.5f,%.5f,%.5f,", r.motor_n[0], r.motor_n[1], r.motor_n[2], r.motor_n[3],
                 r.cam_axis_w.x(), r.cam_axis_w.y(), r.cam_axis_w.z());
    std::fprintf(f, "%.4f,%.6g,%.6g,%.6g,%.6g,%.6g,%.6g,%d,", r.poi_meas_stamp_s, r.poi_meas_w_m.x(),
                 r.poi_meas_w_m.y(), r.poi_meas_w_m.z(), r.poi_meas_v_m_s.x(), r.poi_meas_v_m_s.y(),
                 r.poi_meas_v_m_s.z(), r.poi_meas_valid ? 1 : 0);
    std::fprintf(f, "%d,%.4f,%.4f,%.4f,%d,%d,%d,%.5f\n", r.cmd_edge_flags, r.disturbance_w_m_s2.x(),
                 r.disturbance_w_m_s2.y(), r.disturbance_w_m_s2.z(), r.landmarks_tracked, r.solver_layer,
                 r.qp_iterations, r.disturbance_thrust_scale);
  }
  std::fclose(f);
}

namespace {
std::string num(double v) {
  if (!std::isfinite(v)) return "null";
  char b[64];
  std::snprintf(b, sizeof b, "%.6g", v);
  return b;
}
std::string stats(const Stats& s) {
  return "{\"mean\": " + num(s.mean) + ", \"std\": " + num(s.std) + ", \"p50\": " + num(s.p50) +
         ", \"p99\": " + num(s.p99) +
         ", \"max\": " + num(s.max) + "}";
}
const char* b(bool v) { return v ? "true" : "false"; }
}  // namespace

std::string summaryJson(const Summary& s) {
  std::ostringstream o;
  o << "{\n"
    << "  \"scenario\": \"" << s.scenario << "\",\n"
    << "  \"perception\": " << b(s.perception) << ",\n"
    << "  \"mode\": \"" << s.mode << "\",\n"
    << "  \"scalar\": \"" << s.scalar << "\",\n"
    << "  \"completed\": " << b(s.completed) << ",\n"
    << "  \"crashed\": " << b(s.crashed) << ",\n"
    << "  \"estimator_lost\": " << b(s.estimator_lost) << ",\n"
    << "  \"end_reason\": \"" << s.end_reason << "\",\n"
    << "  \"duration_s\": " << num(s.duration_s) << ",\n"
    << "  \"sim_time_s\": " << num(s.sim_time_s) << ",\n"
    << "  \"ticks\": " << s.ticks << ",\n"
    << "  \"poi_visible_fraction\": " << num(s.poi_visible_fraction) << ",\n"
    << "  \"first_visible_s\": " << (s.first_visible_s < 0 ? std::string("null") : num(s.first_visible_s)) << ",\n"
    << "  \"visible_after_first_fraction\": " << num(s.visible_after_first_fraction) << ",\n"
    << "  \"mean_reprojection_px\": " << num(s.mean_reprojection_px) << ",\n"
    << "  \"mean_image_speed_px_s\": " << num(s.mean_image_speed_px_s) << ",\n"
    << "  \"position_rmse_m\": " << num(s.position_rmse_m) << ",\n"
    << "  \"final_position_error_m\": " << num(s.final_position_error_m) << ",\n"
    << "  \"max_position_error_m\": " << num(s.max_position_error_m) << ",\n"
    << "  \"max_pitch_deg\": " << num(s.max_pitch_deg) << ",\n"
    << "  \"max_tilt_deg\": " << num(s.max_tilt_deg) << ",\n"
    << "  \"max_altitude_gain_m\": " << num(s.max_altitude_gain_m) << ",\n"
    << "  \"solver_failures\": " << s.solver_failures << ",\n"
    << "  \"rti_time_us\": " << stats(s.rti_time_us) << ",\n"
    << "  \"commands_non_finite\": " << s.commands_non_finite << ",\n"
    << "  \"commands_out_of_bounds\": " << s.commands_out_of_bounds << ",\n"
    << "  \"output_clamped_ticks\": " << s.output_clamped_ticks << ",\n"
    << "  \"fallback_ticks\": " << s.fallback_ticks << ",\n"
    << "  \"reinitialisations\": " << s.reinitialisations << ",\n"
    << "  \"estimator_resets\": " << s.estimator_resets << ",\n"
    << "  \"mean_tracked_features\": " << num(s.mean_tracked_features) << ",\n"
    << "  \"min_tracked_features\": " << s.min_tracked_features << ",\n"
    << "  \"all_landmarks_tracked_fraction\": " << num(s.all_landmarks_tracked_fraction) << ",\n"
    << "  \"qp_iterations_mean\": " << num(s.qp_iterations_mean) << ",\n"
    << "  \"final_vio_drift_m\": " << num(s.final_vio_drift_m) << ",\n"
    << "  \"wall_time_s\": " << num(s.wall_time_s) << ",\n"
    << "  \"ticks_over_budget\": " << s.ticks_over_budget << ",\n"
    << "  \"controller_initialised\": " << b(s.controller_initialised) << ",\n"
    << "  \"controller_init_status\": \"" << s.controller_init_status << "\",\n"
    << "  \"controller_init_failures\": " << s.controller_init_failures << ",\n"
    << "  \"image_width\": " << s.image_width << ",\n"
    << "  \"image_height\": " << s.image_height << ",\n"
    << "  \"real_time_factor\": " << num(s.real_time_factor) << "\n"
    << "}\n";
  return o.str();
}

void writeSummaryJson(const std::string& path, const Summary& s) {
  std::ofstream f(path);
  if (!f) throw std::runtime_error("cannot write '" + path + "'");
  f << summaryJson(s);
}

}  // namespace sim
}  // namespace pampc
