// Disturbance observer for offset-free tracking: the acceleration the model does not explain
// (mass and thrust-map error, drag, steady wind), in the world frame, m/s^2.
//
// Each update compares the estimate's velocity with the model's prediction of it from the
// previous estimate (the model already includes the current disturbance d, and the command that
// was held in between), so the innovation is the acceleration still missing:
//   e = (v_meas - v_pred) / dt
//   d <- d + (dt / time_constant_s) e        (a first-order integrator: d follows the missing
//                                             acceleration with that time constant)
// with the change per update limited to max_rate_m_s3 dt and |d| to max_accel_m_s2. The
// controller resets it on initialisation and on estimator resets (a jump of the estimate),
// and holds it while it does not fly its own command (fallback).
//
// Noise: the prediction starts from the previous estimate, so white velocity noise n enters the
// innovation as (n_k - n_{k-1}) / dt and the integrator's sum telescopes: d carries n_k /
// time_constant_s, a std of sigma_v / time_constant_s (0.01 m/s and 0.2 s: 0.05 m/s^2). The
// default rate limit lies within that noise (its steps have a std of sqrt(2) sigma_v /
// time_constant_s = 7 m/s^3): clipped steps do not cancel, and the spread becomes 0.059 m/s^2
// (tests/control/disturbance_observer_test.cpp).
//
// Thrust scale (updateWithThrustScale, disturbance_thrust_scale = 1): a wrong mass or thrust map
// is an error along the thrust axis, k c z_b, which turns with the vehicle (at 27 deg of tilt on
// a 3 m/s circle, 20 % of mass puts 1 m/s^2 of it horizontally, rotating at 1.5 rad/s: a
// world-frame d follows it late and the OCP holds it constant over a horizon in which it turns
// by 3 rad). So the vertical part of the innovation is taken as a thrust-scale error and the rest
// as a horizontal world-frame acceleration (wind, drag), the split solved exactly per update:
//   e = dk c z_b + dd,  dd_z = 0   =>   dk = e_z / (c z_b,z),  dd_xy = e_xy - dk c z_b,xy
// and both filtered with the same gain (the acceleration step is then gain e, as above, and the
// rate limit scales both). k is limited to 1 +- max_accel_m_s2 / 9.81 (the same acceleration
// bound at hover thrust; at least 0.1), |d| to max_accel_m_s2. PX4's hover-thrust estimator makes the same
// choice: vertical acceleration errors are the thrust map's. No update below half of hover's
// vertical thrust.
#pragma once

#include <cmath>
#include <cstring>

#include "firmware/common/status.hpp"
#include "firmware/common/types.hpp"
#include "firmware/common/value_range.hpp"

namespace pampc {

template <typename S>
struct DisturbanceObserverParams {
  S time_constant_s = S(0.2);  // how fast d follows the missing acceleration (docs/offset-free.md)
  S max_accel_m_s2 = S(4);     // |d| limit (about 40 % of g)
  S max_rate_m_s3 = S(10);     // |d change| per second limit
};

// Ranges by the controller's parameter names (controller_params.hpp setParameter(), the board
// file, --set): the one source of validate() below and the board's line check.
inline constexpr ValueRange kDisturbanceRanges[] = {
    PAMPC_RANGE_CLOSED("disturbance_time_constant_s", 0.05, 60),  // s
    PAMPC_RANGE_CLOSED("disturbance_max_m_s2", 0, 20),            // m/s^2
    PAMPC_RANGE_LEFT_OPEN("disturbance_max_rate_m_s3", 0, 1000),  // m/s^3
};

namespace detail {
template <typename S>
S* disturbanceSlot(DisturbanceObserverParams<S>& p, const char* name) {
  if (std::strcmp(name, "disturbance_time_constant_s") == 0) return &p.time_constant_s;
  if (std::strcmp(name, "disturbance_max_m_s2") == 0) return &p.max_accel_m_s2;
  if (std::strcmp(name, "disturbance_max_rate_m_s3") == 0) return &p.max_rate_m_s3;
  return nullptr;
}
}  // namespace detail

template <typename S>
Status validate(const DisturbanceObserverParams<S>& p, const char** why) {
  const ValueRange* bad = firstOutside<S>(
      kDisturbanceRanges,
      detail::SlotReader<S, DisturbanceObserverParams<S>, &detail::disturbanceSlot<S>>{p});
  if (bad != nullptr) {
    *why = bad->message;
    return Status::kInvalidArgument;
  }
  return Status::kOk;
}

template <typename S>
class DisturbanceObserver {
 public:
  void reset() {
    d_.setZero();
    thrust_scale_ = S(1);
  }

  // One innovation over dt_s (> 0) between two estimates. A non-finite or non-positive input
  // leaves d as it is and returns false.
  bool update(const Vec3<S>& v_meas_m_s, const Vec3<S>& v_pred_m_s, S dt_s,
              const DisturbanceObserverParams<S>& p) {
    if (!(dt_s > S(0)) || !v_meas_m_s.allFinite() || !v_pred_m_s.allFinite()) return false;
    const Vec3<S> innovation = (v_meas_m_s - v_pred_m_s) / dt_s;
    const S gain = std::fmin(dt_s / p.time_constant_s, S(1));
    Vec3<S> step = gain * innovation;
    const S max_step = p.max_rate_m_s3 * dt_s;
    const S step_norm = step.norm();
    if (step_norm > max_step) step *= max_step / step_norm;
    const Vec3<S> d = clampedAcceleration(d_ + step, p);
    if (!d.allFinite()) return false;
    d_ = d;
    return true;
  }

  // The thrust-scale form (file comment). thrust_accel_w_m_s2 = c z_b, the commanded thrust's
  // acceleration in the world at nominal scale (the command held over dt, its axis at the start).
  // Refused (false, nothing changes) for non-finite input, dt_s <= 0, or a thrust whose vertical
  // part is below half of hover's (dk = e_z / (c z_b,z) amplifies the innovation's noise by
  // g / (c z_b,z); near free fall the split cannot tell a scale from a force at all).
  bool updateWithThrustScale(const Vec3<S>& v_meas_m_s, const Vec3<S>& v_pred_m_s, S dt_s,
                             const Vec3<S>& thrust_accel_w_m_s2,
                             const DisturbanceObserverParams<S>& p) {
    if (!(dt_s > S(0)) || !v_meas_m_s.allFinite() || !v_pred_m_s.allFinite() ||
        !thrust_accel_w_m_s2.allFinite() || !(thrust_accel_w_m_s2[2] > kMinVerticalThrustM_s2)) {
      return false;
    }
    const Vec3<S> innovation = (v_meas_m_s - v_pred_m_s) / dt_s;
    const S gain = std::fmin(dt_s / p.time_constant_s, S(1));
    S step_scale = gain;  // the acceleration step gain * innovation, rate limited
    const S max_step = p.max_rate_m_s3 * dt_s;
    const S step_norm = gain * innovation.norm();
    if (step_norm > max_step) step_scale *= max_step / step_norm;
    const S dk = innovation[2] / thrust_accel_w_m_s2[2];
    Vec3<S> dd = innovation - dk * thrust_accel_w_m_s2;  // dd_z = 0 up to rounding
    dd[2] = S(0);
    const S k = clampedScale(thrust_scale_ + step_scale * dk, p);
    const Vec3<S> d = clampedAcceleration(d_ + step_scale * dd, p);
    if (!d.allFinite() || !std::isfinite(k) || !(k > S(0))) return false;
    d_ = d;
    thrust_scale_ = k;
    return true;
  }

  const Vec3<S>& accelerationW() const { return d_; }
  // k of the model (1 unless updateWithThrustScale moved it).
  S thrustScale() const { return thrust_scale_; }

  // New limits in force (a parameter set): d and k brought within them at once, not at the next
  // accepted update.
  void clampTo(const DisturbanceObserverParams<S>& p) {
    d_ = clampedAcceleration(d_, p);
    thrust_scale_ = clampedScale(thrust_scale_, p);
  }

  static constexpr S kMinVerticalThrustM_s2 = S(0.5 * 9.81);

 private:
  // |d| at most max_accel_m_s2 (the direction kept).
  static Vec3<S> clampedAcceleration(Vec3<S> d, const DisturbanceObserverParams<S>& p) {
    const S norm = d.norm();
    if (norm > p.max_accel_m_s2) d *= p.max_accel_m_s2 / norm;
    return d;
  }

  // k within 1 +- max_accel_m_s2 / g (the same acceleration bound at hover thrust), at least 0.1.
  static S clampedScale(S k, const DisturbanceObserverParams<S>& p) {
    const S k_dev_max = p.max_accel_m_s2 / S(9.81);
    return std::fmin(std::fmax(k, std::fmax(S(1) - k_dev_max, S(0.1))), S(1) + k_dev_max);
  }

  Vec3<S> d_ = Vec3<S>::Zero();
  S thrust_scale_ = S(1);
};

}  // namespace pampc
