// The operator modes of the app (issue 13): engage and disengage as PX4 offboard expects, take
// off, fly to hover goals, land, and answer the loss of the estimate, of the point of interest
// and of the ground link. One small state machine; time is the tick time it is given (no clock
// of its own), every transition has a static reason, and nothing allocates.
//
//   standby --usable estimate--> ready --PX4 armed + offboard--> hold
//   hold --takeoff--> takeoff --arrived--> hold        hold / goal --goal--> goal --arrived--> hold
//   hold / goal / takeoff --land--> land --touchdown--> landed (touchdown: still, the reference
//   below the vehicle and the MPC's thrust well under hover, for touchdown_time_s)
//   any engaged mode --PX4 leaves offboard or disarms--> ready
//   any engaged mode --no usable estimate for estimate_loss_s--> lost
//   landed / lost --PX4 leaves offboard or disarms--> ready (or standby)
//   goal --no usable point of interest for poi_loss_hold_s (when > 0)--> hold where it is
//   engaged --no ground link for ground_loss_timeout_s (when > 0)--> hold or land
//
// Streaming (operatorModeStreams): ready and the engaged modes stream setpoints; standby,
// landed and lost send idle commands, which the link does not forward. PX4 accepts offboard only
// while a stream runs, so "ready" streams a hold of the current pose: at the switch the vehicle
// holds where it is. "lost" stays silent until PX4 has left offboard: PX4 flies the last
// setpoint until its COM_OF_LOSS_T, then its own failsafe, and the board does not take over
// again behind its back when the estimate comes back (docs/px4-offboard.md).
//
// With engage = kFirstEstimate (a bench without PX4's HEARTBEAT, the SIL) the app engages at the
// first usable estimate and "lost" ends when the estimate is usable again.
#pragma once

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstring>

#include "firmware/app/rest_to_rest.hpp"
#include "firmware/common/status.hpp"
#include "firmware/common/types.hpp"
#include "firmware/common/value_range.hpp"
#include "firmware/control/reference_generator.hpp"
#include "firmware/messages/operator_io.hpp"

namespace pampc {
namespace app {

enum class EngageSource : std::uint8_t {
  kPx4Offboard = 0,  // engaged while PX4 reports armed and offboard (HEARTBEAT)
  kFirstEstimate,    // engaged from the first usable estimate (bench, SIL)
};

enum class GroundLossAnswer : std::uint8_t { kHold = 0, kLand };

template <typename S>
struct OperatorConfig {
  EngageSource engage = EngageSource::kPx4Offboard;
  S takeoff_height_m = S(1.0);        // above the point where it engaged
  MoveLimits<S> move{S(1.0), S(1.0), S(0.5), S(0.5)};  // goals and take-off
  S land_speed_m_s = S(0.3);          // descent speed
  S land_descent_max_m = S(20.0);     // the descent's reference ends this far below its start
  S touchdown_speed_m_s = S(0.1);     // touchdown: |vertical speed| below this ...
  S touchdown_margin_m = S(0.15);     // ... while the reference is this far below the vehicle ...
  S touchdown_time_s = S(0.5);        // ... for this long, with the commanded thrust below
  S touchdown_thrust_ratio = S(0.7);  // this share of the hover thrust (the MPC pushes down)
  S arrive_tolerance_m = S(0.1);      // a move has arrived within this distance after its end
  S goal_max_distance_m = S(10.0);    // a goal farther from the vehicle is refused (and a
                                      // waypoint farther from the one before it)
  S circle_max_accel_m_s2 = S(6.0);   // a circle with speed^2 / radius above this is refused
  S estimate_max_age_s = S(0.1);      // an estimate older than this is not usable
  S estimate_loss_s = S(0.2);         // engaged without a usable estimate this long: lost
  S poi_max_age_s = S(0.2);           // a point of interest older than this is not usable
  S poi_loss_hold_s = S(0.0);         // > 0: in goal, hold after this long without a point
  S ground_loss_timeout_s = S(0.0);   // > 0: engaged without the ground link this long ...
  GroundLossAnswer ground_loss_answer = GroundLossAnswer::kHold;  // ... then this
};

// Each range's message names the key (value_range.hpp).
inline constexpr ValueRange kOperatorRanges[] = {
    PAMPC_RANGE_CLOSED("takeoff_height_m", 0.1, 20),
    PAMPC_RANGE_CLOSED("move_speed_m_s", 0.05, 5),
    PAMPC_RANGE_CLOSED("move_accel_m_s2", 0.05, 5),
    PAMPC_RANGE_CLOSED("move_yaw_rate_rad_s", 0.05, 3),
    PAMPC_RANGE_CLOSED("move_yaw_accel_rad_s2", 0.05, 5),
    PAMPC_RANGE_CLOSED("land_speed_m_s", 0.05, 1.5),
    PAMPC_RANGE_CLOSED("land_descent_max_m", 1, 100),
    PAMPC_RANGE_CLOSED("touchdown_speed_m_s", 0.01, 0.5),
    PAMPC_RANGE_CLOSED("touchdown_margin_m", 0.02, 1),
    PAMPC_RANGE_CLOSED("touchdown_time_s", 0.05, 5),
    PAMPC_RANGE_CLOSED("touchdown_thrust_ratio", 0.1, 0.95),
    PAMPC_RANGE_CLOSED("arrive_tolerance_m", 0.01, 1),
    PAMPC_RANGE_CLOSED("goal_max_distance_m", 0.1, 100),
    PAMPC_RANGE_CLOSED("circle_max_accel_m_s2", 0.5, 15),
    PAMPC_RANGE_CLOSED("estimate_max_age_s", 0.005, 1),
    PAMPC_RANGE_CLOSED("estimate_loss_s", 0, 5),
    PAMPC_RANGE_CLOSED("poi_max_age_s", 0.005, 5),
    PAMPC_RANGE_CLOSED("poi_loss_hold_s", 0, 60),
    PAMPC_RANGE_CLOSED("ground_loss_timeout_s", 0, 600),
};

template <typename S>
S* operatorSlot(OperatorConfig<S>& c, const char* key) {
  struct Entry { const char* key; S* slot; };
  const Entry entries[] = {
      {"takeoff_height_m", &c.takeoff_height_m},       {"move_speed_m_s", &c.move.speed_m_s},
      {"move_accel_m_s2", &c.move.accel_m_s2},         {"move_yaw_rate_rad_s", &c.move.yaw_rate_rad_s},
      {"move_yaw_accel_rad_s2", &c.move.yaw_accel_rad_s2}, {"land_speed_m_s", &c.land_speed_m_s},
      {"land_descent_max_m", &c.land_descent_max_m},   {"touchdown_speed_m_s", &c.touchdown_speed_m_s},
      {"touchdown_margin_m", &c.touchdown_margin_m},   {"touchdown_time_s", &c.touchdown_time_s},
      {"touchdown_thrust_ratio", &c.touchdown_thrust_ratio},
      {"arrive_tolerance_m", &c.arrive_tolerance_m},   {"goal_max_distance_m", &c.goal_max_distance_m},
      {"circle_max_accel_m_s2", &c.circle_max_accel_m_s2},
      {"estimate_max_age_s", &c.estimate_max_age_s},   {"estimate_loss_s", &c.estimate_loss_s},
      {"poi_max_age_s", &c.poi_max_age_s},             {"poi_loss_hold_s", &c.poi_loss_hold_s},         {"ground_loss_timeout_s", &c.ground_loss_timeout_s},
  };
  for (const Entry& e : entries)
    if (std::strcmp(e.key, key) == 0) return e.slot;
  return nullptr;
}

// kOk, or kInvalidArgument with the first refused key's message.
template <typename S>
Status validate(const OperatorConfig<S>& c, const char** why) {
  const ValueRange* bad = firstOutside<S>(
      kOperatorRanges, detail::SlotReader<S, OperatorConfig<S>, &operatorSlot<S>>{c});
  if (bad != nullptr) {
    if (why) *why = bad->message;
    return Status::kInvalidArgument;
  }
  if (c.engage != EngageSource::kPx4Offboard && c.engage != EngageSource::kFirstEstimate) {
    if (why) *why = "engage must be px4_offboard (0) or first_estimate (1)";
    return Status::kInvalidArgument;
  }
  if (c.ground_loss_answer != GroundLossAnswer::kHold && c.ground_loss_answer != GroundLossAnswer::kLand) {
    if (why) *why = "ground_loss_answer must be hold (0) or land (1)";
    return Status::kInvalidArgument;
  }
  return Status::kOk;
}

// What the app knows at the start of a tick.
template <typename S>
struct OperatorTickInputs {
  S t_s = S(0);
  bool estimate_usable = false;  // valid, finite and younger than estimate_max_age_s
  Vec3<S> position_m = Vec3<S>::Zero();
  S yaw_rad = S(0);
  S vertical_speed_m_s = S(0);
  S thrust_ratio = S(1);  // the last command's thrust / the hover thrust
  bool poi_usable = false;
  VehicleModeReport vehicle{};  // PX4's mode, and whether the ground station is heard
};

// The reference the modes want flown: a hover point, or a move (samples()).
enum class ReferenceKind : std::uint8_t { kHover = 0, kMove };

template <typename S>
class OperatorModes {
 public:
  static constexpr int kMoveSamples = 256;

  Status configure(const OperatorConfig<S>& c, const char** why) {
    const Status s = validate(c, why);
    if (s == Status::kOk) config_ = c;
    return s;
  }
  const OperatorConfig<S>& config() const { return config_; }

  // The tick's transitions (engagement, losses, arrival, touchdown). True when the mode changed:
  // lastTransitionReason() says why.
  bool update(const OperatorTickInputs<S>& in) {
    const OperatorMode before = mode_;
    trackLosses(in);
    switch (mode_) {
      case OperatorMode::kStandby:
        if (in.estimate_usable) {
          holdAt(in.position_m, in.yaw_rad);
          enter(OperatorMode::kReady, "usable estimate");
        }
        break;
      case OperatorMode::kReady:
        if (!in.estimate_usable) {
          enter(OperatorMode::kStandby, "no usable estimate");
        } else if (engaged(in)) {
          engage_point_m_ = in.position_m;
          holdAt(in.position_m, in.yaw_rad);
          enter(OperatorMode::kHold, config_.engage == EngageSource::kPx4Offboard
                                         ? "engaged: PX4 armed and in offboard; holding the pose"
                                         : "engaged at the first usable estimate; holding the pose");
        } else {
          holdAt(in.position_m, in.yaw_rad);  // the pose to hold if PX4 switches now
        }
        break;
      case OperatorMode::kHold:
      case OperatorMode::kTakeoff:
      case OperatorMode::kGoal:
      case OperatorMode::kLand:
      case OperatorMode::kTrajectory:
        updateEngaged(in);
        break;
      case OperatorMode::kLanded:
      case OperatorMode::kLost:
        if (!engaged(in) || (mode_ == OperatorMode::kLost && config_.engage == EngageSource::kFirstEstimate &&
                             in.estimate_usable)) {
          const bool usable = in.estimate_usable;
          if (usable) holdAt(in.position_m, in.yaw_rad);
          enter(usable ? OperatorMode::kReady : OperatorMode::kStandby,
                config_.engage == EngageSource::kPx4Offboard ? "PX4 left offboard or disarmed"
                                                              : "usable estimate again");
        }
        break;
    }
    return mode_ != before;
  }

  // A request between update()s, judged with the same tick's inputs: kOk (applied), else
  // refused with a static reason and nothing changed.
  Status request(const OperatorRequest<S>& r, const OperatorTickInputs<S>& in, const char** why) {
    const char* unused = nullptr;
    const char** reason = why ? why : &unused;
    const bool engaged_mode = mode_ == OperatorMode::kHold || mode_ == OperatorMode::kTakeoff ||
                              mode_ == OperatorMode::kGoal || mode_ == OperatorMode::kLand ||
                              mode_ == OperatorMode::kTrajectory;
    if (!engaged_mode) {
      *reason = "refused: not engaged (PX4 armed and in offboard, with a usable estimate)";
      return Status::kInvalidArgument;
    }
    if (!in.estimate_usable) {
      *reason = "refused: no usable estimate";
      return Status::kInvalidArgument;
    }
    switch (r.kind) {
      case OperatorRequestKind::kTakeoff: {
        if (mode_ != OperatorMode::kHold) {
          *reason = "takeoff refused: only from hold";
          return Status::kInvalidArgument;
        }
        const Vec3<S> target = engage_point_m_ + Vec3<S>(S(0), S(0), config_.takeoff_height_m);
        if (!startMove(in.t_s, target, hold_yaw_rad_, config_.move)) return moveRefused(reason);
        enter(OperatorMode::kTakeoff, "takeoff");
        return Status::kOk;
      }
      case OperatorRequestKind::kGoal: {
        if (!r.position_m.allFinite() || (r.use_yaw && !std::isfinite(r.yaw_rad))) {
          *reason = "goal refused: not finite";
          return Status::kNonFiniteInput;
        }
        if (mode_ != OperatorMode::kHold && mode_ != OperatorMode::kGoal) {
          *reason = "goal refused: only from hold or goal";
          return Status::kInvalidArgument;
        }
        if ((r.position_m - in.position_m).norm() > config_.goal_max_distance_m) {
          *reason = "goal refused: farther from the vehicle than goal_max_distance_m";
          return Status::kInvalidArgument;
        }
        const S yaw = r.use_yaw ? r.yaw_rad : referenceYawAt(in.t_s);
        if (!startMove(in.t_s, r.position_m, yaw, config_.move)) return moveRefused(reason);
        if (mode_ != OperatorMode::kGoal) poi_seen_s_ = in.t_s;  // the point's age counts from here
        enter(OperatorMode::kGoal, "goal");
        return Status::kOk;
      }
      case OperatorRequestKind::kLand: {
        if (mode_ == OperatorMode::kLand) {
          *reason = "land: already landing";
          return Status::kOk;
        }
        MoveLimits<S> descent = config_.move;
        descent.speed_m_s = config_.land_speed_m_s;
        const Vec3<S> start = referencePositionAt(in.t_s);
        const Vec3<S> bottom(in.position_m[0], in.position_m[1], start[2] - config_.land_descent_max_m);
        const Vec3<S> from(in.position_m[0], in.position_m[1], start[2]);
        if (!startMove(in.t_s, from, referenceYawAt(in.t_s), descent, &bottom)) return moveRefused(reason);
        touchdown_since_s_ = S(-1);
        enter(OperatorMode::kLand, "land");
        return Status::kOk;
      }
      case OperatorRequestKind::kHold:
        holdAt(in.position_m, referenceYawAt(in.t_s));
        enter(OperatorMode::kHold, "hold requested");
        return Status::kOk;
      case OperatorRequestKind::kCircle:
      case OperatorRequestKind::kWaypoints: {
        if (mode_ != OperatorMode::kHold && mode_ != OperatorMode::kGoal && mode_ != OperatorMode::kTrajectory) {
          *reason = "trajectory refused: only from hold, goal or trajectory";
          return Status::kInvalidArgument;
        }
        const Status st = r.kind == OperatorRequestKind::kCircle ? startCircle(r, in, reason)
                                                                 : startWaypoints(r, in, reason);
        if (st != Status::kOk) return st;
        if (mode_ != OperatorMode::kGoal && mode_ != OperatorMode::kTrajectory) poi_seen_s_ = in.t_s;
        enter(OperatorMode::kTrajectory, r.kind == OperatorRequestKind::kCircle ? "circle" : "waypoints");
        return Status::kOk;
      }
      case OperatorRequestKind::kNone:
        break;
    }
    *reason = "refused: unknown request";
    return Status::kInvalidArgument;
  }

  OperatorMode mode() const { return mode_; }
  bool streams() const { return operatorModeStreams(mode_); }
  // The app's time was re-based by shift_s (app_time_base.hpp): every stored time moves with it,
  // and the move in force is re-applied (its sample times changed).
  void shiftTime(S shift_s) {
    estimate_seen_s_ -= shift_s;
    poi_seen_s_ -= shift_s;
    ground_seen_s_ -= shift_s;
    move_end_s_ -= shift_s;
    if (touchdown_since_s_ >= S(0)) touchdown_since_s_ -= shift_s;
    for (int i = 0; i < sample_count_; ++i) samples_[i].t_s -= shift_s;
    if (kind_ == ReferenceKind::kMove) ++generation_;
  }
  // True when the last update() engaged (ready -> hold): the app re-initialises the controller
  // then, so that nothing it learnt from commands nobody flew (the observer) carries over.
  bool justEngaged() const { return previous_ == OperatorMode::kReady && mode_ == OperatorMode::kHold; }
  const char* lastTransitionReason() const { return reason_; }
  OperatorMode previousMode() const { return previous_; }

  // The reference in force; referenceGeneration() changes whenever a new one is to be applied.
  ReferenceKind referenceKind() const { return kind_; }
  std::uint32_t referenceGeneration() const { return generation_; }
  const Vec3<S>& holdPosition() const { return hold_m_; }
  S holdYaw() const { return hold_yaw_rad_; }
  const TrajectorySample<S>* moveSamples() const { return samples_; }
  int moveSampleCount() const { return sample_count_; }
  const Vec3<S>& engagePoint() const { return engage_point_m_; }

 private:
  bool engaged(const OperatorTickInputs<S>& in) const {
    if (config_.engage == EngageSource::kFirstEstimate) return true;
    return in.vehicle.known && in.vehicle.armed && in.vehicle.offboard;
  }

  void trackLosses(const OperatorTickInputs<S>& in) {
    if (in.estimate_usable) estimate_seen_s_ = in.t_s;
    if (in.poi_usable || mode_ != OperatorMode::kGoal) poi_seen_s_ = in.t_s;
    if (in.vehicle.ground_link_alive) ground_seen_s_ = in.t_s;
  }

  void updateEngaged(const OperatorTickInputs<S>& in) {
    if (!engaged(in)) {
      if (in.estimate_usable) holdAt(in.position_m, in.yaw_rad);
      enter(in.estimate_usable ? OperatorMode::kReady : OperatorMode::kStandby, "PX4 left offboard or disarmed");
      return;
    }
    if (!in.estimate_usable) {
      if (in.t_s - estimate_seen_s_ >= config_.estimate_loss_s)
        enter(OperatorMode::kLost, "estimate lost: setpoints stopped, PX4's failsafe follows");
      return;  // the controller's own fallback flies until then
    }
    if (config_.ground_loss_timeout_s > S(0) && in.t_s - ground_seen_s_ >= config_.ground_loss_timeout_s &&
        !ground_loss_answered_) {
      ground_loss_answered_ = true;
      answerGroundLoss(in);
      return;
    }
    if (in.vehicle.ground_link_alive) ground_loss_answered_ = false;
    switch (mode_) {
      case OperatorMode::kTakeoff:
      case OperatorMode::kGoal:
      case OperatorMode::kTrajectory:
        if (mode_ != OperatorMode::kTakeoff && config_.poi_loss_hold_s > S(0) &&
            in.t_s - poi_seen_s_ >= config_.poi_loss_hold_s) {
          holdAt(in.position_m, referenceYawAt(in.t_s));
          enter(OperatorMode::kHold, "point of interest lost: holding where it is");
        } else if (in.t_s >= move_end_s_ && (in.position_m - move_target_m_).norm() <= config_.arrive_tolerance_m) {
          holdAt(move_target_m_, move_target_yaw_);
          enter(OperatorMode::kHold, mode_ == OperatorMode::kTakeoff ? "takeoff height reached"
                                     : mode_ == OperatorMode::kGoal  ? "goal reached"
                                                                     : "trajectory flown");
        }
        break;
      case OperatorMode::kLand: {
        const bool pressing = referencePositionAt(in.t_s)[2] < in.position_m[2] - config_.touchdown_margin_m;
        const bool still = std::fabs(in.vertical_speed_m_s) < config_.touchdown_speed_m_s;
        const bool pushing_down = in.thrust_ratio < config_.touchdown_thrust_ratio;
        if (pressing && still && pushing_down) {
          if (touchdown_since_s_ < S(0)) touchdown_since_s_ = in.t_s;
          if (in.t_s - touchdown_since_s_ >= config_.touchdown_time_s)
            enter(OperatorMode::kLanded, "touchdown: idle, setpoints stopped");
        } else {
          touchdown_since_s_ = S(-1);
        }
        break;
      }
      default:
        break;
    }
  }

  void answerGroundLoss(const OperatorTickInputs<S>& in) {
    if (config_.ground_loss_answer == GroundLossAnswer::kLand && mode_ != OperatorMode::kLand) {
      OperatorRequest<S> land;
      land.kind = OperatorRequestKind::kLand;
      const char* why = nullptr;
      if (request(land, in, &why) == Status::kOk) {
        reason_ = "ground link lost: landing";
        return;
      }
    }
    if (mode_ == OperatorMode::kTakeoff || mode_ == OperatorMode::kGoal || mode_ == OperatorMode::kTrajectory) {
      holdAt(in.position_m, referenceYawAt(in.t_s));
      enter(OperatorMode::kHold, "ground link lost: holding where it is");
    }
  }

  void holdAt(const Vec3<S>& p, S yaw) {
    hold_m_ = p;
    hold_yaw_rad_ = yaw;
    kind_ = ReferenceKind::kHover;
    ++generation_;
  }

  // A move from the reference in force to (target, yaw); `end` moves the segment's far end
  // beyond the target (land: the descent continues below the ground until touchdown).
  bool startMove(S t_s, const Vec3<S>& target, S yaw, const MoveLimits<S>& lim,
                 const Vec3<S>* end = nullptr) {
    const Vec3<S> from = end != nullptr ? target : referencePositionAt(t_s);
    const Vec3<S> to = end != nullptr ? *end : target;
    const int n = writeRestToRest(from, referenceYawAt(t_s), to, yaw, t_s, lim, S(0.05), samples_, kMoveSamples);
    if (n < 2) return false;
    sample_count_ = n;
    move_end_s_ = samples_[n - 1].t_s;
    move_target_m_ = to;
    move_target_yaw_ = yaw;
    kind_ = ReferenceKind::kMove;
    ++generation_;
    return true;
  }

  // A circle: a move from the reference in force to the point east of the centre, then laps
  // counter-clockwise at a smooth trapezoidal speed along the arc, ending at rest where it began.
  Status startCircle(const OperatorRequest<S>& r, const OperatorTickInputs<S>& in, const char** reason) {
    if (!r.position_m.allFinite() || !std::isfinite(r.radius_m) || !std::isfinite(r.laps) || !std::isfinite(r.speed_m_s)) {
      *reason = "circle refused: not finite";
      return Status::kNonFiniteInput;
    }
    if (!(r.radius_m >= S(0.2) && r.radius_m <= S(20)) || !(r.laps > S(0) && r.laps <= S(20)) ||
        !(r.speed_m_s > S(0) && r.speed_m_s <= S(5))) {
      *reason = "circle refused: radius must lie in [0.2, 20] m, laps in (0, 20], speed in (0, 5] m/s";
      return Status::kInvalidArgument;
    }
    if (r.speed_m_s * r.speed_m_s / r.radius_m > config_.circle_max_accel_m_s2) {
      *reason = "circle refused: speed^2 / radius above circle_max_accel_m_s2";
      return Status::kInvalidArgument;
    }
    const Vec3<S> start = r.position_m + Vec3<S>(r.radius_m, S(0), S(0));
    if ((start - in.position_m).norm() > config_.goal_max_distance_m) {
      *reason = "circle refused: its start is farther from the vehicle than goal_max_distance_m";
      return Status::kInvalidArgument;
    }
    const S pi = S(3.14159265358979323846);
    const S yaw_at_start = r.heading == CircleHeading::kFaceCentre ? pi : pi / S(2);  // at theta = 0
    const int n_in = writeRestToRest(referencePositionAt(in.t_s), referenceYawAt(in.t_s), start, yaw_at_start,
                                     in.t_s, config_.move, S(0.05), samples_, kMoveSamples / 4);
    if (n_in < 2) return moveRefused(reason);
    // keep the heading continuous: the move ended at yaw_at_start + a multiple of 2 pi
    const S yaw0 = samples_[n_in - 1].yaw_rad - yaw_at_start;
    const S arc = S(2) * pi * r.laps * r.radius_m;
    const SmoothTrapezoid<S> profile(r.speed_m_s / arc, config_.move.accel_m_s2 / arc);
    const S t0 = samples_[n_in - 1].t_s;
    const S total = profile.duration();
    const int room = kMoveSamples - n_in + 1;  // the circle's sample 0 is the move's last
    const S spacing = std::fmax(S(0.05), total / S(room - 1));
    const int n = std::min(room, 2 + static_cast<int>(total / spacing));
    for (int i = 0; i < n; ++i) {
      const S t = (i == n - 1) ? std::fmax(total, S(i) * spacing) : S(i) * spacing;
      const Progress<S> pr = profile.at(t);
      const S theta = pr.sigma * S(2) * pi * r.laps;
      const S w = pr.rate * S(2) * pi * r.laps;    // rad/s
      const S alpha = pr.accel * S(2) * pi * r.laps;  // rad/s^2
      const Vec3<S> radial(std::cos(theta), std::sin(theta), S(0)), tangent(-std::sin(theta), std::cos(theta), S(0));
      TrajectorySample<S>& s = samples_[n_in - 1 + i];
      s = TrajectorySample<S>{};
      s.t_s = t0 + t;
      s.position_m = r.position_m + r.radius_m * radial;
      s.velocity_m_s = r.radius_m * w * tangent;
      s.acceleration_m_s2 = r.radius_m * alpha * tangent - r.radius_m * w * w * radial;
      s.yaw_rad = yaw0 + yaw_at_start + theta;
    }
    sample_count_ = n_in - 1 + n;
    move_end_s_ = samples_[sample_count_ - 1].t_s;
    move_target_m_ = samples_[sample_count_ - 1].position_m;
    move_target_yaw_ = samples_[sample_count_ - 1].yaw_rad;
    kind_ = ReferenceKind::kMove;
    ++generation_;
    return Status::kOk;
  }

  // Waypoints: rest-to-rest moves in order, one trajectory (each move's first sample is the
  // last one's end).
  Status startWaypoints(const OperatorRequest<S>& r, const OperatorTickInputs<S>& in, const char** reason) {
    const int count = r.waypoint_count;
    if (count < 1 || count > OperatorRequest<S>::kMaxWaypoints) {
      *reason = "waypoints refused: 1 to 8 waypoints";
      return Status::kInvalidArgument;
    }
    if (!std::isfinite(r.speed_m_s) || !(r.speed_m_s > S(0) && r.speed_m_s <= S(5))) {
      *reason = "waypoints refused: speed must lie in (0, 5] m/s";
      return std::isfinite(r.speed_m_s) ? Status::kInvalidArgument : Status::kNonFiniteInput;
    }
    Vec3<S> from = in.position_m;
    for (int i = 0; i < count; ++i) {
      if (!r.waypoint_m[i].allFinite() || (r.waypoint_use_yaw[i] && !std::isfinite(r.waypoint_yaw_rad[i]))) {
        *reason = "waypoints refused: not finite";
        return Status::kNonFiniteInput;
      }
      if ((r.waypoint_m[i] - from).norm() > config_.goal_max_distance_m) {
        *reason = "waypoints refused: a waypoint farther from the one before than goal_max_distance_m";
        return Status::kInvalidArgument;
      }
      from = r.waypoint_m[i];
    }
    MoveLimits<S> lim = config_.move;
    lim.speed_m_s = r.speed_m_s;
    Vec3<S> p = referencePositionAt(in.t_s);
    S yaw = referenceYawAt(in.t_s);
    S t = in.t_s;
    int used = 0;  // samples written; the next move starts on the last one
    for (int i = 0; i < count; ++i) {
      const int offset = used == 0 ? 0 : used - 1;
      const S yaw_i = r.waypoint_use_yaw[i] ? r.waypoint_yaw_rad[i] : yaw;
      const int n = writeRestToRest(p, yaw, r.waypoint_m[i], yaw_i, t, lim, S(0.05), samples_ + offset,
                                    kMoveSamples - offset);
      if (n < 2) return moveRefused(reason);
      used = offset + n;
      p = samples_[used - 1].position_m;
      yaw = samples_[used - 1].yaw_rad;
      t = samples_[used - 1].t_s;
    }
    sample_count_ = used;
    move_end_s_ = t;
    move_target_m_ = p;
    move_target_yaw_ = yaw;
    kind_ = ReferenceKind::kMove;
    ++generation_;
    return Status::kOk;
  }

  Status moveRefused(const char** reason) {
    *reason = "refused: the move could not be planned (limits)";
    return Status::kInvalidArgument;
  }

  // The reference position / heading in force at t (a move's samples interpolated linearly).
  // The last sample at or before t (0 before the first).
  int sampleAt(S t) const {
    int i = 0;
    while (i + 1 < sample_count_ && samples_[i + 1].t_s <= t) ++i;
    return i;
  }
  Vec3<S> referencePositionAt(S t) const {
    if (kind_ == ReferenceKind::kHover || sample_count_ < 1) return hold_m_;
    const int i = sampleAt(t);
    if (i + 1 >= sample_count_ || !(t > samples_[i].t_s)) return samples_[i].position_m;
    const S a = (t - samples_[i].t_s) / (samples_[i + 1].t_s - samples_[i].t_s);
    return samples_[i].position_m + a * (samples_[i + 1].position_m - samples_[i].position_m);
  }
  S referenceYawAt(S t) const {
    if (kind_ == ReferenceKind::kHover || sample_count_ < 1) return hold_yaw_rad_;
    return samples_[sampleAt(t)].yaw_rad;
  }

  void enter(OperatorMode m, const char* reason) {
    previous_ = mode_;
    mode_ = m;
    reason_ = reason;
  }

  OperatorConfig<S> config_{};
  OperatorMode mode_ = OperatorMode::kStandby;
  OperatorMode previous_ = OperatorMode::kStandby;
  const char* reason_ = "start";
  ReferenceKind kind_ = ReferenceKind::kHover;
  std::uint32_t generation_ = 0;
  Vec3<S> hold_m_ = Vec3<S>::Zero();
  S hold_yaw_rad_ = S(0);
  Vec3<S> engage_point_m_ = Vec3<S>::Zero();
  TrajectorySample<S> samples_[kMoveSamples]{};
  int sample_count_ = 0;
  S move_end_s_ = S(0);
  Vec3<S> move_target_m_ = Vec3<S>::Zero();
  S move_target_yaw_ = S(0);
  S touchdown_since_s_ = S(-1);
  S estimate_seen_s_ = S(0);
  S poi_seen_s_ = S(0);
  S ground_seen_s_ = S(0);
  bool ground_loss_answered_ = false;
};

}  // namespace app
}  // namespace pampc
