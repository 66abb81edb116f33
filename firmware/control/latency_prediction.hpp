// The model's prediction of a state forward in time: the latency compensation (estimate -> the
// time the command takes effect) and the disturbance observer's prediction of one estimate from
// the previous one.
//
//   latency_mode 0 (constant): predictWithInputHeld over latency_compensation_s, the last command
//     held (the behaviour before latency_mode existed).
//   latency_mode 1 (from the time of validity): latencyPredictionHorizon() from the estimate's
//     stamp to t_now + actuation_delay_s, and predictWithCommandHistory() over it with the
//     commands that are in effect over that interval (each sent command takes effect
//     actuation_delay_s after its tick; CommandHistory keeps the recent ones).
#pragma once

#include <cmath>
#include <limits>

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

// The time over which latency_mode 1 predicts an estimate stamped stamp_s (its time of validity,
// controller clock) at a tick t_now_s whose command takes effect at t_now_s + actuation_delay_s:
// (t_now + delay) - stamp, clamped to [0, max_horizon_s]. A stamp at or after the time the
// command takes effect predicts 0 (a stamp between t_now and that time: the rest of the way);
// an older stamp than max_horizon_s allows predicts max_horizon_s, not further; a non-finite
// stamp, tick time, delay or bound predicts 0 (the estimate gate refuses such an estimate before
// this is asked, estimate_check.hpp; the answer is defined all the same).
template <typename S>
S latencyPredictionHorizon(S t_now_s, S stamp_s, S actuation_delay_s, S max_horizon_s) {
  const S h = (t_now_s + actuation_delay_s) - stamp_s;
  if (!std::isfinite(h) || !std::isfinite(max_horizon_s) || !(h > S(0))) return S(0);
  return h < max_horizon_s ? h : (max_horizon_s > S(0) ? max_horizon_s : S(0));
}

// The last CAP commands with the time each takes effect (controller clock), in the order sent:
// which input acts on the vehicle at a time t. Fixed capacity; the oldest entry is dropped when
// full. A non-finite entry or one earlier than the newest is not kept (push returns false).
template <typename S, int CAP = 16>
class CommandHistory {
  static_assert(CAP >= 2, "a history needs room for two commands");

 public:
  using Input = Vec<S, kNu>;

  void clear() { count_ = 0; head_ = 0; }
  int size() const { return count_; }

  bool push(S t_effect_s, const Input& u) {
    if (!std::isfinite(t_effect_s) || !u.allFinite()) return false;
    if (count_ > 0 && t_effect_s < time(count_ - 1)) return false;
    if (count_ == CAP) {  // drop the oldest
      head_ = (head_ + 1) % CAP;
      --count_;
    }
    const int slot = (head_ + count_) % CAP;
    t_[slot] = t_effect_s;
    u_[slot] = u;
    ++count_;
    return true;
  }

  // Entry i in age order (0 the oldest), i in [0, size()).
  S time(int i) const { return t_[(head_ + i) % CAP]; }
  const Input& input(int i) const { return u_[(head_ + i) % CAP]; }

  // The input in effect at t_s: the newest entry that took effect at or before t_s. Before the
  // oldest entry: the oldest (the history knows no earlier command). Empty: fallback.
  // *next_change_s (may be null): when the input changes after t_s (infinity: not before the
  // newest entry's end).
  const Input& inputAt(S t_s, const Input& fallback, S* next_change_s) const {
    if (next_change_s) *next_change_s = std::numeric_limits<S>::infinity();
    if (count_ == 0) return fallback;
    int i = count_ - 1;
    while (i > 0 && time(i) > t_s) --i;
    if (next_change_s) {
      for (int j = i + 1; j < count_; ++j) {
        if (time(j) > t_s) {
          *next_change_s = time(j);
          break;
        }
      }
    }
    return input(i);
  }

 private:
  S t_[CAP] = {};
  Input u_[CAP];
  int head_ = 0;
  int count_ = 0;
};

// x (valid at t_from_s) predicted to t_to_s (>= t_from_s) with the input in effect at each
// instant (history.inputAt, fallback when the history is empty), the interval split where the
// input changes; each piece as predictWithInputHeld. false (x as it was) for a non-finite or
// negative interval or a non-finite result.
template <typename S, int CAP>
bool predictWithCommandHistory(const QuadrotorDynamics<S>& model, const CommandHistory<S, CAP>& history,
                               const Vec<S, kNu>& fallback, S t_from_s, S t_to_s, Vec<S, kNx>& x) {
  if (!std::isfinite(t_from_s) || !std::isfinite(t_to_s) || t_to_s < t_from_s) return false;
  Vec<S, kNx> y = x;
  S t = t_from_s;
  // at most one piece per entry and a last one: the loop is bounded by CAP + 1
  for (int piece = 0; piece <= CAP && t < t_to_s; ++piece) {
    S next = S(0);
    const Vec<S, kNu>& u = history.inputAt(t, fallback, &next);
    const S end = next < t_to_s ? next : t_to_s;
    if (!predictWithInputHeld(model, u, end - t, y)) return false;
    t = end;
  }
  x = y;
  return true;
}

}  // namespace pampc
