#include "sim/vio_model.hpp"

#include <algorithm>
#include <cmath>

namespace pampc {
namespace sim {

namespace {
// Three draws in a fixed order. The order of a call's arguments is unspecified: with the draws
// written as Vector3d(normal(), normal(), normal()) GCC drew z first and clang x first, so the
// same seed flew differently with the two compilers (the sanitizer build, clang, found it).
// This keeps GCC's order, so every seeded figure made so far stands.
Eigen::Vector3d draw3(std::normal_distribution<double>& normal, std::mt19937_64& rng, double z_scale = 1.0) {
  const double z = normal(rng);
  const double y = normal(rng);
  const double x = normal(rng);
  return Eigen::Vector3d(x, y, z_scale * z);
}
}  // namespace

namespace {
constexpr double kDriftDirectionTime_s = 2.0;  // the drift direction wanders on this time scale
}

VioModel::VioModel(const VioSpec& spec, unsigned seed) : spec_(spec), rng_(seed * 2654435761ULL + 5ULL) {
  drift_dir_ = draw3(normal_, rng_, 0.3).normalized();
  yaw_dir_ = normal_(rng_) >= 0 ? 1.0 : -1.0;
}

void VioModel::recordTruth(const TrueState& x) {
  history_.push_back(x);
  const double keep_s = spec_.latency_s + 0.05;
  while (history_.size() > 2 && history_.front().t_s < x.t_s - keep_s) history_.pop_front();
}

double VioModel::driftRate_m_s(int n) const {
  if (n >= spec_.min_features) return spec_.drift_rate_m_s;
  const double starved = static_cast<double>(spec_.min_features - std::max(n, 0)) / spec_.min_features;
  return spec_.drift_rate_m_s + starved * (spec_.starved_drift_rate_m_s - spec_.drift_rate_m_s);
}

void VioModel::update(double t_s, int n, double dt_s) {
  if (lost_) return;
  if (n > 0) last_seen_s_ = t_s;
  if (t_s - last_seen_s_ >= spec_.lost_after_s) {
    lost_ = true;
    lost_at_s_ = t_s;
    return;
  }
  // the direction performs a slow random walk on the unit sphere
  const double a = dt_s / kDriftDirectionTime_s;
  drift_dir_ += std::sqrt(2 * a) * draw3(normal_, rng_, 0.3);
  drift_dir_.normalize();
  const double rate = driftRate_m_s(n);
  drift_m_ += rate * dt_s * drift_dir_;
  yaw_drift_rad_ += yaw_dir_ * spec_.yaw_drift_rad_per_m * rate * dt_s;
}

VioEstimate VioModel::estimate(double t_s) {
  VioEstimate e;
  if (history_.empty()) return e;
  // newest truth not younger than the latency
  const double t_valid = t_s - spec_.latency_s;
  const TrueState* x = &history_.front();
  for (const TrueState& h : history_)
    if (h.t_s <= t_valid + 1e-9) x = &h;
  const Eigen::Quaterniond q_yaw(Eigen::AngleAxisd(yaw_drift_rad_, Eigen::Vector3d::UnitZ()));
  const Eigen::Vector3d rot_noise = spec_.attitude_noise_rad * draw3(normal_, rng_);
  const Eigen::Quaterniond q_noise(Eigen::AngleAxisd(rot_noise.norm(), rot_noise.norm() > 0 ? rot_noise.normalized() : Eigen::Vector3d::UnitZ()));
  e.stamp_s = x->t_s;
  e.p_m = x->p_m + drift_m() + spec_.position_noise_m * draw3(normal_, rng_);
  e.q = (q_yaw * x->q * q_noise).normalized();
  e.v_m_s = q_yaw * x->v_m_s + spec_.velocity_noise_m_s * draw3(normal_, rng_);
  e.w_b_rad_s = x->w_b_rad_s;
  e.valid = !lost_;
  return e;
}

Eigen::Vector3d VioModel::gyro(const TrueState& x) {
  return x.w_b_rad_s + spec_.gyro_noise_rad_s * draw3(normal_, rng_);
}

}  // namespace sim
}  // namespace pampc
