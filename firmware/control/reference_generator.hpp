// References of the controller: a hover setpoint or a sampled trajectory, both in the
// controller's own time, turned into one NodeReference per shooting node.
//
// Hover: position, yaw (or free heading: no yaw cost), zero velocity, hover thrust.
// Trajectory: TrajectorySample<S> at increasing times t_s, interpolated linearly (position,
// velocity, acceleration, feed-forward), attitude by normalised linear interpolation in one
// hemisphere; before the first sample the first is held, after the last the last is held.
// Without an explicit attitude, the attitude follows from the acceleration and yaw by
// differential flatness (thrust axis along a + g e_z) and the feed-forward thrust is |a + g e_z|.
#pragma once

#include <array>
#include <cmath>

#include "firmware/common/status.hpp"
#include "firmware/common/types.hpp"
#include "firmware/model/quaternion.hpp"
#include "firmware/common/state_layout.hpp"
#include "firmware/ocp/pampc_problem_data.hpp"

namespace pampc {

template <typename S>
struct TrajectorySample {
  S t_s = S(0);                                   // controller time (s)
  Vec3<S> position_m = Vec3<S>::Zero();           // world
  Vec3<S> velocity_m_s = Vec3<S>::Zero();         // world
  Vec3<S> acceleration_m_s2 = Vec3<S>::Zero();    // world, used when !use_attitude / !has_feedforward
  S yaw_rad = S(0);                               // heading, used when !use_attitude
  bool use_attitude = false;                      // true: attitude below is the reference
  Vec4<S> attitude = Vec4<S>(S(1), S(0), S(0), S(0));  // (w, x, y, z) body -> world
  bool free_heading = false;                      // no yaw cost at this sample
  bool has_feedforward = false;                   // true: thrust / rates below; false: from a
  S thrust_m_s2 = S(9.81);                        // mass-normalised collective thrust
  Vec3<S> bodyrate_rad_s = Vec3<S>::Zero();       // body frame
};

constexpr int kTrajectoryCapacity = 512;  // samples (e.g. 51 s at 10 Hz)

template <typename S>
class ReferenceGenerator {
 public:
  enum class Mode : unsigned char { kHover, kTrajectory };

  void setGravity(S g_m_s2) { gravity_m_s2_ = g_m_s2; }
  // The model's external acceleration (world, m/s^2; the disturbance observer's estimate): the
  // flat-output attitude and thrust of every sample then point the thrust along
  // a_ref + g e_z - a_ext, so the reference is one the disturbed model can hold (offset-free).
  // Non-finite input is refused (kNonFiniteInput, the previous value stays).
  Status setExternalAcceleration(const Vec3<S>& a_ext_w_m_s2) {
    if (!a_ext_w_m_s2.allFinite()) return Status::kNonFiniteInput;
    external_accel_w_m_s2_ = a_ext_w_m_s2;
    return Status::kOk;
  }

  // The model's thrust scale k (v' = g + k c z_b + a_ext; the observer's estimate, 1 = the
  // thrust map is right): the feed-forward thrust of every sample is |thrust vector| / k, the
  // command that gives it. Non-finite: kNonFiniteInput, not positive: kInvalidArgument (kept).
  Status setThrustScale(S k) {
    if (!std::isfinite(k)) return Status::kNonFiniteInput;
    if (!(k > S(0))) return Status::kInvalidArgument;
    thrust_scale_ = k;
    return Status::kOk;
  }

  // Returns kNonFiniteInput (and keeps the previous reference) for non-finite input.
  Status setHover(const Vec3<S>& position_m, S yaw_rad, bool free_heading) {
    if (!position_m.allFinite() || (!free_heading && !std::isfinite(yaw_rad))) {
      return Status::kNonFiniteInput;
    }
    hover_position_m_ = position_m;
    hover_yaw_rad_ = free_heading ? S(0) : yaw_rad;
    hover_free_heading_ = free_heading;
    mode_ = Mode::kHover;
    return Status::kOk;
  }

  // Copies count samples (1..kTrajectoryCapacity, strictly increasing t_s). The previous
  // reference stays in force on kNonFiniteInput / kInvalidArgument.
  Status setTrajectory(const TrajectorySample<S>* samples, int count) {
    if (samples == nullptr || count < 1 || count > kTrajectoryCapacity) return Status::kInvalidArgument;
    for (int i = 0; i < count; ++i) {
      const TrajectorySample<S>& s = samples[i];
      if (!std::isfinite(s.t_s) || !s.position_m.allFinite() || !s.velocity_m_s.allFinite() ||
          !s.acceleration_m_s2.allFinite() || !std::isfinite(s.yaw_rad) ||
          !s.attitude.allFinite() || !std::isfinite(s.thrust_m_s2) ||
          !s.bodyrate_rad_s.allFinite()) {
        return Status::kNonFiniteInput;
      }
      if (i > 0 && !(s.t_s > samples[i - 1].t_s)) return Status::kInvalidArgument;
      if (s.use_attitude && std::fabs(s.attitude.norm() - S(1)) > S(1e-2)) return Status::kInvalidArgument;
    }
    any_feedforward_ = false;
    for (int i = 0; i < count; ++i) {
      samples_[i] = samples[i];
      any_feedforward_ = any_feedforward_ || samples[i].has_feedforward;
    }
    count_ = count;
    mode_ = Mode::kTrajectory;
    return Status::kOk;
  }

  Mode mode() const { return mode_; }
  int trajectorySize() const { return count_; }
  // A trajectory in force of which some sample gives its own thrust and rates (has_feedforward):
  // the controller then derives no rates of its own (rate_feedforward.hpp).
  bool hasExplicitFeedforward() const { return mode_ == Mode::kTrajectory && any_feedforward_; }

  // The reference at time t_s (controller time). Always finite when the stored reference is.
  NodeReference<S> sample(S t_s) const {
    NodeReference<S> ref;
    if (mode_ == Mode::kHover || count_ == 0) {
      ref.x_ref.template segment<3>(sx::kPos) = hover_position_m_;
      ref.x_ref.template segment<3>(sx::kVel).setZero();
      if ((external_accel_w_m_s2_.array() == S(0)).all() && thrust_scale_ == S(1)) {  // bit for bit the level hover
        ref.x_ref.template segment<4>(sx::kQuat) = quat::fromYaw(hover_yaw_rad_);
        ref.u_ref << gravity_m_s2_, S(0), S(0), S(0);
      } else {
        const Vec3<S> thrust_w = thrustVector(Vec3<S>::Zero());
        ref.x_ref.template segment<4>(sx::kQuat) = quat::fromThrustAxisAndYaw<S>(thrust_w, hover_yaw_rad_);
        ref.u_ref << thrust_w.norm() / thrust_scale_, S(0), S(0), S(0);
      }
      ref.free_heading = hover_free_heading_;
      return ref;
    }
    // interval [lo, lo + 1] containing t (binary search over increasing times)
    int lo = 0;
    S a = S(0);
    if (!(t_s > samples_[0].t_s)) {
      lo = 0;
      a = S(0);
    } else if (!(t_s < samples_[count_ - 1].t_s)) {
      lo = count_ - 1;
      a = S(0);
    } else {
      int hi = count_ - 1;
      while (hi - lo > 1) {
        const int mid = (lo + hi) / 2;
        if (samples_[mid].t_s <= t_s) lo = mid; else hi = mid;
      }
      a = (t_s - samples_[lo].t_s) / (samples_[hi].t_s - samples_[lo].t_s);
    }
    const TrajectorySample<S>& s0 = samples_[lo];
    const TrajectorySample<S>& s1 = samples_[lo + 1 < count_ ? lo + 1 : lo];
    const Vec3<S> p = s0.position_m + a * (s1.position_m - s0.position_m);
    const Vec3<S> v = s0.velocity_m_s + a * (s1.velocity_m_s - s0.velocity_m_s);
    const Vec4<S> q0 = attitudeOf(s0);
    const Vec4<S> q1 = quat::alignHemisphere(attitudeOf(s1), q0);
    Vec4<S> q = q0 + a * (q1 - q0);
    if (!quat::normalise(q)) q = q0;
    ref.x_ref.template segment<3>(sx::kPos) = p;
    ref.x_ref.template segment<4>(sx::kQuat) = q;
    ref.x_ref.template segment<3>(sx::kVel) = v;
    const Vec<S, kNu> u0 = feedforwardOf(s0);
    const Vec<S, kNu> u1 = feedforwardOf(s1);
    ref.u_ref = u0 + a * (u1 - u0);
    ref.free_heading = (a < S(0.5)) ? s0.free_heading : s1.free_heading;
    return ref;
  }

 private:
  // Attitude of a sample: given, or thrust axis along a + g e_z with heading yaw (flatness).
  Vec4<S> attitudeOf(const TrajectorySample<S>& s) const {
    if (s.use_attitude) {
      Vec4<S> q = s.attitude;
      if (!quat::normalise(q)) q = quat::identity<S>();
      return q;
    }
    return quat::fromThrustAxisAndYaw<S>(thrustVector(s.acceleration_m_s2), s.yaw_rad);
  }

  // The mass-normalised thrust vector (world) that gives acceleration acc: acc + g e_z - a_ext.
  Vec3<S> thrustVector(const Vec3<S>& acc) const {
    return acc + Vec3<S>(S(0), S(0), gravity_m_s2_) - external_accel_w_m_s2_;
  }

  Vec<S, kNu> feedforwardOf(const TrajectorySample<S>& s) const {
    const Vec3<S>& acc = s.acceleration_m_s2;
    Vec<S, kNu> u;
    if (s.has_feedforward) {
      u << s.thrust_m_s2 / thrust_scale_, s.bodyrate_rad_s[0], s.bodyrate_rad_s[1], s.bodyrate_rad_s[2];
    } else {
      u << thrustVector(acc).norm() / thrust_scale_, S(0), S(0), S(0);
    }
    return u;
  }

  Mode mode_ = Mode::kHover;
  S gravity_m_s2_ = S(9.81);
  Vec3<S> external_accel_w_m_s2_ = Vec3<S>::Zero();
  S thrust_scale_ = S(1);
  Vec3<S> hover_position_m_ = Vec3<S>::Zero();
  S hover_yaw_rad_ = S(0);
  bool hover_free_heading_ = false;
  std::array<TrajectorySample<S>, kTrajectoryCapacity> samples_{};  // [count_ used]
  int count_ = 0;
  bool any_feedforward_ = false;
};

}  // namespace pampc
