// The perception-aware MPC controller (paper Sec. IV) around PampcOcp + SqpRti, with its
// references, point of interest, fallback and recovery.
//
// One control tick (100 Hz), time injected by the caller:
//   RateCommand c = ctrl.feedback(estimate, poi, t_now);   // command out as early as possible
//   send(c);
//   ctrl.prepare(t_now);                                   // linearise for the next tick
//
// feedback(): checks the estimate (finite, valid, fresh, |q| ~ 1), brings its quaternion into
//   the hemisphere of the solver's node 0, predicts it to the time node 0 stands for (below),
//   and solves the prepared QP. The point of interest given here enters the QP prepared right
//   after (RTI: one tick later).
// prepare(t): shifts the solution by round(control_period_s / dt_s) nodes (0 at 100 Hz with
//   dt = 0.1 s: the last solution is already the best warm start), samples the references and
//   the point(s) of interest at the next tick's node times t + control_period_s + offset + i dt,
//   and linearises.
// Latency (latency_prediction.hpp), the offset of node 0 from the tick's time:
//   latency_mode 0: offset = latency_compensation_s; the estimate is predicted over that time
//     with the last command held, whatever its age (0 = no prediction; the default).
//   latency_mode 1: offset = actuation_delay_s (node 0 = the time the tick's command takes
//     effect); the estimate is predicted from its stamp to t_now + actuation_delay_s with the
//     commands in effect over that interval (a command acts actuation_delay_s after its tick).
//     prepare() needs no guess of the next estimate's age: node 0's time depends on the tick's
//     time and the configured delay only; the age enters the prediction in feedback.
//
// Fallback (bits of FallbackReason in the command, counted in ControllerCounters):
//   solver failure, estimate non-finite / invalid / stale, a non-finite reference (refused, but
//   latched until a finite one is set), a reported deadline overrun. The command then comes
//   from the last valid solution, replayed at its own time (zero-order hold per node), while
//   younger than shifted_solution_max_age_s; after that from the hover / attitude-hold law
//   (hover_hold_law.hpp). PAMPC resumes by itself on the first sane tick; when the solver failed
//   or the replay ran out, it is first re-initialised from the estimate (forward simulation of
//   hover + one linearisation: no solve to convergence inside a tick).
// Offset-free tracking (disturbance_observer = 1): on every tick that flies PAMPC, the estimate is
//   compared with the model's prediction of it from the previous estimate (stamps = times of
//   validity) and the observer's acceleration goes to the model and the references for the
//   next preparation. It is held during fallback and across the solver's re-initialisation
//   (the hover-hold law flies its thrust scale), and reset by initialisation and by an
//   estimator reset (a jump beyond kEstimatorResetJumpM against the prediction).
// Estimator reset announced (the estimate's reset_counter changed, e.g. MAVLink ODOMETRY after a
//   VIO re-initialisation): counted in estimator_resets; the observer keeps its force and skips
//   the innovation across the jump (an unannounced jump beyond kEstimatorResetJumpM resets it).
//   An unusable point of interest is not a failure: the last usable one stands in for
//   poi_hold_s (it is a world point: it stays where it was when it left the image), then the
//   perception terms are dropped.
// Output edge: every command is finite and within the configured thrust / body-rate bounds.
//
// The policies live in files of their own, each with its tests
// (tests/control/controller_policies_test.cpp): estimate_check.hpp (the estimate gate),
// poi_memory.hpp (points held, extrapolated, aimed at), solution_replay.hpp (the fallback's
// replay), hover_hold_law.hpp, latency_prediction.hpp, disturbance_tracking.hpp (observer fed
// by estimates), output_edge.hpp (the clamp and the plan check), command_counting.hpp.
//
// Memory: the OCP and the solver are members (hundreds of kB): make the controller a static
// object or a member of one. Nothing here allocates.
#pragma once

#include <cmath>

#include "firmware/common/status.hpp"
#include "firmware/common/types.hpp"
#include "firmware/messages/controller_io.hpp"
#include "firmware/control/command_counting.hpp"
#include "firmware/control/controller_params.hpp"
#include "firmware/control/disturbance_tracking.hpp"
#include "firmware/control/estimate_check.hpp"
#include "firmware/control/hover_hold_law.hpp"
#include "firmware/control/latency_prediction.hpp"
#include "firmware/control/output_edge.hpp"
#include "firmware/control/poi_heading.hpp"
#include "firmware/control/poi_memory.hpp"
#include "firmware/control/rate_feedforward.hpp"
#include "firmware/control/reference_generator.hpp"
#include "firmware/control/solution_replay.hpp"
#include "firmware/model/quadrotor_dynamics.hpp"
#include "firmware/model/quaternion.hpp"
#include "firmware/common/state_layout.hpp"
#include "firmware/ocp/pampc_ocp.hpp"
#include "firmware/ocp/pampc_problem_data.hpp"
#include "firmware/solver/sqp_rti.hpp"
#include "firmware/solver/sqp_rti_instances.hpp"  // the solver sizes compiled once (extern)

namespace pampc {

template <typename S, int N_MAX = kDefaultHorizonCapacity, int K_MAX = 1>
class PampcController {
 public:
  using Ocp = PampcOcp<S, N_MAX, K_MAX>;
  using Solver = SqpRti<Ocp>;
  using State = Vec<S, kNx>;
  using Input = Vec<S, kNu>;
  using Poi = PoiSet<S, K_MAX>;

  // Validates p (controller_params.hpp) and applies it; on any refusal the previous set stays in
  // force and *reason (may be null) names the problem.
  Status configure(const ControllerParams<S>& p, const char** reason);

  // Forward simulation of hover from the estimate, SQP to convergence, first linearisation.
  // kNonFiniteInput / kInvalidArgument for a bad estimate; the controller then stays idle.
  Status initialise(const StateEstimate<S>& est);

  // Hover setpoint (m, rad). free_heading: no yaw cost (yaw_rad ignored, may be NaN). A
  // non-finite setpoint is refused (kNonFiniteInput, counted in reference_refused) and the
  // reference in force keeps flying; only while no reference has ever been accepted does a
  // refusal hold the fallback (kFallbackReferenceNonFinite) until a finite one arrives.
  // (It used to latch the fallback whatever flew before: one corrupted setpoint left a
  // trajectory flight in hover-hold for good, metres off its path.)
  void setHoverReference(const Vec3<S>& position_m, S yaw_rad, bool free_heading) {
    (void)noteReference(references_.setHover(position_m, yaw_rad, free_heading));
  }

  // Sampled trajectory in controller time (copied; capacity kTrajectoryCapacity). Non-finite
  // samples: kNonFiniteInput, refused as a non-finite hover setpoint is. Bad shape (count, time
  // order): kInvalidArgument, refused, the reference in force kept.
  Status setTrajectoryReference(const TrajectorySample<S>* samples, int count) {
    return noteReference(references_.setTrajectory(samples, count));
  }

  // The tick's feedback with the point of interest (the features' centroid or a moving point:
  // position_w + velocity_w * (t - poi.stamp_s) along the horizon); with K_MAX > 1 and clusters
  // in the measurement, its first K_MAX clusters instead (a count outside [0, kClustersMax]
  // makes the tick's points unusable, as a non-finite point does: the last ones are held).
  RateCommand<S> feedback(const StateEstimate<S>& est, const PoiMeasurement<S>& poi, S t_now_s);

  // Same, with a deadline overrun flagged by the caller for this tick.
  RateCommand<S> feedback(const StateEstimate<S>& est, const PoiMeasurement<S>& poi, S t_now_s,
                          bool deadline_overrun) {
    if (deadline_overrun) overrun_pending_ = true;
    return feedback(est, poi, t_now_s);
  }

  // The tick's feedback with up to K_MAX weighted points (count 0: no perception this tick).
  RateCommand<S> feedbackPoints(const StateEstimate<S>& est, const Poi& points, S points_stamp_s,
                                S t_now_s);

  // Preparation for the next tick (t_now_s: this tick's time, the same as given to feedback).
  Status prepare(S t_now_s);

  // The app saw the last tick overrun its deadline: the next feedback falls back (replays the
  // last solution without solving) and counts it.
  void reportDeadlineOverrun() { overrun_pending_ = true; }

  // Fault injection (tests, SIL): while on, every solve is treated as failed.
  void injectSolverFailure(bool on) { inject_failure_ = on; }

  const ControllerCounters& counters() const { return counters_; }
  const ControllerParams<S>& params() const { return params_; }
  bool isInitialised() const { return initialised_; }
  bool referenceFault() const { return reference_fault_; }
  const Ocp& ocp() const { return ocp_; }
  const Solver& solver() const { return solver_; }
  int horizonNodes() const { return solver_.horizonNodes(); }
  const State& predictedState(int i) const { return solver_.state(i); }
  const Input& predictedInput(int i) const { return solver_.input(i); }
  // The disturbance observer's acceleration (world, m/s^2; 0 when off or reset) and thrust scale
  // (1 when off, reset, or disturbance_thrust_scale = 0).
  const Vec3<S>& disturbanceAccelerationW() const { return disturbance_.accelerationW(); }
  S disturbanceThrustScale() const { return disturbance_.thrustScale(); }

  // Where the last prepare()'s status was decided (kController: not initialised or no time).
  StatusLayer lastPrepareLayer() const { return prepare_layer_; }

  // Time of node 0 of the last valid solution (controller time).
  S lastSolutionTime() const { return replay_.solutionTime(); }

 private:
  Input hoverInput() const {
    Input u;
    u << params_.gravity_m_s2, S(0), S(0), S(0);
    return u;
  }

  Status applyToOcp(const ControllerParams<S>& p);

  // The reference policy of setHoverReference / setTrajectoryReference (their comments).
  Status noteReference(Status s);

  // The tick's points (poi_memory.hpp), counted when perception is on.
  void storePoi(const Poi& points, S stamp_s, S t_now_s);

  // References and points of interest at the node times t0 + nodeOffset() + i dt.
  void updateNodes(S t_tick_s);
  // rate_feedforward: every node's rate reference from its and the next node's attitude
  // (rate_feedforward.hpp); a free heading's in the predicted body axes (have_solution).
  void setRateFeedforward(int n, bool have_solution);
  // The time node 0 stands for after the tick's time (latency_mode 0: latency_compensation_s;
  // 1: actuation_delay_s, the time the tick's command takes effect).
  S nodeOffset() const {
    return params_.latency_mode == 1 ? params_.actuation_delay_s : params_.latency_compensation_s;
  }
  // The estimate x (stamped stamp_s) brought to the time node 0 stands for (the file comment).
  void compensateLatency(State& x, S stamp_s, S t_now_s) const;
  // Every node's reference: a hover at x's position and attitude (the fallback of initialise()).
  void holdPoseAtEveryNode(const State& x);

  // One PAMPC tick on a usable estimate x_hat (sanitised): the estimator-reset, recovery and
  // observer policies, latency prediction, the solve. True with cmd set when the solver's
  // answer is one to fly (usable status, a plan finite and within the bounds); false marks the
  // solver for re-initialisation.
  bool flyPampc(const StateEstimate<S>& est, State x_hat, S t_now_s, Status& solver_status,
                RateCommand<S>& cmd);

  void storeSolution(S t_s) {
    replay_.store([this](int i) { return solver_.input(i); }, solver_.horizonNodes(), ocp_.dt(), t_s);
  }

  // The last solution replayed while fresh, else the hover / attitude-hold law.
  void fallbackCommand(const StateEstimate<S>& est, bool estimate_ok, S t_now_s,
                       RateCommand<S>& cmd);

  // Forward simulation of hover from x (after a failure or a long fallback), then linearise.
  void reinitialise(const State& x, S t_now_s);

  // Moves the solver's trajectories to start at t_next_s (warm_start_time_shift), or by
  // round(control_period_s / dt_s) whole nodes.
  void shiftWarmStart(S t_next_s);

  // An estimator reset shows as a position jump this large against the model's prediction (m).
  static constexpr S kEstimatorResetJumpM = S(0.3);

  void resetDisturbance() {
    disturbance_.reset();
    applyDisturbance();
  }

  void applyDisturbance() {
    const Vec3<S>& a = disturbance_.accelerationW();
    const S k = disturbance_.thrustScale();
    (void)ocp_.setExternalAcceleration(a);          // finite, and k > 0: the observer keeps them so
    (void)references_.setExternalAcceleration(a);
    (void)ocp_.setThrustScale(k);
    (void)references_.setThrustScale(k);
  }

  // One observer innovation (disturbance_tracking.hpp). x is the sanitised estimate, stamp its
  // validity time.
  void observeDisturbance(const State& x, S stamp_s);

  // The model over dt_s with the last command held (latency_prediction.hpp).
  void predictForward(State& x, S dt_s) const {
    Input u;
    u << last_thrust_, last_rates_;
    (void)predictWithInputHeld(ocp_.model(), u, dt_s, x);
  }

  // A reset_counter other than the last usable estimate's: the estimator re-initialised (its
  // estimate jumped on purpose, the frame moved, not the vehicle). Counted. The observer keeps
  // what it learnt (the force did not change) and skips the innovation across the jump, which
  // an unannounced jump beyond kEstimatorResetJumpM would have reset it for. The solver flies
  // on from its warm start (node 0 takes the new estimate, as on every tick): re-initialising
  // it cold from the new estimate was measured worse (91 against 95 of 100 campaign runs back
  // on track within 1 s, docs/faults.md).
  void notePossibleEstimatorReset(std::uint8_t reset_counter) {
    if (reset_counter == estimate_reset_counter_) return;
    estimate_reset_counter_ = reset_counter;
    ++counters_.estimator_resets;
    disturbance_.forgetPrevious();
  }

  ControllerParams<S> params_;
  Ocp ocp_;
  Solver solver_;
  ReferenceGenerator<S> references_;
  ControllerCounters counters_;

  PoiMemory<S, K_MAX> poi_;         // the points the OCP sees, held while none arrives
  S camera_yaw_offset_rad_ = S(0);  // optical axis vs body x (poi_heading.hpp)
  bool camera_can_aim_ = false;

  SolutionReplay<S, N_MAX> replay_;  // the last valid solution (fallback)

  S last_thrust_ = S(9.81);  // the last command (latency prediction)
  Vec3<S> last_rates_ = Vec3<S>::Zero();
  // The commands sent, each with the time it takes effect (t_now + actuation_delay_s): the
  // inputs of latency_mode 1's prediction. 16 ticks cover 0.16 s at 100 Hz; the prediction
  // holds the oldest one before that.
  CommandHistory<S, 16> sent_;
  DisturbanceTracking<S> disturbance_;       // offset-free tracking
  std::uint8_t estimate_reset_counter_ = 0;  // reset_counter of the last usable estimate

  bool configured_ = false;
  bool initialised_ = false;
  bool needs_reinit_ = false;
  bool reference_fault_ = false;  // a non-finite reference refused before any was accepted
  bool have_reference_ = false;   // a reference has been accepted since construction
  bool overrun_pending_ = false;
  bool inject_failure_ = false;
  StatusLayer prepare_layer_ = StatusLayer::kController;
  S node0_t_s_ = S(0);  // the controller time the solver's node 0 stands for
};

// ---- Member definitions ----
// Outside the class on purpose: GCC instantiates in-class (implicitly inline) members again in
// every translation unit that calls them, extern template or not, to inline them. Defined here,
// a user of an instantiated size (the extern declarations at the end) compiles none of this.

template <typename S, int N_MAX, int K_MAX>
Status PampcController<S, N_MAX, K_MAX>::configure(const ControllerParams<S>& p,
                                                  const char** reason) {
  const char* dummy = nullptr;
  const char** why = reason ? reason : &dummy;
  const Status v = validate(p, N_MAX, why);
  if (v != Status::kOk) return v;
  if (std::fabs(p.gravity_m_s2 - ocp_.model().gravity_m_s2) > S(1e-4)) {
    *why = "gravity_m_s2 must equal the OCP model's gravity";
    return Status::kInvalidArgument;
  }
  const Status a = applyToOcp(p);
  if (a != Status::kOk) {
    *why = "the OCP refused the parameters (kept the previous set)";
    if (configured_) (void)applyToOcp(params_);
    return a;
  }
  // switched off, or to the other form: the last estimate must not stay in the model and the
  // references (a world-frame vertical force is not a thrust scale)
  const bool form_changed = p.disturbance_thrust_scale != params_.disturbance_thrust_scale;
  params_ = p;
  references_.setGravity(p.gravity_m_s2);
  if (!p.disturbance_observer || form_changed) {
    resetDisturbance();
  } else {
    disturbance_.clampTo(p.disturbance);  // tighter limits apply at once
    applyDisturbance();
  }
  camera_can_aim_ = cameraYawOffset(p.camera.q_B_C, camera_yaw_offset_rad_);
  configured_ = true;
  return Status::kOk;
}

template <typename S, int N_MAX, int K_MAX>
Status PampcController<S, N_MAX, K_MAX>::initialise(const StateEstimate<S>& est) {
  if (!configured_) {
    const Status c = configure(params_, nullptr);  // the defaults
    if (c != Status::kOk) return c;
  }
  State x;
  const Status es = sanitiseEstimate(est, params_.estimate_quaternion_norm_tolerance, x);
  if (es != Status::kOk) return es;
  initialised_ = false;
  resetDisturbance();
  estimate_reset_counter_ = est.reset_counter;
  const S t0 = est.stamp_s;
  updateNodes(t0);
  node0_t_s_ = t0;
  (void)ocp_.holdFieldOfViewFrom(x);
  Status s = solver_.initialise(ocp_, x, hoverInput());
  if (s != Status::kOk) return s;
  s = solver_.solveToConvergence(ocp_, x, params_.init_max_iterations, params_.init_tolerance);
  if (!isUsable(s)) {
    // The first solve to a far reference can fail in float (not_positive_definite for a goal
    // 8 m away horizontally, tests/control): converge to a hover where the vehicle is instead,
    // and let the real-time iterations fly the way from there.
    holdPoseAtEveryNode(x);
    s = solver_.initialise(ocp_, x, hoverInput());
    if (s == Status::kOk) {
      s = solver_.solveToConvergence(ocp_, x, params_.init_max_iterations, params_.init_tolerance);
    }
    if (!isUsable(s)) return s;
    ++counters_.init_from_hover;
  }
  storeSolution(t0);
  // linearise for the first feedback (same tick in the app)
  updateNodes(t0);
  (void)ocp_.holdFieldOfViewFrom(solver_.state(0));
  const Status ps = solver_.prepare(ocp_);
  if (!isUsable(ps)) return ps;
  initialised_ = true;
  needs_reinit_ = false;
  last_thrust_ = hoverInput()[0];
  last_rates_.setZero();
  // The history starts with the hover input the initialisation assumes, in effect from as far
  // back as a prediction may reach (the history holds the oldest command before its first entry)
  sent_.clear();
  (void)sent_.push(t0 - (params_.estimate_stale_timeout_s + params_.actuation_delay_s), hoverInput());
  return Status::kOk;
}

template <typename S, int N_MAX, int K_MAX>
RateCommand<S> PampcController<S, N_MAX, K_MAX>::feedback(const StateEstimate<S>& est,
                                                         const PoiMeasurement<S>& poi, S t_now_s) {
  return feedbackPoints(est, poiSetFromMeasurement<S, K_MAX>(poi), poi.stamp_s, t_now_s);
}

template <typename S, int N_MAX, int K_MAX>
RateCommand<S> PampcController<S, N_MAX, K_MAX>::feedbackPoints(const StateEstimate<S>& est,
                                                               const Poi& points, S points_stamp_s,
                                                               S t_now_s) {
  RateCommand<S> cmd;
  cmd.stamp_s = std::isfinite(t_now_s) ? t_now_s : S(0);
  ++counters_.ticks;
  storePoi(points, points_stamp_s, t_now_s);

  if (!initialised_) {
    cmd.thrust_m_s2 = params_.bounds.min_thrust;
    cmd.bodyrate_rad_s.setZero();
    cmd.source = CommandSource::kIdle;
    cmd.solver_status = Status::kNotInitialised;
    cmd.status_layer = StatusLayer::kController;
    ++counters_.idle_ticks;
    overrun_pending_ = false;
    return cmd;
  }

  State x_hat;
  const std::uint16_t est_reasons = checkEstimate(est, t_now_s, params_.estimate_stale_timeout_s,
                                                  params_.estimate_quaternion_norm_tolerance, x_hat);
  std::uint16_t reasons = est_reasons;
  if (reference_fault_) reasons |= kFallbackReferenceNonFinite;
  if (overrun_pending_) reasons |= kFallbackDeadlineOverrun;
  if (!std::isfinite(t_now_s)) reasons |= kFallbackEstimateStale;
  overrun_pending_ = false;

  Status solver_status = Status::kOk;  // not solved: the estimate or the app said no
  cmd.status_layer = StatusLayer::kNone;
  bool have_command = false;
  if (reasons == kFallbackNone) {
    have_command = flyPampc(est, x_hat, t_now_s, solver_status, cmd);
    if (!have_command) reasons |= kFallbackSolverFailed;
  }
  if (!have_command) {
    fallbackCommand(est, est_reasons == kFallbackNone, t_now_s, cmd);
    disturbance_.forgetPrevious();  // the next innovation would span commands not our own
  }
  cmd.fallback_reasons = reasons;
  cmd.solver_status = solver_status;
  const OutputEdgeResult edge = applyOutputEdge(params_.bounds, params_.gravity_m_s2, params_.dt_s, cmd);
  countCommand(counters_, cmd.source, reasons, edge);
  last_thrust_ = cmd.thrust_m_s2;
  last_rates_ = cmd.bodyrate_rad_s;
  if (std::isfinite(t_now_s)) {
    Input u;
    u << last_thrust_, last_rates_;
    (void)sent_.push(t_now_s + params_.actuation_delay_s, u);  // finite: the output edge saw to it
  }
  return cmd;
}

template <typename S, int N_MAX, int K_MAX>
void PampcController<S, N_MAX, K_MAX>::compensateLatency(State& x, S stamp_s, S t_now_s) const {
  if (params_.latency_mode != 1) {
    if (params_.latency_compensation_s > S(0)) predictForward(x, params_.latency_compensation_s);
    return;
  }
  const S t_effect_s = t_now_s + params_.actuation_delay_s;
  const S h = latencyPredictionHorizon(t_now_s, stamp_s, params_.actuation_delay_s,
                                       params_.estimate_stale_timeout_s + params_.actuation_delay_s);
  if (!(h > S(0))) return;
  Input held;
  held << last_thrust_, last_rates_;
  (void)predictWithCommandHistory(ocp_.model(), sent_, held, t_effect_s - h, t_effect_s, x);
}

template <typename S, int N_MAX, int K_MAX>
bool PampcController<S, N_MAX, K_MAX>::flyPampc(const StateEstimate<S>& est, State x_hat,
                                               S t_now_s, Status& solver_status,
                                               RateCommand<S>& cmd) {
  notePossibleEstimatorReset(est.reset_counter);
  if (needs_reinit_) reinitialise(x_hat, t_now_s);
  x_hat.template segment<4>(sx::kQuat) = quat::alignHemisphere<S>(
      x_hat.template segment<4>(sx::kQuat), solver_.state(0).template segment<4>(sx::kQuat));
  observeDisturbance(x_hat, est.stamp_s);
  compensateLatency(x_hat, est.stamp_s, t_now_s);
  if (inject_failure_) {
    solver_status = Status::kNonFiniteResult;
    cmd.status_layer = StatusLayer::kController;
  } else {
    solver_status = solver_.feedback(ocp_, x_hat);
    cmd.status_layer = solver_.lastStatusLayer();
  }
  const int n = solver_.horizonNodes();
  const bool plan_ok =
      isUsable(solver_status) &&
      planWithinBounds(params_.bounds, [this](int i) -> const Input& { return solver_.input(i); }, n) &&
      solver_.state(0).allFinite() && solver_.state(n).allFinite();
  if (!plan_ok) {
    if (isUsable(solver_status)) {  // the solver said yes, the plan check no
      solver_status = Status::kNonFiniteResult;
      cmd.status_layer = StatusLayer::kController;
    }
    needs_reinit_ = true;
    return false;
  }
  const Input& u0 = solver_.input(0);
  cmd.thrust_m_s2 = u0[su::kThrust];
  cmd.bodyrate_rad_s = u0.template segment<3>(su::kRate);
  if (n > 1) {
    cmd.angular_accel_rad_s2 = (solver_.input(1).template segment<3>(su::kRate) - cmd.bodyrate_rad_s) / ocp_.dt();
  }
  cmd.source = CommandSource::kPampc;
  storeSolution(t_now_s);
  return true;
}

template <typename S, int N_MAX, int K_MAX>
Status PampcController<S, N_MAX, K_MAX>::prepare(S t_now_s) {
  prepare_layer_ = StatusLayer::kController;
  if (!initialised_) return Status::kNotInitialised;
  if (!std::isfinite(t_now_s)) {
    ++counters_.prepare_failures;
    return Status::kNonFiniteInput;
  }
  const S t_next_s = t_now_s + params_.control_period_s;
  shiftWarmStart(t_next_s);
  updateNodes(t_next_s);
  (void)ocp_.holdFieldOfViewFrom(solver_.state(0));
  const Status s = solver_.prepare(ocp_);
  prepare_layer_ = solver_.lastStatusLayer();
  if (!isUsable(s)) {
    ++counters_.prepare_failures;
    needs_reinit_ = true;
  }
  return s;
}

template <typename S, int N_MAX, int K_MAX>
void PampcController<S, N_MAX, K_MAX>::storePoi(const Poi& points, S stamp_s, S t_now_s) {
  const auto outcome = poi_.store(points, stamp_s, t_now_s, params_.poi_stale_timeout_s, params_.poi_hold_s);
  if (!params_.perception_enabled || outcome == PoiMemory<S, K_MAX>::Outcome::kFresh) return;
  ++counters_.poi_dropped;
  if (outcome == PoiMemory<S, K_MAX>::Outcome::kHeld) ++counters_.poi_held;
}

template <typename S, int N_MAX, int K_MAX>
void PampcController<S, N_MAX, K_MAX>::updateNodes(S t_tick_s) {
  const int n = ::pampc::horizonNodes(params_);
  const S dt = params_.dt_s;
  const S t0 = t_tick_s + nodeOffset();
  const bool have_solution = solver_.isInitialised() && solver_.horizonNodes() >= n;
  for (int i = 0; i <= n; ++i) {
    const S t_i = t0 + S(i) * dt;
    NodeReference<S> ref = references_.sample(t_i);
    Vec3<S> aim_w;
    if (params_.heading_to_poi && camera_can_aim_ && poi_.aimPointAt(t_i, aim_w))
      (void)aimHeadingAt(ref, aim_w, params_.camera.q_B_C, camera_yaw_offset_rad_);
    if (have_solution) {  // keep the reference quaternion in the hemisphere of the prediction
      ref.x_ref.template segment<4>(sx::kQuat) = quat::alignHemisphere<S>(
          ref.x_ref.template segment<4>(sx::kQuat), solver_.state(i).template segment<4>(sx::kQuat));
    }
    (void)ocp_.setReference(i, ref);  // finite by construction (references are checked on set)
    if (i < n) {
      Poi node_poi = poi_.atTime(t_i);
      if (ocp_.setPoi(i, node_poi) != Status::kOk) {
        node_poi.count = 0;
        (void)ocp_.setPoi(i, node_poi);
      }
    }
  }
  if (params_.rate_feedforward && references_.mode() == ReferenceGenerator<S>::Mode::kTrajectory &&
      !references_.hasExplicitFeedforward()) {
    setRateFeedforward(n, have_solution);
  }
}

template <typename S, int N_MAX, int K_MAX>
void PampcController<S, N_MAX, K_MAX>::setRateFeedforward(int n, bool have_solution) {
  const S dt = params_.dt_s;
  for (int i = 0; i < n; ++i) {  // node i's rates from nodes i and i + 1 (i + 1 not yet changed)
    NodeReference<S> ref = ocp_.reference(i);
    const Vec4<S> q0 = ref.x_ref.template segment<4>(sx::kQuat);
    const Vec4<S> q1 = ocp_.reference(i + 1).x_ref.template segment<4>(sx::kQuat);
    Vec3<S> w;
    if (!ref.free_heading) {
      w = bodyRatesBetween<S>(q0, q1, dt);
    } else if (have_solution) {
      w = tiltRatesBetween<S>(q0, q1, solver_.state(i).template segment<4>(sx::kQuat), dt);
    } else {
      continue;  // a free heading and no predicted attitude to express the rates in
    }
    if (!w.allFinite()) continue;
    ref.u_ref.template segment<3>(su::kRate) =
        clampRates<S>(w, params_.bounds.max_bodyrate_xy, params_.bounds.max_bodyrate_z);
    (void)ocp_.setReference(i, ref);
  }
}

template <typename S, int N_MAX, int K_MAX>
void PampcController<S, N_MAX, K_MAX>::holdPoseAtEveryNode(const State& x) {
  NodeReference<S> ref;
  ref.x_ref = x;
  ref.x_ref.template segment<3>(sx::kVel).setZero();
  ref.u_ref = hoverInput();
  for (int i = 0; i <= ::pampc::horizonNodes(params_); ++i) (void)ocp_.setReference(i, ref);
}

template <typename S, int N_MAX, int K_MAX>
Status PampcController<S, N_MAX, K_MAX>::noteReference(Status s) {
  if (s == Status::kOk) {
    have_reference_ = true;
    reference_fault_ = false;
  } else if (s == Status::kNonFiniteInput) {
    ++counters_.reference_refused;
    reference_fault_ = !have_reference_;
  }
  return s;
}

template <typename S, int N_MAX, int K_MAX>
Status PampcController<S, N_MAX, K_MAX>::applyToOcp(const ControllerParams<S>& p) {
  Status s = ocp_.setWeights(p.weights);
  if (s != Status::kOk) return s;
  s = ocp_.setBounds(p.bounds);
  if (s != Status::kOk) return s;
  s = ocp_.setCamera(p.camera);
  if (s != Status::kOk) return s;
  s = ocp_.setHorizon(::pampc::horizonNodes(p), p.dt_s);
  if (s != Status::kOk) return s;
  s = ocp_.setIntegratorSubsteps(p.integrator_substeps);
  if (s != Status::kOk) return s;
  s = ocp_.setPerceptionResidual(p.perception_residual == 0 ? PerceptionResidualForm::kImagePlane
                                                            : PerceptionResidualForm::kBearing);
  if (s != Status::kOk) return s;
  s = ocp_.setPerceptionWeightUnit(p.perception_weight_unit == 1 ? PerceptionWeightUnit::kPixel
                                                                 : PerceptionWeightUnit::kNormalised);
  if (s != Status::kOk) return s;
  return ocp_.setPerceptionEnabled(p.perception_enabled);
}

template <typename S, int N_MAX, int K_MAX>
void PampcController<S, N_MAX, K_MAX>::fallbackCommand(const StateEstimate<S>& est,
                                                      bool estimate_ok, S t_now_s,
                                                      RateCommand<S>& cmd) {
  Input u;
  if (replay_.replay(t_now_s, params_.shifted_solution_max_age_s, u)) {
    cmd.thrust_m_s2 = u[su::kThrust];
    cmd.bodyrate_rad_s = u.template segment<3>(su::kRate);
    cmd.source = CommandSource::kShiftedSolution;
    return;
  }
  // the observer's thrust scale is held during fallback: what it learnt of the vehicle's mass
  const HoverHoldOutput<S> h = hoverHoldLaw(params_, est.x, estimate_ok, disturbance_.thrustScale());
  cmd.thrust_m_s2 = h.thrust_m_s2;
  cmd.bodyrate_rad_s = h.bodyrate_rad_s;
  cmd.source = CommandSource::kHoverHold;
  needs_reinit_ = true;  // the solver's trajectory no longer describes the flight
}

template <typename S, int N_MAX, int K_MAX>
void PampcController<S, N_MAX, K_MAX>::reinitialise(const State& x, S t_now_s) {
  ++counters_.reinitialisations;
  // The observer keeps what it learnt: a solver that failed or a fallback that ran out says
  // nothing about the vehicle's mass or the wind, and the hover-hold law that flies meanwhile
  // needs the thrust scale (a vehicle 30 % heavier sinks 0.6 m in 1 s of hover-hold on g alone).
  // initialise() (a new flight), an estimator jump and switching it off reset it.
  disturbance_.forgetPrevious();
  updateNodes(t_now_s);
  node0_t_s_ = t_now_s;
  (void)ocp_.holdFieldOfViewFrom(x);
  if (solver_.initialise(ocp_, x, hoverInput()) != Status::kOk) return;
  if (!isUsable(solver_.prepare(ocp_))) return;
  needs_reinit_ = false;
}

template <typename S, int N_MAX, int K_MAX>
void PampcController<S, N_MAX, K_MAX>::observeDisturbance(const State& x, S stamp_s) {
  if (!params_.disturbance_observer) return;
  const auto predict = [this](State& y, S dt_s) { predictForward(y, dt_s); };
  using Innovation = typename DisturbanceTracking<S>::Innovation;
  switch (disturbance_.observe(x, stamp_s, params_.disturbance, kEstimatorResetJumpM,
                               params_.disturbance_thrust_scale, last_thrust_, predict)) {
    case Innovation::kReset:
      ++counters_.disturbance_resets;
      applyDisturbance();
      break;
    case Innovation::kUpdated: applyDisturbance(); break;
    case Innovation::kNone: break;
  }
}

template <typename S, int N_MAX, int K_MAX>
void PampcController<S, N_MAX, K_MAX>::shiftWarmStart(S t_next_s) {
  const int n = solver_.horizonNodes();
  if (!params_.warm_start_time_shift) {
    const int shifts = static_cast<int>(std::round(params_.control_period_s / params_.dt_s));
    for (int k = 0; k < shifts && k < n; ++k) solver_.shift(ocp_);
    node0_t_s_ = t_next_s;
    return;
  }
  // time backwards or repeated: nothing to move, and node 0 keeps standing for its later time
  // (the shifts resume once the clock has caught up); beyond the horizon: the whole of it
  const S nodes = (t_next_s - node0_t_s_) / params_.dt_s;
  if (!(nodes > S(0))) return;
  node0_t_s_ = t_next_s;
  const S whole = std::floor(nodes);
  const int k_max = whole < S(n) ? static_cast<int>(whole) : n;
  for (int k = 0; k < k_max; ++k) solver_.shift(ocp_);
  if (k_max < n) solver_.shiftByFraction(nodes - whole);
}

// Compiled once in control_instantiations.cpp; other translation units link them. K = 2 is the
// SIL's two-point controller (poi.clusters: 2).
extern template class PampcController<float, kDefaultHorizonCapacity>;
extern template class PampcController<double, kDefaultHorizonCapacity>;
extern template class PampcController<float, kDefaultHorizonCapacity, 2>;
extern template class PampcController<double, kDefaultHorizonCapacity, 2>;

}  // namespace pampc
