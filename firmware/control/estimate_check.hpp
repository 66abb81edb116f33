// The controller's gate on a state estimate: is it finite, valid, fresh, and is its quaternion
// close enough to unit norm to be normalised? (PampcController::feedback / initialise.)
#pragma once

#include <cmath>
#include <cstdint>

#include "firmware/common/state_layout.hpp"
#include "firmware/common/status.hpp"
#include "firmware/common/types.hpp"
#include "firmware/messages/controller_io.hpp"
#include "firmware/model/quaternion.hpp"

namespace pampc {

// x gets the estimate with its quaternion normalised. kNonFiniteInput: a NaN / inf in the state
// or the stamp; kInvalidArgument: the estimator says it is lost, or | |q| - 1 | is beyond
// quaternion_norm_tolerance (a corrupted attitude, not rounding). x is untouched then.
template <typename S>
Status sanitiseEstimate(const StateEstimate<S>& est, S quaternion_norm_tolerance, Vec<S, kNx>& x) {
  if (!est.x.allFinite() || !std::isfinite(est.stamp_s)) return Status::kNonFiniteInput;
  if (!est.valid) return Status::kInvalidArgument;
  Vec<S, kNx> y = est.x;
  Vec4<S> q = y.template segment<4>(sx::kQuat);
  if (std::fabs(q.norm() - S(1)) > quaternion_norm_tolerance || !quat::normalise(q)) {
    return Status::kInvalidArgument;
  }
  y.template segment<4>(sx::kQuat) = q;
  x = y;
  return Status::kOk;
}

// The fallback reason the estimate gives at t_now_s (kFallbackNone: usable, x holds it
// sanitised). Stale: older than stale_timeout_s, or stamped more than that in the future (a
// clock mix-up, not an estimate of now).
template <typename S>
std::uint16_t checkEstimate(const StateEstimate<S>& est, S t_now_s, S stale_timeout_s,
                            S quaternion_norm_tolerance, Vec<S, kNx>& x) {
  const Status s = sanitiseEstimate(est, quaternion_norm_tolerance, x);
  if (s == Status::kNonFiniteInput) return kFallbackEstimateNonFinite;
  if (s != Status::kOk) return kFallbackEstimateInvalid;
  const S age = t_now_s - est.stamp_s;
  if (!(age <= stale_timeout_s) || age < -stale_timeout_s) return kFallbackEstimateStale;
  return kFallbackNone;
}

}  // namespace pampc
