// A straight rest-to-rest move (position and heading) as a sampled trajectory for the
// controller's reference: how the operator modes fly to a goal, take off and land, so that the
// MPC sees the whole move over its horizon instead of a hover point that jumps.
//
// Profile: progress sigma(t) in [0, 1] along the segment (position p0 + sigma (p1 - p0), heading
// yaw0 + sigma dyaw, dyaw the shortest turn), with a smooth trapezoidal speed: the speed rises
// over T_a as v_c (3 r^2 - 2 r^3), r = t / T_a (zero acceleration at both ends of the ramp,
// peak acceleration 1.5 v_c / T_a), cruises at v_c and falls symmetrically. In progress units
// v_c and the ramp obey the tighter of the translational and the heading limits:
//   v_c = min(v_max / d, w_max / |dyaw|),  a = min(a_max / d, alpha_max / |dyaw|),
//   T_a = 1.5 v_c / a; when 2 ramps are longer than the segment (v_c T_a > 1) the cruise
//   speed drops to v_c = sqrt(a / 1.5) (two ramps, no cruise).
// Ramp distance: integral of the speed over a ramp = v_c T_a / 2.
#pragma once

#include <algorithm>
#include <cmath>

#include "firmware/common/types.hpp"
#include "firmware/control/reference_generator.hpp"

namespace pampc {
namespace app {

template <typename S>
struct MoveLimits {
  S speed_m_s = S(1);
  S accel_m_s2 = S(1);
  S yaw_rate_rad_s = S(0.5);
  S yaw_accel_rad_s2 = S(0.5);
};

// The smallest turn from a to b (rad), in [-pi, pi].
template <typename S>
S shortestTurn(S a, S b) {
  const S two_pi = S(2 * 3.14159265358979323846);
  S d = std::fmod(b - a, two_pi);
  if (d > S(3.14159265358979323846)) d -= two_pi;
  if (d < -S(3.14159265358979323846)) d += two_pi;
  return d;
}

// Progress of the smooth trapezoid at time t: sigma, its rate and its second derivative.
template <typename S>
struct Progress {
  S sigma = S(0), rate = S(0), accel = S(0);
};

template <typename S>
class SmoothTrapezoid {
 public:
  // v, a: the progress limits (1/s, 1/s^2), both > 0.
  SmoothTrapezoid(S v, S a) {
    v_c_ = v;
    t_a_ = S(1.5) * v / a;
    if (v_c_ * t_a_ > S(1)) {  // no room to cruise
      v_c_ = std::sqrt(a / S(1.5));
      t_a_ = S(1.5) * v_c_ / a;
    }
    t_c_ = (S(1) - v_c_ * t_a_) / v_c_;  // cruise time, >= 0
  }
  S duration() const { return S(2) * t_a_ + t_c_; }
  Progress<S> at(S t) const {
    Progress<S> p;
    if (!(t > S(0))) return p;
    const S total = duration();
    if (t >= total) {
      p.sigma = S(1);
      return p;
    }
    if (t < t_a_) return rampUp(t);
    if (t < t_a_ + t_c_) {
      const S ramp = S(0.5) * v_c_ * t_a_;
      p.sigma = ramp + v_c_ * (t - t_a_);
      p.rate = v_c_;
      return p;
    }
    const Progress<S> mirror = rampUp(total - t);  // the fall is the rise, backwards
    p.sigma = S(1) - mirror.sigma;
    p.rate = mirror.rate;
    p.accel = -mirror.accel;
    return p;
  }

 private:
  Progress<S> rampUp(S t) const {
    const S r = t / t_a_;
    Progress<S> p;
    p.sigma = v_c_ * t_a_ * (r * r * r - S(0.5) * r * r * r * r);
    p.rate = v_c_ * (S(3) * r * r - S(2) * r * r * r);
    p.accel = v_c_ * (S(6) * r - S(6) * r * r) / t_a_;
    return p;
  }
  S v_c_ = S(1), t_a_ = S(1), t_c_ = S(0);
};

// Writes the move from (p0, yaw0) to (p1, yaw1), starting at t0_s, into out[0 .. capacity) and
// returns the number of samples (>= 2: the first at t0_s, the last at rest on the target), or
// 0 when an input is not finite, a limit is not > 0 or capacity < 2. Samples are spaced by at
// least min_spacing_s, further apart when the move is too long for the capacity.
template <typename S>
int writeRestToRest(const Vec3<S>& p0, S yaw0, const Vec3<S>& p1, S yaw1, S t0_s,
                    const MoveLimits<S>& lim, S min_spacing_s, TrajectorySample<S>* out, int capacity) {
  if (out == nullptr || capacity < 2 || !p0.allFinite() || !p1.allFinite() || !std::isfinite(yaw0) ||
      !std::isfinite(yaw1) || !std::isfinite(t0_s) || !(lim.speed_m_s > S(0)) || !(lim.accel_m_s2 > S(0)) ||
      !(lim.yaw_rate_rad_s > S(0)) || !(lim.yaw_accel_rad_s2 > S(0)) || !(min_spacing_s > S(0)))
    return 0;
  const Vec3<S> delta = p1 - p0;
  const S d = delta.norm();
  const S turn = shortestTurn(yaw0, yaw1);
  const S big = S(1e6);  // progress limit of a zero-length part: no constraint from it
  const S v = std::fmin(d > S(0) ? lim.speed_m_s / d : big,
                        std::fabs(turn) > S(0) ? lim.yaw_rate_rad_s / std::fabs(turn) : big);
  const S a = std::fmin(d > S(0) ? lim.accel_m_s2 / d : big,
                        std::fabs(turn) > S(0) ? lim.yaw_accel_rad_s2 / std::fabs(turn) : big);
  const SmoothTrapezoid<S> profile(v, a);
  const S total = profile.duration();
  const S spacing = std::fmax(min_spacing_s, total / S(capacity - 1));
  const int n = std::min(capacity, 2 + static_cast<int>(total / spacing));
  for (int i = 0; i < n; ++i) {
    const S t = (i == n - 1) ? std::fmax(total, S(i) * spacing) : S(i) * spacing;
    const Progress<S> pr = profile.at(t);
    TrajectorySample<S>& s = out[i];
    s = TrajectorySample<S>{};
    s.t_s = t0_s + t;
    s.position_m = p0 + pr.sigma * delta;
    s.velocity_m_s = pr.rate * delta;
    s.acceleration_m_s2 = pr.accel * delta;
    s.yaw_rad = yaw0 + pr.sigma * turn;  // continuous through +-pi (the reference takes any angle)
  }
  return n;
}

}  // namespace app
}  // namespace pampc
