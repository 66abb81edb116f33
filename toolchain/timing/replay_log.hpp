// Reader of the SIL's per-tick log (pampc-sil --out DIR writes DIR/log.csv, sim/run_log.cpp) for
// pampc-timing --replay: the columns the controller's tick needs (estimate as the firmware
// received it, the point of interest, the hover reference), by header name so column order and
// extra columns do not matter. Host code (exceptions-free: errors come back as text).
#pragma once

#include <string>
#include <vector>

namespace pampc {
namespace timing {

struct ReplayRow {
  int line = 0;                 // 1-based line in the file (for messages)
  double t_s = 0;               // tick time (controller clock)
  double est_stamp_s = 0;
  double est_x[10] = {};        // p (m), q (w,x,y,z), v (m/s); may be NaN (estimate_nan fault)
  bool est_valid = false;
  double poi_w_m[3] = {};       // the point of interest the controller is given (world)
  double poi_v_m_s[3] = {};     // its velocity (moving points of interest)
  double poi_stamp_s = 0;       // its stamp; = t_s when the log has no poi_meas_* columns
  bool poi_exists = false;      // valid as delivered
  int tracked_features = 0;
  double ref_p_m[3] = {};       // reference position at this tick
  double ref_yaw_rad = 0;
  bool ref_free_heading = false;
};

// The columns read, in the order of ReplayRow; every one must be in the header.
const std::vector<std::string>& replayColumns();

// The point of interest as delivered to the controller (estimator frame, faults applied), logged
// by pampc-sil since 2026-12-13. When all of them are in the header they replace poi_x/y/z and
// poi_exists; older logs replay the true point of interest, and `measured_poi` says which.
const std::vector<std::string>& measuredPoiColumns();

// Reads `path`. On failure returns false with `error` = "<path>: <reason>" or
// "<path>:<line>: <reason>" (missing file, empty file, missing columns (all named), a row with
// the wrong number of fields, a field that is not a number / 0-1 flag, time not finite or going
// backwards, no data rows). NaN in the estimate fields is accepted: it is a recorded fault.
bool readReplayLog(const std::string& path, std::vector<ReplayRow>& rows, std::string& error,
                   bool* measured_poi = nullptr);

}  // namespace timing
}  // namespace pampc
