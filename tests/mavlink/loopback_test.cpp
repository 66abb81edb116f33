// End-to-end loopback: the firmware app (FlightApp with the real PAMPC controller) on the linux
// HAL's real-time loop, closing the loop through UDP on 127.0.0.1 with a separate process
// (mavlink_fake_vehicle) that plays estimator + flight controller: it integrates the quadrotor
// model with the SET_ATTITUDE_TARGET it receives and streams ODOMETRY at 100 Hz.
// Then the estimator stream is stopped (SIGUSR1 to that process): the app must fall back at
// once and the setpoint stream must stop within command_timeout_s, seen from both sides.
// The same flight once more with a hostile neighbour on the link from 2.5 s to 5.5 s: an
// independent client (tests/mavlink/flood.js, node-mavlink) sends forged ODOMETRY of another
// system, a ground station's HEARTBEAT, truncated frames and random bytes at 2000 datagrams/s.
// About 9 s of wall-clock time per flight.
#include <gtest/gtest.h>

#include <fcntl.h>
#include <signal.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <climits>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <map>
#include <memory>
#include <set>
#include <sstream>
#include <string>

#include "firmware/app/flight_app_types.hpp"
#include "hal/linux/mavlink/udp_board_io.hpp"
#include "hal/linux/monotonic_clock.hpp"
#include "hal/linux/rt_loop.hpp"
#include "tests/support/sanitizer.hpp"

extern char** environ;

namespace pampc {
namespace {

#ifndef PAMPC_SCALAR
#define PAMPC_SCALAR double
#endif
using S = PAMPC_SCALAR;
namespace rt = hal::rt;

std::map<std::string, std::string> readReport(const std::string& path) {
  std::map<std::string, std::string> kv;
  std::ifstream in(path);
  std::string line;
  while (std::getline(in, line)) {
    const auto eq = line.find('=');
    if (eq != std::string::npos) kv[line.substr(0, eq)] = line.substr(eq + 1);
  }
  return kv;
}

Vec3<double> vec3(const std::string& s) {
  Vec3<double> v = Vec3<double>::Constant(NAN);
  std::sscanf(s.c_str(), "%lf,%lf,%lf", &v[0], &v[1], &v[2]);
  return v;
}

// What one loopback flight measured, on both sides of the link.
struct LoopbackFlight {
  bool ran = false;
  std::string failure;                 // set when the flight itself could not run
  Vec3<double> p_at_kill_m = Vec3<double>::Constant(NAN);   // truth (fake vehicle) at 6 s
  Vec3<double> v_at_kill_m_s = Vec3<double>::Constant(NAN);
  std::uint32_t pampc_ticks_before_kill = 0;
  long fc_setpoints = 0, fc_bad_setpoints = 0, fc_heartbeats = 0;
  double fallback_after_kill_s = -1;   // app side
  double stopped_after_kill_s = -1;    // app side: UdpBoardIo stopped streaming setpoints
  int non_pampc_ticks_after_fallback = 0;  // ticks in fallback for a lost estimate
  bool setpoints_after_stop = true;
  std::uint32_t commands_withheld = 0;
  double fc_last_setpoint_after_kill_s = -1;  // flight-controller side
  double fc_offboard_lost_after_last_setpoint_s = -1;
  double estimate_timeout_s = 0.1, command_timeout_s = 0.5;
  // the flood (flood flight only): what the client sent, what the link dropped, and the loop
  std::map<std::string, std::string> flood_sent;
  std::uint32_t frames_wrong_system = 0;
  int flood_ticks = 0, flood_pampc_ticks = 0;
  unsigned flood_fallback_reasons = 0;     // OR of the fallback reasons of the non-PAMPC ticks
  // Non-PAMPC ticks for a stale estimate (or the deadline) within 10 ticks of a loop overrun: the
  // host stalled the processes (2 shared cores), not the flood. Since issue 12 the estimate's
  // stamp is its time of validity, so after a stall it is seen as old as it is (up to ~100 ms
  // measured); stamped at reception it looked fresh.
  int flood_stall_ticks = 0;
  double flood_max_estimate_age_s = 0;     // tick time - the estimate's stamp
  std::int64_t flood_offset_min_ns = INT64_MAX, flood_offset_max_ns = INT64_MIN;  // TIMESYNC's
  double flood_max_estimate_error_m = -1;  // of the estimate the app was given, from (0, 0, 1)
  double flood_max_rate_rad_s = -1;        // of the commands sent
  unsigned long long overruns = 0;
};

constexpr int kFloodStartTick = 250, kFloodTicks = 300;  // 2.5 s to 5.5 s

// Starts the flood client (node, flood.js) against the board's port; its counts go to out_path.
pid_t startFlood(const std::string& port, const std::string& out_path) {
  posix_spawn_file_actions_t io;
  posix_spawn_file_actions_init(&io);
  posix_spawn_file_actions_addopen(&io, STDOUT_FILENO, out_path.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
  const std::string seconds = std::to_string(kFloodTicks / 100.0);
  const char* argv[] = {"node", PAMPC_FLOOD_JS, PAMPC_NPM_PREFIX, port.c_str(), seconds.c_str(), "2000", nullptr};
  pid_t pid = -1;
  if (posix_spawnp(&pid, "node", &io, nullptr, const_cast<char**>(argv), environ) != 0) pid = -1;
  posix_spawn_file_actions_destroy(&io);
  return pid;
}

// Flies once per test process (each ctest test is its own process: ~9 s each).
LoopbackFlight flyLoopback(bool flood);

const LoopbackFlight& flight() {
  static const LoopbackFlight f = flyLoopback(false);
  return f;
}

const LoopbackFlight& floodedFlight() {
  static const LoopbackFlight f = flyLoopback(true);
  return f;
}

LoopbackFlight flyLoopback(bool flood) {
  LoopbackFlight f;
  f.ran = true;
  rt::MonotonicClock clock;
  auto io = std::make_unique<mavlink::UdpBoardIo<S>>(clock);
  mavlink::UdpLinkParams<S> link;
  link.bind_address = "127.0.0.1";
  link.bind_port = 0;
  link.thrust_map.hover_thrust_normalised = S(0.5);
  link.estimate_timeout_s = f.estimate_timeout_s;
  link.command_timeout_s = f.command_timeout_s;
  if (io->open(link) != Status::kOk) {
    f.failure = "cannot open the UDP link";
    return f;
  }

  app::FlightAppHal<S> hal;
  hal.clock = &clock;
  hal.estimates = io.get();
  hal.pois = io.get();
  hal.commands = io.get();
  auto app = std::make_unique<app::FlightApp<S>>(hal);
  const char* why = nullptr;
  if (app->controller().configure(ControllerParams<S>(), &why) != Status::kOk) {
    f.failure = std::string("controller parameters refused: ") + (why ? why : "?");
    return f;
  }
  if (app->setHoverReference(Vec3<S>(S(0), S(0), S(1)), S(0), false) != Status::kOk) {
    f.failure = "hover reference refused";
    return f;
  }

  const std::string report = ::testing::TempDir() + "fake_vehicle_report_" + std::to_string(::getpid()) + ".txt";
  std::remove(report.c_str());
  const std::string port = std::to_string(io->boundPort());
  const char* argv[] = {PAMPC_FAKE_VEHICLE, "--app-port", port.c_str(), "--report", report.c_str(),
                        "--start", "0.6,-0.4,0.7", "--poi", "1,0,0", "--hover-thrust", "0.5",
                        "--loss-timeout-s", "1.0", "--duration-s", "30", nullptr};
  pid_t pid = -1;
  if (posix_spawn(&pid, PAMPC_FAKE_VEHICLE, nullptr, nullptr, const_cast<char**>(argv), environ) != 0) {
    f.failure = "cannot start " PAMPC_FAKE_VEHICLE;
    return f;
  }

  constexpr int kTicks = 900;      // 9 s at 100 Hz
  constexpr int kKillTick = 600;   // the estimator dies at 6 s
  rt::LoopConfig cfg;
  cfg.period_ns = 10000000;
  cfg.max_ticks = kTicks;
  rt::RealTimeLoop loop(clock, cfg);
  pid_t flood_pid = -1;
  const std::string flood_report = ::testing::TempDir() + "flood_report_" + std::to_string(::getpid()) + ".txt";
  const bool trace = std::getenv("PAMPC_LOOPBACK_TRACE") != nullptr;
  double t_kill = -1, t_fallback = -1, t_stopped = -1;
  std::uint32_t setpoints_at_stop = 0;
  int last_overrun_tick = -1000;
  const rt::LoopStats stats = loop.run([&](const rt::TickContext& ctx) {
    if (ctx.previous_overran) app->reportOverrun();
    if (ctx.previous_overran) last_overrun_tick = static_cast<int>(ctx.index);
    const double t = clock.now_s();
    app->controlTick(static_cast<S>(t));
    if (trace && ctx.index % 25 == 0) {
      const StateEstimate<S> e = io->latestEstimate();
      const RateCommand<S> c = app->lastCommand();
      std::printf("t=%.2f valid=%d p=(%.3f %.3f %.3f) src=%d reasons=0x%x c=%.3f w=(%.3f %.3f %.3f)\n",
                  double(ctx.index) * 0.01, int(e.valid), double(e.x[0]), double(e.x[1]), double(e.x[2]),
                  int(c.source), unsigned(c.fallback_reasons), double(c.thrust_m_s2),
                  double(c.bodyrate_rad_s[0]), double(c.bodyrate_rad_s[1]), double(c.bodyrate_rad_s[2]));
    }
    const int tick = static_cast<int>(ctx.index);
    if (flood && tick == kFloodStartTick) {
      flood_pid = startFlood(port, flood_report);
      if (flood_pid < 0) f.failure = "cannot start node " PAMPC_FLOOD_JS;
    }
    if (flood && tick >= kFloodStartTick && tick < kFloodStartTick + kFloodTicks) {
      ++f.flood_ticks;
      const RateCommand<S> c = app->lastCommand();
      const unsigned stall = kFallbackEstimateStale | kFallbackDeadlineOverrun;
      if (c.source == CommandSource::kPampc) {
        ++f.flood_pampc_ticks;
      } else if ((c.fallback_reasons & ~stall) == 0 && tick - last_overrun_tick <= 10) {
        ++f.flood_stall_ticks;
      } else {
        f.flood_fallback_reasons |= c.fallback_reasons;
      }
      const StateEstimate<S> e = io->latestEstimate();
      f.flood_max_estimate_age_s = std::fmax(f.flood_max_estimate_age_s, t - double(e.stamp_s));
      f.flood_offset_min_ns = std::min(f.flood_offset_min_ns, io->timeSync().offsetNs());
      f.flood_offset_max_ns = std::max(f.flood_offset_max_ns, io->timeSync().offsetNs());
      if (e.valid) {
        const double err = (e.x.template head<3>().template cast<double>() - Vec3<double>(0, 0, 1)).norm();
        f.flood_max_estimate_error_m = std::fmax(f.flood_max_estimate_error_m, err);
      }
      f.flood_max_rate_rad_s = std::fmax(f.flood_max_rate_rad_s, double(c.bodyrate_rad_s.norm()));
    }
    if (tick == kKillTick) {
      ::kill(pid, SIGUSR1);
      t_kill = t;
    }
    const bool pampc = app->lastCommand().source == CommandSource::kPampc;
    if (t_kill < 0) {
      if (pampc) ++f.pampc_ticks_before_kill;
      return;
    }
    // The fallback must be for the right reason: the estimate is stale / invalid.
    const std::uint16_t estimate_lost = kFallbackEstimateStale | kFallbackEstimateInvalid;
    const bool lost = !pampc && (app->lastCommand().fallback_reasons & estimate_lost) != 0;
    if (t_fallback < 0 && lost) t_fallback = t;
    if (t_fallback >= 0 && lost) ++f.non_pampc_ticks_after_fallback;
    if (t_stopped < 0 && !io->commanding()) {
      t_stopped = t;
      setpoints_at_stop = io->counters().setpoints_out;
    }
  });
  ::kill(pid, SIGTERM);
  if (flood_pid > 0) {
    int flood_status = 0;
    if (::waitpid(flood_pid, &flood_status, 0) != flood_pid || !WIFEXITED(flood_status) ||
        WEXITSTATUS(flood_status) != 0) {
      f.failure = "the flood client failed";
    }
    f.flood_sent = readReport(flood_report);
  }
  f.frames_wrong_system = io->counters().frames_wrong_system;
  f.overruns = static_cast<unsigned long long>(stats.overruns);
  int wstatus = 0;
  if (::waitpid(pid, &wstatus, 0) != pid || !WIFEXITED(wstatus) || WEXITSTATUS(wstatus) != 0) {
    f.failure = "the fake vehicle process failed";
    return f;
  }
  auto r = readReport(report);
  if (r.empty()) {
    f.failure = "no report from the fake vehicle";
    return f;
  }
  f.p_at_kill_m = vec3(r["position_at_estimator_dead_m"]);
  f.v_at_kill_m_s = vec3(r["velocity_at_estimator_dead_m_s"]);
  f.fc_setpoints = std::stol(r["setpoints"]);
  f.fc_bad_setpoints = std::stol(r["bad_setpoints"]);
  f.fc_heartbeats = std::stol(r["heartbeats"]);
  const double t_last_sp = std::stod(r["t_last_setpoint_s"]);
  const double t_dead_fc = std::stod(r["t_estimator_dead_s"]);
  const double t_lost = std::stod(r["t_offboard_lost_s"]);
  f.fallback_after_kill_s = t_fallback >= 0 ? t_fallback - t_kill : -1;
  f.stopped_after_kill_s = t_stopped >= 0 ? t_stopped - t_kill : -1;
  f.setpoints_after_stop = t_stopped < 0 || io->counters().setpoints_out != setpoints_at_stop;
  f.commands_withheld = io->counters().commands_withheld;
  f.fc_last_setpoint_after_kill_s = t_last_sp - t_dead_fc;
  f.fc_offboard_lost_after_last_setpoint_s = t_lost >= 0 ? t_lost - t_last_sp : -1;
  std::printf("loopback: p(6 s) = (%.3f, %.3f, %.3f) m, |v| = %.3f m/s; setpoints %ld, heartbeats %ld, "
              "bad %ld; fallback %.3f s and setpoints stopped %.3f s after the estimator died (app "
              "side); last setpoint %.3f s after it (FC side); offboard lost %.3f s after the last "
              "setpoint; loop overruns %llu, max tick %.2f ms\n",
              f.p_at_kill_m[0], f.p_at_kill_m[1], f.p_at_kill_m[2], f.v_at_kill_m_s.norm(), f.fc_setpoints,
              f.fc_heartbeats, f.fc_bad_setpoints, f.fallback_after_kill_s, f.stopped_after_kill_s,
              f.fc_last_setpoint_after_kill_s, f.fc_offboard_lost_after_last_setpoint_s,
              static_cast<unsigned long long>(stats.overruns), double(stats.max_tick_ns) * 1e-6);
  return f;
}

// Every flight here runs the 100 Hz loop in real time: the sanitized controller (~6 ms a tick at
// -O1) overran 25 times on a loaded machine and the tick-count check failed. The UDP paths are
// covered in that build by udp_board_io_test; the Release and armhf builds run these.
class MavlinkLoopback : public ::testing::Test {
 protected:
  void SetUp() override {
#if PAMPC_TEST_UNDER_ASAN
    GTEST_SKIP() << "real-time loop: too slow under the sanitizers";
#endif
  }
};

// These tests fly the real controller: if they fail, first check that the controller flies the
// same scenario in-process (start (0.6, -0.4, 0.7), hover (0, 0, 1), point of interest (1, 0, 0));
// at 23:50 UTC on 2026-12-12 it did not (initialise() returned not_positive_definite), at 00:05
// after the QP fix it did, and both tests passed.
TEST_F(MavlinkLoopback, AppFliesToTheHoverSetpointThroughUdp) {
  const LoopbackFlight& f = flight();
  ASSERT_TRUE(f.failure.empty()) << f.failure;
  // Truth from the other process, just before its estimator stream is stopped (6 s).
  EXPECT_LT((f.p_at_kill_m - Vec3<double>(0, 0, 1)).norm(), 0.1);
  EXPECT_LT(f.v_at_kill_m_s.norm(), 0.1);
  EXPECT_GT(f.pampc_ticks_before_kill, 500u);
  EXPECT_GT(f.fc_setpoints, 500);
  EXPECT_EQ(f.fc_bad_setpoints, 0);
  EXPECT_GE(f.fc_heartbeats, 6);  // ~1 Hz over 9 s
}

TEST_F(MavlinkLoopback, EstimatorLossMakesTheAppFallBackAndStopCommandingWithinItsTimeout) {
  const LoopbackFlight& f = flight();
  ASSERT_TRUE(f.failure.empty()) << f.failure;
  EXPECT_GT(f.fc_setpoints, 500);  // the loop was closed before the loss
  // Falls back, for a stale / invalid estimate, within the staleness timeouts (controller
  // 0.05 s, link 0.1 s) plus a few ticks...
  ASSERT_GE(f.fallback_after_kill_s, 0.0);
  EXPECT_LE(f.fallback_after_kill_s, f.estimate_timeout_s + 0.05);
  EXPECT_GT(f.non_pampc_ticks_after_fallback, 250);  // ... and stays there
  // Stops commanding after command_timeout_s (not before, not much later), sends nothing after.
  ASSERT_GE(f.stopped_after_kill_s, 0.0);
  EXPECT_GE(f.stopped_after_kill_s, f.command_timeout_s - 0.03);
  EXPECT_LE(f.stopped_after_kill_s, f.command_timeout_s + 0.1);  // a few late ticks on a loaded host
  EXPECT_FALSE(f.setpoints_after_stop);
  EXPECT_GT(f.commands_withheld, 200u);
  // Seen from the flight controller: the stream ended within the timeout, and (modelled) PX4
  // left offboard COM_OF_LOSS_T = 1 s after the last setpoint.
  EXPECT_LE(f.fc_last_setpoint_after_kill_s, f.command_timeout_s + 0.1);
  EXPECT_GT(f.fc_offboard_lost_after_last_setpoint_s, 0.99);
}

// Issue 15: an independent client on the same port, as a neighbour on the network could be.
// Nothing it sends may reach the controller or change what the vehicle does: the forged
// estimates are dropped and counted, setpoints keep going to the flight controller (not to the
// ground station that sent the last HEARTBEAT), and the loop keeps its rate.
TEST_F(MavlinkLoopback, AFloodFromAnIndependentClientChangesNeitherTheEstimateNorTheFlight) {
  const LoopbackFlight& f = floodedFlight();
  ASSERT_TRUE(f.failure.empty()) << f.failure;
  const long forged = std::stol(f.flood_sent.at("forged_odometry"));
  const long heartbeats = std::stol(f.flood_sent.at("gcs_heartbeats"));
  EXPECT_GT(forged, 1000);  // ~500/s for 3 s
  EXPECT_EQ(std::stol(f.flood_sent.at("send_errors")), 0);
  // every forged frame and every ground-station heartbeat that arrived was dropped for its
  // system id (a few may be lost in the kernel's buffer, none may get through)
  EXPECT_GE(f.frames_wrong_system, static_cast<std::uint32_t>(0.9 * double(forged + heartbeats)));
  // the estimate the app was given never moved towards the forged one (100 m away)
  ASSERT_GE(f.flood_max_estimate_error_m, 0.0);
  EXPECT_LT(f.flood_max_estimate_error_m, 0.15);
  EXPECT_LT(f.flood_max_rate_rad_s, 1.0);  // hover commands, not full-scale ones
  EXPECT_EQ(f.flood_ticks, kFloodTicks);
  // the loop kept its rate and its solver (ticks lost to a stall of the host are not the flood's)
  EXPECT_GE(f.flood_pampc_ticks + f.flood_stall_ticks, kFloodTicks - 3);
  // and the flight is the unflooded one: at the hover point when the estimator is stopped,
  // the flight controller got its setpoints
  EXPECT_LT((f.p_at_kill_m - Vec3<double>(0, 0, 1)).norm(), 0.1);
  EXPECT_LT(f.v_at_kill_m_s.norm(), 0.1);
  EXPECT_GT(f.fc_setpoints, 500);
  EXPECT_EQ(f.fc_bad_setpoints, 0);
  std::printf("flood: sent %ld forged ODOMETRY, %ld GCS HEARTBEAT, %s truncated, %s random; link "
              "dropped %u frames of other systems; max estimate error %.3f m, max commanded rate "
              "%.3f rad/s; %d of %d ticks PAMPC, %d after a stall of the host (others: reasons 0x%x); loop "
              "overruns %llu; estimate age "
              "max %.1f ms, clock offset spread %.3f ms\n",
              forged, heartbeats, f.flood_sent.at("truncated").c_str(), f.flood_sent.at("random").c_str(),
              f.frames_wrong_system, f.flood_max_estimate_error_m, f.flood_max_rate_rad_s,
              f.flood_pampc_ticks, f.flood_ticks, f.flood_stall_ticks, f.flood_fallback_reasons, f.overruns,
              f.flood_max_estimate_age_s * 1e3, double(f.flood_offset_max_ns - f.flood_offset_min_ns) * 1e-6);
}

// ---- the operator modes over MAVLink (issue 13) -------------------------------------------
// The board's app with its operator modes against the fake vehicle playing PX4's modes (it
// starts disarmed on the ground; the "pilot" arms and switches to Offboard at 1 s), and a ground
// station that sends a take-off at 2 s, a goal at 6 s, a circle around a point 0.6 m west of
// the goal at 12 s (0.6 m/s, heading along the path) and a landing at 20 s (29 s in all): our own codec in
// this process, or node-mavlink (tests/mavlink/gcs_script.js) in another.

constexpr int kOperatorTicks = 2900;
const Vec3<double> kGroundStart(0.6, -0.4, 0.0);  // ENU
const Vec3<double> kGoalEnu(1.6, 0.6, 1.5);       // the script's goal: NED (0.6, 1.6, -1.5)
const Vec3<double> kCircleCentreEnu(1.0, 0.6, 1.5);  // NED (0.6, 1.0, -1.5); radius 0.6 m: starts at the goal

// A ground station on our codec: HEARTBEAT at 1 Hz, the script's requests, and what comes back.
class OurGroundStation {
 public:
  explicit OurGroundStation(std::uint16_t board_port) : enc_(255, 190) {
    fd_ = ::socket(AF_INET, SOCK_DGRAM | SOCK_NONBLOCK, 0);
    sockaddr_in a{};
    a.sin_family = AF_INET;
    a.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
    ::bind(fd_, reinterpret_cast<sockaddr*>(&a), sizeof a);
    to_.sin_family = AF_INET;
    to_.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
    to_.sin_port = htons(board_port);
  }
  ~OurGroundStation() { ::close(fd_); }
  void tick(int tick) {  // 100 Hz
    if (tick % 100 == 0) send(mavlink::Heartbeat{});
    if (tick == 200) send(command(mavlink::kMavCmdNavTakeoff));
    if (tick == 600) {
      mavlink::HoverGoal<double> g;
      g.position_enu_m = kGoalEnu;
      g.yaw_enu_rad = 1.57079632679489661923;  // facing north: the circle's direction at its start
      g.hold_heading = true;
      mavlink::SetPositionTargetLocalNed t;
      (void)mavlink::hoverGoalToPositionTarget(g, 0, 1, 191, t);
      send(t);
    }
    if (tick == 1200) {
      mavlink::PampcTrajectory c;
      c.kind = mavlink::kTrajectoryKindCircle;
      c.x[0] = 0.6f;
      c.y[0] = 1.0f;
      c.z[0] = -1.5f;
      c.radius = 0.6f;
      c.laps = 1.0f;
      c.speed = 0.6f;
      c.yaw_mode = 1;  // along the path
      send(c);
    }
    if (tick == 2000) send(command(mavlink::kMavCmdNavLand));
    if (tick == 300) {
      mavlink::ParamRequestList l;
      l.target_component = 191;
      send(l);
    }
    if (tick == 550) {  // a set that changes the flight, and one that is refused
      send(paramSet("max_bodyrate_xy", 0.15f));
      send(paramSet("max_thrust", 1.0f));
    }
    receive();
  }
  std::map<std::string, std::string> report() const {
    std::map<std::string, std::string> r;
    r["ack_takeoff"] = std::to_string(ack_takeoff);
    r["ack_land"] = std::to_string(ack_land);
    r["status_texts"] = texts;
    r["param_values_distinct"] = std::to_string(param_indices.size());
    r["param_count"] = std::to_string(param_count);
    r["max_bodyrate_xy"] = std::to_string(max_bodyrate_xy);
    r["max_thrust"] = std::to_string(max_thrust);
    r["telemetry"] = std::to_string(telemetry);
    r["telemetry_with_plan"] = std::to_string(telemetry_with_plan);
    return r;
  }

 private:
  static mavlink::ParamSet paramSet(const char* id, float v) {
    mavlink::ParamSet m;
    m.target_system = 1;
    m.target_component = 191;
    (void)mavlink::setParamId(m.param_id, id);
    m.param_value = v;
    return m;
  }
  static mavlink::CommandLong command(std::uint16_t c) {
    mavlink::CommandLong m;
    m.command = c;
    m.target_system = 1;
    m.target_component = 191;
    return m;
  }
  template <class Msg>
  void send(const Msg& m) {
    std::uint8_t buf[mavlink::kMaxFrameLength];
    const std::size_t n = enc_.encode(m, buf, sizeof buf);
    ::sendto(fd_, buf, n, 0, reinterpret_cast<sockaddr*>(&to_), sizeof to_);
  }
  void receive() {
    std::uint8_t buf[2048];
    for (;;) {
      const ssize_t n = ::recv(fd_, buf, sizeof buf, 0);
      if (n <= 0) return;
      parser_.parse(buf, std::size_t(n), [&](const mavlink::Frame& f) {
        mavlink::CommandAck a;
        mavlink::StatusText t;
        mavlink::ParamValue v;
        mavlink::PampcTelemetry tm;
        if (mavlink::decode(f, tm)) {
          ++telemetry;
          if (tm.plan_points == mavlink::kTelemetryPlanPoints) {
            ++telemetry_with_plan;
            last_plan_z_ned = tm.z[mavlink::kTelemetryPlanPoints - 1];
          }
        } else if (mavlink::decode(f, v)) {
          param_indices.insert(v.param_index);
          param_count = v.param_count;
          if (mavlink::paramIdEquals(v.param_id, "max_bodyrate_xy")) max_bodyrate_xy = v.param_value;
          if (mavlink::paramIdEquals(v.param_id, "max_thrust")) max_thrust = v.param_value;
        } else if (mavlink::decode(f, a)) {
          if (a.command == mavlink::kMavCmdNavTakeoff) ack_takeoff = a.result;
          if (a.command == mavlink::kMavCmdNavLand) ack_land = a.result;
        } else if (mavlink::decode(f, t)) {
          texts += std::string(t.text, mavlink::statusTextLength(t));
          if (t.id == 0 || mavlink::statusTextLength(t) < mavlink::kStatusTextLength) texts += "|";
        }
      });
    }
  }
  int fd_ = -1;
  sockaddr_in to_{};
  mavlink::Encoder enc_;
  mavlink::Parser parser_;
  int ack_takeoff = -1, ack_land = -1;
  std::string texts;
  std::set<int> param_indices;
  int param_count = -1;
  float max_bodyrate_xy = NAN, max_thrust = NAN;
  int telemetry = 0, telemetry_with_plan = 0;
  float last_plan_z_ned = NAN;
};

pid_t startNodeGroundStation(std::uint16_t port, const std::string& out_path) {
  posix_spawn_file_actions_t io;
  posix_spawn_file_actions_init(&io);
  posix_spawn_file_actions_addopen(&io, STDOUT_FILENO, out_path.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
  const std::string p = std::to_string(port);
  const char* argv[] = {"node", PAMPC_GCS_JS, PAMPC_NPM_PREFIX, p.c_str(), nullptr};
  pid_t pid = -1;
  if (posix_spawnp(&pid, "node", &io, nullptr, const_cast<char**>(argv), environ) != 0) pid = -1;
  posix_spawn_file_actions_destroy(&io);
  return pid;
}

struct OperatorFlight {
  std::string failure;
  Vec3<double> p_engaged = Vec3<double>::Constant(NAN);   // at 1.9 s (engaged at ~1 s)
  Vec3<double> p_took_off = Vec3<double>::Constant(NAN);  // at 5.9 s
  Vec3<double> p_at_goal = Vec3<double>::Constant(NAN);   // at 11.9 s
  Vec3<double> p_after_circle = Vec3<double>::Constant(NAN);  // at 19.9 s
  OperatorMode mode_after_circle = OperatorMode::kStandby;
  double circle_max_radial_m = 0, circle_max_angle_rad = 0;  // while in the trajectory mode
  Vec3<double> p_end = Vec3<double>::Constant(NAN);       // the fake vehicle's truth at the end
  OperatorMode mode_at_engage = OperatorMode::kStandby, mode_at_takeoff = OperatorMode::kStandby,
               mode_at_goal = OperatorMode::kStandby, mode_end = OperatorMode::kStandby;
  std::map<std::string, std::string> gcs, vehicle;
  std::uint32_t requests = 0, refusals = 0, transitions = 0, setpoints_out = 0;
  std::uint32_t param_sets = 0, param_refusals = 0;
  double max_rate_xy_in_goal = 0;  // commanded, while flying the goal (after the set)
};

OperatorFlight flyOperatorLoopback(bool node_gcs) {
  OperatorFlight f;
  rt::MonotonicClock clock;
  auto io = std::make_unique<mavlink::UdpBoardIo<S>>(clock);
  mavlink::UdpLinkParams<S> link;
  link.bind_address = "127.0.0.1";
  link.bind_port = 0;
  link.thrust_map.hover_thrust_normalised = S(0.5);
  link.gcs_system = 255;
  if (io->open(link) != Status::kOk) {
    f.failure = "cannot open the UDP link";
    return f;
  }
  app::FlightAppHal<S> hal;
  hal.clock = &clock;
  hal.estimates = io.get();
  hal.pois = io.get();
  hal.commands = io.get();
  hal.operator_link = io.get();
  hal.param_link = io.get();
  hal.telemetry = io.get();
  auto app = std::make_unique<app::FlightApp<S>>(hal);
  const char* why = nullptr;
  ControllerParams<S> params;
  if (app->configure(params, &why) != Status::kOk ||
      app->configureOperatorModes(app::OperatorConfig<S>(), &why) != Status::kOk) {
    f.failure = std::string("refused: ") + (why ? why : "?");
    return f;
  }
  const std::string tag = std::to_string(::getpid()) + (node_gcs ? "_node" : "_ours");
  const std::string report = ::testing::TempDir() + "fake_vehicle_operator_" + tag + ".txt";
  const std::string gcs_out = ::testing::TempDir() + "gcs_" + tag + ".txt";
  std::remove(report.c_str());
  const std::string port = std::to_string(io->boundPort());
  // No point of interest: the modes are under test here (with one, the perception terms trade
  // position for the view by design: tests/app/operator_flight_test.cpp).
  const char* argv[] = {PAMPC_FAKE_VEHICLE, "--app-port", port.c_str(), "--report", report.c_str(),
                        "--start", "0.6,-0.4,0", "--poi", "none", "--hover-thrust", "0.5",
                        "--loss-timeout-s", "0.5", "--duration-s", "30", "--px4-modes", "1",
                        "--engage-at-s", "1.0", "--ground", "1", nullptr};
  pid_t pid = -1;
  if (posix_spawn(&pid, PAMPC_FAKE_VEHICLE, nullptr, nullptr, const_cast<char**>(argv), environ) != 0) {
    f.failure = "cannot start " PAMPC_FAKE_VEHICLE;
    return f;
  }
  std::unique_ptr<OurGroundStation> ours;
  pid_t gcs_pid = -1;
  if (node_gcs) {
    gcs_pid = startNodeGroundStation(io->boundPort(), gcs_out);
    if (gcs_pid < 0) f.failure = "cannot start node " PAMPC_GCS_JS;
  } else {
    ours = std::make_unique<OurGroundStation>(io->boundPort());
  }
  rt::LoopConfig cfg;
  cfg.period_ns = 10000000;
  cfg.max_ticks = kOperatorTicks;
  rt::RealTimeLoop loop(clock, cfg);
  const bool trace = std::getenv("PAMPC_LOOPBACK_TRACE") != nullptr;
  (void)loop.run([&](const rt::TickContext& ctx) {
    if (ctx.previous_overran) app->reportOverrun();
    app->controlTick(static_cast<S>(clock.now_s()));
    const int tick = static_cast<int>(ctx.index);
    if (ours) ours->tick(tick);
    const StateEstimate<S> e = io->latestEstimate();
    const Vec3<double> p = e.x.template head<3>().template cast<double>();
    const OperatorMode m = app->operatorModes().mode();
    if (trace && tick % 25 == 0)
      std::printf("t=%.2f mode=%s p=(%.3f %.3f %.3f) src=%d\n", tick * 0.01, operatorModeName(m), p[0], p[1],
                  p[2], int(app->lastCommand().source));
    if (tick == 190) { f.p_engaged = p; f.mode_at_engage = m; }
    if (tick == 590) { f.p_took_off = p; f.mode_at_takeoff = m; }
    if (tick == 1190) { f.p_at_goal = p; f.mode_at_goal = m; }
    if (tick == 1990) { f.p_after_circle = p; f.mode_after_circle = m; }
    if (m == OperatorMode::kTrajectory) {
      const Vec3<double> d = p - kCircleCentreEnu;
      f.circle_max_radial_m = std::fmax(f.circle_max_radial_m, std::fabs(d.head<2>().norm() - 0.6));
      f.circle_max_angle_rad = std::fmax(f.circle_max_angle_rad, std::fabs(std::atan2(d[1], d[0])));
    }
    if (tick >= 600 && tick < 1190) {
      const Vec3<S>& w = app->lastCommand().bodyrate_rad_s;
      f.max_rate_xy_in_goal = std::fmax(f.max_rate_xy_in_goal, std::fmax(std::fabs(double(w[0])), std::fabs(double(w[1]))));
    }
  });
  f.mode_end = app->operatorModes().mode();
  f.requests = app->counters().operator_requests;
  f.refusals = app->counters().operator_refusals;
  f.transitions = app->counters().operator_transitions;
  f.setpoints_out = io->counters().setpoints_out;
  f.param_sets = app->counters().param_sets;
  f.param_refusals = app->counters().param_refusals;
  ::kill(pid, SIGTERM);
  int wstatus = 0;
  if (::waitpid(pid, &wstatus, 0) != pid || !WIFEXITED(wstatus) || WEXITSTATUS(wstatus) != 0) {
    f.failure = "the fake vehicle process failed";
    return f;
  }
  if (gcs_pid > 0) {
    ::kill(gcs_pid, SIGTERM);
    int gs = 0;
    if (::waitpid(gcs_pid, &gs, 0) != gcs_pid || !WIFEXITED(gs) || WEXITSTATUS(gs) != 0) {
      f.failure = "the node ground station failed";
      return f;
    }
    f.gcs = readReport(gcs_out);
  } else if (ours) {
    f.gcs = ours->report();
  }
  f.vehicle = readReport(report);
  if (f.vehicle.empty()) {
    f.failure = "no report from the fake vehicle";
    return f;
  }
  f.p_end = vec3(f.vehicle["position_m"]);
  std::printf("operator loopback (%s ground station): circle radial error max %.3f m; engaged at (%.3f %.3f %.3f), took off to (%.3f %.3f %.3f), "
              "goal (%.3f %.3f %.3f), end (%.3f %.3f %.3f) in %s; %u requests, %u refused, %u mode changes; "
              "%u parameter sets, %u refused; max roll/pitch rate in the goal %.3f rad/s; ground station saw: %s\n",
              node_gcs ? "node-mavlink" : "our codec", f.circle_max_radial_m, f.p_engaged[0], f.p_engaged[1], f.p_engaged[2],
              f.p_took_off[0], f.p_took_off[1], f.p_took_off[2], f.p_at_goal[0], f.p_at_goal[1], f.p_at_goal[2],
              f.p_end[0], f.p_end[1], f.p_end[2], operatorModeName(f.mode_end), f.requests, f.refusals,
              f.transitions, f.param_sets, f.param_refusals, f.max_rate_xy_in_goal, f.gcs["status_texts"].c_str());
  return f;
}

void expectOperatorFlight(const OperatorFlight& f) {
  ASSERT_TRUE(f.failure.empty()) << f.failure;
  // engaged on the ground (PX4 armed in offboard at 1 s) and held the pose
  EXPECT_EQ(f.mode_at_engage, OperatorMode::kHold);
  EXPECT_LT((f.p_engaged - kGroundStart).norm(), 0.05);
  // the take-off reached 1 m above it, the goal its point
  EXPECT_EQ(f.mode_at_takeoff, OperatorMode::kHold);
  EXPECT_LT((f.p_took_off - (kGroundStart + Vec3<double>(0, 0, 1))).norm(), 0.05);
  EXPECT_EQ(f.mode_at_goal, OperatorMode::kHold);
  EXPECT_LT((f.p_at_goal - kGoalEnu).norm(), 0.05);
  // the circle: all the way round within 10 cm of its radius, then hold where it began
  EXPECT_GT(f.circle_max_angle_rad, 3.0);
  EXPECT_LT(f.circle_max_radial_m, 0.1);
  EXPECT_EQ(f.mode_after_circle, OperatorMode::kHold);
  EXPECT_LT((f.p_after_circle - kGoalEnu).norm(), 0.05);
  // the landing touched down below the goal, the stream stopped, PX4 left offboard and disarmed
  EXPECT_LT(std::fabs(f.p_end[2]), 1e-6);
  EXPECT_LT((f.p_end.head<2>() - kGoalEnu.head<2>()).norm(), 0.1);
  EXPECT_EQ(f.vehicle.at("armed"), "0");
  EXPECT_GE(std::stod(f.vehicle.at("t_disarmed_s")), 20.0);
  EXPECT_TRUE(f.mode_end == OperatorMode::kReady || f.mode_end == OperatorMode::kLanded)
      << operatorModeName(f.mode_end);
  EXPECT_EQ(f.requests, 4u);
  EXPECT_EQ(f.refusals, 0u);
  // the parameter protocol: the whole list, a set that changed the flight (the goal flown
  // with roll / pitch rates at the new 0.15 rad/s, where it commanded 0.21 rad/s without the
  // set), a bad set refused with its reason and the
  // value in force echoed
  EXPECT_EQ(f.gcs.at("param_count"), std::to_string(app::kParamCount));
  EXPECT_EQ(f.gcs.at("param_values_distinct"), std::to_string(app::kParamCount));
  EXPECT_NEAR(std::stod(f.gcs.at("max_bodyrate_xy")), 0.15, 1e-6);
  EXPECT_NEAR(std::stod(f.gcs.at("max_thrust")), double(ControllerParams<S>().bounds.max_thrust), 1e-4);
  EXPECT_EQ(f.param_sets, 1u);
  EXPECT_EQ(f.param_refusals, 1u);
  EXPECT_GT(f.max_rate_xy_in_goal, 0.05) << "the goal was flown";
  // telemetry at 10 Hz from the first heartbeat of the ground station on (29 s), with the plan
  // once the controller runs
  ASSERT_EQ(f.gcs.count("telemetry"), 1u);
  EXPECT_GE(std::stoi(f.gcs.at("telemetry")), 200);
  if (f.gcs.count("telemetry_with_plan") != 0) {  // decoded by our codec (node-mavlink counts the frames)
    EXPECT_GE(std::stoi(f.gcs.at("telemetry_with_plan")), 200);
  }
  EXPECT_LE(f.max_rate_xy_in_goal, 0.15 + 1e-6);
  // what the ground station saw: both commands accepted, every mode change announced
  EXPECT_EQ(f.gcs.at("ack_takeoff"), "0");  // MAV_RESULT_ACCEPTED
  EXPECT_EQ(f.gcs.at("ack_land"), "0");
  const std::string& t = f.gcs.at("status_texts");
  for (const char* want : {"pampc: ready -> hold: engaged: PX4 armed and in offboard; holding the pose",
                           "pampc: hold -> takeoff: takeoff", "pampc: takeoff -> hold: takeoff height reached",
                           "pampc: hold -> goal: goal", "pampc: goal -> hold: goal reached",
                           "pampc: hold -> trajectory: circle", "pampc: trajectory -> hold: trajectory flown",
                           "pampc: hold -> land: land", "pampc: land -> landed: touchdown: idle, setpoints stopped",
                           "pampc: parameter max_thrust refused: "})
    EXPECT_NE(t.find(want), std::string::npos) << "missing: " << want << "\nin: " << t;
}

// The operator modes' answers to losses over the link, with a clock: the ground station goes
// silent at 3 s (configured answer: land, 1 s after the link's 1.5 s heartbeat timeout), then
// the estimator dies during the descent at 7 s (the modes stop the stream after
// estimate_max_age_s + estimate_loss_s = 0.3 s; PX4 leaves offboard COM_OF_LOSS_T = 0.5 s after
// the last setpoint; the modes then stand by). 10 s.
struct LossFlight {
  std::string failure;
  double t_gcs_silent = 3.0, t_land = -1, t_kill = -1, t_lost = -1, t_standby = -1;
  double z_at_land = NAN, z_before_kill = NAN;
  OperatorMode mode_end = OperatorMode::kStandby;
  std::map<std::string, std::string> vehicle;
};

LossFlight flyOperatorLosses() {
  LossFlight f;
  rt::MonotonicClock clock;
  auto io = std::make_unique<mavlink::UdpBoardIo<S>>(clock);
  mavlink::UdpLinkParams<S> link;
  link.bind_address = "127.0.0.1";
  link.bind_port = 0;
  link.thrust_map.hover_thrust_normalised = S(0.5);
  link.gcs_system = 255;
  link.ground_heartbeat_timeout_s = 1.5;
  if (io->open(link) != Status::kOk) {
    f.failure = "cannot open the UDP link";
    return f;
  }
  app::FlightAppHal<S> hal;
  hal.clock = &clock;
  hal.estimates = io.get();
  hal.pois = io.get();
  hal.commands = io.get();
  hal.operator_link = io.get();
  auto app = std::make_unique<app::FlightApp<S>>(hal);
  app::OperatorConfig<S> modes;
  modes.ground_loss_timeout_s = S(1.0);
  modes.ground_loss_answer = app::GroundLossAnswer::kLand;
  const char* why = nullptr;
  if (app->configure(ControllerParams<S>(), &why) != Status::kOk ||
      app->configureOperatorModes(modes, &why) != Status::kOk) {
    f.failure = std::string("refused: ") + (why ? why : "?");
    return f;
  }
  const std::string report = ::testing::TempDir() + "fake_vehicle_losses_" + std::to_string(::getpid()) + ".txt";
  std::remove(report.c_str());
  const std::string port = std::to_string(io->boundPort());
  const char* argv[] = {PAMPC_FAKE_VEHICLE, "--app-port", port.c_str(), "--report", report.c_str(),
                        "--start", "0.6,-0.4,1", "--poi", "none", "--hover-thrust", "0.5",
                        "--loss-timeout-s", "0.5", "--duration-s", "30", "--px4-modes", "1",
                        "--engage-at-s", "1.0", "--ground", "1", nullptr};
  pid_t pid = -1;
  if (posix_spawn(&pid, PAMPC_FAKE_VEHICLE, nullptr, nullptr, const_cast<char**>(argv), environ) != 0) {
    f.failure = "cannot start " PAMPC_FAKE_VEHICLE;
    return f;
  }
  OurGroundStation gcs(io->boundPort());
  rt::LoopConfig cfg;
  cfg.period_ns = 10000000;
  cfg.max_ticks = 1000;
  rt::RealTimeLoop loop(clock, cfg);
  double t0 = -1;
  (void)loop.run([&](const rt::TickContext& ctx) {
    if (ctx.previous_overran) app->reportOverrun();
    const double now = clock.now_s();
    if (t0 < 0) t0 = now;
    const double t = now - t0;
    app->controlTick(static_cast<S>(now));
    const int tick = static_cast<int>(ctx.index);
    if (tick < 300 && tick % 100 == 0) gcs.tick(0);  // heartbeats until 3 s, then silence
    const OperatorMode m = app->operatorModes().mode();
    const StateEstimate<S> e = io->latestEstimate();
    if (f.t_land < 0 && m == OperatorMode::kLand) {
      f.t_land = t;
      f.z_at_land = double(e.x[2]);
    }
    if (tick == 690) f.z_before_kill = double(e.x[2]);
    if (tick == 700) {
      ::kill(pid, SIGUSR1);
      f.t_kill = t;
    }
    if (f.t_kill >= 0 && f.t_lost < 0 && m == OperatorMode::kLost) f.t_lost = t;
    if (f.t_lost >= 0 && f.t_standby < 0 && m == OperatorMode::kStandby) f.t_standby = t;
  });
  f.mode_end = app->operatorModes().mode();
  ::kill(pid, SIGTERM);
  int wstatus = 0;
  if (::waitpid(pid, &wstatus, 0) != pid || !WIFEXITED(wstatus) || WEXITSTATUS(wstatus) != 0) {
    f.failure = "the fake vehicle process failed";
    return f;
  }
  f.vehicle = readReport(report);
  if (f.vehicle.empty()) f.failure = "no report from the fake vehicle";
  std::printf("operator losses: ground station silent at %.2f s, landing at %.2f s (z %.3f, %.3f at 6.9 s); "
              "estimator dead at %.2f s, lost %.3f s later, standby %.3f s later\n",
              f.t_gcs_silent, f.t_land, f.z_at_land, f.z_before_kill, f.t_kill, f.t_lost - f.t_kill,
              f.t_standby - f.t_kill);
  return f;
}

TEST_F(MavlinkLoopback, OperatorModesAnswerTheGroundLinkAndTheEstimatorLossWithinTheirDeadlines) {
  const LossFlight f = flyOperatorLosses();
  ASSERT_TRUE(f.failure.empty()) << f.failure;
  // the last heartbeat at 2 s (1 Hz from 0): silent from then; 1.5 s (link) + 1 s (modes)
  ASSERT_GE(f.t_land, 0.0) << "no landing after the ground link was lost";
  EXPECT_GE(f.t_land, 2.0 + 1.5 + 1.0 - 0.02);
  EXPECT_LE(f.t_land, 2.0 + 1.5 + 1.0 + 0.1);
  EXPECT_LT(f.z_before_kill, f.z_at_land - 0.2) << "it was descending";
  // the estimator's loss: silent after 0.3 s (0.1 s age + 0.2 s), within a few ticks
  ASSERT_GE(f.t_lost, 0.0);
  EXPECT_GE(f.t_lost - f.t_kill, 0.28);
  EXPECT_LE(f.t_lost - f.t_kill, 0.40);
  // seen from PX4: the last setpoint within that, offboard lost COM_OF_LOSS_T after it
  const double t_last_sp = std::stod(f.vehicle.at("t_last_setpoint_s"));
  const double t_dead = std::stod(f.vehicle.at("t_estimator_dead_s"));
  const double t_lost_fc = std::stod(f.vehicle.at("t_offboard_lost_s"));
  EXPECT_LE(t_last_sp - t_dead, 0.42);
  EXPECT_NEAR(t_lost_fc - t_last_sp, 0.5, 0.02);
  // and once PX4 left offboard (and no estimate): standby, not a take-over
  ASSERT_GE(f.t_standby, 0.0);
  EXPECT_LE(f.t_standby - f.t_kill, 0.42 + 0.5 + 0.6);  // + PX4's next 2 Hz HEARTBEAT
  EXPECT_EQ(f.mode_end, OperatorMode::kStandby);
}

TEST_F(MavlinkLoopback, OperatorModesEngageTakeOffFlyAGoalAndLandForAGroundStationOnOurCodec) {
  expectOperatorFlight(flyOperatorLoopback(false));
}

TEST_F(MavlinkLoopback, OperatorModesPassTheSameScriptForANodeMavlinkGroundStation) {
  expectOperatorFlight(flyOperatorLoopback(true));
}

}  // namespace
}  // namespace pampc
