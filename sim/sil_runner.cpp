#include "sim/sil_runner.hpp"

#include <cstdio>
#include <filesystem>

#include "sim/sil_flight.hpp"

namespace pampc {
namespace sim {

const char* toString(PerceptionMode m) {
  switch (m) {
    case PerceptionMode::kOn: return "on";
    case PerceptionMode::kOff: return "off";
    case PerceptionMode::kTwoStep: return "two-step";
  }
  return "?";
}

bool parsePerceptionMode(const std::string& text, PerceptionMode& m) {
  for (PerceptionMode c : {PerceptionMode::kOn, PerceptionMode::kOff, PerceptionMode::kTwoStep}) {
    if (text == toString(c)) {
      m = c;
      return true;
    }
  }
  return false;
}

RunResult runScenario(const Scenario& sc, const RunOptions& opt) {
  if (sc.poi.clusters == 2) return flight::fly<flight::ClusterController>(sc, opt);
  return flight::fly<PampcController<flight::S>>(sc, opt);
}

void writeRun(const std::string& dir, const RunResult& r) {
  std::filesystem::create_directories(dir);
  writeLogCsv(dir + "/log.csv", r.rows);
  writeSummaryJson(dir + "/summary.json", r.summary);
}

std::string compareTable(const std::vector<Summary>& runs) {
  struct Line {
    const char* key;
    double (*get)(const Summary&);
    const char* fmt;  // "bool" or a printf format
  };
  const Line lines[] = {
      {"completed", [](const Summary& s) { return s.completed ? 1.0 : 0.0; }, "bool"},
      {"crashed", [](const Summary& s) { return s.crashed ? 1.0 : 0.0; }, "bool"},
      {"estimator_lost", [](const Summary& s) { return s.estimator_lost ? 1.0 : 0.0; }, "bool"},
      {"sim_time_s", [](const Summary& s) { return s.sim_time_s; }, "%.2f"},
      {"poi_visible_fraction", [](const Summary& s) { return s.poi_visible_fraction; }, "%.3f"},
      {"mean_reprojection_px", [](const Summary& s) { return s.mean_reprojection_px; }, "%.1f"},
      {"mean_image_speed_px_s", [](const Summary& s) { return s.mean_image_speed_px_s; }, "%.1f"},
      {"mean_tracked_features", [](const Summary& s) { return s.mean_tracked_features; }, "%.1f"},
      {"min_tracked_features", [](const Summary& s) { return double(s.min_tracked_features); }, "%.0f"},
      {"all_landmarks_tracked", [](const Summary& s) { return s.all_landmarks_tracked_fraction; }, "%.3f"},
      {"position_rmse_m", [](const Summary& s) { return s.position_rmse_m; }, "%.3f"},
      {"final_position_error_m", [](const Summary& s) { return s.final_position_error_m; }, "%.3f"},
      {"max_pitch_deg", [](const Summary& s) { return s.max_pitch_deg; }, "%.1f"},
      {"max_tilt_deg", [](const Summary& s) { return s.max_tilt_deg; }, "%.1f"},
      {"max_altitude_gain_m", [](const Summary& s) { return s.max_altitude_gain_m; }, "%.3f"},
      {"final_vio_drift_m", [](const Summary& s) { return s.final_vio_drift_m; }, "%.3f"},
      {"solver_failures", [](const Summary& s) { return double(s.solver_failures); }, "%.0f"},
      {"fallback_ticks", [](const Summary& s) { return double(s.fallback_ticks); }, "%.0f"},
      {"commands_non_finite", [](const Summary& s) { return double(s.commands_non_finite); }, "%.0f"},
      {"commands_out_of_bounds", [](const Summary& s) { return double(s.commands_out_of_bounds); }, "%.0f"},
      {"rti_time_us.mean", [](const Summary& s) { return s.rti_time_us.mean; }, "%.0f"},
      {"rti_time_us.p50", [](const Summary& s) { return s.rti_time_us.p50; }, "%.0f"},
      {"rti_time_us.p99", [](const Summary& s) { return s.rti_time_us.p99; }, "%.0f"},
      {"rti_time_us.max", [](const Summary& s) { return s.rti_time_us.max; }, "%.0f"},
      {"real_time_factor", [](const Summary& s) { return s.real_time_factor; }, "%.1f"},
  };
  std::string out;
  char buf[64];
  std::snprintf(buf, sizeof buf, "%-26s", runs.empty() ? "" : runs.front().scenario.c_str());
  out += buf;
  for (const Summary& s : runs) {
    std::snprintf(buf, sizeof buf, " %14s", s.mode.c_str());
    out += buf;
  }
  out += "\n";
  for (const Line& l : lines) {
    std::snprintf(buf, sizeof buf, "  %-24s", l.key);
    out += buf;
    for (const Summary& s : runs) {
      const double v = l.get(s);
      char cell[32];
      if (std::string(l.fmt) == "bool") {
        std::snprintf(cell, sizeof cell, "%s", v != 0 ? "true" : "false");
      } else {
        std::snprintf(cell, sizeof cell, l.fmt, v);
      }
      std::snprintf(buf, sizeof buf, " %14s", cell);
      out += buf;
    }
    out += "\n";
  }
  return out;
}

}  // namespace sim
}  // namespace pampc
