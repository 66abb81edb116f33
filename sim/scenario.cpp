// Strict YAML loader of sim/scenario.hpp. Every map is read through a KeyReader that remembers
// which keys it consumed; keys left over are reported as unknown, with the keys that are known.
#include "sim/scenario.hpp"

#include <cmath>
#include <fstream>
#include <set>
#include <sstream>

#include <yaml-cpp/yaml.h>

#include "firmware/control/controller_params.hpp"

namespace pampc {
namespace sim {
namespace {

std::string join(const std::vector<std::string>& v) {
  std::string s;
  for (const auto& k : v) s += (s.empty() ? "" : ", ") + k;
  return s;
}

class KeyReader {
 public:
  KeyReader(const YAML::Node& node, std::string path) : node_(node), path_(std::move(path)) {
    if (node_ && !node_.IsNull() && !node_.IsMap())
      throw ScenarioError("'" + label() + "' must be a map");
  }

  bool has(const std::string& key) {
    known_.push_back(key);
    return node_ && node_.IsMap() && node_[key] && !node_[key].IsNull();
  }
  bool present(const std::string& key) {  // present, possibly null
    known_.push_back(key);
    return node_ && node_.IsMap() && node_[key];
  }
  YAML::Node child(const std::string& key) const { return node_ ? node_[key] : YAML::Node(); }
  std::string keyPath(const std::string& key) const { return path_.empty() ? key : path_ + "." + key; }

  template <typename T>
  void read(const std::string& key, T& out) {
    if (!has(key)) return;
    try {
      out = node_[key].as<T>();
    } catch (const YAML::Exception&) {
      throw ScenarioError("bad value for '" + keyPath(key) + "': '" + dump(node_[key]) + "'");
    }
  }
  void read(const std::string& key, double& out) {
    if (!has(key)) return;
    try {
      out = node_[key].as<double>();
    } catch (const YAML::Exception&) {
      throw ScenarioError("bad value for '" + keyPath(key) + "': '" + dump(node_[key]) +
                          "' is not a number");
    }
    if (!std::isfinite(out)) throw ScenarioError("'" + keyPath(key) + "' must be finite");
  }
  template <int N>
  void readVec(const std::string& key, Eigen::Matrix<double, N, 1>& out) {
    if (!has(key)) return;
    out = vecFrom<N>(node_[key], keyPath(key));
  }

  // Every key of this map must have been asked for.
  void finish() const {
    if (!node_ || !node_.IsMap()) return;
    std::set<std::string> known(known_.begin(), known_.end());
    for (const auto& kv : node_) {
      const std::string k = kv.first.as<std::string>();
      if (!known.count(k))
        throw ScenarioError("unknown key '" + keyPath(k) + "' (known keys of '" + label() +
                            "': " + join(known_) + ")");
    }
  }

  template <int N>
  static Eigen::Matrix<double, N, 1> vecFrom(const YAML::Node& n, const std::string& path) {
    if (!n.IsSequence() || static_cast<int>(n.size()) != N)
      throw ScenarioError("'" + path + "' must be a list of " + std::to_string(N) + " numbers, got '" +
                          dump(n) + "'");
    Eigen::Matrix<double, N, 1> v;
    for (int i = 0; i < N; ++i) {
      try {
        v[i] = n[i].as<double>();
      } catch (const YAML::Exception&) {
        throw ScenarioError("'" + path + "' element " + std::to_string(i) + " is not a number: '" +
                            dump(n[i]) + "'");
      }
      if (!std::isfinite(v[i])) throw ScenarioError("'" + path + "' must be finite");
    }
    return v;
  }
  static std::string dump(const YAML::Node& n) {
    YAML::Emitter e;
    e.SetSeqFormat(YAML::Flow);
    e.SetMapFormat(YAML::Flow);
    e << n;
    return e.c_str();
  }

 private:
  std::string label() const { return path_.empty() ? "<top level>" : path_; }
  YAML::Node node_;
  std::string path_;
  std::vector<std::string> known_;
};

template <typename E>
E readEnum(KeyReader& r, const std::string& key, E current,
           const std::vector<std::pair<std::string, E>>& names) {
  std::string s;
  r.read(key, s);
  if (s.empty()) return current;
  std::vector<std::string> allowed;
  for (const auto& [n, e] : names) {
    if (n == s) return e;
    allowed.push_back(n);
  }
  throw ScenarioError("bad value for '" + r.keyPath(key) + "': '" + s + "' (one of: " + join(allowed) + ")");
}

void require(bool ok, const std::string& msg) {
  if (!ok) throw ScenarioError(msg);
}

void parseReference(const YAML::Node& n, ReferenceSpec& ref) {
  KeyReader r(n, "reference");
  ref.type = readEnum<ReferenceType>(r, "type", ref.type,
                                     {{"hover", ReferenceType::kHover},
                                      {"waypoints", ReferenceType::kWaypoints},
                                      {"circle", ReferenceType::kCircle}});
  r.readVec<3>("center", ref.center_m);
  r.read("radius_m", ref.radius_m);
  r.read("speed_m_s", ref.speed_m_s);
  r.read("ramp_s", ref.ramp_s);
  r.read("clockwise", ref.clockwise);
  ref.heading = readEnum<HeadingMode>(r, "heading", ref.heading,
                                      {{"tangent", HeadingMode::kTangent},
                                       {"fixed", HeadingMode::kFixed},
                                       {"center", HeadingMode::kCenter},
                                       {"free", HeadingMode::kFree}});
  if (r.present("yaw_deg")) {
    if (r.child("yaw_deg").IsNull()) {
      ref.yaw_deg.reset();
    } else {
      double y = 0;
      r.read("yaw_deg", y);
      ref.yaw_deg = y;
    }
  }
  r.readVec<3>("position", ref.position_m);
  r.read("start_s", ref.start_s);
  if (r.has("waypoints")) {
    const YAML::Node w = r.child("waypoints");
    require(w.IsSequence(), "'reference.waypoints' must be a list of [x, y, z]");
    ref.waypoints_m.clear();
    for (std::size_t i = 0; i < w.size(); ++i)
      ref.waypoints_m.push_back(KeyReader::vecFrom<3>(w[i], "reference.waypoints." + std::to_string(i)));
  }
  r.finish();
  require(ref.radius_m > 0, "'reference.radius_m' must be > 0");
  require(ref.speed_m_s >= 0, "'reference.speed_m_s' must be >= 0");
  require(ref.ramp_s >= 0, "'reference.ramp_s' must be >= 0");
  require(ref.type != ReferenceType::kWaypoints || !ref.waypoints_m.empty(),
          "'reference.type: waypoints' needs a non-empty 'reference.waypoints'");
  require(ref.type != ReferenceType::kWaypoints || ref.speed_m_s > 0,
          "'reference.speed_m_s' must be > 0 for waypoints");
}

void parseLandmark(const YAML::Node& n, const std::string& path, LandmarkSpec& lm) {
  KeyReader r(n, path);
  lm.type = readEnum<LandmarkType>(r, "type", lm.type, {{"box", LandmarkType::kBox}, {"spot", LandmarkType::kSpot}});
  r.readVec<3>("center", lm.center_m);
  r.readVec<3>("size_m", lm.size_m);
  r.read("radius_m", lm.radius_m);
  r.read("features", lm.features);
  r.read("solid", lm.solid);
  r.finish();
  require(lm.features >= 0, "'" + path + ".features' must be >= 0");
  require(lm.size_m.minCoeff() > 0, "'" + path + ".size_m' must be positive");
  require(lm.radius_m > 0, "'" + path + ".radius_m' must be > 0");
}

void parseOccluder(const YAML::Node& n, const std::string& path, OccluderSpec& oc) {
  KeyReader r(n, path);
  std::string type = "wall";
  r.read("type", type);
  require(type == "wall", "bad value for '" + path + ".type': '" + type + "' (one of: wall)");
  r.readVec<3>("center", oc.center_m);
  r.readVec<3>("size_m", oc.size_m);
  r.finish();
  require(oc.size_m.minCoeff() > 0, "'" + path + ".size_m' must be positive");
}

void parseFault(const YAML::Node& n, const std::string& path, FaultSpec& f) {
  KeyReader r(n, path);
  require(r.has("type"), "'" + path + "' needs a 'type'");
  f.type = readEnum<FaultType>(r, "type", f.type,
                               {{"estimate_nan", FaultType::kEstimateNan},
                                {"estimate_stale", FaultType::kEstimateStale},
                                {"estimate_jump", FaultType::kEstimateJump},
                                {"features_lost", FaultType::kFeaturesLost},
                                {"poi_behind_camera", FaultType::kPoiBehindCamera},
                                {"compute_delay", FaultType::kComputeDelay},
                                {"reference_nan", FaultType::kReferenceNan},
                                {"reference_jump", FaultType::kReferenceJump},
                                {"motor_weak", FaultType::kMotorWeak},
                                {"gust", FaultType::kGust},
                                {"vio_reset", FaultType::kVioReset}});
  r.read("at_s", f.at_s);
  r.read("duration_s", f.duration_s);
  r.read("magnitude_m", f.magnitude_m);
  r.read("magnitude_m_s", f.magnitude_m_s);
  r.readVec<3>("direction", f.direction);
  r.read("delay_ms", f.delay_ms);
  r.read("factor", f.factor);
  r.read("motor", f.motor);
  r.finish();
  require(f.at_s >= 0 && f.duration_s >= 0, "'" + path + "': at_s and duration_s must be >= 0");
  require(f.direction.norm() > 1e-9, "'" + path + ".direction' must not be zero");
  f.direction.normalize();
  require(f.motor >= 0 && f.motor < 4, "'" + path + ".motor' must be 0..3");
  require(f.factor >= 0 && f.factor <= 1, "'" + path + ".factor' must be in [0, 1]");
  require(f.delay_ms >= 0, "'" + path + ".delay_ms' must be >= 0");
}

// A scenario list ("landmarks", "faults", ...): each element parsed by parse_one under the
// dotted path "key.i", so errors name the element.
template <class Spec>
void parseList(const YAML::Node& list, const std::string& key,
               void (*parse_one)(const YAML::Node&, const std::string&, Spec&),
               std::vector<Spec>& out) {
  require(list.IsSequence(), "'" + key + "' must be a list");
  for (std::size_t i = 0; i < list.size(); ++i) {
    Spec spec;
    parse_one(list[i], key + "." + std::to_string(i), spec);
    out.push_back(spec);
  }
}


// --set a.b.c=value: walks (and creates) maps, indexes sequences by number, and stores the
// value parsed as YAML ("3" -> 3, "[1,2,3]" -> list, "null" -> null).
void applyOverride(YAML::Node& root, const std::string& assignment) {
  const auto eq = assignment.find('=');
  if (eq == std::string::npos || eq == 0)
    throw ScenarioError("bad --set '" + assignment + "': expected key=value (e.g. reference.speed_m_s=3)");
  const std::string path = assignment.substr(0, eq);
  const std::string value_text = assignment.substr(eq + 1);
  std::vector<std::string> parts;
  std::stringstream ss(path);
  for (std::string p; std::getline(ss, p, '.');) {
    if (p.empty()) throw ScenarioError("bad --set key '" + path + "': empty path component");
    parts.push_back(p);
  }
  YAML::Node value;
  try {
    value = YAML::Load(value_text);
  } catch (const YAML::Exception& e) {
    throw ScenarioError("bad --set value for '" + path + "': '" + value_text + "' (" + e.msg + ")");
  }
  YAML::Node cur = root;
  for (std::size_t i = 0; i < parts.size(); ++i) {
    const bool last = (i + 1 == parts.size());
    YAML::Node next;
    if (cur.IsSequence()) {
      std::size_t idx = 0;
      try {
        idx = std::stoul(parts[i]);
      } catch (...) {
        throw ScenarioError("bad --set key '" + path + "': '" + parts[i] + "' must be a list index");
      }
      if (idx >= cur.size())
        throw ScenarioError("bad --set key '" + path + "': index " + parts[i] + " beyond the list's " +
                            std::to_string(cur.size()) + " entries");
      next = cur[idx];
    } else {
      if (cur.IsScalar())
        throw ScenarioError("bad --set key '" + path + "': '" + parts[i - 1] + "' is not a map");
      next = cur[parts[i]];
    }
    if (last) {
      next = value;
    } else {
      if (!next || next.IsNull()) next = YAML::Node(YAML::NodeType::Map);
      cur.reset(next);
    }
  }
}

// controller: { Q_perception: 20, hover_hold: { max_tilt_rad: 0.3 } } -> flat dotted names,
// each checked against the firmware's own parameter table (controller_params.hpp).
void readControllerMap(const YAML::Node& m, const std::string& prefix, std::map<std::string, double>& out) {
  for (const auto& kv : m) {
    const std::string name = prefix + kv.first.as<std::string>();
    const std::string path = "controller." + name;
    if (kv.second.IsMap()) {
      readControllerMap(kv.second, name + ".", out);
      continue;
    }
    if (name == "p_B_C" || name == "q_B_C" || name == "fx" || name == "fy")
      throw ScenarioError("'" + path + "': the controller's camera comes from 'camera." + name + "'");
    if (name == "perception_enabled")
      throw ScenarioError("'" + path + "': use --perception on|off");
    if (!isControllerKey(name))
      throw ScenarioError("unknown key '" + path + "' (not a parameter of firmware/control/controller_params.hpp)");
    double v = 0;
    try {
      v = kv.second.as<double>();
    } catch (const YAML::Exception&) {
      throw ScenarioError("bad value for '" + path + "': '" + KeyReader::dump(kv.second) + "' is not a number");
    }
    if (!std::isfinite(v)) throw ScenarioError("'" + path + "' must be finite");
    out[name] = v;
  }
}

Scenario fromNode(const YAML::Node& root) {
  Scenario s;
  KeyReader top(root, "");
  top.read("name", s.name);
  top.read("duration_s", s.duration_s);
  top.read("seed", s.seed);
  {
    KeyReader r(top.child("start"), "start");
    top.present("start");
    r.readVec<3>("position", s.start.position_m);
    r.read("yaw_deg", s.start.yaw_deg);
    r.readVec<3>("velocity_m_s", s.start.velocity_m_s);
    r.finish();
  }
  top.present("reference");
  parseReference(top.child("reference"), s.reference);
  {
    top.present("poi");
    KeyReader r(top.child("poi"), "poi");
    s.poi.type = readEnum<PoiType>(r, "type", s.poi.type,
                                   {{"feature_centroid", PoiType::kFeatureCentroid},
                                    {"fixed", PoiType::kFixed},
                                    {"moving", PoiType::kMoving}});
    r.readVec<3>("position", s.poi.position_m);
    r.readVec<3>("velocity_m_s", s.poi.velocity_m_s);
    r.read("clusters", s.poi.clusters);
    if (s.poi.clusters != 1 && s.poi.clusters != 2)
      throw ScenarioError("'poi.clusters' must be 1 (the centroid) or 2 (two points: the features by landmark)");
    r.finish();
  }
  if (top.has("landmarks")) parseList(top.child("landmarks"), "landmarks", parseLandmark, s.landmarks);
  if (top.has("occluders")) parseList(top.child("occluders"), "occluders", parseOccluder, s.occluders);
  {
    top.present("camera");
    KeyReader r(top.child("camera"), "camera");
    CameraSpec& c = s.camera;
    r.read("width", c.width);
    r.read("height", c.height);
    r.read("fx", c.fx);
    r.read("fy", c.fy);
    r.read("cx", c.cx);
    r.read("cy", c.cy);
    r.readVec<3>("p_B_C", c.p_B_C);
    r.readVec<4>("q_B_C", c.q_B_C);
    r.read("max_range_m", c.max_range_m);
    r.read("min_depth_m", c.min_depth_m);
    r.read("pixel_noise_px", c.pixel_noise_px);
    r.finish();
    require(c.width > 0 && c.height > 0, "'camera.width/height' must be > 0");
    require(c.fx > 0 && c.fy > 0, "'camera.fx/fy' must be > 0");
    require(std::abs(c.q_B_C.norm() - 1.0) < 1e-3, "'camera.q_B_C' must be a unit quaternion (w, x, y, z)");
    c.q_B_C.normalize();
    require(c.max_range_m > 0 && c.min_depth_m > 0 && c.pixel_noise_px >= 0, "camera ranges/noise out of range");
  }
  {
    top.present("vehicle");
    KeyReader r(top.child("vehicle"), "vehicle");
    VehicleSpec& v = s.vehicle;
    r.read("mass_kg", v.mass_kg);
    r.read("thrust_to_weight", v.thrust_to_weight);
    r.read("arm_length_m", v.arm_length_m);
    r.read("motor_time_constant_s", v.motor_time_constant_s);
    r.read("rotor_torque_constant_m", v.rotor_torque_constant_m);
    r.readVec<3>("inertia_kg_m2", v.inertia_kg_m2);
    r.readVec<3>("drag_n_s_m", v.drag_n_s_m);
    r.read("min_motor_thrust_fraction", v.min_motor_thrust_fraction);
    r.readVec<3>("collision_half_extents_m", v.collision_half_extents_m);
    r.read("mass_error", v.mass_error);
    r.readVec<3>("rate_ki_1_s2", v.rate_ki_1_s2);
    r.read("actuation_delay_s", v.actuation_delay_s);
    r.finish();
    require(v.actuation_delay_s >= 0 && v.actuation_delay_s <= 0.2, "'vehicle.actuation_delay_s' must lie in [0, 0.2]");
    require(v.rate_ki_1_s2.minCoeff() >= 0, "'vehicle.rate_ki_1_s2' must be >= 0");
    require(v.mass_kg > 0 && v.thrust_to_weight > 1.0, "'vehicle.mass_kg' > 0 and 'vehicle.thrust_to_weight' > 1 required");
    require(v.arm_length_m > 0 && v.motor_time_constant_s >= 0 && v.inertia_kg_m2.minCoeff() > 0,
            "'vehicle' arm length, motor time constant and inertia must be positive");
    require(v.drag_n_s_m.minCoeff() >= 0, "'vehicle.drag_n_s_m' must be >= 0");
    require(v.min_motor_thrust_fraction >= 0 && v.min_motor_thrust_fraction < 1, "'vehicle.min_motor_thrust_fraction' in [0, 1)");
    require(v.collision_half_extents_m.minCoeff() > 0, "'vehicle.collision_half_extents_m' must be positive");
  }
  {
    top.present("vio");
    KeyReader r(top.child("vio"), "vio");
    VioSpec& v = s.vio;
    r.read("min_features", v.min_features);
    r.read("lost_after_s", v.lost_after_s);
    r.read("latency_s", v.latency_s);
    r.read("position_noise_m", v.position_noise_m);
    r.read("velocity_noise_m_s", v.velocity_noise_m_s);
    r.read("attitude_noise_rad", v.attitude_noise_rad);
    r.read("gyro_noise_rad_s", v.gyro_noise_rad_s);
    r.read("drift_rate_m_s", v.drift_rate_m_s);
    r.read("starved_drift_rate_m_s", v.starved_drift_rate_m_s);
    r.read("yaw_drift_rad_per_m", v.yaw_drift_rad_per_m);
    r.finish();
    require(v.min_features >= 1 && v.lost_after_s > 0 && v.latency_s >= 0 && v.latency_s < 0.5,
            "'vio': min_features >= 1, lost_after_s > 0, 0 <= latency_s < 0.5 required");
    require(v.position_noise_m >= 0 && v.velocity_noise_m_s >= 0 && v.attitude_noise_rad >= 0 &&
                v.gyro_noise_rad_s >= 0 && v.drift_rate_m_s >= 0 && v.starved_drift_rate_m_s >= 0,
            "'vio' noise and drift figures must be >= 0");
  }
  {
    top.present("disturbances");
    KeyReader r(top.child("disturbances"), "disturbances");
    r.readVec<3>("wind_m_s", s.disturbances.wind_m_s);
    r.read("gust_m_s", s.disturbances.gust_m_s);
    r.read("gust_time_constant_s", s.disturbances.gust_time_constant_s);
    r.read("mass_error", s.disturbances.mass_error);
    r.finish();
    require(s.disturbances.gust_m_s >= 0 && s.disturbances.gust_time_constant_s > 0, "'disturbances' gust figures out of range");
    require(s.trueMassKg() > 0, "mass errors leave no mass");
  }
  {
    top.present("controller");
    const YAML::Node c = top.child("controller");
    require(!c || c.IsNull() || c.IsMap(), "'controller' must be a map");
    if (c && c.IsMap()) readControllerMap(c, "", s.controller);
  }
  if (top.has("faults")) parseList(top.child("faults"), "faults", parseFault, s.faults);
  {
    top.present("physics");
    KeyReader r(top.child("physics"), "physics");
    r.read("rate_hz", s.physics.rate_hz);
    r.read("control_rate_hz", s.physics.control_rate_hz);
    r.read("rate_loop_hz", s.physics.rate_loop_hz);
    r.finish();
    const double steps_ctrl = s.physics.rate_hz / s.physics.control_rate_hz;
    const double steps_rate = s.physics.rate_hz / s.physics.rate_loop_hz;
    require(s.physics.rate_hz >= 1000, "'physics.rate_hz' must be >= 1000");
    require(steps_ctrl >= 1 && std::abs(steps_ctrl - std::round(steps_ctrl)) < 1e-9 && steps_rate >= 1 &&
                std::abs(steps_rate - std::round(steps_rate)) < 1e-9,
            "'physics': rate_hz must be an integer multiple of control_rate_hz and rate_loop_hz");
  }
  top.finish();
  require(s.duration_s > 0, "'duration_s' must be > 0");
  return s;
}

}  // namespace

bool isControllerKey(const std::string& name) {
  double v = 0;
  return getParameter(ControllerParams<double>{}, name.c_str(), &v) && name != "perception_enabled";
}

Scenario parseScenario(const std::string& yaml_text, const std::vector<std::string>& overrides,
                       const std::string& origin) {
  YAML::Node root;
  try {
    root = YAML::Load(yaml_text);
  } catch (const YAML::Exception& e) {
    throw ScenarioError(origin + ": YAML syntax error: " + e.what());
  }
  if (!root || root.IsNull()) root = YAML::Node(YAML::NodeType::Map);
  if (!root.IsMap()) throw ScenarioError(origin + ": the top level must be a map");
  try {
    for (const auto& o : overrides) applyOverride(root, o);
    Scenario s = fromNode(root);
    s.source_file = origin;
    return s;
  } catch (const ScenarioError& e) {
    throw ScenarioError(origin + ": " + e.what());
  } catch (const YAML::Exception& e) {
    throw ScenarioError(origin + ": " + e.what());
  }
}

Scenario loadScenario(const std::string& file, const std::vector<std::string>& overrides) {
  std::ifstream in(file);
  if (!in) throw ScenarioError("cannot open scenario file '" + file + "'");
  std::stringstream buf;
  buf << in.rdbuf();
  return parseScenario(buf.str(), overrides, file);
}

const char* toString(FaultType t) {
  switch (t) {
    case FaultType::kEstimateNan: return "estimate_nan";
    case FaultType::kEstimateStale: return "estimate_stale";
    case FaultType::kEstimateJump: return "estimate_jump";
    case FaultType::kFeaturesLost: return "features_lost";
    case FaultType::kPoiBehindCamera: return "poi_behind_camera";
    case FaultType::kComputeDelay: return "compute_delay";
    case FaultType::kReferenceNan: return "reference_nan";
    case FaultType::kReferenceJump: return "reference_jump";
    case FaultType::kMotorWeak: return "motor_weak";
    case FaultType::kGust: return "gust";
    case FaultType::kVioReset: return "vio_reset";
  }
  return "unknown";
}

const char* toString(HeadingMode h) {
  switch (h) {
    case HeadingMode::kTangent: return "tangent";
    case HeadingMode::kFixed: return "fixed";
    case HeadingMode::kCenter: return "center";
    case HeadingMode::kFree: return "free";
  }
  return "unknown";
}

}  // namespace sim
}  // namespace pampc
