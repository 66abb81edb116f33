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

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <map>
#include <memory>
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
  const rt::LoopStats stats = loop.run([&](const rt::TickContext& ctx) {
    if (ctx.previous_overran) app->reportOverrun();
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
      if (c.source == CommandSource::kPampc) ++f.flood_pampc_ticks;
      const StateEstimate<S> e = io->latestEstimate();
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
  EXPECT_GE(f.flood_pampc_ticks, kFloodTicks - 3);  // the loop kept its rate and its solver
  // and the flight is the unflooded one: at the hover point when the estimator is stopped,
  // the flight controller got its setpoints
  EXPECT_LT((f.p_at_kill_m - Vec3<double>(0, 0, 1)).norm(), 0.1);
  EXPECT_LT(f.v_at_kill_m_s.norm(), 0.1);
  EXPECT_GT(f.fc_setpoints, 500);
  EXPECT_EQ(f.fc_bad_setpoints, 0);
  std::printf("flood: sent %ld forged ODOMETRY, %ld GCS HEARTBEAT, %s truncated, %s random; link "
              "dropped %u frames of other systems; max estimate error %.3f m, max commanded rate "
              "%.3f rad/s; %d of %d ticks PAMPC; loop overruns %llu\n",
              forged, heartbeats, f.flood_sent.at("truncated").c_str(), f.flood_sent.at("random").c_str(),
              f.frames_wrong_system, f.flood_max_estimate_error_m, f.flood_max_rate_rad_s,
              f.flood_pampc_ticks, f.flood_ticks, f.overruns);
}

}  // namespace
}  // namespace pampc
