// mavlink_fake_vehicle: the estimator + flight controller side of the loopback test, a separate
// process on 127.0.0.1. It integrates the quadrotor model (firmware/model/quadrotor_dynamics.hpp,
// RK4 at 1 kHz) with the thrust and body rates it receives in SET_ATTITUDE_TARGET (as PX4 reads
// them: attitude ignored, rates FRD, thrust normalised by the hover thrust; the body rates are
// tracked with a first-order lag, as a rate controller would), and streams the state as ODOMETRY
// (NED / FRD) at 100 Hz, with a fixed point of interest as PAMPC_POI.
//
// Before the first setpoint the vehicle holds its start state (PX4 holding position before the
// switch to offboard). No setpoint for --loss-timeout-s (PX4's COM_OF_LOSS_T): "offboard lost",
// the vehicle then holds its state (the failsafe), and the time is reported.
// SIGUSR1 stops the ODOMETRY / POI stream (the estimator dies); setpoints are still received and
// timed. SIGTERM (or --duration-s) ends the run and writes the report (key=value lines).
//
// With --px4-modes 1 it also plays PX4's mode logic as the operator modes see it (issue 13):
// HEARTBEAT at 2 Hz with PX4's armed flag and main mode; disarmed in Position mode at the start
// (holding its state); at --engage-at-s the pilot arms and switches to Offboard, which PX4
// accepts only while setpoints stream (else it retries every 0.5 s); offboard lost after
// --loss-timeout-s without a setpoint: back to Position (hold); on the ground out of offboard
// for 1 s: disarmed (PX4's land detector). --ground 1 puts a ground at z = 0 (ENU up): the
// vehicle cannot sink below it, and stops and levels on contact.
//
// Its clock (issue 12): time_usec of ODOMETRY / PAMPC_POI and TIMESYNC's tc1 are on the
// vehicle's own clock, CLOCK_MONOTONIC + --clock-offset-s (without it: the time since its start,
// as PX4's boot time). --latency-s L sends, each 10 ms, the state of L ago (rounded to 10 ms)
// stamped with the time it was valid: an estimator's latency. With --timesync 1 (the default) it
// answers the board's TIMESYNC requests as PX4 does (tc1 = its clock in ns, ts1 echoed, addressed
// to the requester) and asks the board itself at 1 Hz; the report counts both.
//
//   mavlink_fake_vehicle --app-port P --report FILE [--start x,y,z] [--poi x,y,z]
//                        [--hover-thrust T] [--loss-timeout-s S] [--duration-s S]
//                        [--px4-modes 0|1] [--engage-at-s S] [--ground 0|1]
//                        [--clock-offset-s S] [--latency-s S] [--timesync 0|1]
// (--poi none: no PAMPC_POI at all)
#include <arpa/inet.h>
#include <netinet/in.h>
#include <sys/socket.h>
#include <unistd.h>

#include <csignal>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <ctime>

#include "firmware/model/quadrotor_dynamics.hpp"
#include "firmware/model/quaternion.hpp"
#include "firmware/model/rk4_step.hpp"
#include "hal/linux/mavlink/frame.hpp"
#include "hal/linux/mavlink/px4_adapter.hpp"

using namespace pampc;
using namespace pampc::mavlink;

namespace {

volatile std::sig_atomic_t g_stop = 0;
volatile std::sig_atomic_t g_estimator_dead = 0;
void onTerm(int) { g_stop = 1; }
void onUsr1(int) { g_estimator_dead = 1; }

std::int64_t rawNowNs() {
  timespec ts{};
  clock_gettime(CLOCK_MONOTONIC, &ts);
  return static_cast<std::int64_t>(ts.tv_sec) * 1000000000LL + ts.tv_nsec;
}
double nowS() { return double(rawNowNs()) * 1e-9; }

bool parseVec3(const char* s, Vec3<double>& v) {
  return std::sscanf(s, "%lf,%lf,%lf", &v[0], &v[1], &v[2]) == 3;
}

using Dyn = QuadrotorDynamics<double>;

Dyn::State rk4(const Dyn& f, const Dyn::State& x, const Dyn::Input& u, double h) {
  Dyn::State y = x;
  rk4Step([&](double, const Dyn::State& z, Dyn::State& zdot) { f.evaluate(z, u, zdot); }, h, y);
  Vec4<double> q = y.segment<4>(sx::kQuat);
  if (quat::normalise(q)) y.segment<4>(sx::kQuat) = q;
  return y;
}

}  // namespace

int main(int argc, char** argv) {
  int app_port = -1;
  const char* report_path = nullptr;
  Vec3<double> start(0.0, 0.0, 1.0), poi_w(1.0, 0.0, 0.0);
  double hover_thrust = 0.5, loss_timeout_s = 1.0, duration_s = 60.0, engage_at_s = 1.0;
  bool px4_modes = false, ground = false, send_poi = true, timesync = true;
  double clock_offset_s = NAN, latency_s = 0.0;
  for (int i = 1; i + 1 < argc; i += 2) {
    const char* k = argv[i];
    const char* v = argv[i + 1];
    bool ok = true;
    if (!std::strcmp(k, "--app-port")) app_port = std::atoi(v);
    else if (!std::strcmp(k, "--report")) report_path = v;
    else if (!std::strcmp(k, "--start")) ok = parseVec3(v, start);
    else if (!std::strcmp(k, "--poi")) ok = !std::strcmp(v, "none") ? (send_poi = false, true) : parseVec3(v, poi_w);
    else if (!std::strcmp(k, "--hover-thrust")) hover_thrust = std::atof(v);
    else if (!std::strcmp(k, "--loss-timeout-s")) loss_timeout_s = std::atof(v);
    else if (!std::strcmp(k, "--duration-s")) duration_s = std::atof(v);
    else if (!std::strcmp(k, "--px4-modes")) px4_modes = std::atoi(v) != 0;
    else if (!std::strcmp(k, "--engage-at-s")) engage_at_s = std::atof(v);
    else if (!std::strcmp(k, "--ground")) ground = std::atoi(v) != 0;
    else if (!std::strcmp(k, "--clock-offset-s")) clock_offset_s = std::atof(v);
    else if (!std::strcmp(k, "--latency-s")) latency_s = std::atof(v);
    else if (!std::strcmp(k, "--timesync")) timesync = std::atoi(v) != 0;
    else ok = false;
    if (!ok) {
      std::fprintf(stderr, "fake_vehicle: bad argument %s %s\n", k, v);
      return 2;
    }
  }
  if (app_port <= 0 || report_path == nullptr) {
    std::fprintf(stderr, "usage: mavlink_fake_vehicle --app-port P --report FILE [...]\n");
    return 2;
  }
  std::signal(SIGTERM, onTerm);
  std::signal(SIGINT, onTerm);
  std::signal(SIGUSR1, onUsr1);

  const int fd = ::socket(AF_INET, SOCK_DGRAM | SOCK_NONBLOCK, 0);
  sockaddr_in local{};
  local.sin_family = AF_INET;
  local.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  if (fd < 0 || ::bind(fd, reinterpret_cast<sockaddr*>(&local), sizeof local) != 0) {
    std::perror("fake_vehicle: socket");
    return 1;
  }
  sockaddr_in app{};
  app.sin_family = AF_INET;
  app.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  app.sin_port = htons(static_cast<std::uint16_t>(app_port));

  Dyn dyn;
  Dyn::State x = Dyn::State::Zero();
  x.segment<3>(sx::kPos) = start;
  x[sx::kQuat] = 1.0;
  Vec3<double> rate_flu = Vec3<double>::Zero();  // actual body rate (lagged)
  RateCommand<double> cmd;
  cmd.thrust_m_s2 = dyn.gravity_m_s2;
  Px4ThrustMap<double> map;
  map.hover_thrust_normalised = hover_thrust;
  const double rate_tau_s = 0.02;

  Encoder enc(1, 1);  // the vehicle's system / autopilot component
  Parser parser;
  const double t0 = nowS();
  // The vehicle's clock (ns): CLOCK_MONOTONIC + offset; by default its time since the start.
  const std::int64_t clock_offset_ns = std::isnan(clock_offset_s)
                                           ? -static_cast<std::int64_t>(t0 * 1e9)
                                           : static_cast<std::int64_t>(std::llround(clock_offset_s * 1e9));
  const auto vehicleNowNs = [&] { return rawNowNs() + clock_offset_ns; };
  // The last kHistory 100 Hz states, for --latency-s.
  constexpr int kHistory = 64;
  struct Past { Dyn::State x; Vec3<double> rate; std::int64_t t_ns; };
  static Past history[kHistory];
  const int latency_steps = static_cast<int>(std::lround(latency_s * 100.0));
  if (latency_steps < 0 || latency_steps >= kHistory) {
    std::fprintf(stderr, "fake_vehicle: --latency-s must lie in [0, %.2f]\n", (kHistory - 1) / 100.0);
    return 2;
  }
  long send_count = 0, timesync_answered = 0, timesync_answers_in = 0, timesync_requests_out = 0;
  std::int64_t timesync_pending_ts1 = 0;
  double t_next_timesync = 0.5;
  double t_first_sp = -1, t_last_sp = -1, t_estimator_dead = -1, t_offboard_lost = -1;
  long setpoints = 0, heartbeats = 0, odometry_sent = 0, bad_setpoints = 0;
  bool offboard = false;
  bool armed = !px4_modes;  // without the mode logic: armed, offboard at the first setpoint
  double t_engaged = -1, t_disarmed = -1, t_next_engage_try = engage_at_s, t_next_mode_hb = 0;
  double on_ground_out_of_offboard_s = 0;
  long mode_heartbeats = 0;
  double max_speed_after_first = 0.0;
  Vec3<double> p_at_estimator_dead = Vec3<double>::Constant(NAN);
  Vec3<double> v_at_estimator_dead = Vec3<double>::Constant(NAN);

  const double h = 0.001;
  timespec next{};
  clock_gettime(CLOCK_MONOTONIC, &next);
  for (long step = 0; !g_stop; ++step) {
    const double t = nowS() - t0;
    if (t > duration_s) break;
    // Receive setpoints.
    std::uint8_t buf[2048];
    for (;;) {
      const ssize_t n = ::recv(fd, buf, sizeof buf, 0);
      if (n <= 0) break;
      parser.parse(buf, std::size_t(n), [&](const Frame& f) {
        SetAttitudeTarget sp;
        Heartbeat hb;
        Timesync ts;
        if (timesync && decode(f, ts)) {
          if (ts.tc1 == 0) {  // the board asks: answer at once, as PX4's MavlinkTimesync does
            Timesync answer;
            answer.tc1 = vehicleNowNs();
            answer.ts1 = ts.ts1;
            answer.target_system = f.sysid;
            answer.target_component = f.compid;
            std::uint8_t out[kMaxFrameLength];
            const std::size_t len = enc.encode(answer, out, sizeof out);
            if (::sendto(fd, out, len, 0, reinterpret_cast<sockaddr*>(&app), sizeof app) == ssize_t(len)) ++timesync_answered;
          } else if (ts.ts1 == timesync_pending_ts1 && ts.target_system == 1 && ts.target_component == 1) {
            ++timesync_answers_in;  // the board answered our own request
            timesync_pending_ts1 = 0;
          }
        } else if (decode(f, sp)) {
          RateCommand<double> c;
          if (attitudeTargetToRateCommand(sp, map, t, c) == Status::kOk) {
            cmd = c;
            ++setpoints;
            if (t_first_sp < 0) t_first_sp = t;
            t_last_sp = t;
            if (!px4_modes && t_offboard_lost < 0) offboard = true;
          } else {
            ++bad_setpoints;
          }
        } else if (decode(f, hb)) {
          ++heartbeats;
        }
      });
    }
    if (offboard && t - t_last_sp > loss_timeout_s) {  // PX4: COM_OF_LOSS_T
      offboard = false;
      t_offboard_lost = t;
    }
    const bool streaming = t_last_sp >= 0 && t - t_last_sp < 0.5;
    if (px4_modes && t_engaged < 0 && t >= t_next_engage_try) {  // the pilot: arm, Offboard
      if (streaming) {
        armed = true;
        offboard = true;
        t_engaged = t;
      } else {
        t_next_engage_try = t + 0.5;  // PX4 refuses Offboard without a setpoint stream
      }
    }
    const bool on_ground = ground && x[sx::kPos + 2] <= 0.0;
    on_ground_out_of_offboard_s = (px4_modes && armed && !offboard && on_ground) ? on_ground_out_of_offboard_s + h : 0.0;
    if (on_ground_out_of_offboard_s >= 1.0) {  // PX4's land detector
      armed = false;
      t_disarmed = t;
    }
    if (px4_modes && t >= t_next_mode_hb) {
      std::uint8_t out[kMaxFrameLength];
      const std::size_t len = enc.encode(px4Heartbeat(armed, offboard), out, sizeof out);
      if (::sendto(fd, out, len, 0, reinterpret_cast<sockaddr*>(&app), sizeof app) == ssize_t(len)) ++mode_heartbeats;
      t_next_mode_hb = t + 0.5;
    }
    if (g_estimator_dead && t_estimator_dead < 0) {
      t_estimator_dead = t;
      p_at_estimator_dead = x.segment<3>(sx::kPos);
      v_at_estimator_dead = x.segment<3>(sx::kVel);
    }

    // Integrate: offboard -> the commands; otherwise hold (before offboard / failsafe).
    if (offboard) {
      rate_flu += (h / rate_tau_s) * (cmd.bodyrate_rad_s - rate_flu);
      Dyn::Input u;
      u << cmd.thrust_m_s2, rate_flu;
      x = rk4(dyn, x, u, h);
      if (ground && x[sx::kPos + 2] <= 0.0 && x[sx::kVel + 2] <= 0.0) {  // contact: stop, level
        x[sx::kPos + 2] = 0.0;
        x.segment<3>(sx::kVel).setZero();
        const Vec4<double> q = x.segment<4>(sx::kQuat);
        const double yaw = std::atan2(2.0 * (q[0] * q[3] + q[1] * q[2]), 1.0 - 2.0 * (q[2] * q[2] + q[3] * q[3]));
        x.segment<4>(sx::kQuat) = quat::fromYaw(yaw);
        rate_flu.setZero();
      }
      max_speed_after_first = std::fmax(max_speed_after_first, x.segment<3>(sx::kVel).norm());
    }

    if (timesync && t >= t_next_timesync) {  // PX4 asks its companions too (1 Hz)
      Timesync request;
      request.ts1 = vehicleNowNs();
      timesync_pending_ts1 = request.ts1;
      std::uint8_t out[kMaxFrameLength];
      const std::size_t len = enc.encode(request, out, sizeof out);
      if (::sendto(fd, out, len, 0, reinterpret_cast<sockaddr*>(&app), sizeof app) == ssize_t(len)) ++timesync_requests_out;
      t_next_timesync = t + 1.0;
    }

    // 100 Hz: ODOMETRY + PAMPC_POI, unless the estimator is dead; the state of latency_s ago,
    // stamped with the time it was valid on the vehicle's clock.
    if (step % 10 == 0) history[send_count % kHistory] = Past{x, rate_flu, vehicleNowNs()};
    if (step % 10 == 0 && !g_estimator_dead && send_count >= latency_steps) {
      const Past& past = history[(send_count - latency_steps) % kHistory];
      StateEstimate<double> est;
      est.x = past.x;
      est.bodyrate_rad_s = past.rate;
      est.valid = true;
      const auto usec = static_cast<std::uint64_t>(past.t_ns / 1000);
      std::uint8_t out[kMaxFrameLength * 2];
      std::size_t len = enc.encode(estimateToOdometry(est, usec), out, sizeof out);
      PoiMeasurement<double> poi;
      poi.position_w = poi_w;
      poi.tracked_features = 40;
      poi.valid = true;
      if (send_poi) len += enc.encode(measurementToPoi(poi, usec), out + len, sizeof out - len);
      if (::sendto(fd, out, len, 0, reinterpret_cast<sockaddr*>(&app), sizeof app) == ssize_t(len)) ++odometry_sent;
    }

    if (step % 10 == 0) ++send_count;
    next.tv_nsec += 1000000;
    if (next.tv_nsec >= 1000000000) {
      next.tv_nsec -= 1000000000;
      ++next.tv_sec;
    }
    clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME, &next, nullptr);
  }

  std::FILE* r = std::fopen(report_path, "w");
  if (!r) return 1;
  const Vec3<double> tilt_axis = quat::rotate(Vec4<double>(x.segment<4>(sx::kQuat)), Vec3<double>(0, 0, 1));
  std::fprintf(r, "position_m=%.6f,%.6f,%.6f\n", x[0], x[1], x[2]);
  std::fprintf(r, "velocity_m_s=%.6f,%.6f,%.6f\n", x[7], x[8], x[9]);
  std::fprintf(r, "tilt_deg=%.4f\n", std::acos(std::fmin(1.0, tilt_axis[2])) * 180.0 / M_PI);
  std::fprintf(r, "setpoints=%ld\nbad_setpoints=%ld\nheartbeats=%ld\nodometry_sent=%ld\n", setpoints,
               bad_setpoints, heartbeats, odometry_sent);
  std::fprintf(r, "t_first_setpoint_s=%.6f\nt_last_setpoint_s=%.6f\n", t_first_sp, t_last_sp);
  std::fprintf(r, "t_estimator_dead_s=%.6f\nt_offboard_lost_s=%.6f\n", t_estimator_dead, t_offboard_lost);
  std::fprintf(r, "max_speed_m_s=%.6f\n", max_speed_after_first);
  std::fprintf(r, "armed=%d\noffboard=%d\nt_engaged_s=%.6f\nt_disarmed_s=%.6f\nmode_heartbeats=%ld\n",
               int(armed), int(offboard), t_engaged, t_disarmed, mode_heartbeats);
  std::fprintf(r, "timesync_answered=%ld\ntimesync_requests_out=%ld\ntimesync_answers_in=%ld\n",
               timesync_answered, timesync_requests_out, timesync_answers_in);
  std::fprintf(r, "position_at_estimator_dead_m=%.6f,%.6f,%.6f\n", p_at_estimator_dead[0],
               p_at_estimator_dead[1], p_at_estimator_dead[2]);
  std::fprintf(r, "velocity_at_estimator_dead_m_s=%.6f,%.6f,%.6f\n", v_at_estimator_dead[0],
               v_at_estimator_dead[1], v_at_estimator_dead[2]);
  std::fclose(r);
  ::close(fd);
  return 0;
}
