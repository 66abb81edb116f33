// The model's prediction of a state forward in time with one input held: the latency
// compensation (estimate -> the time the command takes effect) and the disturbance observer's
// prediction of one estimate from the previous one.
#pragma once

#include "firmware/common/state_layout.hpp"
#include "firmware/common/types.hpp"
#include "firmware/model/quadrotor_dynamics.hpp"
#include "firmware/model/quaternion.hpp"
#include "firmware/model/rk4_step.hpp"

namespace pampc {

// RK4 over dt_s (>= 0) in steps of at most 10 ms, quaternion renormalised at the end. A result
// that is not finite (or a quaternion that cannot be normalised) leaves x as it was: false.
template <typename S>
bool predictWithInputHeld(const QuadrotorDynamics<S>& model, const Vec<S, kNu>& u, S dt_s,
                          Vec<S, kNx>& x) {
  const int steps = 1 + static_cast<int>(dt_s / S(0.01));
  const S h = dt_s / S(steps);
  const auto f = [&model, &u](S, const Vec<S, kNx>& y, Vec<S, kNx>& ydot) { model.evaluate(y, u, ydot); };
  Vec<S, kNx> y = x;
  for (int i = 0; i < steps; ++i) rk4Step(f, h, y);
  Vec4<S> q = y.template segment<4>(sx::kQuat);
  if (!y.allFinite() || !quat::normalise(q)) return false;
  y.template segment<4>(sx::kQuat) = q;
  x = y;
  return true;
}

}  // namespace pampc
