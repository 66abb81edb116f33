#include "toolchain/timing/replay_log.hpp"

#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <fstream>
#include <sstream>

namespace pampc {
namespace timing {

namespace {

std::vector<std::string> splitCsv(const std::string& line) {
  std::vector<std::string> out;
  std::string field;
  std::istringstream in(line);
  while (std::getline(in, field, ',')) out.push_back(field);
  if (!line.empty() && line.back() == ',') out.emplace_back();  // trailing empty field
  return out;
}

// Whole-field number ("nan", "-nan", "inf" accepted by strtod; the caller decides).
bool toDouble(const std::string& s, double& v) {
  if (s.empty()) return false;
  errno = 0;
  char* end = nullptr;
  v = std::strtod(s.c_str(), &end);
  return end == s.c_str() + s.size() && errno != ERANGE;
}

}  // namespace

const std::vector<std::string>& replayColumns() {
  static const std::vector<std::string> cols = {
      "t_s",      "est_stamp_s", "est_px",     "est_py",          "est_pz",  "est_qw",
      "est_qx",   "est_qy",      "est_qz",     "est_vx",          "est_vy",  "est_vz",
      "est_valid", "poi_x",      "poi_y",      "poi_z",           "poi_exists",
      "tracked_features", "ref_px", "ref_py",  "ref_pz",          "ref_yaw_deg",
      "ref_free_heading"};
  return cols;
}

const std::vector<std::string>& measuredPoiColumns() {
  static const std::vector<std::string> cols = {"poi_meas_stamp_s", "poi_meas_x",  "poi_meas_y",
                                                "poi_meas_z",       "poi_meas_vx", "poi_meas_vy",
                                                "poi_meas_vz",      "poi_meas_valid"};
  return cols;
}

bool readReplayLog(const std::string& path, std::vector<ReplayRow>& rows, std::string& error,
                   bool* measured_poi) {
  rows.clear();
  std::ifstream f(path);
  if (!f) {
    error = path + ": cannot open (missing file or no permission)";
    return false;
  }
  std::string line;
  if (!std::getline(f, line)) {
    error = path + ": empty file (no header line)";
    return false;
  }
  if (!line.empty() && line.back() == '\r') line.pop_back();
  const std::vector<std::string> header = splitCsv(line);
  const std::vector<std::string>& want = replayColumns();
  std::vector<int> index(want.size(), -1);
  std::string missing;
  for (std::size_t c = 0; c < want.size(); ++c) {
    for (std::size_t h = 0; h < header.size(); ++h)
      if (header[h] == want[c]) index[c] = static_cast<int>(h);
    if (index[c] < 0) missing += (missing.empty() ? "" : ", ") + want[c];
  }
  if (!missing.empty()) {
    error = path + ":1: missing column(s) " + missing + " (is this a pampc-sil log.csv?)";
    return false;
  }
  // the delivered point of interest: all of its columns, or none (then the true one is used)
  const std::vector<std::string>& meas = measuredPoiColumns();
  std::vector<int> meas_index(meas.size(), -1);
  std::string meas_missing, meas_found;
  for (std::size_t c = 0; c < meas.size(); ++c) {
    for (std::size_t h = 0; h < header.size(); ++h)
      if (header[h] == meas[c]) meas_index[c] = static_cast<int>(h);
    std::string& list = meas_index[c] < 0 ? meas_missing : meas_found;
    list += (list.empty() ? "" : ", ") + meas[c];
  }
  if (!meas_found.empty() && !meas_missing.empty()) {
    error = path + ":1: has " + meas_found + " but lacks " + meas_missing +
            " (the delivered point of interest needs all of them)";
    return false;
  }
  const bool use_meas = meas_missing.empty();
  if (measured_poi) *measured_poi = use_meas;
  int lineno = 1;
  double last_t = -INFINITY;
  while (std::getline(f, line)) {
    ++lineno;
    if (!line.empty() && line.back() == '\r') line.pop_back();
    if (line.empty()) continue;
    const std::string where = path + ":" + std::to_string(lineno) + ": ";
    const std::vector<std::string> fields = splitCsv(line);
    if (fields.size() != header.size()) {
      error = where + std::to_string(fields.size()) + " fields, the header has " +
              std::to_string(header.size());
      return false;
    }
    double v[32];
    for (std::size_t c = 0; c < want.size(); ++c) {
      if (!toDouble(fields[index[c]], v[c])) {
        error = where + "column " + want[c] + ": '" + fields[index[c]] + "' is not a number";
        return false;
      }
    }
    ReplayRow r;
    r.line = lineno;
    r.t_s = v[0];
    if (!std::isfinite(r.t_s)) {
      error = where + "t_s is not finite";
      return false;
    }
    if (r.t_s < last_t) {
      error = where + "t_s goes backwards (" + fields[index[0]] + " after " +
              std::to_string(last_t) + ")";
      return false;
    }
    last_t = r.t_s;
    r.est_stamp_s = v[1];
    for (int i = 0; i < 10; ++i) r.est_x[i] = v[2 + i];
    for (int i = 0; i < 3; ++i) r.poi_w_m[i] = v[13 + i];
    for (int i = 0; i < 3; ++i) r.ref_p_m[i] = v[18 + i];
    r.ref_yaw_rad = v[21] * M_PI / 180.0;
    // flags and counts: exactly 0/1 and a non-negative integer
    const int flag_cols[] = {12, 16, 22};
    for (int c : flag_cols) {
      if (v[c] != 0.0 && v[c] != 1.0) {
        error = where + "column " + want[c] + ": '" + fields[index[c]] + "' is not 0 or 1";
        return false;
      }
    }
    r.est_valid = v[12] == 1.0;
    r.poi_exists = v[16] == 1.0;
    r.ref_free_heading = v[22] == 1.0;
    if (!(v[17] >= 0) || v[17] != std::floor(v[17]) || v[17] > 1e6) {
      error = where + "column tracked_features: '" + fields[index[17]] + "' is not a count";
      return false;
    }
    r.tracked_features = static_cast<int>(v[17]);
    // the POI and reference are what the controller is given: they must be numbers we can use
    // (the yaw only when it is used: a free-heading reference may log yaw as nan)
    for (int c : {13, 14, 15, 18, 19, 20, 21}) {
      if (c == 21 && r.ref_free_heading) continue;
      if (!std::isfinite(v[c])) {
        error = where + "column " + want[c] + " is not finite";
        return false;
      }
    }
    r.poi_stamp_s = r.t_s;
    if (use_meas) {
      double m[8];
      for (std::size_t c = 0; c < meas.size(); ++c) {
        if (!toDouble(fields[meas_index[c]], m[c]) || !std::isfinite(m[c])) {
          error = where + "column " + meas[c] + ": '" + fields[meas_index[c]] +
                  "' is not a finite number";
          return false;
        }
      }
      if (m[7] != 0.0 && m[7] != 1.0) {
        error = where + "column poi_meas_valid: '" + fields[meas_index[7]] + "' is not 0 or 1";
        return false;
      }
      r.poi_stamp_s = m[0];
      for (int i = 0; i < 3; ++i) r.poi_w_m[i] = m[1 + i];
      for (int i = 0; i < 3; ++i) r.poi_v_m_s[i] = m[4 + i];
      r.poi_exists = m[7] == 1.0;
    }
    rows.push_back(r);
  }
  if (rows.empty()) {
    error = path + ": no data rows after the header";
    return false;
  }
  return true;
}

}  // namespace timing
}  // namespace pampc
