// The closed-loop flight behind runScenario (sil_runner.hpp), for one controller type: with
// room for one point (the board's, PampcController<S>) or for two (poi.clusters = 2: the
// features grouped by landmark). Included by sil_runner.cpp (K = 1) and
// sil_runner_clusters.cpp (K = 2), so that the two heavy instantiations compile apart.
#pragma once

#include <chrono>
#include <cmath>
#include <cstdio>
#include <deque>
#include <filesystem>
#include <limits>
#include <memory>

#include "firmware/app/flight_app.hpp"
#include "firmware/control/body_rate_controller.hpp"
#include "firmware/control/controller_params.hpp"
#include "firmware/control/pampc_controller.hpp"
#include "firmware/control/reference_generator.hpp"
#include "firmware/control/thrust_chain.hpp"
#include "hal/sim/sim_hal.hpp"
#include "sim/camera_model.hpp"
#include "sim/mission.hpp"
#include "sim/vehicle_world.hpp"
#include "sim/vio_model.hpp"
#include "sim/sil_runner.hpp"

namespace pampc {
namespace sim {
namespace flight {

#ifdef PAMPC_SCALAR
using S = PAMPC_SCALAR;
#else
using S = double;
#endif
using RateLoop = BodyRateController<S>;

constexpr double kNan = std::numeric_limits<double>::quiet_NaN();
// The board's compute budget per tick (FlightAppConfig default). In the SIL the app's own
// wall-clock overrun check is relaxed (kHostBudget_s): a host stall (other processes on the
// build machine) is not the board's overrun and must not change a seeded flight. Overruns are
// injected deterministically by the compute_delay fault instead, judged against this budget,
// and ticks whose measured compute exceeds it are counted in the summary.
constexpr double kBoardBudget_s = 0.008;
constexpr double kHostBudget_s = 1.0;

inline ControllerParams<S> controllerParams(const Scenario& sc, PerceptionMode mode) {
  ControllerParams<S> p;
  p.camera.fx = static_cast<S>(sc.camera.fx);
  p.camera.fy = static_cast<S>(sc.camera.fy);
  p.camera.width_px = static_cast<S>(sc.camera.width);
  p.camera.height_px = static_cast<S>(sc.camera.height);
  p.camera.cx_px = static_cast<S>(sc.camera.cx);
  p.camera.cy_px = static_cast<S>(sc.camera.cy);
  p.camera.p_B_C = sc.camera.p_B_C.cast<S>();
  p.camera.q_B_C = sc.camera.q_B_C.cast<S>();
  p.control_period_s = static_cast<S>(1.0 / sc.physics.control_rate_hz);
  for (const auto& [name, value] : sc.controller) {
    if (setParameter(p, name.c_str(), value) != Status::kOk)
      throw ScenarioError(sc.source_file + ": controller." + name + " = " + std::to_string(value) + " refused");
  }
  if (mode != PerceptionMode::kOn) {  // the same MPC without any perception cost
    p.perception_enabled = false;
    p.weights.Q_perception = S(0);
    p.weights.Q_perception_velocity = S(0);
    p.weights.Q_field_of_view = S(0);
    p.heading_to_poi = false;
  }
  if (mode == PerceptionMode::kTwoStep) p.heading_to_poi = true;
  const char* why = nullptr;
  if (validate(p, &why) != Status::kOk)
    throw ScenarioError(sc.source_file + ": controller parameters refused: " + why);
  return p;
}

inline VehicleParams<S> vehicleParams(const Scenario& sc, const VehicleWorld& w) {
  // What the firmware believes: the NOMINAL mass (no mass error), the geometry, the motor limits.
  // Inertia and rotor torque constant keep the firmware's own estimates (vehicle_params.hpp):
  // the simulated vehicle is deliberately not the controller's model.
  VehicleParams<S> v;
  v.mass_kg = static_cast<S>(sc.vehicle.mass_kg);
  v.arm_length_m = static_cast<S>(sc.vehicle.arm_length_m);
  v.motor_min_thrust_n = static_cast<S>(w.minMotorThrustN());
  v.motor_max_thrust_n = static_cast<S>(w.maxMotorThrustN());
  return v;
}

inline bool anyActive(const Scenario& sc, FaultType type, double t, const FaultSpec** which = nullptr) {
  for (const auto& f : sc.faults) {
    if (f.type == type && f.activeAt(t)) {
      if (which) *which = &f;
      return true;
    }
  }
  return false;
}

inline std::vector<TrajectorySample<S>> trajectoryOf(const Scenario& sc, const Mission& m, double horizon_s,
                                              const Eigen::Vector3d& offset) {
  const double span_s = sc.duration_s + horizon_s + 1.0;
  const double rate_hz = std::min(20.0, (kTrajectoryCapacity - 2) / span_s);
  const int n = std::min(kTrajectoryCapacity, static_cast<int>(std::floor(span_s * rate_hz)) + 1);
  std::vector<TrajectorySample<S>> out(n);
  for (int i = 0; i < n; ++i) {
    const double t = i / rate_hz;
    const ReferencePoint r = m.at(t);
    TrajectorySample<S>& s = out[i];
    s.t_s = static_cast<S>(t);
    s.position_m = (r.p_m + offset).cast<S>();
    s.velocity_m_s = r.v_m_s.cast<S>();
    s.acceleration_m_s2 = r.a_m_s2.cast<S>();
    s.yaw_rad = static_cast<S>(r.yaw_rad);
    s.free_heading = r.free_heading;
  }
  return out;
}

inline bool commandInBounds(const RateCommand<S>& c, const ControllerParams<S>& p) {
  const double tol = 1e-6;
  const double thr = c.thrust_m_s2;
  if (thr < p.bounds.min_thrust - tol || thr > p.bounds.max_thrust + tol) return false;
  if (std::abs(c.bodyrate_rad_s[0]) > p.bounds.max_bodyrate_xy + tol) return false;
  if (std::abs(c.bodyrate_rad_s[1]) > p.bounds.max_bodyrate_xy + tol) return false;
  if (std::abs(c.bodyrate_rad_s[2]) > p.bounds.max_bodyrate_z + tol) return false;
  return true;
}


template <class Controller>
RunResult fly(const Scenario& sc, const RunOptions& opt) {
  using App = app::FlightAppT<S, Controller, RateLoop>;
  const auto wall0 = std::chrono::steady_clock::now();
  const ControllerParams<S> params = controllerParams(sc, opt.mode);

  VehicleWorld world(sc);
  CameraModel camera(sc);
  VioModel vio(sc.vio, sc.seed);
  Mission mission(sc);

  hal::sim::SimClock clock;
  hal::sim::SimEstimates<S> estimates;
  hal::sim::SimPois<S> pois;
  hal::sim::SimGyro<S> gyro;
  hal::sim::SimCommands<S> commands;
  hal::sim::SimMotors<S> motors;
  hal::sim::SimLog<S> log;
  app::FlightAppHal<S> hal{&clock, &estimates, &pois, &commands, &motors, &gyro, &log};
  app::FlightAppConfig<S> cfg;
  cfg.hover_at_first_estimate = false;
  cfg.compute_budget_s = static_cast<S>(kHostBudget_s);
  auto flight = std::make_unique<App>(hal, cfg);  // the controller's workspace is large: heap (host)
  const char* why = nullptr;
  if (flight->configure(params, &why) != Status::kOk)
    throw ScenarioError(sc.source_file + ": the controller refused its parameters: " + (why ? why : "?"));
  const VehicleParams<S> vehicle = vehicleParams(sc, world);
  BodyRateGains<S> rate_gains;
  rate_gains.ki_1_s2 = sc.vehicle.rate_ki_1_s2.cast<S>();
  if (flight->rateLoop().configure(vehicle, rate_gains) != Status::kOk)
    throw ScenarioError(sc.source_file + ": the body-rate loop refused the vehicle parameters");
  if (validateThrustChain(params.bounds, vehicle, &why) != Status::kOk)
    throw ScenarioError(sc.source_file + ": thrust chain: " + why + " (vehicle.thrust_to_weight, " +
                        "vehicle.min_motor_thrust_fraction or controller.min_thrust / max_thrust)");

  // The mission: hover setpoints through the app, trajectories to the controller directly
  // (the board's mission layer would do the same).
  const double start_yaw = sc.start.yaw_deg * M_PI / 180.0;
  bool goal_sent = false;
  auto sendHover = [&](const Eigen::Vector3d& p, double yaw, bool free) {
    return flight->setHoverReference(p.cast<S>(), static_cast<S>(yaw), free);
  };
  auto sendTrajectory = [&](const Eigen::Vector3d& offset) {
    const auto samples = trajectoryOf(sc, mission, static_cast<double>(params.horizon_s), offset);
    return flight->controller().setTrajectoryReference(samples.data(), static_cast<int>(samples.size()));
  };
  if (mission.isHover()) {
    const ReferencePoint r0 = mission.at(0.0);
    (void)sendHover(r0.p_m, r0.free_heading ? start_yaw : r0.yaw_rad, r0.free_heading);
  } else if (sendTrajectory(Eigen::Vector3d::Zero()) != Status::kOk) {
    throw ScenarioError(sc.source_file + ": the controller refused the reference trajectory");
  }

  const double dt = world.dt_s();
  const int ctrl_div = static_cast<int>(std::lround(sc.physics.rate_hz / sc.physics.control_rate_hz));
  const int rate_div = static_cast<int>(std::lround(sc.physics.rate_hz / sc.physics.rate_loop_hz));
  const double ctrl_dt = ctrl_div * dt, rate_dt = rate_div * dt;
  const long steps = std::lround(sc.duration_s / dt);

  RunResult result;
  result.rows.reserve(static_cast<std::size_t>(steps / ctrl_div + 2));
  Summary& sum = result.summary;
  sum.scenario = sc.name;
  sum.perception = (opt.mode == PerceptionMode::kOn);
  sum.mode = toString(opt.mode);
  sum.duration_s = sc.duration_s;

  int landmarks_with_features = 0;
  for (const LandmarkSpec& lm : sc.landmarks) landmarks_with_features += lm.features > 0 ? 1 : 0;

  vio.recordTruth(world.state());
  TrueState prev_state = world.state();  // the vehicle at the last control tick
  bool have_prev_state = false;
  CameraFrame frame;
  Eigen::Vector3d metric_poi = Eigen::Vector3d::Zero();
  bool metric_poi_exists = false;
  long pending_step = -1;   // a control tick delayed by a compute_delay fault
  double pending_t = 0;
  bool ref_fault_active = false;
  std::vector<char> est_jump_done(sc.faults.size(), 0);
  std::uint8_t vio_reset_counter = 0;  // the estimate's reset_counter (vio_reset faults)
  bool lost = false, crashed = false;
  // vehicle.actuation_delay_s > 0: each sent command reaches the rate loop this much later
  // (queued by the time it takes effect); the rate loop then runs here on the delayed command
  // instead of in the app's rateTick (which always flies the newest one). Before the first
  // delayed command arrives the rate loop flies the default (idle) RateCommand.
  const double actuation_delay_s = sc.vehicle.actuation_delay_s;
  std::deque<std::pair<double, RateCommand<S>>> command_queue;
  RateCommand<S> delayed_command{};
  std::uint64_t commands_queued = 0;
  double last_progress_wall = 0;
  bool progress_printed = false;

  std::string init_status = "ok";
  auto controlTick = [&](double t_tick) {
    const bool was_initialised = flight->controllerInitialised();
    flight->controlTick(static_cast<S>(t_tick));
    if (!was_initialised && !flight->controllerInitialised() && init_status == "ok" && estimates.latest.valid) {
      // Diagnose once why the app's controller refuses to initialise (a probe of the same set).
      auto probe = std::make_unique<Controller>();
      const char* r = nullptr;
      const Status cs = probe->configure(params, &r);
      init_status = cs != Status::kOk ? std::string("configure: ") + (r ? r : "?")
                                      : std::string("initialise: ") + toString(probe->initialise(estimates.latest));
    }
    const TrueState x = world.state();
    const RateCommand<S>& cmd = commands.last;
    TickRow row;
    row.t_s = t_tick;
    row.p_m = x.p_m;
    row.q = x.q;
    row.v_m_s = x.v_m_s;
    row.w_b_rad_s = x.w_b_rad_s;
    const ReferencePoint ref = mission.at(t_tick);
    row.ref_p_m = mission.isHover() ? (goal_sent ? sc.reference.position_m : sc.start.position_m) : ref.p_m;
    row.ref_yaw_rad = ref.yaw_rad;
    row.ref_free_heading = ref.free_heading;
    const StateEstimate<S>& e = estimates.latest;
    row.est_stamp_s = e.stamp_s;
    row.est_x = e.x.template cast<double>();
    row.est_valid = e.valid;
    row.cmd_thrust_m_s2 = cmd.thrust_m_s2;
    row.cmd_rate_rad_s = cmd.bodyrate_rad_s.template cast<double>();
    row.cmd_source = static_cast<int>(cmd.source);
    row.fallback_reasons = cmd.fallback_reasons;
    row.solver_status = static_cast<int>(cmd.solver_status);
    row.solver_layer = static_cast<int>(cmd.status_layer);
    row.qp_iterations = flight->controller().solver().lastQpIterations();
    row.solver_usable = (cmd.fallback_reasons & kFallbackSolverFailed) == 0;
    // counted on what the controller produced, before its output clamp (DESIGN.md contract)
    row.cmd_finite = (cmd.edge_flags & kEdgeNonFinite) == 0 && std::isfinite(cmd.thrust_m_s2) &&
                     cmd.bodyrate_rad_s.allFinite();
    row.cmd_in_bounds = row.cmd_finite && (cmd.edge_flags & kEdgeOutOfBounds) == 0 &&
                        commandInBounds(cmd, params);
    row.cmd_clamped = cmd.edge_flags != kEdgeNone;
    row.fallback = cmd.source != CommandSource::kPampc;
    // the point of interest the controller is asked to keep in view, seen by the TRUE camera
    row.poi_exists = metric_poi_exists;
    row.poi_meas_stamp_s = static_cast<double>(pois.latest.stamp_s);
    row.poi_meas_w_m = pois.latest.position_w.template cast<double>();
    row.poi_meas_v_m_s = pois.latest.velocity_w.template cast<double>();
    row.poi_meas_valid = pois.latest.valid;
    row.cmd_edge_flags = cmd.edge_flags;
    row.disturbance_w_m_s2 = flight->controller().disturbanceAccelerationW().template cast<double>();
    row.disturbance_thrust_scale = static_cast<double>(flight->controller().disturbanceThrustScale());
    row.poi_w_m = metric_poi;
    const CameraPose pose = camera.pose(x);
    row.cam_axis_w = pose.r_w_c.col(2);
    if (metric_poi_exists) {
      const Projection pr = camera.project(x, metric_poi);
      row.poi_u_px = pr.u_px;
      row.poi_v_px = pr.v_px;
      row.poi_depth_m = pr.depth_m;
      row.poi_visible = pr.in_image;
      row.poi_reprojection_px = std::hypot(pr.u_px - sc.camera.cx, pr.v_px - sc.camera.cy);
      if (have_prev_state && pr.in_image) {
        // image speed of this point from the camera's motion (not from the centroid's jumps)
        const Projection pp = camera.project(prev_state, metric_poi);
        if (pp.in_front) {
          row.poi_image_speed_px_s = std::hypot(pr.u_px - pp.u_px, pr.v_px - pp.v_px) / ctrl_dt;
          row.poi_speed_valid = true;
        }
      }
    }
    prev_state = x;
    have_prev_state = true;
    row.tracked_features = static_cast<int>(frame.tracked.size());
    row.landmarks_tracked = static_cast<int>(frame.clusters.size());
    row.landmarks_total = landmarks_with_features;
    row.vio_drift_m = vio.drift_m().norm();
    if (!log.records.empty()) {
      const auto& rec = log.records.back();
      row.feedback_us = rec.feedback_us;
      row.prepare_us = rec.prepare_us;
      row.total_us = rec.total_us;
      row.init_tick = (rec.flags & hal::kLogFlagControllerInitTick) != 0;
    }
    for (int i = 0; i < 4; ++i) row.motor_n[i] = world.motorThrusts()[i];
    result.rows.push_back(row);
  };

  long k = 0;
  for (; k <= steps; ++k) {
    const double t = k * dt;
    // actuator / environment faults
    for (int m = 0; m < 4; ++m) world.setMotorFactor(m, 1.0);
    Eigen::Vector3d extra_wind = Eigen::Vector3d::Zero();
    for (const auto& f : sc.faults) {
      if (!f.activeAt(t)) continue;
      if (f.type == FaultType::kMotorWeak) world.setMotorFactor(f.motor, f.factor);
      if (f.type == FaultType::kGust) extra_wind += f.magnitude_m_s * f.direction;
    }
    world.setExtraWind(extra_wind);

    const TrueState x = world.state();
    if (k % ctrl_div == 0) {
      // --- sensing at the tick
      frame = anyActive(sc, FaultType::kFeaturesLost, t) ? CameraFrame{} : camera.observe(x, world);
      vio.update(t, static_cast<int>(frame.tracked.size()), ctrl_dt);
      if (vio.lost()) {
        lost = true;
        break;
      }
      for (std::size_t i = 0; i < sc.faults.size(); ++i) {
        const FaultSpec& f = sc.faults[i];
        const bool jump = f.type == FaultType::kEstimateJump || f.type == FaultType::kVioReset;
        if (jump && f.activeAt(t) && !est_jump_done[i]) {
          vio.addJump(f.magnitude_m * f.direction);
          if (f.type == FaultType::kVioReset) ++vio_reset_counter;  // announced, as ODOMETRY does
          est_jump_done[i] = 1;
        }
      }
      if (!anyActive(sc, FaultType::kEstimateStale, t)) {
        const VioEstimate ve = vio.estimate(t);
        StateEstimate<S> e;
        e.stamp_s = static_cast<S>(ve.stamp_s);
        e.x.template segment<3>(sx::kPos) = ve.p_m.cast<S>();
        e.x.template segment<4>(sx::kQuat) = Eigen::Vector4d(ve.q.w(), ve.q.x(), ve.q.y(), ve.q.z()).cast<S>();
        e.x.template segment<3>(sx::kVel) = ve.v_m_s.cast<S>();
        e.bodyrate_rad_s = ve.w_b_rad_s.cast<S>();
        e.valid = ve.valid;
        e.reset_counter = vio_reset_counter;
        if (anyActive(sc, FaultType::kEstimateNan, t)) e.x.setConstant(static_cast<S>(kNan));
        estimates.latest = e;
      }
      // the point of interest, in the estimator's (drifting) frame like the features it tracks
      PoiMeasurement<S> poi;
      poi.stamp_s = static_cast<S>(t);
      switch (sc.poi.type) {
        case PoiType::kFeatureCentroid:
          metric_poi_exists = frame.has_centroid;
          metric_poi = frame.centroid_w;
          break;
        case PoiType::kFixed:
          metric_poi_exists = true;
          metric_poi = sc.poi.position_m;
          break;
        case PoiType::kMoving:
          metric_poi_exists = true;
          metric_poi = sc.poi.position_m + t * sc.poi.velocity_m_s;
          poi.velocity_w = sc.poi.velocity_m_s.cast<S>();
          break;
      }
      poi.valid = metric_poi_exists;
      poi.position_w = (metric_poi + vio.drift_m()).cast<S>();
      if (sc.poi.clusters > 1 && sc.poi.type == PoiType::kFeatureCentroid) {
        // the features by landmark, heaviest first, weighted by their share of the features
        const int n = std::min<int>(static_cast<int>(frame.clusters.size()), PoiMeasurement<S>::kClustersMax);
        poi.cluster_count = n;
        for (int c = 0; c < n; ++c) {
          const FeatureCluster& fc = frame.clusters[c];
          poi.cluster_position_w[c] = (fc.centroid_w + vio.drift_m()).cast<S>();
          poi.cluster_weight[c] = static_cast<S>(static_cast<double>(fc.features) / frame.tracked.size());
        }
      }
      poi.tracked_features = static_cast<std::uint16_t>(std::min<std::size_t>(frame.tracked.size(), 65535));
      if (anyActive(sc, FaultType::kPoiBehindCamera, t)) {
        const CameraPose pose = camera.pose(x);
        poi.position_w = (pose.p_w_m - 1.5 * pose.r_w_c.col(2)).cast<S>();
        poi.valid = true;
        poi.cluster_count = 0;  // the faulty point is all there is, with clusters too
      }
      pois.latest = poi;
      // --- the mission and its faults
      if (mission.isHover() && !goal_sent && t >= sc.reference.start_s) {
        const ReferencePoint r = mission.at(t);
        (void)sendHover(r.p_m, r.free_heading ? start_yaw : r.yaw_rad, r.free_heading);
        goal_sent = true;
      }
      const FaultSpec* rf = nullptr;
      const bool ref_nan = anyActive(sc, FaultType::kReferenceNan, t, &rf);
      const bool ref_jump = anyActive(sc, FaultType::kReferenceJump, t, &rf);
      if (ref_nan) {
        // refused by the firmware (non-finite input); the old reference stays in force
        if (mission.isHover()) {
          (void)sendHover(Eigen::Vector3d::Constant(kNan), kNan, false);
        } else {
          (void)sendTrajectory(Eigen::Vector3d::Constant(kNan));
        }
      } else if (ref_jump != ref_fault_active) {
        const Eigen::Vector3d off = ref_jump ? Eigen::Vector3d(rf->magnitude_m * rf->direction) : Eigen::Vector3d::Zero();
        if (mission.isHover()) {
          const ReferencePoint r = mission.at(t);
          (void)sendHover((goal_sent ? sc.reference.position_m : sc.start.position_m) + off,
                          r.free_heading ? start_yaw : r.yaw_rad, r.free_heading);
        } else {
          (void)sendTrajectory(off);
        }
        ref_fault_active = ref_jump;
      }
      // --- compute: now, or stretched by a compute_delay fault (the command leaves late)
      const FaultSpec* cd = nullptr;
      if (pending_step >= 0) {
        // the loop is still busy with a delayed tick: this tick is missed
      } else if (anyActive(sc, FaultType::kComputeDelay, t, &cd) && cd->delay_ms > 0) {
        pending_step = k + std::max(1L, std::lround(cd->delay_ms * 1e-3 / dt));
        pending_t = t;
      } else {
        controlTick(t);
      }
    }
    if (k == pending_step) {
      controlTick(pending_t);
      if ((k - std::lround(pending_t / dt)) * dt > kBoardBudget_s) flight->reportOverrun();
      pending_step = -1;
    }
    if (actuation_delay_s > 0 && commands.count != commands_queued) {  // sent at this step
      command_queue.emplace_back(t + actuation_delay_s, commands.last);
      commands_queued = commands.count;
    }
    if (k % rate_div == 0) {
      hal::GyroSample<S> g;
      g.stamp_s = static_cast<S>(t);
      g.rate_rad_s = vio.gyro(x).cast<S>();
      g.valid = true;
      gyro.latest = g;
      if (actuation_delay_s > 0) {
        while (!command_queue.empty() && command_queue.front().first <= t + 1e-9) {
          delayed_command = command_queue.front().second;
          command_queue.pop_front();
        }
        motors.last = flight->rateLoop().update(delayed_command, g.rate_rad_s, static_cast<S>(rate_dt));
        motors.last.stamp_s = static_cast<S>(t);
        ++motors.count;
      } else {
        flight->rateTick(static_cast<S>(t), static_cast<S>(rate_dt));
      }
      std::array<double, 4> th{};
      for (int i = 0; i < 4; ++i) th[i] = static_cast<double>(motors.last.thrust_n[i]);
      if (motors.count > 0) world.setMotorCommands(th);
    }
    if (k == steps) break;
    if (!world.step()) {
      crashed = true;
      break;
    }
    vio.recordTruth(world.state());

    if (opt.progress && (k % 1000) == 0) {
      const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - wall0).count();
      if (wall - last_progress_wall > 1.0) {
        std::fprintf(stderr, "\r  %s  t = %5.1f / %.1f s  (%.1fx real time)   ", opt.label.c_str(), t,
                     sc.duration_s, t / std::max(wall, 1e-9));
        last_progress_wall = wall;
        progress_printed = true;
      }
    }
  }
  const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - wall0).count();
  if (progress_printed) std::fprintf(stderr, "\n");

  const Summary stats = summarise(result.rows);
  const std::string name = sum.scenario;
  sum = stats;
  sum.scenario = name;
  sum.perception = (opt.mode == PerceptionMode::kOn);
  sum.mode = toString(opt.mode);
  sum.scalar = sizeof(S) == sizeof(float) ? "float" : "double";
  sum.duration_s = sc.duration_s;
  sum.crashed = crashed;
  sum.estimator_lost = lost;
  sum.completed = !crashed && !lost;
  sum.sim_time_s = std::min(k, steps) * dt;
  sum.end_reason = crashed ? "crash" : lost ? "estimator_lost" : "completed";
  sum.wall_time_s = wall;
  sum.image_width = sc.camera.width;
  sum.image_height = sc.camera.height;
  sum.real_time_factor = sum.sim_time_s / std::max(wall, 1e-9);
  for (const TickRow& r : result.rows)
    if (!r.init_tick && r.total_us > kBoardBudget_s * 1e6) ++sum.ticks_over_budget;
  const auto& c = flight->counters();
  sum.controller_initialised = flight->controllerInitialised();
  sum.controller_init_failures = static_cast<int>(c.init_failures);
  sum.controller_init_status = sum.controller_initialised ? "ok" : init_status;
  if (c.commands_replaced > 0) sum.commands_non_finite += static_cast<int>(c.commands_replaced);
  const ControllerCounters& cc = flight->controller().counters();
  sum.output_clamped_ticks = static_cast<int>(cc.output_clamped);
  sum.reinitialisations = static_cast<int>(cc.reinitialisations);
  sum.estimator_resets = static_cast<int>(cc.estimator_resets);
  return result;
}


// the K = 2 controller of poi.clusters = 2 (compiled in sil_runner_clusters.cpp)
using ClusterController = PampcController<S, kDefaultHorizonCapacity, 2>;
extern template RunResult fly<ClusterController>(const Scenario&, const RunOptions&);

}  // namespace flight
}  // namespace sim
}  // namespace pampc
