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
// controller resets it on (re)initialisation and on estimator resets (a jump of the estimate),
// and holds it while it does not fly its own command (fallback).
//
// Noise: the prediction starts from the previous estimate, so white velocity noise n enters the
// innovation as (n_k - n_{k-1}) / dt and the integrator's sum telescopes: d carries n_k /
// time_constant_s, a std of sigma_v / time_constant_s (0.01 m/s and 0.2 s: 0.05 m/s^2). The
// default rate limit lies within that noise (its steps have a std of sqrt(2) sigma_v /
// time_constant_s = 7 m/s^3): clipped steps do not cancel, and the spread becomes 0.059 m/s^2
// (tests/control/disturbance_observer_test.cpp).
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
  void reset() { d_.setZero(); }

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
    Vec3<S> d = d_ + step;
    const S norm = d.norm();
    if (norm > p.max_accel_m_s2) d *= p.max_accel_m_s2 / norm;
    if (!d.allFinite()) return false;
    d_ = d;
    return true;
  }

  const Vec3<S>& accelerationW() const { return d_; }

 private:
  Vec3<S> d_ = Vec3<S>::Zero();
};

}  // namespace pampc
