// What the operator (a ground station, a script, PX4's mode) asks of the app and what the app
// answers: the messages of the operator modes (firmware/app/operator_modes.hpp). Positions and
// headings are in the firmware's world frame (ENU, yaw from east, counter-clockwise): the link
// converts from PX4's NED at its edge (hal/linux/mavlink/px4_adapter.hpp).
#pragma once

#include <cstdint>

#include "firmware/common/types.hpp"

namespace pampc {

// The app's operator mode. Only kReady .. kLand stream setpoints (PX4 takes offboard only while
// a stream runs; everything else sends idle commands, which the link does not forward).
enum class OperatorMode : std::uint8_t {
  kStandby = 0,  // no usable estimate: idle, nothing streamed
  kReady,        // usable estimate, not engaged: streams a hold of the current pose
  kHold,         // engaged: holds the pose it engaged at, or the goal it reached
  kTakeoff,      // climbing to the configured height above the engage point
  kGoal,         // flying a rest-to-rest segment to a hover goal
  kLand,         // descending at a bounded rate until touchdown
  kLanded,       // touched down: idle, nothing streamed, until PX4 disarms or leaves offboard
  kLost,         // the estimate was lost while engaged: idle, nothing streamed (PX4's failsafe
                 // takes over), latched until PX4 leaves offboard
  kTrajectory,   // flying a circle or waypoints (a sampled trajectory), then hold at its end
};

constexpr const char* operatorModeName(OperatorMode m) {
  switch (m) {
    case OperatorMode::kStandby: return "standby";
    case OperatorMode::kReady: return "ready";
    case OperatorMode::kHold: return "hold";
    case OperatorMode::kTakeoff: return "takeoff";
    case OperatorMode::kGoal: return "goal";
    case OperatorMode::kLand: return "land";
    case OperatorMode::kLanded: return "landed";
    case OperatorMode::kLost: return "lost";
    case OperatorMode::kTrajectory: return "trajectory";
  }
  return "?";
}

constexpr bool operatorModeStreams(OperatorMode m) {
  return m == OperatorMode::kReady || m == OperatorMode::kHold || m == OperatorMode::kTakeoff ||
         m == OperatorMode::kGoal || m == OperatorMode::kLand || m == OperatorMode::kTrajectory;
}

enum class OperatorRequestKind : std::uint8_t { kNone = 0, kTakeoff, kLand, kHold, kGoal, kCircle, kWaypoints };

enum class CircleHeading : std::uint8_t { kFaceCentre = 0, kAlongPath };

template <typename S>
struct OperatorRequest {
  static constexpr int kMaxWaypoints = 8;
  OperatorRequestKind kind = OperatorRequestKind::kNone;
  Vec3<S> position_m = Vec3<S>::Zero();  // kGoal: world ENU; kCircle: the centre
  S yaw_rad = S(0);                      // kGoal, when use_yaw: ENU yaw
  bool use_yaw = false;                  // false: keep the heading in force
  std::uint16_t link_command = 0;        // the link's id of the request (MAVLink command), echoed
  // kCircle: counter-clockwise seen from above, from and back to the point east of the centre
  S radius_m = S(0);
  S laps = S(0);
  S speed_m_s = S(0);                    // kCircle / kWaypoints: top speed
  CircleHeading heading = CircleHeading::kFaceCentre;
  // kWaypoints: flown in order as rest-to-rest moves
  int waypoint_count = 0;
  Vec3<S> waypoint_m[kMaxWaypoints];       // world ENU (zero until set)
  S waypoint_yaw_rad[kMaxWaypoints] = {};  // ENU yaw, when waypoint_use_yaw
  bool waypoint_use_yaw[kMaxWaypoints] = {};

  OperatorRequest() {
    for (Vec3<S>& w : waypoint_m) w.setZero();  // Eigen leaves a fixed-size vector uninitialised
  }
};

// The flight controller's mode as its link reports it (PX4's HEARTBEAT).
// Also whether the ground station is heard (true when no ground link is watched).
struct VehicleModeReport {
  bool known = false;     // a report has arrived (and is not stale)
  bool armed = false;
  bool offboard = false;  // PX4 is in offboard mode
  bool ground_link_alive = true;
};

}  // namespace pampc
