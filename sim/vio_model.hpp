// Model of a visual-inertial odometry pipeline: the estimate the firmware sees is the true state
// of `latency_s` ago, plus white noise, plus a drift (position and yaw) whose growth rate rises
// linearly from drift_rate_m_s (>= min_features tracked) to starved_drift_rate_m_s (none
// tracked). With no features for lost_after_s the estimator is lost for good.
// Seeded and deterministic: the random stream does not depend on wall time.
#pragma once

#include <deque>
#include <random>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "sim/scenario.hpp"
#include "sim/vehicle_world.hpp"

namespace pampc {
namespace sim {

struct VioEstimate {
  double stamp_s = 0;
  Eigen::Vector3d p_m = Eigen::Vector3d::Zero();
  Eigen::Quaterniond q = Eigen::Quaterniond::Identity();
  Eigen::Vector3d v_m_s = Eigen::Vector3d::Zero();
  Eigen::Vector3d w_b_rad_s = Eigen::Vector3d::Zero();
  bool valid = false;
};

class VioModel {
 public:
  VioModel(const VioSpec& spec, unsigned seed);

  // Truth of every physics step (the latency buffer).
  void recordTruth(const TrueState& x);
  // Advance drift and loss detection by dt_s with the currently tracked feature count.
  void update(double t_s, int tracked_features, double dt_s);
  // The estimate available at t_s (truth of t_s - latency + drift + noise).
  VioEstimate estimate(double t_s);
  // A VIO reset (estimate_jump fault): the estimate jumps by offset_m from now on.
  void addJump(const Eigen::Vector3d& offset_m) { jump_m_ += offset_m; }
  // Gyro measurement for the rate loop (IMU, no latency).
  Eigen::Vector3d gyro(const TrueState& x);

  bool lost() const { return lost_; }
  double lostAt_s() const { return lost_at_s_; }
  // Position drift the estimate carries now (m); the POI the front end reports shares it.
  Eigen::Vector3d drift_m() const { return drift_m_ + jump_m_; }
  double yawDrift_rad() const { return yaw_drift_rad_; }
  double driftRate_m_s(int tracked_features) const;

 private:
  VioSpec spec_;
  std::deque<TrueState> history_;
  std::mt19937_64 rng_;
  std::normal_distribution<double> normal_{0.0, 1.0};
  Eigen::Vector3d drift_dir_ = Eigen::Vector3d(1, 0, 0);
  Eigen::Vector3d drift_m_ = Eigen::Vector3d::Zero();
  Eigen::Vector3d jump_m_ = Eigen::Vector3d::Zero();
  double yaw_drift_rad_ = 0;
  double yaw_dir_ = 1;
  double last_seen_s_ = 0;
  bool lost_ = false;
  double lost_at_s_ = -1;
};

}  // namespace sim
}  // namespace pampc
