// CSV form of the app's LogRecord: one header line, one row per record. Host code (stdio).
// Columns, in order (units in the names):
//   tick, t_s, est_stamp_s, est_valid, px_m, py_m, pz_m, qw, qx, qy, qz, vx_m_s, vy_m_s, vz_m_s,
//   thrust_m_s2, wx_rad_s, wy_rad_s, wz_rad_s, source, fallback_reasons, solver_status,
//   prepare_status, poi_u_px, poi_v_px, poi_depth_m, poi_valid, feature_count,
//   feedback_us, prepare_us, total_us, flags, solver_layer, prepare_layer, operator_mode
// Text columns: source as its CommandSource name, solver/prepare status as toString(Status),
// solver/prepare layer (where that status was decided: qp, sqp, ocp, controller, app, none) as
// toString(StatusLayer); operator_mode as its OperatorMode name ("off" when the modes are off);
// fallback_reasons and flags as decimal bit sets (FallbackReason, LogFlag).
#pragma once

#include <cstdio>

#include "firmware/common/status.hpp"
#include "firmware/messages/controller_io.hpp"
#include "firmware/messages/operator_io.hpp"
#include "hal/interfaces/log_record.hpp"

namespace pampc {
namespace hal {
namespace rt {

inline const char* commandSourceName(std::uint8_t s) {
  switch (static_cast<CommandSource>(s)) {
    case CommandSource::kPampc: return "pampc";
    case CommandSource::kShiftedSolution: return "shifted_solution";
    case CommandSource::kHoverHold: return "hover_hold";
    case CommandSource::kIdle: return "idle";
  }
  return "unknown";
}

inline const char* operatorModeColumn(std::uint8_t m) {
  return m == kLogNoOperatorMode ? "off" : operatorModeName(static_cast<OperatorMode>(m));
}

constexpr int kLogCsvColumns = 34;

inline int writeCsvHeader(std::FILE* out) {
  return std::fprintf(out,
                      "tick,t_s,est_stamp_s,est_valid,px_m,py_m,pz_m,qw,qx,qy,qz,vx_m_s,vy_m_s,"
                      "vz_m_s,thrust_m_s2,wx_rad_s,wy_rad_s,wz_rad_s,source,fallback_reasons,"
                      "solver_status,prepare_status,poi_u_px,poi_v_px,poi_depth_m,poi_valid,"
                      "feature_count,feedback_us,prepare_us,total_us,flags,solver_layer,prepare_layer,"
                      "operator_mode\n");
}

template <typename S>
int writeCsvRow(std::FILE* out, const LogRecord<S>& r) {
  const auto d = [](S v) { return static_cast<double>(v); };
  return std::fprintf(
      out,
      "%u,%.6f,%.6f,%u,%.6g,%.6g,%.6g,%.7g,%.7g,%.7g,%.7g,%.6g,%.6g,%.6g,%.6g,%.6g,%.6g,%.6g,"
      "%s,%u,%s,%s,%.6g,%.6g,%.6g,%u,%u,%.3f,%.3f,%.3f,%u,%s,%s,%s\n",
      static_cast<unsigned>(r.tick_index), d(r.t_tick_s), d(r.est_stamp_s),
      static_cast<unsigned>(r.est_valid), d(r.est_x[0]), d(r.est_x[1]), d(r.est_x[2]),
      d(r.est_x[3]), d(r.est_x[4]), d(r.est_x[5]), d(r.est_x[6]), d(r.est_x[7]), d(r.est_x[8]),
      d(r.est_x[9]), d(r.cmd_thrust_m_s2), d(r.cmd_bodyrate_rad_s[0]), d(r.cmd_bodyrate_rad_s[1]),
      d(r.cmd_bodyrate_rad_s[2]), commandSourceName(r.cmd_source),
      static_cast<unsigned>(r.fallback_reasons), toString(static_cast<Status>(r.solver_status)),
      toString(static_cast<Status>(r.prepare_status)), d(r.poi_u_px), d(r.poi_v_px),
      d(r.poi_depth_m), static_cast<unsigned>(r.poi_valid), static_cast<unsigned>(r.feature_count),
      static_cast<double>(r.feedback_us), static_cast<double>(r.prepare_us),
      static_cast<double>(r.total_us), static_cast<unsigned>(r.flags),
      toString(static_cast<StatusLayer>(r.solver_layer)),
      toString(static_cast<StatusLayer>(r.prepare_layer)), operatorModeColumn(r.operator_mode));
}

}  // namespace rt
}  // namespace hal
}  // namespace pampc
