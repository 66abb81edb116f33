// Body-rate loop (run at >= 500 Hz between the MPC and the motors): from the MPC's collective
// thrust c (m/s^2, mass-normalised) and body-rate reference w_ref to four rotor thrusts (N).
//
//   tau = J (Kp (w_ref - w) + Ki integral(w_ref - w) + w_dot_ff) + w x J w
//   f   = mass * c
//   -> QuadXMixer (motor order, positions and spins in mixer.hpp)
//
// w_dot_ff is the command's angular_accel_rad_s2 (the slope of the MPC's planned rates), so the
// 100 Hz steps of w_ref are not differentiated here. The integrator (optional, Ki = 0 by
// default) is clamped and frozen while the mixer saturates (anti-windup).
// Edges, as PX4's rate controller does: a non-finite rate reference is replaced by the
// measured rate; a non-finite measured rate disables feedback; non-finite torques become zero;
// the mixer keeps every motor within its limits.
#pragma once

#include <cmath>

#include "firmware/common/status.hpp"
#include "firmware/common/types.hpp"
#include "firmware/messages/controller_io.hpp"
#include "firmware/control/mixer.hpp"
#include "firmware/control/vehicle_params.hpp"

namespace pampc {

template <typename S>
struct BodyRateGains {
  Vec3<S> kp_1_s = Vec3<S>(S(20), S(20), S(8));     // angular accel per rate error (1/s)
  Vec3<S> ki_1_s2 = Vec3<S>::Zero();                 // integral gain (1/s^2); 0 = off
  Vec3<S> integral_limit_rad = Vec3<S>(S(0.3), S(0.3), S(0.3));  // |integral of rate error|
  S max_dt_s = S(0.02);  // a longer step (missed ticks) is clamped: the integrator never jumps
};

template <typename S>
class BodyRateController {
 public:
  Status configure(const VehicleParams<S>& v) { return configure(v, BodyRateGains<S>()); }

  Status configure(const VehicleParams<S>& v, const BodyRateGains<S>& g) {
    if (validate(v, nullptr) != Status::kOk) return Status::kInvalidArgument;
    if (!g.kp_1_s.allFinite() || !g.ki_1_s2.allFinite() || !g.integral_limit_rad.allFinite() ||
        !std::isfinite(g.max_dt_s) || g.kp_1_s.minCoeff() < S(0) || g.ki_1_s2.minCoeff() < S(0) ||
        g.integral_limit_rad.minCoeff() < S(0) || !(g.max_dt_s > S(0))) {
      return Status::kInvalidArgument;
    }
    if (mixer_.configure(v) != Status::kOk) return Status::kInvalidArgument;
    vehicle_ = v;
    gains_ = g;
    reset();
    configured_ = true;
    return Status::kOk;
  }

  void reset() {
    integral_rad_.setZero();
    last_saturated_ = false;
  }

  // One step of the loop. dt_s is the time since the previous update (s).
  MotorCommand<S> update(const RateCommand<S>& cmd, const Vec3<S>& measured_rate_rad_s, S dt_s) {
    MotorCommand<S> out;
    out.stamp_s = cmd.stamp_s;
    if (!configured_) {
      out.thrust_n.fill(S(0));
      out.saturated = true;
      return out;
    }
    const bool rate_ok = measured_rate_rad_s.allFinite();
    const Vec3<S> w = rate_ok ? measured_rate_rad_s : Vec3<S>::Zero();
    Vec3<S> w_ref = cmd.bodyrate_rad_s;
    if (!w_ref.allFinite()) w_ref = w;  // hold the current rate
    Vec3<S> w_dot_ff = cmd.angular_accel_rad_s2;
    if (!w_dot_ff.allFinite()) w_dot_ff.setZero();
    S dt = dt_s;
    if (!std::isfinite(dt) || dt < S(0)) dt = S(0);
    if (dt > gains_.max_dt_s) dt = gains_.max_dt_s;

    const Vec3<S> err = rate_ok ? Vec3<S>(w_ref - w) : Vec3<S>::Zero();
    if (!last_saturated_ && rate_ok) {  // conditional integration: anti-windup
      integral_rad_ += err * dt;
      integral_rad_ = integral_rad_.cwiseMax(-gains_.integral_limit_rad)
                          .cwiseMin(gains_.integral_limit_rad);
    }
    const Vec3<S> w_dot_cmd =
        gains_.kp_1_s.cwiseProduct(err) + gains_.ki_1_s2.cwiseProduct(integral_rad_) + w_dot_ff;
    const Vec3<S> j = vehicle_.inertia_kg_m2;
    const Vec3<S> jw = j.cwiseProduct(w);
    Vec3<S> tau = j.cwiseProduct(w_dot_cmd) + w.cross(jw);
    if (!tau.allFinite()) tau.setZero();

    S collective_n = vehicle_.mass_kg * cmd.thrust_m_s2;
    if (!std::isfinite(collective_n)) collective_n = S(0);  // mixer clamps to 4 * min
    const typename QuadXMixer<S>::Result mix = mixer_.allocate(collective_n, tau);
    out.thrust_n = mix.thrust_n;
    out.saturated = mix.saturated;
    last_saturated_ = mix.saturated;
    last_torque_n_m_ = tau;
    return out;
  }

  const QuadXMixer<S>& mixer() const { return mixer_; }
  const Vec3<S>& integral() const { return integral_rad_; }
  const Vec3<S>& lastRequestedTorque() const { return last_torque_n_m_; }
  const VehicleParams<S>& vehicle() const { return vehicle_; }

 private:
  VehicleParams<S> vehicle_;
  BodyRateGains<S> gains_;
  QuadXMixer<S> mixer_;
  Vec3<S> integral_rad_ = Vec3<S>::Zero();
  Vec3<S> last_torque_n_m_ = Vec3<S>::Zero();
  bool last_saturated_ = false;
  bool configured_ = false;
};

}  // namespace pampc
