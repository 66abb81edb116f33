// The disturbance observer fed by the estimate stream: each new estimate against the model's
// prediction of it from the previous one (stamps are times of validity; the caller's predict()
// holds the command that flew in between). A jump of the position beyond reset_jump_m against
// the prediction is an estimator reset, not a force: the observer starts again from zero.
#pragma once

#include "firmware/common/state_layout.hpp"
#include "firmware/common/types.hpp"
#include "firmware/control/disturbance_observer.hpp"
#include "firmware/model/quaternion.hpp"

namespace pampc {

template <typename S>
class DisturbanceTracking {
 public:
  using State = Vec<S, kNx>;

  enum class Innovation {
    kNone,     // nothing new (first estimate of a pair, the same estimate again, a gap > 0.1 s,
               // or an innovation the observer refused)
    kUpdated,  // the observer moved
    kReset,    // the estimate jumped: the observer was reset to zero
  };

  // predict(State& y, S dt_s): y forward over dt_s with the command held. thrust_held_m_s2 is
  // that command's thrust; with thrust_scale_form the observer splits the innovation into a
  // thrust scale and a horizontal acceleration (disturbance_observer.hpp), the thrust's axis
  // taken at the previous estimate.
  template <typename Predict>
  Innovation observe(const State& x, S stamp_s, const DisturbanceObserverParams<S>& p,
                     S reset_jump_m, bool thrust_scale_form, S thrust_held_m_s2,
                     const Predict& predict) {
    const S dt = stamp_s - previous_stamp_s_;
    if (have_previous_ && !(dt > S(0))) return Innovation::kNone;
    Innovation result = Innovation::kNone;
    if (have_previous_ && dt <= S(0.1)) {
      State predicted = previous_;
      predict(predicted, dt);
      const S jump = (x.template segment<3>(sx::kPos) - predicted.template segment<3>(sx::kPos)).norm();
      if (jump > reset_jump_m) {
        observer_.reset();
        result = Innovation::kReset;
      } else {
        const Vec3<S> v_meas = x.template segment<3>(sx::kVel);
        const Vec3<S> v_pred = predicted.template segment<3>(sx::kVel);
        const bool moved =
            thrust_scale_form
                ? observer_.updateWithThrustScale(
                      v_meas, v_pred, dt,
                      thrust_held_m_s2 * quat::bodyZAxisInWorld<S>(previous_.template segment<4>(sx::kQuat)), p)
                : observer_.update(v_meas, v_pred, dt, p);
        if (moved) result = Innovation::kUpdated;
      }
    }
    previous_ = x;
    previous_stamp_s_ = stamp_s;
    have_previous_ = true;
    return result;
  }

  // The next estimate starts a new pair (its predecessor flew a command not our own, or the
  // estimator announced a reset): no innovation across the gap.
  void forgetPrevious() { have_previous_ = false; }

  void reset() {
    observer_.reset();
    have_previous_ = false;
  }

  // New limits in force: the estimate brought within them (DisturbanceObserver::clampTo).
  void clampTo(const DisturbanceObserverParams<S>& p) { observer_.clampTo(p); }

  const Vec3<S>& accelerationW() const { return observer_.accelerationW(); }
  S thrustScale() const { return observer_.thrustScale(); }

 private:
  DisturbanceObserver<S> observer_;
  State previous_ = State::Zero();
  S previous_stamp_s_ = S(0);
  bool have_previous_ = false;
};

}  // namespace pampc
