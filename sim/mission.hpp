// The reference the SIL hands to the controller (the "mission"): hover setpoint, waypoints at
// constant speed, or a circle with a speed ramp, each with its heading rule. Pure functions of
// time; the runner samples them into the controller's TrajectorySample list.
#pragma once

#include <Eigen/Core>

#include "sim/scenario.hpp"

namespace pampc {
namespace sim {

struct ReferencePoint {
  Eigen::Vector3d p_m = Eigen::Vector3d::Zero();
  Eigen::Vector3d v_m_s = Eigen::Vector3d::Zero();
  Eigen::Vector3d a_m_s2 = Eigen::Vector3d::Zero();
  double yaw_rad = 0;
  bool free_heading = false;
};

class Mission {
 public:
  explicit Mission(const Scenario& s);
  ReferencePoint at(double t_s) const;
  bool isHover() const { return ref_.type == ReferenceType::kHover; }
  // Time at which a waypoint mission reaches its last waypoint (0 for the others).
  double endOfPath_s() const { return path_end_s_; }

 private:
  double yawFor(const Eigen::Vector3d& p, const Eigen::Vector3d& v, double fallback) const;
  ReferenceSpec ref_;
  Eigen::Vector3d start_m_;
  double start_yaw_rad_;
  double path_end_s_ = 0;
};

}  // namespace sim
}  // namespace pampc
