// A SIL scenario: everything one run needs, with a documented default for every key
// (sim/scenarios/README.md lists them). Loaded from YAML with strict key checking, so a typo in
// a file or in a --set override is an error, never silently ignored. Host-only code.
#pragma once

#include <map>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

#include <Eigen/Core>

namespace pampc {
namespace sim {

// Thrown for any bad scenario input (file, key, value); what() is meant for the user.
struct ScenarioError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

struct StartSpec {
  Eigen::Vector3d position_m{0, 0, 1};
  double yaw_deg = 0;
  Eigen::Vector3d velocity_m_s{0, 0, 0};
};

enum class ReferenceType { kHover, kWaypoints, kCircle };
enum class HeadingMode { kTangent, kFixed, kCenter, kFree };

struct ReferenceSpec {
  ReferenceType type = ReferenceType::kHover;
  Eigen::Vector3d center_m{0, 0, 1};        // circle
  double radius_m = 2.0;                     // circle
  double speed_m_s = 1.0;                    // circle, waypoints
  double ramp_s = 2.0;                       // circle: time to reach speed_m_s from rest
  bool clockwise = false;                    // circle: direction seen from above
  HeadingMode heading = HeadingMode::kFixed;
  std::optional<double> yaw_deg = 0.0;       // hover / waypoints / fixed; nullopt = free heading
  Eigen::Vector3d position_m{0, 0, 1};       // hover
  double start_s = 0.0;                      // hover: the setpoint jumps at this time (before: start)
  std::vector<Eigen::Vector3d> waypoints_m;  // waypoints, flown in order from the start position
};

enum class PoiType { kFeatureCentroid, kFixed, kMoving };

struct PoiSpec {
  PoiType type = PoiType::kFeatureCentroid;
  Eigen::Vector3d position_m{0, 0, 0};
  Eigen::Vector3d velocity_m_s{0, 0, 0};
  // feature_centroid only: 1 = the centroid of all tracked features (one point); 2 = also the
  // features grouped by landmark, flown by a controller with room for two points (K = 2)
  int clusters = 1;
};

enum class LandmarkType { kBox, kSpot };

struct LandmarkSpec {
  LandmarkType type = LandmarkType::kBox;
  Eigen::Vector3d center_m{0, 0, 0.3};
  Eigen::Vector3d size_m{0.6, 0.6, 0.6};  // box
  double radius_m = 0.3;                  // spot (a disc in the horizontal plane)
  int features = 60;
  bool solid = true;                      // box: also a collision body (and occluder)
};

struct OccluderSpec {  // type: wall (an axis-aligned solid box)
  Eigen::Vector3d center_m{0, 0, 1};
  Eigen::Vector3d size_m{0.05, 1.5, 2.0};
};

struct CameraSpec {
  int width = 640, height = 480;
  double fx = 260, fy = 260, cx = 320, cy = 240;
  Eigen::Vector3d p_B_C{0, 0, 0};
  Eigen::Vector4d q_B_C{0.2705981, -0.6532815, 0.6532815, -0.2705981};  // (w,x,y,z), 45 deg down
  double max_range_m = 10.0;
  double min_depth_m = 0.1;
  double pixel_noise_px = 0.5;
};

struct VehicleSpec {
  double mass_kg = 0.42;
  double thrust_to_weight = 2.0;
  double arm_length_m = 0.11;             // centre to rotor axis (220 mm diagonal); rotors at +-l/sqrt2 in x and y
  double motor_time_constant_s = 0.03;
  double rotor_torque_constant_m = 0.013;  // yaw drag torque per unit thrust (N m / N)
  Eigen::Vector3d inertia_kg_m2{1.02e-3, 1.02e-3, 1.95e-3};
  Eigen::Vector3d drag_n_s_m{0.13, 0.13, 0.04};  // linear drag per axis in body frame
  double min_motor_thrust_fraction = 0.02;      // idle thrust as a fraction of the motor maximum
  Eigen::Vector3d collision_half_extents_m{0.13, 0.13, 0.035};
  double mass_error = 0.0;                 // true mass = mass_kg (1 + mass_error + disturbances.mass_error)
  // integral gain of the body-rate loop that stands in for the flight controller's (1/s^2 per
  // axis, firmware/control/body_rate_controller.hpp; 0 = proportional only, the default)
  Eigen::Vector3d rate_ki_1_s2{0, 0, 0};
  // a command sent at a control tick reaches the body-rate loop this much later (s): the link
  // to the flight controller and its own delay. 0 = at once through the app's own rate loop
  // (the shipped flights); > 0: the rate loop flies the command of that long ago
  double actuation_delay_s = 0.0;
};

struct VioSpec {
  int min_features = 5;
  double lost_after_s = 0.5;
  double latency_s = 0.01;
  double position_noise_m = 0.003;
  double velocity_noise_m_s = 0.01;
  double attitude_noise_rad = 0.002;
  double gyro_noise_rad_s = 0.005;
  double drift_rate_m_s = 0.002;          // drift growth with enough features
  double starved_drift_rate_m_s = 0.15;   // drift growth with no features (linear in between)
  double yaw_drift_rad_per_m = 0.05;      // yaw drift per metre of position drift
};

struct DisturbanceSpec {
  Eigen::Vector3d wind_m_s{0, 0, 0};
  double gust_m_s = 0.0;             // std of the gust velocity per axis
  double gust_time_constant_s = 1.0;
  double mass_error = 0.0;
};

enum class FaultType {
  kEstimateNan, kEstimateStale, kEstimateJump, kFeaturesLost, kPoiBehindCamera, kComputeDelay,
  kReferenceNan, kReferenceJump, kMotorWeak, kGust,
  kVioReset  // estimate_jump announced: the estimate's reset_counter counts it (MAVLink ODOMETRY)
};

struct FaultSpec {
  FaultType type = FaultType::kEstimateNan;
  double at_s = 0.0;
  double duration_s = 0.1;
  double magnitude_m = 0.5;           // estimate_jump, vio_reset, reference_jump
  double magnitude_m_s = 3.0;         // gust
  Eigen::Vector3d direction{1, 0, 0};  // jumps, gust
  double delay_ms = 20.0;             // compute_delay
  double factor = 0.7;                // motor_weak
  int motor = 0;                      // motor_weak
  bool activeAt(double t_s) const { return t_s >= at_s && t_s < at_s + duration_s; }
};

struct PhysicsSpec {
  double rate_hz = 1000.0;
  double control_rate_hz = 100.0;
  double rate_loop_hz = 500.0;
};

struct Scenario {
  std::string name = "unnamed";
  std::string source_file;
  double duration_s = 20.0;
  unsigned seed = 1;
  StartSpec start;
  ReferenceSpec reference;
  PoiSpec poi;
  std::vector<LandmarkSpec> landmarks;
  std::vector<OccluderSpec> occluders;
  CameraSpec camera;
  VehicleSpec vehicle;
  VioSpec vio;
  DisturbanceSpec disturbances;
  // Controller parameters by their DESIGN.md names; a key absent here keeps the firmware's own
  // default (firmware/control/controller_params.hpp). Only names isControllerKey() accepts.
  std::map<std::string, double> controller;
  std::vector<FaultSpec> faults;
  PhysicsSpec physics;

  double trueMassKg() const { return vehicle.mass_kg * (1.0 + vehicle.mass_error + disturbances.mass_error); }
};

// True for a scalar parameter name of firmware/control/controller_params.hpp (setParameter()).
bool isControllerKey(const std::string& name);

// Loads FILE, applies each "dotted.path=value" override in order, and validates.
// Throws ScenarioError with a message naming the file / key / value on any problem.
Scenario loadScenario(const std::string& file, const std::vector<std::string>& overrides = {});
// Same, from YAML text (for tests).
Scenario parseScenario(const std::string& yaml_text, const std::vector<std::string>& overrides = {},
                       const std::string& origin = "<string>");

const char* toString(FaultType t);
const char* toString(HeadingMode h);

}  // namespace sim
}  // namespace pampc
