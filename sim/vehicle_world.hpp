// The Bullet world of one SIL run: a ground plane, static boxes (landmark piles) and walls, and
// the quadrotor as one rigid body driven by four rotor forces at the arm tips (body z), with
// first-order motor lag and limits, rotor drag yaw torque, linear aerodynamic drag against the
// wind, and a crash flag raised by any contact of the vehicle with anything.
#pragma once

#include <array>
#include <memory>
#include <random>
#include <vector>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "sim/rotor_layout.hpp"
#include "sim/scenario.hpp"

class btCollisionWorld;

namespace pampc {
namespace sim {

// True rigid-body state, world frame, body origin at the centre of mass.
struct TrueState {
  double t_s = 0;
  Eigen::Vector3d p_m = Eigen::Vector3d::Zero();
  Eigen::Quaterniond q = Eigen::Quaterniond::Identity();  // body -> world
  Eigen::Vector3d v_m_s = Eigen::Vector3d::Zero();
  Eigen::Vector3d w_b_rad_s = Eigen::Vector3d::Zero();  // body rates, body frame
  Eigen::Vector3d a_m_s2 = Eigen::Vector3d::Zero();     // last step's acceleration (world)
};

class VehicleWorld {
 public:
  explicit VehicleWorld(const Scenario& s);
  ~VehicleWorld();
  VehicleWorld(const VehicleWorld&) = delete;
  VehicleWorld& operator=(const VehicleWorld&) = delete;

  // Places the vehicle (no contact check until the first step); motors start at hover thrust.
  void reset(const Eigen::Vector3d& p_m, double yaw_rad, const Eigen::Vector3d& v_m_s);

  // Motor set-points (N, mixer order); clipped to the motor limits, then lagged.
  void setMotorCommands(const std::array<double, 4>& thrust_n);
  // Extra wind (gust faults) on top of the scenario's wind and gusts.
  void setExtraWind(const Eigen::Vector3d& w) { extra_wind_m_s_ = w; }
  // Scales one motor's delivered thrust (motor_weak fault); 1 = healthy.
  void setMotorFactor(int motor, double factor) { motor_factor_[motor] = factor; }

  // One fixed physics step of dt_s(). Returns false once the vehicle touched anything.
  bool step();

  TrueState state() const;
  bool crashed() const { return crashed_; }
  double dt_s() const { return dt_s_; }
  double time_s() const { return t_s_; }
  const std::array<double, 4>& motorThrusts() const { return motor_thrust_n_; }
  double maxMotorThrustN() const { return max_motor_n_; }
  double minMotorThrustN() const { return min_motor_n_; }
  double hoverMotorThrustN() const;
  const RotorLayout& rotors() const { return layout_; }
  Eigen::Vector3d wind_m_s() const;

  // Ray test against the static world (ground, boxes, walls; never the vehicle).
  // Returns the distance from `from` to the first hit along the segment, or +inf.
  double firstHitDistance(const Eigen::Vector3d& from, const Eigen::Vector3d& to) const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
  RotorLayout layout_;
  double dt_s_;
  double t_s_ = 0;
  double mass_kg_;
  double max_motor_n_, min_motor_n_;
  double tau_s_, kappa_m_;
  Eigen::Vector3d drag_n_s_m_;
  Eigen::Vector3d wind_base_m_s_;
  double gust_std_m_s_, gust_tau_s_;
  Eigen::Vector3d gust_m_s_ = Eigen::Vector3d::Zero();
  Eigen::Vector3d extra_wind_m_s_ = Eigen::Vector3d::Zero();
  std::array<double, 4> motor_cmd_n_{}, motor_thrust_n_{};
  std::array<double, 4> motor_factor_{1, 1, 1, 1};
  Eigen::Vector3d last_v_m_s_ = Eigen::Vector3d::Zero();
  Eigen::Vector3d last_a_m_s2_ = Eigen::Vector3d::Zero();
  bool crashed_ = false;
  std::mt19937_64 rng_;
  std::normal_distribution<double> normal_{0.0, 1.0};
};

}  // namespace sim
}  // namespace pampc
