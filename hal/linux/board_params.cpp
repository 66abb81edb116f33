// The board's parameter file reader (format and keys: board_params.hpp).
// stdio, not iostreams: the static board binary would carry ~0.5 MB of libstdc++'s locale and
// stream code for two file reads.
#include "hal/linux/board_params.hpp"

#include <cctype>
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <map>

#include "firmware/app/operator_modes.hpp"
#include "firmware/common/value_range.hpp"
#include "firmware/control/controller_params.hpp"
#include "firmware/control/thrust_chain.hpp"
#include "firmware/control/vehicle_params.hpp"

namespace pampc {
namespace board {
namespace {

// Single-value ranges are checked line by line so the message can name the line. The ranges
// are the firmware's own tables (findControllerRange(): controller_params.hpp and
// firmware/ocp/pampc_param_ranges.hpp; kVehicleRanges: vehicle_params.hpp), so the file refuses
// exactly what validate() refuses; only the keys that exist on the board alone have their
// ranges here. Relations between values (min < max, horizon / dt an integer, |q_B_C| = 1) are
// the complete set's check (validateSettings).
constexpr ValueRange kHoverThrustRange = PAMPC_RANGE_LEFT_OPEN("hover_thrust_normalised", 0, 1);  // PX4 link
constexpr ValueRange kHoverHeadingRange = PAMPC_RANGE_CLOSED("hover_heading_deg", -360, 360);
const ValueRange kBoardRanges[] = {
    kHoverThrustRange,
    kHoverHeadingRange,  // reference (NED heading)
    // operator modes (firmware/app/operator_modes.hpp; their numbers: kOperatorRanges)
    PAMPC_RANGE_FLAG("operator_modes"),
    PAMPC_RANGE_INTEGER("operator_engage", 0, 1),      // 0 px4_offboard, 1 first_estimate
    PAMPC_RANGE_INTEGER("ground_loss_answer", 0, 1),   // 0 hold, 1 land
    PAMPC_RANGE_INTEGER("gcs_system", 0, 255),         // 0: no ground station listened to
    // stamps (hal/linux/mavlink/stamp_map.hpp; UdpBoardIo::open() refuses the same)
    PAMPC_RANGE_INTEGER("stamp_source", 0, 1),         // 0 reception, 1 time_usec via TIMESYNC
    PAMPC_RANGE_INTEGER("poi_stamp_source", 0, 2),     // 2: the board's CLOCK_MONOTONIC
    PAMPC_RANGE_LEFT_OPEN("stamp_max_age_s", 0, 10),
    PAMPC_RANGE_LEFT_OPEN("stamp_future_tolerance_s", 0, 1),
    PAMPC_RANGE_LEFT_OPEN("timesync_max_rtt_s", 0, 0.1),  // s; half of it stays below the 0.1 s jump threshold
};

const ValueRange* findRange(const std::string& component) {
  const char* key = component.c_str();
  if (const ValueRange* r = findControllerRange(key)) return r;
  if (const ValueRange* r = pampc::findRange(kVehicleRanges, key)) return r;
  if (const ValueRange* r = pampc::findRange(app::kOperatorRanges, key)) return r;
  return pampc::findRange(kBoardRanges, key);
}

std::string formatNumber(double v) {
  char buf[40];
  std::snprintf(buf, sizeof buf, "%.9g", v);
  return buf;
}

std::string trim(const std::string& t) {
  const char* ws = " \t\r\n";
  const std::size_t a = t.find_first_not_of(ws);
  if (a == std::string::npos) return "";
  const std::size_t b = t.find_last_not_of(ws);
  return t.substr(a, b - a + 1);
}

// Comma-separated finite numbers. False with a reason.
bool parseNumbers(const std::string& value, std::vector<double>& out, std::string& reason) {
  out.clear();
  std::size_t start = 0;
  while (true) {
    const std::size_t comma = value.find(',', start);
    const std::string item = trim(value.substr(start, comma == std::string::npos ? std::string::npos : comma - start));
    if (item.empty()) {
      reason = value.empty() ? "no value after '='" : "empty element in '" + value + "'";
      return false;
    }
    errno = 0;
    char* end = nullptr;
    const double v = std::strtod(item.c_str(), &end);
    if (end == item.c_str() || *end != '\0') {
      reason = "'" + item + "' is not a number";
      return false;
    }
    if (!std::isfinite(v) || errno == ERANGE) {
      reason = "'" + item + "' is not a finite number";
      return false;
    }
    out.push_back(v);
    if (comma == std::string::npos) break;
    start = comma + 1;
  }
  return true;
}

bool validKeySyntax(const std::string& key) {
  if (key.empty() || !(std::isalpha(static_cast<unsigned char>(key[0])) || key[0] == '_')) return false;
  for (char c : key)
    if (!(std::isalnum(static_cast<unsigned char>(c)) || c == '_' || c == '.')) return false;
  return true;
}

// Vector keys: name -> component suffixes (also the canonical scalar names).
struct VectorKey {
  const char* name;
  const char* components[4];
  int count;
};
const VectorKey kVectors[] = {
    {"p_B_C", {"x", "y", "z", nullptr}, 3},
    {"q_B_C", {"w", "x", "y", "z"}, 4},
    {"inertia_kg_m2", {"x", "y", "z", nullptr}, 3},
    {"hover_position_ned_m", {"n", "e", "d", nullptr}, 3},
};

// p_B_C.0 -> p_B_C.x (the store's index form and the letter form are the same slot).
std::string canonical(const std::string& key) {
  for (const VectorKey& v : kVectors) {
    const std::string prefix = std::string(v.name) + ".";
    if (key.size() == prefix.size() + 1 && key.compare(0, prefix.size(), prefix) == 0) {
      const char c = key.back();
      if (c >= '0' && c < '0' + v.count) return prefix + v.components[c - '0'];
    }
  }
  return key;
}

// One scalar slot, by canonical name. False: unknown.
template <typename S>
bool setScalar(BoardSettings<S>& s, const std::string& name, double v) {
  if (S* slot = pampc::detail::vehicleSlot(s.vehicle, name.c_str())) {
    *slot = static_cast<S>(v);
    return true;
  }
  if (name == "hover_thrust_normalised") {
    s.hover_thrust_normalised = v;
    return true;
  }
  const char* hover_axes[] = {"hover_position_ned_m.n", "hover_position_ned_m.e", "hover_position_ned_m.d"};
  for (int i = 0; i < 3; ++i) {
    if (name == hover_axes[i]) {
      s.hover_position_ned_m[i] = v;
      s.hover_set |= (1u << i);
      return true;
    }
  }
  if (name == "hover_heading_deg") {
    s.hover_heading_deg = v;
    s.hover_set |= kHoverYaw;
    return true;
  }
  if (S* slot = app::operatorSlot(s.operator_config, name.c_str())) {
    *slot = static_cast<S>(v);
    return true;
  }
  if (name == "operator_modes") {
    s.operator_modes = v != 0.0;
    return true;
  }
  if (name == "operator_engage") {
    s.operator_config.engage = static_cast<app::EngageSource>(static_cast<int>(v));
    return true;
  }
  if (name == "ground_loss_answer") {
    s.operator_config.ground_loss_answer = static_cast<app::GroundLossAnswer>(static_cast<int>(v));
    return true;
  }
  if (name == "gcs_system") {
    s.gcs_system = static_cast<int>(v);
    return true;
  }
  if (name == "stamp_source") {
    s.stamp_source = static_cast<int>(v);
    return true;
  }
  if (name == "poi_stamp_source") {
    s.poi_stamp_source = static_cast<int>(v);
    return true;
  }
  if (name == "stamp_max_age_s") {
    s.stamp_max_age_s = v;
    return true;
  }
  if (name == "stamp_future_tolerance_s") {
    s.stamp_future_tolerance_s = v;
    return true;
  }
  if (name == "timesync_max_rtt_s") {
    s.timesync_max_rtt_s = v;
    return true;
  }
  return s.controller.set(name.c_str(), v) == Status::kOk;
}

template <typename S>
bool isKnownScalar(const BoardSettings<S>& s, const std::string& name) {
  BoardSettings<S> probe = s;  // a throw-away copy: the known names are exactly those that set
  return setScalar(probe, name, 1.0) || [&] {
    double dummy = 0.0;
    return s.controller.get(name.c_str(), &dummy) == Status::kOk;
  }();
}

}  // namespace

void hoverSetpointEnu(const double position_ned_m[3], double heading_deg, double position_enu_m[3],
                      double* yaw_enu_rad) {
  position_enu_m[0] = position_ned_m[1];   // east
  position_enu_m[1] = position_ned_m[0];   // north
  position_enu_m[2] = -position_ned_m[2];  // up
  *yaw_enu_rad = (90.0 - heading_deg) * 3.14159265358979323846 / 180.0;
}

template <typename S>
bool applySetting(BoardSettings<S>& s, const std::string& key, const std::string& value,
                  std::string& reason, std::vector<std::string>* components) {
  if (!validKeySyntax(key)) {
    reason = "'" + key + "' is not a key (letters, digits, '_' and '.')";
    return false;
  }
  if (key.rfind("hover_position_m", 0) == 0 || key == "hover_yaw_deg") {
    reason = "'" + key + "' (world ENU) is no longer read: give the hover setpoint in PX4's frame, "
             "hover_position_ned_m = NORTH, EAST, DOWN (m) and hover_heading_deg (clockwise from "
             "north); ENU x, y, z is NED y, x, -z and heading = 90 - ENU yaw";
    return false;
  }
  // Which scalar slots does this key write?
  std::vector<std::string> slots;
  const VectorKey* vec = nullptr;
  for (const VectorKey& v : kVectors)
    if (key == v.name) vec = &v;
  if (vec != nullptr) {
    for (int i = 0; i < vec->count; ++i) slots.push_back(std::string(vec->name) + "." + vec->components[i]);
  } else {
    slots.push_back(canonical(key));
    if (!isKnownScalar(s, slots[0])) {
      reason = "unknown key '" + key + "'";
      return false;
    }
  }
  std::vector<double> numbers;
  if (!parseNumbers(value, numbers, reason)) {
    reason = "'" + key + "': " + reason;
    return false;
  }
  if (numbers.size() != slots.size()) {
    reason = "'" + key + "' wants " + std::to_string(slots.size()) +
             (slots.size() == 1 ? " value" : " comma-separated values") + ", got " +
             std::to_string(numbers.size());
    return false;
  }
  for (std::size_t i = 0; i < slots.size(); ++i) {
    const ValueRange* r = findRange(slots[i]);
    if (r != nullptr && !contains(*r, numbers[i])) {
      reason = "'" + slots[i] + "' = " + formatNumber(numbers[i]) + " is out of range: " + r->must;
      return false;
    }
  }
  BoardSettings<S> next = s;  // all slots or none
  for (std::size_t i = 0; i < slots.size(); ++i) {
    if (!setScalar(next, slots[i], numbers[i])) {
      reason = "'" + slots[i] + "' = " + formatNumber(numbers[i]) + " refused by the parameter store";
      return false;
    }
  }
  s = next;
  if (components != nullptr) *components = slots;
  return true;
}

// The thrust chain (firmware/control/thrust_chain.hpp) and PX4's hover map, which is linear
// through hover: normalised = c / g * hover_thrust_normalised, so PX4's full thrust (1) is
// g / hover_thrust_normalised (m/s^2). The MPC's max_thrust must map to at most 1 (else the
// top of its range is clipped by the adapter), and that full thrust must agree with the
// motors' within a factor 2 (PX4's thrust curve need not be linear, THR_MDL_FAC, but a factor
// 2 is a wrong mass, motor limit or MPC_THR_HOVER: a unit slip, another vehicle's file).
template <typename S>
bool thrustChainAgrees(const BoardSettings<S>& s, std::string& reason) {
  const ControllerParams<S>& p = s.controller.staged();
  const double max_thrust = static_cast<double>(p.bounds.max_thrust);
  const double motors = static_cast<double>(vehicleMaxThrust_m_s2(s.vehicle));
  const double idle = static_cast<double>(vehicleMinThrust_m_s2(s.vehicle));
  const char* why = nullptr;
  if (validateThrustChain(p.bounds, s.vehicle, &why) != Status::kOk) {
    reason = std::string(why) + " (max_thrust = " + formatNumber(max_thrust) + ", min_thrust = " +
             formatNumber(static_cast<double>(p.bounds.min_thrust)) + "; the motors give " + formatNumber(idle) +
             " to " + formatNumber(motors) + " m/s^2)";
    return false;
  }
  const double px4_full = static_cast<double>(p.gravity_m_s2) / s.hover_thrust_normalised;
  if (max_thrust > px4_full * (1.0 + kThrustChainTolerance)) {
    reason = "max_thrust = " + formatNumber(max_thrust) + " m/s^2 maps above PX4's full thrust, gravity_m_s2 / "
             "hover_thrust_normalised = " + formatNumber(px4_full) + " m/s^2: the top of the range would be clipped";
    return false;
  }
  const double ratio = px4_full / motors;
  if (!(ratio >= 0.5 && ratio <= 2.0)) {
    reason = "hover_thrust_normalised = " + formatNumber(s.hover_thrust_normalised) +
             " disagrees with the vehicle: PX4's full thrust gravity_m_s2 / hover_thrust_normalised = " +
             formatNumber(px4_full) + " m/s^2, the motors' 4 x motor_max_thrust_n / mass_kg = " + formatNumber(motors) +
             " m/s^2 (more than a factor 2 apart: a wrong mass_kg, motor_max_thrust_n or MPC_THR_HOVER)";
    return false;
  }
  return true;
}

// The board app's horizon capacity is kDefaultHorizonCapacity (board_main.cpp asserts that
// app::kAppHorizonCapacity is the same): not included here, so this reader does not compile
// the solver headers.
template <typename S>
bool validateSettings(const BoardSettings<S>& s, std::string& reason) {
  const char* why = nullptr;
  if (validate(s.controller.staged(), kDefaultHorizonCapacity, &why) != Status::kOk) {
    reason = std::string("controller parameters: ") + (why ? why : "refused");
    return false;
  }
  if (validate(s.vehicle, &why) != Status::kOk) {
    reason = std::string("vehicle parameters: ") + (why ? why : "refused");
    return false;
  }
  if (!contains(kHoverThrustRange, s.hover_thrust_normalised)) {
    reason = kHoverThrustRange.message;
    return false;
  }
  if (validate(s.operator_config, &why) != Status::kOk) {
    reason = std::string("operator modes: ") + (why ? why : "refused");
    return false;
  }
  // the command line's --hover-ned / --hover-heading-deg reach here without the file's line check
  if (!contains(kHoverHeadingRange, s.hover_heading_deg)) {
    reason = kHoverHeadingRange.message;
    return false;
  }
  if (!thrustChainAgrees(s, reason)) return false;
  if (s.hover_set != 0 && (s.hover_set & kHoverPosition) != kHoverPosition) {
    reason = "hover reference incomplete: n, e and d of hover_position_ned_m are all needed "
             "(hover_heading_deg alone, or only some axes, is not a setpoint)";
    return false;
  }
  if (s.operator_modes && s.hasHoverReference()) {
    reason = "a fixed hover setpoint (hover_position_ned_m / hover_heading_deg, --hover-ned ...) "
             "is flown only with operator_modes = 0; with the operator modes the vehicle holds "
             "where it engaged and takes its goals over MAVLink (docs/px4-offboard.md)";
    return false;
  }
  return true;
}

template <typename S>
bool parseSettings(const std::string& text, const std::string& file_name, BoardSettings<S>& s,
                   std::vector<std::string>& errors, int* keys) {
  BoardSettings<S> work = s;
  std::map<std::string, int> first_line;  // canonical slot -> line that set it
  std::size_t pos = 0;
  std::string raw;
  int line_no = 0;
  int count = 0;
  const std::size_t errors_before = errors.size();
  auto error = [&](const std::string& what) {
    errors.push_back(file_name + ":" + std::to_string(line_no) + ": " + what);
  };
  while (pos < text.size()) {
    const std::size_t nl = text.find('\n', pos);
    raw = text.substr(pos, nl == std::string::npos ? std::string::npos : nl - pos);
    pos = nl == std::string::npos ? text.size() : nl + 1;
    ++line_no;
    const std::size_t hash = raw.find('#');
    const std::string line = trim(hash == std::string::npos ? raw : raw.substr(0, hash));
    if (line.empty()) continue;
    const std::size_t eq = line.find('=');
    if (eq == std::string::npos) {
      error("expected 'KEY = VALUE', got '" + line + "'");
      continue;
    }
    const std::string key = trim(line.substr(0, eq));
    const std::string value = trim(line.substr(eq + 1));
    if (key.empty()) {
      error("no key before '='");
      continue;
    }
    std::vector<std::string> slots;
    std::string reason;
    BoardSettings<S> trial = work;
    if (!applySetting(trial, key, value, reason, &slots)) {
      error(reason);
      continue;
    }
    bool duplicate = false;
    for (const std::string& slot : slots) {
      const auto it = first_line.find(slot);
      if (it != first_line.end()) {
        error("duplicate key '" + key + "' (" + slot + " already set on line " +
              std::to_string(it->second) + ")");
        duplicate = true;
        break;
      }
    }
    if (duplicate) continue;
    for (const std::string& slot : slots) first_line[slot] = line_no;
    work = trial;
    ++count;
  }
  if (errors.size() != errors_before) return false;
  std::string reason;
  if (!validateSettings(work, reason)) {
    errors.push_back(file_name + ": the complete parameter set is refused: " + reason);
    return false;
  }
  s = work;
  if (keys != nullptr) *keys = count;
  return true;
}

template <typename S>
bool readSettingsFile(const std::string& path, BoardSettings<S>& s, std::vector<std::string>& errors,
                      int* keys) {
  std::FILE* f = std::fopen(path.c_str(), "rb");
  if (f == nullptr) {
    errors.push_back(path + ": cannot open the parameter file (" + std::strerror(errno) + ")");
    return false;
  }
  std::string text;
  char buf[4096];
  std::size_t n = 0;
  while ((n = std::fread(buf, 1, sizeof buf, f)) > 0) text.append(buf, n);
  const bool failed = std::ferror(f) != 0;
  std::fclose(f);
  if (failed) {
    errors.push_back(path + ": read error");
    return false;
  }
  return parseSettings(text, path, s, errors, keys);
}

#define PAMPC_BOARD_PARAMS_INSTANTIATE(S)                                                          \
  template struct BoardSettings<S>;                                                                \
  template bool applySetting(BoardSettings<S>&, const std::string&, const std::string&,            \
                             std::string&, std::vector<std::string>*);                            \
  template bool validateSettings(const BoardSettings<S>&, std::string&);                           \
  template bool parseSettings(const std::string&, const std::string&, BoardSettings<S>&,          \
                              std::vector<std::string>&, int*);                                    \
  template bool readSettingsFile(const std::string&, BoardSettings<S>&, std::vector<std::string>&, \
                                 int*);
PAMPC_BOARD_PARAMS_INSTANTIATE(float)
PAMPC_BOARD_PARAMS_INSTANTIATE(double)
#undef PAMPC_BOARD_PARAMS_INSTANTIATE

}  // namespace board
}  // namespace pampc
