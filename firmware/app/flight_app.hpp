// The board's main loop logic, independent of the board: the same object runs on the linux
// HAL (hal/linux) and on the SIL HAL (hal/sim). It owns the controllers; the HAL objects are
// owned by the caller. Make it a static object (it holds the controller's workspace); nothing
// here allocates, reads a clock other than the HAL's, or does I/O.
//
// Threading: controlTick() and rateTick() must be called from one thread (or serialised by the
// caller): the rate loop reads the last command without a lock. The board's loop runs the
// control tick at 100 Hz and, with an on-board rate loop, rate ticks in between; the SIL calls
// both in lock-step simulated time.
//
// Controller / RateLoop are the control helper's PampcController<S> and BodyRateController<S>
// (see flight_app_types.hpp for FlightApp<S>); tests substitute doubles. What the app needs:
//   Controller: Status configure(const Params&, const char** reason);  (only if configure() is used)
//               Status initialise(const StateEstimate<S>&);
//               void setHoverReference(const Vec3<S>&, S yaw_rad, bool free_heading);
//               Status setTrajectoryReference(const TrajectorySample<S>*, int count);  (the
//               operator modes' moves)
//               RateCommand<S> feedback(const StateEstimate<S>&, const PoiMeasurement<S>&, S t_s);
//               Status prepare(S t_s);
//               optional: void reportDeadlineOverrun();  (called before feedback of the tick
//               after an overrun, so the controller can fall back and count it)
//   RateLoop:   MotorCommand<S> update(const RateCommand<S>&, const Vec3<S>& rate_rad_s, S dt_s);
#pragma once

#include <cmath>
#include <cstdint>
#include <cstring>
#include <limits>
#include <type_traits>
#include <utility>

#include "firmware/app/operator_modes.hpp"
#include "firmware/app/parameter_ids.hpp"
#include "firmware/app/tick_log.hpp"
#include "firmware/common/status.hpp"
#include "firmware/control/controller_params.hpp"
#include "firmware/messages/controller_io.hpp"
#include "firmware/ocp/pampc_problem_data.hpp"
#include "hal/interfaces/clock.hpp"
#include "hal/interfaces/command_sink.hpp"
#include "hal/interfaces/estimate_source.hpp"
#include "hal/interfaces/gyro_source.hpp"
#include "hal/interfaces/log_sink.hpp"
#include "hal/interfaces/motor_output.hpp"
#include "hal/interfaces/operator_link.hpp"
#include "hal/interfaces/parameter_link.hpp"
#include "hal/interfaces/telemetry_sink.hpp"
#include "hal/interfaces/poi_source.hpp"

namespace pampc {
namespace app {

template <typename S>
struct FlightAppConfig {
  // feedback + preparation longer than this is an overrun: reported to the controller before
  // the next tick's feedback (it then falls back) and counted. 8 ms leaves 2 ms of a 100 Hz tick.
  S compute_budget_s = S(0.008);
  // Hover at the first valid estimate (position, yaw) unless setHoverReference() was called.
  bool hover_at_first_estimate = true;
  // A telemetry record (FlightAppHal::telemetry) every this many control ticks (10: 10 Hz at
  // 100 Hz); 0: none.
  int telemetry_every_ticks = 10;
};

// What the HAL gives the app. clock, estimates, pois and commands are required; motors may be
// null when an external flight controller closes the rate loop; gyro may be null (the rate loop
// then uses the estimate's body rate); log may be null (no logging); operator_link may be null
// (requests, PX4's mode and the answers then go nowhere: see configureOperatorModes()).
template <typename S>
struct FlightAppHal {
  const hal::Clock* clock = nullptr;
  hal::EstimateSource<S>* estimates = nullptr;
  hal::PoiSource<S>* pois = nullptr;
  hal::CommandSink<S>* commands = nullptr;
  hal::MotorOutput<S>* motors = nullptr;
  hal::GyroSource<S>* gyro = nullptr;
  hal::LogSink<S>* log = nullptr;
  hal::OperatorLink<S>* operator_link = nullptr;
  hal::ParameterLink<S>* param_link = nullptr;  // the MAVLink parameter protocol (may be null)
  hal::TelemetrySink<S>* telemetry = nullptr;   // what the MPC plans (may be null)
};

struct FlightAppCounters {
  std::uint32_t control_ticks = 0;
  std::uint32_t rate_ticks = 0;           // rate ticks that wrote the motors
  std::uint32_t rate_ticks_skipped = 0;   // external rate loop, no motors, or a bad dt
  std::uint32_t rate_ticks_without_gyro = 0;  // no valid rate measurement: feed-forward only
  std::uint32_t overruns = 0;             // ticks whose compute exceeded the budget
  std::uint32_t external_overruns = 0;    // overruns reported by the loop runner
  std::uint32_t commands_replaced = 0;    // non-finite controller outputs replaced (must stay 0)
  std::uint32_t command_send_errors = 0;
  std::uint32_t motor_write_errors = 0;
  std::uint32_t init_attempts = 0;
  std::uint32_t init_failures = 0;
  std::uint32_t prepare_failures = 0;
  std::uint32_t operator_transitions = 0;  // operator mode changes
  std::uint32_t operator_requests = 0;     // requests answered (accepted or refused)
  std::uint32_t operator_refusals = 0;     // ... of them refused
  std::uint32_t param_sets = 0;            // parameter sets applied over the link
  std::uint32_t param_refusals = 0;        // parameter requests refused
  std::uint32_t time_rebases = 0;          // app time re-based (app_time_base.hpp)
};

namespace detail {
template <class C, class = void>
struct HasReportDeadlineOverrun : std::false_type {};
template <class C>
struct HasReportDeadlineOverrun<C, std::void_t<decltype(std::declval<C&>().reportDeadlineOverrun())>>
    : std::true_type {};
template <class C, class = void>
struct HasLastPrepareLayer : std::false_type {};
template <class C>
struct HasLastPrepareLayer<C, std::void_t<decltype(std::declval<const C&>().lastPrepareLayer())>>
    : std::true_type {};
// The controller's plan for telemetry: horizonNodes(), predictedState(i), solver().lastQpIterations().
template <class C, class = void>
struct HasPlan : std::false_type {};
template <class C>
struct HasPlan<C, std::void_t<decltype(std::declval<const C&>().predictedState(0)),
                              decltype(std::declval<const C&>().horizonNodes()),
                              decltype(std::declval<const C&>().solver().lastQpIterations())>>
    : std::true_type {};
}  // namespace detail

template <typename S, class Controller, class RateLoop>
class FlightAppT {
 public:
  FlightAppT(const FlightAppHal<S>& hal, const FlightAppConfig<S>& config = FlightAppConfig<S>())
      : hal_(hal), config_(config) {
    (void)logCameraFrom(PampcCamera<S>{}, log_camera_);  // the defaults are valid
  }

  // Configure these before the first tick (their own validated configure()).
  Controller& controller() { return controller_; }
  RateLoop& rateLoop() { return rate_loop_; }

  // Applies a complete controller parameter set through the controller's validated
  // configure() (the old set stays in force on refusal, with the reason). Call between ticks.
  // On success the logged point-of-interest projection follows the new camera; configure the
  // controller through here, not through controller(), or the log keeps the old camera.
  template <class Params>
  Status configure(const Params& params, const char** reason) {
    const Status s = controller_.configure(params, reason);
    if (s == Status::kOk) {
      // The OCP took this camera through the same CameraModel setters, so they pass here too.
      CameraModel<S> camera;
      if (logCameraFrom(params.camera, camera) == Status::kOk) log_camera_ = camera;
      replacement_bounds_ = params.bounds;
      replacement_hover_thrust_ = params.gravity_m_s2;
      if constexpr (std::is_same<Params, ControllerParams<S>>::value) {
        params_in_force_ = params;  // what the parameter protocol reads and changes
        have_params_ = true;
      }
    }
    return s;
  }

  // Forwarded to the controller now, finite or not: the controller owns the policy for a bad
  // reference (it refuses it; the reference in force keeps flying, or, before any, it falls
  // back until a finite one is set). Returns the controller's status (kNonFiniteInput for a
  // non-finite position, or yaw unless free_heading: the controller's refusal), so the caller
  // knows.
  Status setHoverReference(const Vec3<S>& position_m, S yaw_rad, bool free_heading) {
    controller_.setHoverReference(position_m, yaw_rad, free_heading);
    reference_set_ = true;
    const bool finite = position_m.allFinite() && (free_heading || std::isfinite(yaw_rad));
    return finite ? Status::kOk : Status::kNonFiniteInput;
  }

  // Switches the operator modes on (firmware/app/operator_modes.hpp): from then on they decide
  // the reference (engage, goals, take-off, landing, the answers to losses) and whether the
  // command is streamed (idle commands otherwise). Off (the default, and the SIL's), the app
  // flies the hover reference it was given, as before. Call before the first tick; kInvalidArgument
  // with the refused key's reason, the modes unchanged.
  Status configureOperatorModes(const OperatorConfig<S>& config, const char** reason) {
    const Status s = modes_.configure(config, reason);
    if (s == Status::kOk) modes_on_ = true;
    return s;
  }
  bool operatorModesOn() const { return modes_on_; }

  // Whether the app's time may be re-based now (app_time_base.hpp): nothing is streamed (the
  // operator modes in standby, ready, landed or lost), or, with the modes off, the controller
  // has not started. A re-base then re-initialises the controller from the next estimate.
  bool timeRebaseSafe() const {
    if (!modes_on_) return !initialised_;
    const OperatorMode m = modes_.mode();
    return m == OperatorMode::kStandby || m == OperatorMode::kReady || m == OperatorMode::kLanded ||
           m == OperatorMode::kLost;
  }
  // The app's time moved back by shift_s (between ticks): the stored times follow, and the
  // controller starts afresh at the next valid estimate (its node times, warm start and
  // observer are in the old time).
  void rebaseTime(S shift_s) {
    last_command_.stamp_s -= shift_s;
    last_estimate_.stamp_s -= shift_s;
    telemetry_.t_s -= shift_s;
    modes_.shiftTime(shift_s);
    initialised_ = false;
    ++counters_.time_rebases;
  }
  const OperatorModes<S>& operatorModes() const { return modes_; }

  // One control tick (100 Hz) at tick time t_now_s (HAL time base): read inputs -> (operator
  // modes) -> feedback -> command out -> preparation for the next tick -> log record.
  void controlTick(S t_now_s) {
    const std::int64_t t0_ns = hal_.clock->now_ns();
    hal::LogRecord<S> rec{};
    rec.tick_index = counters_.control_ticks;
    rec.t_tick_s = t_now_s;

    const StateEstimate<S> est = hal_.estimates->latestEstimate();
    const PoiMeasurement<S> poi = hal_.pois->latestPoi();
    last_estimate_ = est;
    if (hal_.param_link != nullptr) serviceParameters(*hal_.param_link);
    if (modes_on_) stepOperatorModes(t_now_s, est, poi);
    rec.operator_mode = modes_on_ ? static_cast<std::uint8_t>(modes_.mode()) : hal::kLogNoOperatorMode;

    if (!initialised_ && est.valid && est.x.allFinite()) {
      initialiseController(est);
      if (initialised_) rec.flags |= hal::kLogFlagControllerInitTick;
    }

    if (overrun_pending_) {
      reportOverrunToController();
      rec.flags |= hal::kLogFlagOverrunReported;
      overrun_pending_ = false;
    }

    RateCommand<S> cmd = controller_.feedback(est, poi, t_now_s);
    if (!isFinite(cmd)) {  // last line of defence: nothing non-finite leaves the app
      cmd = safeReplacement(t_now_s);
      ++counters_.commands_replaced;
      rec.flags |= hal::kLogFlagCommandReplaced;
    }
    if (modes_on_ && !modes_.streams()) cmd = idleCommand(t_now_s);  // the link does not send it
    if (hal_.commands->sendCommand(cmd) != Status::kOk) ++counters_.command_send_errors;
    last_command_ = cmd;
    const std::int64_t t1_ns = hal_.clock->now_ns();
    const bool telemetry_tick = hal_.telemetry != nullptr && config_.telemetry_every_ticks > 0 &&
                                counters_.control_ticks % static_cast<std::uint32_t>(config_.telemetry_every_ticks) == 0;
    if (telemetry_tick) capturePlan(t_now_s, cmd, poi);  // the plan this command came from

    const Status prep = controller_.prepare(t_now_s);
    if (!isUsable(prep)) ++counters_.prepare_failures;
    const std::int64_t t2_ns = hal_.clock->now_ns();

    // The record is pushed after the preparation so that it carries the tick's full timing.
    fillEstimate(rec, est);
    fillCommand(rec, cmd);
    fillPoi(rec, est, poi, log_camera_);
    rec.prepare_status = static_cast<std::uint8_t>(prep);
    if constexpr (detail::HasLastPrepareLayer<Controller>::value)
      rec.prepare_layer = static_cast<std::uint8_t>(controller_.lastPrepareLayer());
    rec.feedback_us = static_cast<float>(t1_ns - t0_ns) * 1e-3f;
    rec.prepare_us = static_cast<float>(t2_ns - t1_ns) * 1e-3f;
    rec.total_us = static_cast<float>(t2_ns - t0_ns) * 1e-3f;

    // The tick that initialised the controller (solve to convergence) is expected to be long.
    const bool init_tick = (rec.flags & hal::kLogFlagControllerInitTick) != 0;
    if (!init_tick && static_cast<double>(t2_ns - t0_ns) * 1e-9 > static_cast<double>(config_.compute_budget_s)) {
      overrun_pending_ = true;
      ++counters_.overruns;
      rec.flags |= hal::kLogFlagOverrun;
    }
    if (hal_.log != nullptr) (void)hal_.log->pushRecord(rec);  // drops are counted by the sink
    if (telemetry_tick) {
      telemetry_.feedback_us = rec.feedback_us;
      telemetry_.prepare_us = rec.prepare_us;
      telemetry_.total_us = rec.total_us;
      hal_.telemetry->pushTelemetry(telemetry_);
    }
    ++counters_.control_ticks;
  }

  // One body-rate tick (>= 500 Hz): last command -> rate controller -> motors. Skipped when an
  // external flight controller closes the rate loop or there is no motor output.
  void rateTick(S t_now_s, S dt_s) {
    if (hal_.motors == nullptr || hal_.commands->closesRateLoop() || !std::isfinite(dt_s) ||
        !(dt_s > S(0))) {
      ++counters_.rate_ticks_skipped;
      return;
    }
    Vec3<S> rate_rad_s = last_command_.bodyrate_rad_s;  // no measurement: feed-forward only
    bool measured = false;
    if (hal_.gyro != nullptr) {
      const hal::GyroSample<S> g = hal_.gyro->latestGyro();
      if (g.valid && g.rate_rad_s.allFinite()) {
        rate_rad_s = g.rate_rad_s;
        measured = true;
      }
    } else if (last_estimate_.valid && last_estimate_.bodyrate_rad_s.allFinite()) {
      rate_rad_s = last_estimate_.bodyrate_rad_s;
      measured = true;
    }
    if (!measured) ++counters_.rate_ticks_without_gyro;
    MotorCommand<S> motors = rate_loop_.update(last_command_, rate_rad_s, dt_s);
    motors.stamp_s = t_now_s;
    if (hal_.motors->writeMotors(motors) != Status::kOk) ++counters_.motor_write_errors;
    ++counters_.rate_ticks;
  }

  // The loop runner saw this tick start or end after its deadline: treated like a compute
  // overrun (reported to the controller before the next feedback).
  void reportOverrun() {
    overrun_pending_ = true;
    ++counters_.external_overruns;
  }

  bool controllerInitialised() const { return initialised_; }
  const RateCommand<S>& lastCommand() const { return last_command_; }
  const FlightAppCounters& counters() const { return counters_; }
  const FlightAppConfig<S>& config() const { return config_; }
  const CameraModel<S>& logCamera() const { return log_camera_; }

 private:
  void initialiseController(const StateEstimate<S>& est) {
    ++counters_.init_attempts;
    if (config_.hover_at_first_estimate && !reference_set_) {
      const Vec4<S> q = est.x.template segment<4>(sx::kQuat);
      controller_.setHoverReference(Vec3<S>(est.x.template segment<3>(sx::kPos)), yawOf(q), false);
      reference_set_ = true;
    }
    const Status s = controller_.initialise(est);
    if (s == Status::kOk) {
      initialised_ = true;
    } else {
      ++counters_.init_failures;
    }
  }

  // The parameter protocol, at the start of a tick (between the last tick's preparation and this
  // one's feedback): a set is validated on the complete set by configure() and applied whole,
  // or refused with the reason and nothing changes; every answer echoes the value in force. A
  // list goes out kParamValuesPerTick values a tick.
  void serviceParameters(hal::ParameterLink<S>& link) {
    hal::ParamRequest r;
    for (int k = 0; k < kParamRequestsPerTick && link.nextParamRequest(r); ++k) {
      if (r.kind == hal::ParamRequestKind::kList) {
        list_cursor_ = 0;
        continue;
      }
      int index = r.index;
      const ParamId* p = nullptr;
      if (r.kind == hal::ParamRequestKind::kRead && index >= 0) {
        p = index < kParamCount ? &kParamIds[index] : nullptr;
      } else {
        p = findParamByMavId(r.id, std::strlen(r.id), &index);
      }
      if (p == nullptr || !have_params_) {
        ++counters_.param_refusals;
        link.refuseParam(r.id, p == nullptr ? "unknown parameter"
                                            : "the app's parameters were not set through FlightApp::configure");
        continue;
      }
      if (r.kind == hal::ParamRequestKind::kSet) applyParameter(link, *p, r.value);
      sendParamValue(link, index);
    }
    for (int k = 0; list_cursor_ >= 0 && k < kParamValuesPerTick; ++k) {
      sendParamValue(link, list_cursor_);
      if (++list_cursor_ >= kParamCount) list_cursor_ = -1;
    }
  }

  void applyParameter(hal::ParameterLink<S>& link, const ParamId& p, double value) {
    if (!p.in_flight && initialised_) {
      ++counters_.param_refusals;
      link.refuseParam(p.mav_id, "shapes the solver (horizon, grid, model): set it in the parameter file");
      return;
    }
    ControllerParams<S> next = params_in_force_;
    const Status set = setParameter(next, p.name, value);
    const char* why = "refused";
    if (set != Status::kOk) {
      ++counters_.param_refusals;
      link.refuseParam(p.mav_id, set == Status::kNonFiniteInput ? "not a finite value"
                                                               : "not a value of this switch or count");
      return;
    }
    if (configure(next, &why) != Status::kOk) {  // the old set stays in force
      ++counters_.param_refusals;
      link.refuseParam(p.mav_id, why);
      return;
    }
    ++counters_.param_sets;
  }

  void sendParamValue(hal::ParameterLink<S>& link, int index) {
    double v = 0.0;
    (void)getParameter(params_in_force_, kParamIds[index].name, &v);  // every id is a name (tested)
    link.sendParamValue(kParamIds[index].mav_id, v, index, kParamCount);
  }

  // The operator modes' tick: their transitions, then the link's requests, then the reference
  // they want flown (applied only when it changed).
  void stepOperatorModes(S t_now_s, const StateEstimate<S>& est, const PoiMeasurement<S>& poi) {
    const OperatorConfig<S>& c = modes_.config();
    OperatorTickInputs<S> in;
    in.t_s = t_now_s;
    in.estimate_usable = est.valid && est.x.allFinite() && std::isfinite(est.stamp_s) &&
                         std::fabs(t_now_s - est.stamp_s) <= c.estimate_max_age_s;
    if (in.estimate_usable) {
      in.position_m = est.x.template segment<3>(sx::kPos);
      in.yaw_rad = yawOf(Vec4<S>(est.x.template segment<4>(sx::kQuat)));
      in.vertical_speed_m_s = est.x[sx::kVel + 2];
    }
    if (replacement_hover_thrust_ > S(0) && std::isfinite(last_command_.thrust_m_s2))
      in.thrust_ratio = last_command_.thrust_m_s2 / replacement_hover_thrust_;
    in.poi_usable = poi.valid && poi.position_w.allFinite() && std::isfinite(poi.stamp_s) &&
                    std::fabs(t_now_s - poi.stamp_s) <= c.poi_max_age_s;
    hal::OperatorLink<S>* link = hal_.operator_link;
    if (link != nullptr) in.vehicle = link->vehicleMode();
    if (modes_.update(in)) {
      announceMode(link);
      // Engaged: start the controller afresh from this pose (its observer learnt from commands
      // that nobody flew while PX4 was not in offboard).
      if (modes_.justEngaged()) initialised_ = false;
    }
    OperatorRequest<S> r;
    for (int k = 0; link != nullptr && k < kRequestsPerTick && link->nextRequest(r); ++k) {
      const OperatorMode before = modes_.mode();
      const char* why = "accepted";
      const Status s = modes_.request(r, in, &why);
      ++counters_.operator_requests;
      if (s != Status::kOk) ++counters_.operator_refusals;
      link->answerRequest(r, s, why);
      if (modes_.mode() != before) announceMode(link);
    }
    if (modes_.referenceGeneration() != applied_generation_) {
      applied_generation_ = modes_.referenceGeneration();
      if (modes_.referenceKind() == ReferenceKind::kHover)
        controller_.setHoverReference(modes_.holdPosition(), modes_.holdYaw(), false);
      else
        (void)controller_.setTrajectoryReference(modes_.moveSamples(), modes_.moveSampleCount());
      reference_set_ = true;
    }
  }

  void announceMode(hal::OperatorLink<S>* link) {
    ++counters_.operator_transitions;
    if (link != nullptr) link->announceMode(modes_.previousMode(), modes_.mode(), modes_.lastTransitionReason());
  }

  // What a mode that does not stream sends: minimum thrust, zero rates, source kIdle (the link
  // forwards no kIdle command, so the stream stops).
  RateCommand<S> idleCommand(S t_now_s) const {
    RateCommand<S> c;
    c.stamp_s = t_now_s;
    c.thrust_m_s2 = replacement_bounds_.min_thrust;
    c.source = CommandSource::kIdle;
    c.solver_status = last_command_.solver_status;
    c.status_layer = StatusLayer::kApp;
    return c;
  }

  // The telemetry record's plan: the solution's positions at kPlanPoints nodes spread over the
  // horizon, and where the point of interest of this tick lies in the image at each of them.
  void capturePlan(S t_now_s, const RateCommand<S>& cmd, const PoiMeasurement<S>& poi) {
    hal::TelemetryRecord<S>& r = telemetry_;
    r = hal::TelemetryRecord<S>{};
    r.tick_index = counters_.control_ticks;
    r.t_s = t_now_s;
    r.operator_mode = modes_on_ ? static_cast<std::uint8_t>(modes_.mode()) : hal::kLogNoOperatorMode;
    r.cmd_source = static_cast<std::uint8_t>(cmd.source);
    r.solver_status = static_cast<std::uint8_t>(cmd.solver_status);
    r.solver_layer = static_cast<std::uint8_t>(cmd.status_layer);
    r.fallback_reasons = cmd.fallback_reasons;
    if constexpr (detail::HasPlan<Controller>::value) {
      const int n = initialised_ ? controller_.horizonNodes() : 0;
      if (n < 1) return;
      r.qp_iterations = static_cast<std::uint16_t>(controller_.solver().lastQpIterations());
      constexpr int kPoints = hal::TelemetryRecord<S>::kPlanPoints;
      r.plan_points = static_cast<std::uint8_t>(kPoints);
      r.plan_dt_s = have_params_ ? params_in_force_.dt_s * S(n) / S(kPoints - 1) : S(0);
      for (int k = 0; k < kPoints; ++k) {
        const int i = (k * n + (kPoints - 1) / 2) / (kPoints - 1);  // round(k n / 7)
        const Vec<S, kNx>& x = controller_.predictedState(i);
        for (int a = 0; a < 3; ++a) r.plan_position_m[k][a] = x[sx::kPos + a];
        const PoiInImage<S> img = poi.valid ? projectPoi(x, poi.position_w, log_camera_) : PoiInImage<S>{};
        r.plan_poi_u_px[k] = img.valid ? img.u_px : std::numeric_limits<S>::quiet_NaN();
        r.plan_poi_v_px[k] = img.valid ? img.v_px : std::numeric_limits<S>::quiet_NaN();
      }
    }
  }

  void reportOverrunToController() {
    if constexpr (detail::HasReportDeadlineOverrun<Controller>::value) controller_.reportDeadlineOverrun();
  }

  // Used only if the controller ever returned a non-finite command (it must not): the last sent
  // thrust if it was finite, else zero, with zero body rates.
  RateCommand<S> safeReplacement(S t_now_s) const {
    RateCommand<S> c;
    c.stamp_s = t_now_s;
    // the last command left the output edge finite and bounded; the clamp keeps the replacement
    // inside the bounds of the last configure() (the defaults before one)
    const PampcBounds<S>& b = replacement_bounds_;
    const S thrust = std::isfinite(last_command_.thrust_m_s2) ? last_command_.thrust_m_s2 : replacement_hover_thrust_;
    c.thrust_m_s2 = std::fmin(std::fmax(thrust, b.min_thrust), b.max_thrust);
    c.bodyrate_rad_s.setZero();
    c.edge_flags = kEdgeNonFinite;
    c.source = CommandSource::kHoverHold;
    c.fallback_reasons = kFallbackSolverFailed;
    c.solver_status = Status::kNonFiniteResult;
    c.status_layer = StatusLayer::kApp;
    return c;
  }

  FlightAppHal<S> hal_;
  FlightAppConfig<S> config_;
  CameraModel<S> log_camera_;  // of the logged point-of-interest image position
  PampcBounds<S> replacement_bounds_{};  // thrust / rate bounds of the safe replacement command
  S replacement_hover_thrust_ = S(9.81);
  Controller controller_{};
  RateLoop rate_loop_{};
  StateEstimate<S> last_estimate_{};
  RateCommand<S> last_command_{};
  FlightAppCounters counters_{};
  bool initialised_ = false;
  bool reference_set_ = false;
  bool overrun_pending_ = false;
  static constexpr int kRequestsPerTick = 8;  // bounds a tick's work; the rest waits a tick
  OperatorModes<S> modes_{};
  bool modes_on_ = false;
  std::uint32_t applied_generation_ = 0;
  static constexpr int kParamRequestsPerTick = 4;
  static constexpr int kParamValuesPerTick = 8;
  ControllerParams<S> params_in_force_{};  // the set of the last successful configure()
  bool have_params_ = false;
  int list_cursor_ = -1;                   // next PARAM_VALUE of a list in progress; -1: none
  hal::TelemetryRecord<S> telemetry_{};
};

}  // namespace app
}  // namespace pampc
