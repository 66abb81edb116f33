// pampc-board: the firmware app on the linux HAL, 100 Hz real-time loop.
//
//   pampc-board [--duration-s S] [--rate-hz HZ] [--priority P] [--cpu N] [--no-mlock]
//               [--log FILE|-|none] [--set NAME=VALUE ...]
//               [--io standin|mavlink] [--udp-bind HOST:PORT] [--udp-peer HOST:PORT]
//
// --io mavlink (the default when built with hal/linux/mavlink): MAVLink v2 over UDP in PX4's
// offboard convention (hal/linux/mavlink/README.md): ODOMETRY and PAMPC_POI in, SET_ATTITUDE_TARGET
// and HEARTBEAT out, all from the control loop. --udp-bind defaults to 0.0.0.0:14540 (PX4's
// offboard-API port on the companion); --udp-peer defaults to none: answer whoever sent the last
// valid frame. Until an estimate arrives the controller stays idle and no setpoint is sent.
// --io standin (hal/linux/standin_io.hpp): no estimator, the estimate is always invalid, the
// controller never initialises and commands idle; commands are discarded and counted.
// Everything else is what will fly: the loop, the privileges, the log.
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>

#include "firmware/app/controller_parameter_store.hpp"
#include "firmware/app/flight_app_types.hpp"
#include "hal/interfaces/ring_log_sink.hpp"
#include "hal/linux/log_drain.hpp"
#include "hal/linux/monotonic_clock.hpp"
#include "hal/linux/rt_loop.hpp"
#include "hal/linux/rt_privileges.hpp"
#include "hal/linux/standin_io.hpp"
#include "hal/linux/stop_signal.hpp"
#ifndef PAMPC_BOARD_HAS_MAVLINK
#define PAMPC_BOARD_HAS_MAVLINK 0  // set by hal/linux/CMakeLists.txt when pampc_mavlink exists
#endif
#if PAMPC_BOARD_HAS_MAVLINK
#include "hal/linux/mavlink/udp_board_io.hpp"
#endif

#ifndef PAMPC_SCALAR
#define PAMPC_SCALAR float
#endif

namespace {

using Scalar = PAMPC_SCALAR;
using namespace pampc;
namespace rt = pampc::hal::rt;

constexpr std::uint32_t kLogRecords = 1024;  // ~10 s of ticks at 100 Hz before drops

// Every object the loop touches is static: nothing is allocated once the loop runs.
rt::MonotonicClock g_clock;
rt::StandInNoEstimator<Scalar> g_estimates;
rt::StandInNoPoi<Scalar> g_pois;
rt::StandInDiscardCommands<Scalar> g_commands;
#if PAMPC_BOARD_HAS_MAVLINK
mavlink::UdpBoardIo<Scalar> g_udp(g_clock);
#endif
hal::RingLogSink<Scalar, kLogRecords> g_log;
app::ControllerParameterStore<Scalar> g_params;
app::FlightApp<Scalar>* g_app = nullptr;  // built in main() once --io is known (static storage)

enum class IoKind { kStandIn, kMavlink };

// "HOST:PORT" -> host (into `host`, NUL-terminated) and port; false if malformed.
bool splitHostPort(const char* text, char (&host)[64], std::uint16_t& port) {
  const char* colon = std::strrchr(text, ':');
  if (colon == nullptr || colon == text || static_cast<size_t>(colon - text) >= sizeof host)
    return false;
  char* end = nullptr;
  const long p = std::strtol(colon + 1, &end, 10);
  if (end == colon + 1 || *end != '\0' || p < 0 || p > 65535) return false;
  std::memcpy(host, text, static_cast<size_t>(colon - text));
  host[colon - text] = '\0';
  port = static_cast<std::uint16_t>(p);
  return true;
}

struct Options {
  double duration_s = 0.0;  // 0: until SIGINT / SIGTERM
  double rate_hz = 100.0;
  int priority = 80;
  int cpu = -1;
  bool lock_memory = true;
  const char* log_path = "-";  // "-": stderr, "none": no log
  IoKind io = PAMPC_BOARD_HAS_MAVLINK ? IoKind::kMavlink : IoKind::kStandIn;
  char bind_host[64] = "0.0.0.0";
  std::uint16_t bind_port = 14540;
  char peer_host[64] = "";  // empty: reply to the sender of the last valid frame
  std::uint16_t peer_port = 14580;
};

void usage() {
  std::fprintf(stderr,
               "usage: pampc-board [--duration-s S] [--rate-hz HZ] [--priority P (0: no SCHED_FIFO)]\n"
               "                   [--cpu N] [--no-mlock] [--log FILE|-|none] [--set NAME=VALUE ...]\n"
               "                   [--io standin|mavlink (default %s)]\n"
               "                   [--udp-bind HOST:PORT (default 0.0.0.0:14540)]\n"
               "                   [--udp-peer HOST:PORT (default: sender of the last valid frame)]\n",
               PAMPC_BOARD_HAS_MAVLINK ? "mavlink" : "standin");
}

bool parse(int argc, char** argv, Options& o) {
  for (int i = 1; i < argc; ++i) {
    const char* a = argv[i];
    const bool has_value = i + 1 < argc;
    if (std::strcmp(a, "--duration-s") == 0 && has_value) {
      o.duration_s = std::atof(argv[++i]);
    } else if (std::strcmp(a, "--rate-hz") == 0 && has_value) {
      o.rate_hz = std::atof(argv[++i]);
    } else if (std::strcmp(a, "--priority") == 0 && has_value) {
      o.priority = std::atoi(argv[++i]);
    } else if (std::strcmp(a, "--cpu") == 0 && has_value) {
      o.cpu = std::atoi(argv[++i]);
    } else if (std::strcmp(a, "--no-mlock") == 0) {
      o.lock_memory = false;
    } else if (std::strcmp(a, "--log") == 0 && has_value) {
      o.log_path = argv[++i];
    } else if (std::strcmp(a, "--io") == 0 && has_value) {
      const char* v = argv[++i];
      if (std::strcmp(v, "standin") == 0) {
        o.io = IoKind::kStandIn;
      } else if (std::strcmp(v, "mavlink") == 0 && PAMPC_BOARD_HAS_MAVLINK) {
        o.io = IoKind::kMavlink;
      } else {
        std::fprintf(stderr, "pampc-board: --io %s not available (built with: standin%s)\n", v,
                     PAMPC_BOARD_HAS_MAVLINK ? ", mavlink" : "");
        return false;
      }
    } else if ((std::strcmp(a, "--udp-bind") == 0 || std::strcmp(a, "--udp-peer") == 0) &&
               has_value) {
      const bool bind = std::strcmp(a, "--udp-bind") == 0;
      const char* v = argv[++i];
      if (!splitHostPort(v, bind ? o.bind_host : o.peer_host, bind ? o.bind_port : o.peer_port)) {
        std::fprintf(stderr, "pampc-board: %s wants HOST:PORT, got '%s'\n", a, v);
        return false;
      }
    } else if (std::strcmp(a, "--set") == 0 && has_value) {
      char name[128];
      const char* kv = argv[++i];
      const char* eq = std::strchr(kv, '=');
      if (eq == nullptr || static_cast<size_t>(eq - kv) >= sizeof name) {
        std::fprintf(stderr, "pampc-board: --set wants NAME=VALUE, got '%s'\n", kv);
        return false;
      }
      std::memcpy(name, kv, static_cast<size_t>(eq - kv));
      name[eq - kv] = '\0';
      char* end = nullptr;
      const double v = std::strtod(eq + 1, &end);
      const Status s = (end == eq + 1 || *end != '\0') ? Status::kInvalidArgument : g_params.set(name, v);
      if (s != Status::kOk) {
        std::fprintf(stderr, "pampc-board: --set %s refused (%s)\n", kv, toString(s));
        return false;
      }
    } else {
      usage();
      return false;
    }
  }
  if (!(o.rate_hz > 0.0 && o.rate_hz <= 10000.0) || o.duration_s < 0.0) {
    usage();
    return false;
  }
  return true;
}

}  // namespace

int main(int argc, char** argv) {
  Options opt;
  if (!parse(argc, argv, opt)) return 2;

  app::FlightAppHal<Scalar> io{&g_clock, &g_estimates, &g_pois, &g_commands, nullptr, nullptr,
                               &g_log};
  const char* io_text = "STAND-IN (no estimator, commands discarded)";
#if PAMPC_BOARD_HAS_MAVLINK
  static char io_line[200];
  if (opt.io == IoKind::kMavlink) {
    mavlink::UdpLinkParams<Scalar> link;
    link.bind_address = opt.bind_host;
    link.bind_port = opt.bind_port;
    link.remote_address = opt.peer_host[0] != '\0' ? opt.peer_host : nullptr;
    link.remote_port = opt.peer_port;
    if (g_udp.open(link) != Status::kOk) {
      std::fprintf(stderr, "pampc-board: cannot open the MAVLink UDP link on %s:%u (%s)\n",
                   opt.bind_host, static_cast<unsigned>(opt.bind_port),
                   std::strerror(g_udp.lastErrno()));
      return 2;
    }
    io.estimates = &g_udp;
    io.pois = &g_udp;
    io.commands = &g_udp;
    char peer[80] = "the sender of the last valid frame";
    if (opt.peer_host[0] != '\0')
      std::snprintf(peer, sizeof peer, "%s:%u", opt.peer_host, static_cast<unsigned>(opt.peer_port));
    std::snprintf(io_line, sizeof io_line, "MAVLink/UDP bound %s:%u, peer %s", opt.bind_host,
                  static_cast<unsigned>(g_udp.boundPort()), peer);
    io_text = io_line;
  }
#endif
  static app::FlightApp<Scalar> flight_app(io);
  g_app = &flight_app;

  const char* reason = nullptr;
  if (g_app->configure(g_params.staged(), &reason) != Status::kOk) {
    std::fprintf(stderr, "pampc-board: controller parameters refused: %s\n", reason ? reason : "?");
    return 2;
  }
  if (g_app->rateLoop().configure(VehicleParams<Scalar>()) != Status::kOk) {
    std::fprintf(stderr, "pampc-board: vehicle parameters refused\n");
    return 2;
  }

  std::FILE* log_file = nullptr;
  if (std::strcmp(opt.log_path, "-") == 0) {
    log_file = stderr;
  } else if (std::strcmp(opt.log_path, "none") != 0) {
    log_file = std::fopen(opt.log_path, "w");
    if (log_file == nullptr) {
      std::fprintf(stderr, "pampc-board: cannot open log file '%s'\n", opt.log_path);
      return 2;
    }
  }
  // The drain starts before mlockall so its stack is locked with the rest (MCL_CURRENT).
  static rt::LogDrain<Scalar, kLogRecords> drain(g_log, log_file != nullptr ? log_file : stderr);
  if (log_file != nullptr) drain.start();

  rt::RtRequest request;
  request.fifo_priority = opt.priority;
  request.cpu = opt.cpu;
  request.lock_memory = opt.lock_memory;
  const rt::RtGranted granted = rt::acquireRealTime(request);

  const double period_s = 1.0 / opt.rate_hz;
  rt::LoopConfig loop_config;
  loop_config.period_ns = static_cast<std::int64_t>(period_s * 1e9 + 0.5);
  loop_config.max_ticks = opt.duration_s > 0.0
                              ? static_cast<std::uint64_t>(opt.duration_s * opt.rate_hz + 0.5)
                              : 0u;
  static rt::RealTimeLoop loop(g_clock, loop_config);
  rt::installStopSignals(&loop);
  std::fprintf(stderr,
               "pampc-board: %.0f Hz, scalar %s, SCHED_FIFO %s, affinity %s, mlockall %s; I/O: %s\n",
               opt.rate_hz, sizeof(Scalar) == 4 ? "float" : "double", granted.fifo ? "on" : "off",
               granted.affinity ? "on" : "off", granted.memory_locked ? "on" : "off", io_text);

  const rt::LoopStats stats = loop.run([](const rt::TickContext& ctx) {
    if (ctx.previous_overran) g_app->reportOverrun();
    g_app->controlTick(static_cast<Scalar>(g_clock.now_s()));
  });
  rt::removeStopSignals();
  drain.stop();

  const app::FlightAppCounters& c = g_app->counters();
  std::uint64_t commands_sent = g_commands.count();  // stand-in: commands handed to the sink
#if PAMPC_BOARD_HAS_MAVLINK
  if (opt.io == IoKind::kMavlink) commands_sent = g_udp.counters().setpoints_out;  // on the wire
#endif
  std::fprintf(stderr,
               "pampc-board: stopped after %llu ticks: %llu loop overruns (%llu periods skipped, "
               "max wake latency %.0f us, max tick %.0f us), %u compute overruns, %llu commands "
               "sent, %u log records dropped\n",
               static_cast<unsigned long long>(stats.ticks),
               static_cast<unsigned long long>(stats.overruns),
               static_cast<unsigned long long>(stats.skipped_periods),
               static_cast<double>(stats.max_wake_latency_ns) * 1e-3,
               static_cast<double>(stats.max_tick_ns) * 1e-3, c.overruns,
               static_cast<unsigned long long>(commands_sent), g_log.droppedRecords());
#if PAMPC_BOARD_HAS_MAVLINK
  if (opt.io == IoKind::kMavlink) {
    const mavlink::UdpLinkCounters& u = g_udp.counters();
    std::fprintf(stderr,
                 "pampc-board: MAVLink: %u datagrams in, %u odometry (%u rejected), %u poi, %u "
                 "setpoints sent, %u heartbeats, %u idle commands withheld, %u withheld on "
                 "timeout, %u send errors%s\n",
                 u.datagrams_in, u.odometry_in, u.odometry_rejected, u.poi_in, u.setpoints_out,
                 u.heartbeats_out, u.idle_withheld, u.commands_withheld, u.send_errors,
                 u.odometry_in == 0 ? "; NO ESTIMATE ARRIVED: controller stayed idle, no setpoints"
                                    : "");
    g_udp.close();
  }
#endif
  if (log_file != nullptr && log_file != stderr) std::fclose(log_file);
  return 0;
}
