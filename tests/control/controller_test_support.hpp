// Shared pieces of the controller tests: a model "plant" integrating QuadrotorDynamics with the
// commanded (c, w) directly, and the projection of image metrics.
#pragma once

#include <cmath>
#include <deque>

#include "firmware/app/tick_log.hpp"
#include "firmware/messages/controller_io.hpp"
#include "firmware/model/quadrotor_dynamics.hpp"
#include "firmware/model/quaternion.hpp"
#include "firmware/model/rk4_step.hpp"
#include "firmware/common/state_layout.hpp"

namespace pampc {
namespace test {

template <typename S>
struct ModelPlant {
  Vec<S, kNx> x = Vec<S, kNx>::Zero();
  QuadrotorDynamics<S> f;
  // A vehicle that is not the model: the thrust it really makes per commanded m/s^2 (1 / (1 +
  // mass error)), linear drag against the air, and steady wind. Defaults: the model itself.
  S thrust_scale = S(1);
  S drag_1_s = S(0);
  Vec3<S> wind_m_s = Vec3<S>::Zero();
  // The flight controller's rate loop: the body rates follow the commanded ones with this
  // first-order time constant (0: at once), and every command arrives delay_ticks steps late
  // (the hover command before the first arrives).
  S rate_time_constant_s = S(0);
  int delay_ticks = 0;
  Vec3<S> rate_rad_s = Vec3<S>::Zero();  // the rates flown (with a lag)
  std::deque<RateCommand<S>> in_flight;  // commands on their way (with a delay)

  explicit ModelPlant(const Vec3<S>& p, S yaw_rad = S(0)) {
    x.template segment<3>(sx::kPos) = p;
    x.template segment<4>(sx::kQuat) = quat::fromYaw(yaw_rad);
  }

  // RK4 over dt with the command held, 4 substeps; the quaternion renormalised.
  void step(const RateCommand<S>& sent, S dt) {
    RateCommand<S> c = sent;
    if (delay_ticks > 0) {
      if (in_flight.empty()) {
        RateCommand<S> hover;
        hover.thrust_m_s2 = f.gravity_m_s2;
        in_flight.assign(static_cast<std::size_t>(delay_ticks), hover);
      }
      in_flight.push_back(sent);
      c = in_flight.front();
      in_flight.pop_front();
    }
    if (rate_time_constant_s > S(0)) {
      rate_rad_s += (c.bodyrate_rad_s - rate_rad_s) * (S(1) - std::exp(-dt / rate_time_constant_s));
      c.bodyrate_rad_s = rate_rad_s;
    }
    Vec<S, kNu> u;
    u << c.thrust_m_s2, c.bodyrate_rad_s;
    const int n = 4;
    const S h = dt / S(n);
    auto rhs = [&](S, const Vec<S, kNx>& y, Vec<S, kNx>& ydot) {
      f.evaluate(y, u, ydot);
      const Vec3<S> z_b = quat::toRotationMatrix<S>(y.template segment<4>(sx::kQuat)).col(2);
      ydot.template segment<3>(sx::kVel) += (thrust_scale - S(1)) * u[su::kThrust] * z_b -
                                            drag_1_s * (y.template segment<3>(sx::kVel) - wind_m_s);
    };
    for (int i = 0; i < n; ++i) {
      rk4Step(rhs, h, x);
      Vec4<S> q = x.template segment<4>(sx::kQuat);
      quat::normalise(q);
      x.template segment<4>(sx::kQuat) = q;
    }
  }

  StateEstimate<S> estimate(S t_s) const {
    StateEstimate<S> e;
    e.stamp_s = t_s;
    e.x = x;
    e.valid = true;
    return e;
  }
};

// Where the camera sees a world point from the plant's state: the app's logged projection
// (app::projectPoi, CameraModel::view; its frames are checked by hand in the camera and app
// tests). False when the point is not in front of the camera.
template <typename S>
bool projectPx(const Vec<S, kNx>& x, const PampcCamera<S>& camera, const Vec3<S>& p_f, S& u_px,
               S& v_px) {
  CameraModel<S> cam;
  if (app::logCameraFrom(camera, cam) != Status::kOk) return false;
  const app::PoiInImage<S> seen = app::projectPoi(x, p_f, cam);
  u_px = seen.u_px;
  v_px = seen.v_px;
  return seen.valid;
}

// Pitch of the body (rad), ZYX Euler, positive nose down in the x-fwd/y-left/z-up frame.
template <typename S>
S pitchOf(const Vec<S, kNx>& x) {
  const Mat3<S> r = quat::toRotationMatrix<S>(x.template segment<4>(sx::kQuat));
  S s = -r(2, 0);
  s = std::fmax(S(-1), std::fmin(S(1), s));
  return std::asin(s);
}

}  // namespace test
}  // namespace pampc
