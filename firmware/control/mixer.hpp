// Control allocation of an X quadrotor: collective thrust (N) and body torques (N m) to four
// rotor thrusts (N), with a saturation order that keeps collective and roll/pitch before yaw.
//
// Body frame x forward, y left, z up. Motor order, positions (d = arm_length_m / sqrt 2) and
// spin direction, seen from ABOVE:
//
//        front (+x)
//     0 (CW)   3 (CCW)          motor  position (x, y)   spin   yaw torque on the body
//        \     /                  0     (+d, +d)  front-left   CW    +k T0
//         \   /                   1     (-d, +d)  rear-left    CCW   -k T1
//          [ ]      y <-- left    2     (-d, -d)  rear-right   CW    +k T2
//         /   \                   3     (+d, -d)  front-right  CCW   -k T3
//        /     \ .
//     1 (CCW)  2 (CW)           (CCW = rotor angular velocity along +z; its drag torque
//        rear (-x)               pushes the body clockwise, -z. k = rotor_torque_constant_m.)
//
// Each rotor's thrust T_i acts along body +z at its position (the SIL applies the thrusts at
// these arm tips). Wrench of the four thrusts:
//   f  = T0 + T1 + T2 + T3
//   tx = d (T0 + T1 - T2 - T3)       (roll: left motors up)
//   ty = d (-T0 + T1 + T2 - T3)      (pitch nose down = +ty: rear motors up)
//   tz = k (T0 - T1 + T2 - T3)
//
// Saturation (when the unconstrained allocation leaves [min, max]):
//   1. the collective is clamped to [4 min, 4 max];
//   2. the yaw torque is scaled down (to zero if needed) until every motor fits;
//   3. if roll/pitch alone still do not fit, the roll/pitch torque is scaled (direction kept)
//      until they fit, with no yaw; the collective is kept;
//   4. a final clamp to [min, max] guards rounding.
#pragma once

#include <array>
#include <cmath>

#include "firmware/common/status.hpp"
#include "firmware/common/types.hpp"
#include "firmware/control/vehicle_params.hpp"

namespace pampc {

template <typename S>
class QuadXMixer {
 public:
  using Thrusts = std::array<S, 4>;

  struct Result {
    Thrusts thrust_n{};
    S yaw_scale = S(1);        // fraction of the requested yaw torque delivered
    S rollpitch_scale = S(1);  // fraction of the requested roll/pitch torque delivered
    bool saturated = false;
  };

  Status configure(const VehicleParams<S>& v) {
    if (validate(v, nullptr) != Status::kOk) return Status::kInvalidArgument;
    d_m_ = v.arm_length_m / std::sqrt(S(2));
    k_m_ = v.rotor_torque_constant_m;
    min_n_ = v.motor_min_thrust_n;
    max_n_ = v.motor_max_thrust_n;
    return Status::kOk;
  }

  // Wrench [f, tx, ty, tz] produced by four rotor thrusts (the forward mixing matrix).
  Vec4<S> wrench(const Thrusts& t) const {
    return Vec4<S>(t[0] + t[1] + t[2] + t[3], d_m_ * (t[0] + t[1] - t[2] - t[3]),
                   d_m_ * (-t[0] + t[1] + t[2] - t[3]), k_m_ * (t[0] - t[1] + t[2] - t[3]));
  }

  // The forward mixing matrix M, wrench = M * thrusts (for tests and the SIL).
  Mat<S, 4, 4> mixingMatrix() const {
    Mat<S, 4, 4> m;
    m << S(1), S(1), S(1), S(1), d_m_, d_m_, -d_m_, -d_m_, -d_m_, d_m_, d_m_, -d_m_, k_m_, -k_m_,
        k_m_, -k_m_;
    return m;
  }

  // Allocation with the saturation order above. Non-finite inputs: zero torques, collective 4 min.
  Result allocate(S collective_n, const Vec3<S>& torque_n_m) const {
    Result out;
    S f = collective_n;
    Vec3<S> tau = torque_n_m;
    if (!std::isfinite(f)) {
      f = S(4) * min_n_;
      out.saturated = true;
    }
    if (!tau.allFinite()) {
      tau.setZero();
      out.saturated = true;
    }
    // 1. collective within what four motors can give
    const S f_clamped = std::fmin(std::fmax(f, S(4) * min_n_), S(4) * max_n_);
    if (f_clamped != f) out.saturated = true;
    const S base = f_clamped / S(4);
    // Inverse of M: rows of M are orthogonal with squared norms 4, 4d^2, 4d^2, 4k^2.
    const S ax = tau[0] / (S(4) * d_m_), ay = tau[1] / (S(4) * d_m_), az = tau[2] / (S(4) * k_m_);
    const Thrusts rp = {ax - ay, ax + ay, -ax + ay, -ax - ay};
    const Thrusts yaw = {az, -az, az, -az};

    Thrusts with_rp{};
    for (int i = 0; i < 4; ++i) with_rp[i] = base + rp[i];
    if (fits(with_rp)) {
      // 2. give up yaw first
      out.yaw_scale = largestScale(with_rp, yaw);
    } else {
      // 3. roll/pitch do not fit even without yaw: scale them, keep the collective
      Thrusts base4 = {base, base, base, base};
      out.rollpitch_scale = largestScale(base4, rp);
      for (int i = 0; i < 4; ++i) with_rp[i] = base + out.rollpitch_scale * rp[i];
      out.yaw_scale = largestScale(with_rp, yaw);
    }
    if (out.yaw_scale < S(1) || out.rollpitch_scale < S(1)) out.saturated = true;
    for (int i = 0; i < 4; ++i) {
      const S t = with_rp[i] + out.yaw_scale * yaw[i];
      // 4. guard rounding; the final edge check
      out.thrust_n[i] = std::fmin(std::fmax(t, min_n_), max_n_);
    }
    return out;
  }

  S minThrustN() const { return min_n_; }
  S maxThrustN() const { return max_n_; }

 private:
  bool fits(const Thrusts& t) const {
    for (S v : t) {
      if (v < min_n_ || v > max_n_) return false;
    }
    return true;
  }

  // Largest a in [0, 1] with base + a * dir inside [min, max] for all motors (base must fit).
  S largestScale(const Thrusts& base, const Thrusts& dir) const {
    S a = S(1);
    for (int i = 0; i < 4; ++i) {
      if (dir[i] > S(0)) {
        a = std::fmin(a, (max_n_ - base[i]) / dir[i]);
      } else if (dir[i] < S(0)) {
        a = std::fmin(a, (min_n_ - base[i]) / dir[i]);
      }
    }
    return std::fmax(a, S(0));
  }

  S d_m_ = S(0.11) / std::sqrt(S(2));  // per-axis rotor offset (m)
  S k_m_ = S(0.0125);                   // yaw torque per newton (m)
  S min_n_ = S(0);
  S max_n_ = S(2.06);
};

}  // namespace pampc
