// pampc-board: the firmware app on the linux HAL, 100 Hz real-time loop.
//
//   pampc-board [--params FILE] [--set NAME=VALUE ...] [--hover-ned N,E,D,HEADING_DEG]
//               [--hover-north M] [--hover-east M] [--hover-down M] [--hover-heading-deg DEG]
//               [--hover-thrust F] [--check-params] [--list-params]
//               [--duration-s S] [--rate-hz HZ] [--priority P] [--cpu N] [--no-mlock]
//               [--log FILE|-|none] [--telemetry-log FILE|none]
//               [--io standin|mavlink] [--udp-bind HOST:PORT] [--udp-peer HOST:PORT]
//
// Parameters (hal/linux/board_params.hpp; example toolchain/board/pampc.conf): the defaults,
// then the --params file, then every --set, then the --hover* / --hover-thrust flags, whatever
// their order on the command line. A bad line in the file, a refused --set or an inconsistent
// complete set stops the app before it opens anything (exit 2, every error printed with file
// and line); nothing is half-applied. --check-params reads and checks them, prints the result
// and exits (0: good). --hover-thrust is PX4's MPC_THR_HOVER (hal/linux/mavlink/README.md).
// With operator_modes = 1 (the default) the operator modes fly (docs/px4-offboard.md): stream a
// hold of the current pose once an estimate is valid, engage when PX4 reports armed and
// offboard, take-off / goals / landing from the ground station over MAVLink; a hover setpoint
// is refused then. With operator_modes = 0, without a hover reference the vehicle holds where
// it is at the first estimate. The hover
// setpoint is in PX4's frame (local NED, heading clockwise from north), as the parameter file's
// (board_params.hpp); the ENU flags of before (--hover X,Y,Z,YAW, --hover-x/-y/-z/-yaw-deg) are
// refused with the conversion, not read as NED.
//
// --io mavlink (the default when built with hal/linux/mavlink): MAVLink v2 over UDP in PX4's
// offboard convention (hal/linux/mavlink/README.md): ODOMETRY and PAMPC_POI in, SET_ATTITUDE_TARGET
// and HEARTBEAT out, all from the control loop. --udp-bind defaults to 0.0.0.0:14540 (PX4's
// offboard-API port on the companion); --udp-peer defaults to none: answer the flight
// controller's own address (system 1, component 1). Frames of other systems are dropped and
// counted (udp_board_io.hpp). Until an estimate arrives the controller stays idle and no
// setpoint is sent.
// --io standin (hal/linux/standin_io.hpp): no estimator, the estimate is always invalid, the
// controller never initialises and commands idle; commands are discarded and counted.
// Everything else is what will fly: the loop, the privileges, the log.
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <string>
#include <vector>

#include "firmware/app/controller_parameter_store.hpp"
#include "firmware/app/app_time_base.hpp"
#include "firmware/app/flight_app_types.hpp"
#include "firmware/app/parameter_ids.hpp"
#include "hal/interfaces/ring_log_sink.hpp"
#include "hal/linux/board_params.hpp"
#include "hal/linux/log_drain.hpp"
#include "hal/linux/monotonic_clock.hpp"
#include "hal/linux/rt_loop.hpp"
#include "hal/linux/rt_privileges.hpp"
#include "hal/linux/standin_io.hpp"
#include "hal/linux/stop_signal.hpp"
#include "hal/linux/telemetry_log.hpp"
#ifndef PAMPC_BOARD_HAS_MAVLINK
#define PAMPC_BOARD_HAS_MAVLINK 0  // set by hal/linux/CMakeLists.txt when pampc_mavlink exists
#endif
#if PAMPC_BOARD_HAS_MAVLINK
#include "hal/linux/mavlink/udp_board_io.hpp"
#endif

#ifndef PAMPC_SCALAR
#define PAMPC_SCALAR float
#endif

static_assert(pampc::app::kAppHorizonCapacity == pampc::kDefaultHorizonCapacity,
              "board_params.cpp validates against kDefaultHorizonCapacity");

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
constexpr std::uint32_t kTelemetryRecords = 128;  // ~13 s at 10 Hz before drops
hal::rt::BoardTelemetry<Scalar, kTelemetryRecords> g_telemetry;
app::ControllerParameterStore<Scalar> g_params;  // the controller's parameters (staged set)
app::FlightApp<Scalar>* g_app = nullptr;  // built in main() once --io is known (static storage)
// The app's time: HAL seconds since an epoch that is moved to "now" every 10 min while nothing is
// flown (firmware/app/app_time_base.hpp), so the float app keeps its resolution on a board that
// runs for days.
app::AppTimeBase g_time(600.0);
bool g_link_stamps = false;  // the MAVLink link stamps estimates: it follows the epoch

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
  const char* telemetry_log_path = nullptr;  // nullptr: LOG.telemetry.csv beside a --log FILE, else none
  IoKind io = PAMPC_BOARD_HAS_MAVLINK ? IoKind::kMavlink : IoKind::kStandIn;
  char bind_host[64] = "0.0.0.0";
  std::uint16_t bind_port = 14540;
  char peer_host[64] = "";  // empty: reply to the flight controller's own address
  std::uint16_t peer_port = 14580;
  const char* params_path = nullptr;
  std::vector<std::string> sets;  // --set NAME=VALUE, applied after the file, in order
  // --hover* / --hover-thrust, applied last (the kHover* bits say which were given)
  double hover[4] = {0.0, 0.0, 0.0, 0.0};  // north, east, down (m), heading (deg): PX4's NED
  unsigned hover_given = 0;
  double hover_thrust = -1.0;  // < 0: not given
  bool check_only = false;
  bool list_params = false;  // --list-params: the MAVLink parameter table (Markdown), then exit
};

void usage() {
  std::fprintf(stderr,
               "usage: pampc-board [--params FILE] [--set NAME=VALUE ...] [--check-params] [--list-params]\n"
               "                   [--hover-ned N,E,D,HEADING_DEG | --hover-north M --hover-east M\n"
               "                    --hover-down M [--hover-heading-deg DEG]] (PX4 local NED, heading\n"
               "                    clockwise from north) [--hover-thrust F (PX4 MPC_THR_HOVER)]\n"
               "                   [--duration-s S] [--rate-hz HZ] [--priority P (0: no SCHED_FIFO)]\n"
               "                   [--cpu N] [--no-mlock] [--log FILE|-|none]\n"
               "                   [--telemetry-log FILE|none (default: LOG.telemetry.csv beside --log FILE)]\n"
               "                   [--io standin|mavlink (default %s)]\n"
               "                   [--udp-bind HOST:PORT (default 0.0.0.0:14540)]\n"
               "                   [--udp-peer HOST:PORT (default: the flight controller's address)]\n",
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
    } else if (std::strcmp(a, "--telemetry-log") == 0 && has_value) {
      o.telemetry_log_path = argv[++i];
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
      o.sets.push_back(argv[++i]);
    } else if (std::strcmp(a, "--params") == 0 && has_value) {
      o.params_path = argv[++i];
    } else if (std::strcmp(a, "--check-params") == 0) {
      o.check_only = true;
    } else if (std::strcmp(a, "--list-params") == 0) {
      o.list_params = true;
    } else if (std::strcmp(a, "--hover") == 0 || std::strcmp(a, "--hover-x") == 0 ||
               std::strcmp(a, "--hover-y") == 0 || std::strcmp(a, "--hover-z") == 0 ||
               std::strcmp(a, "--hover-yaw-deg") == 0) {
      std::fprintf(stderr,
                   "pampc-board: %s (world ENU) is no longer read: give the hover setpoint in PX4's "
                   "frame, --hover-ned NORTH,EAST,DOWN,HEADING_DEG (or --hover-north/-east/-down/"
                   "-heading-deg); ENU x, y, z is NED y, x, -z and heading = 90 - ENU yaw\n", a);
      return false;
    } else if (std::strcmp(a, "--hover-ned") == 0 && has_value) {
      const char* v = argv[++i];
      double h[4];
      int used = 0;
      if (std::sscanf(v, " %lf , %lf , %lf , %lf %n", &h[0], &h[1], &h[2], &h[3], &used) != 4 ||
          v[used] != '\0' || !std::isfinite(h[0] + h[1] + h[2] + h[3])) {
        std::fprintf(stderr, "pampc-board: --hover-ned wants NORTH,EAST,DOWN,HEADING_DEG (m, m, m, deg), got '%s'\n", v);
        return false;
      }
      for (int k = 0; k < 4; ++k) o.hover[k] = h[k];
      o.hover_given |= board::kHoverPosition | board::kHoverYaw;
    } else if ((std::strcmp(a, "--hover-north") == 0 || std::strcmp(a, "--hover-east") == 0 ||
                std::strcmp(a, "--hover-down") == 0 || std::strcmp(a, "--hover-heading-deg") == 0 ||
                std::strcmp(a, "--hover-thrust") == 0) &&
               has_value) {
      const char* v = argv[++i];
      char* end = nullptr;
      const double x = std::strtod(v, &end);
      if (end == v || *end != '\0' || !std::isfinite(x)) {
        std::fprintf(stderr, "pampc-board: %s wants a number, got '%s'\n", a, v);
        return false;
      }
      if (std::strcmp(a, "--hover-thrust") == 0) {
        o.hover_thrust = x;
      } else if (std::strcmp(a, "--hover-heading-deg") == 0) {
        o.hover[3] = x;
        o.hover_given |= board::kHoverYaw;
      } else {
        const int k = std::strcmp(a, "--hover-north") == 0 ? 0 : (std::strcmp(a, "--hover-east") == 0 ? 1 : 2);
        o.hover[k] = x;
        o.hover_given |= 1u << k;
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

// Defaults -> --params file -> --set -> --hover* / --hover-thrust, then the complete set is
// checked. False (with every reason printed) if anything is refused; `out` is untouched then.
bool loadSettings(const Options& o, board::BoardSettings<Scalar>& out, int* file_keys) {
  board::BoardSettings<Scalar> s = out;
  std::vector<std::string> errors;
  if (o.params_path != nullptr && !board::readSettingsFile(o.params_path, s, errors, file_keys)) {
    for (const std::string& e : errors) std::fprintf(stderr, "pampc-board: %s\n", e.c_str());
    std::fprintf(stderr, "pampc-board: refusing to start: %zu error(s) in the parameter file %s; "
                 "nothing was applied\n", errors.size(), o.params_path);
    return false;
  }
  for (const std::string& kv : o.sets) {
    const std::size_t eq = kv.find('=');
    std::string reason = "wants NAME=VALUE";
    if (eq == std::string::npos || !board::applySetting(s, kv.substr(0, eq), kv.substr(eq + 1), reason)) {
      std::fprintf(stderr, "pampc-board: --set %s refused (%s)\n", kv.c_str(), reason.c_str());
      return false;
    }
  }
  for (int k = 0; k < 3; ++k)
    if (o.hover_given & (1u << k)) s.hover_position_ned_m[k] = o.hover[k];
  if (o.hover_given & board::kHoverYaw) s.hover_heading_deg = o.hover[3];
  s.hover_set |= o.hover_given;
  if (o.hover_thrust >= 0.0) s.hover_thrust_normalised = o.hover_thrust;
  std::string reason;
  if (!board::validateSettings(s, reason)) {
    std::fprintf(stderr, "pampc-board: parameters refused (%s%s): %s\n",
                 o.params_path ? "file " : "defaults", o.params_path ? o.params_path : "",
                 reason.c_str());
    return false;
  }
  out = s;
  return true;
}

}  // namespace

int main(int argc, char** argv) {
  Options opt;
  if (!parse(argc, argv, opt)) return 2;

  static board::BoardSettings<Scalar> settings;  // defaults; static: the store is ~1 KB
  int file_keys = 0;
  if (!loadSettings(opt, settings, &file_keys)) return 2;
  g_params = settings.controller;
  char hover_text[200] = "hold at the first estimate";
  if (settings.operator_modes)
    std::snprintf(hover_text, sizeof hover_text,
                  "operator modes (engage %s, hold the pose; goals over MAVLink from ground station "
                  "system %d; docs/px4-offboard.md)",
                  settings.operator_config.engage == app::EngageSource::kPx4Offboard
                      ? "when PX4 is armed in offboard"
                      : "at the first estimate",
                  settings.gcs_system);
  double hover_enu_m[3] = {0.0, 0.0, 0.0};
  double hover_yaw_enu_rad = 0.0;
  board::hoverSetpointEnu(settings.hover_position_ned_m, settings.hover_heading_deg, hover_enu_m,
                          &hover_yaw_enu_rad);
  if (settings.hasHoverReference())
    std::snprintf(hover_text, sizeof hover_text,
                  "NED (%.2f, %.2f, %.2f) m, heading %.1f deg (world ENU (%.2f, %.2f, %.2f) m, yaw %.1f deg)",
                  settings.hover_position_ned_m[0], settings.hover_position_ned_m[1],
                  settings.hover_position_ned_m[2], settings.hover_heading_deg, hover_enu_m[0],
                  hover_enu_m[1], hover_enu_m[2], hover_yaw_enu_rad * 180.0 / 3.14159265358979323846);
  char params_text[440];
  std::snprintf(params_text, sizeof params_text,
                "%s%s (%d keys), %zu --set; hover reference %s; PX4 hover thrust %.3f",
                opt.params_path ? "file " : "", opt.params_path ? opt.params_path : "defaults",
                file_keys, opt.sets.size(), hover_text, settings.hover_thrust_normalised);
  if (opt.list_params) {  // the parameter protocol's table, with the values this set would fly
    std::printf("| param_index | MAVLink param_id | parameter file name | value | set in flight |\n|---|---|---|---|---|\n");
    for (int i = 0; i < app::kParamCount; ++i) {
      double v = 0.0;
      (void)g_params.get(app::kParamIds[i].name, &v);
      std::printf("| %d | `%s` | `%s` | %.9g | %s |\n", i, app::kParamIds[i].mav_id, app::kParamIds[i].name, v,
                  app::kParamIds[i].in_flight ? "yes" : "no (shapes the solver)");
    }
    return 0;
  }
  if (opt.check_only) {
    std::fprintf(stderr, "pampc-board: parameters OK: %s\n", params_text);
    return 0;
  }

  app::FlightAppHal<Scalar> io{&g_clock, &g_estimates, &g_pois, &g_commands, nullptr, nullptr,
                               &g_log};
  io.telemetry = &g_telemetry;
  const char* io_text = "STAND-IN (no estimator, commands discarded)";
#if PAMPC_BOARD_HAS_MAVLINK
  static char io_line[320];
  if (opt.io == IoKind::kMavlink) {
    mavlink::UdpLinkParams<Scalar> link;
    link.bind_address = opt.bind_host;
    link.bind_port = opt.bind_port;
    link.remote_address = opt.peer_host[0] != '\0' ? opt.peer_host : nullptr;
    link.remote_port = opt.peer_port;
    link.thrust_map.hover_thrust_normalised = static_cast<Scalar>(settings.hover_thrust_normalised);
    link.thrust_map.gravity_m_s2 = g_params.staged().gravity_m_s2;  // the controller's hover thrust
    link.gcs_system = static_cast<std::uint8_t>(settings.gcs_system);
    // Stamps: the estimate's time of validity (docs/px4-offboard.md "What a stamp means").
    link.stamp_source = static_cast<mavlink::StampSource>(settings.stamp_source);
    link.poi_stamp_source = static_cast<mavlink::StampSource>(settings.poi_stamp_source);
    link.board_monotonic_epoch_ns = g_clock.epochRawNs();  // for a PAMPC_POI on CLOCK_MONOTONIC
    link.stamp_max_age_s = settings.stamp_max_age_s;
    link.stamp_future_tolerance_s = settings.stamp_future_tolerance_s;
    link.time_sync.max_rtt_ns = static_cast<std::int64_t>(settings.timesync_max_rtt_s * 1e9);
    if (g_udp.open(link) != Status::kOk) {
      std::fprintf(stderr, "pampc-board: cannot open the MAVLink UDP link on %s:%u (%s)\n",
                   opt.bind_host, static_cast<unsigned>(opt.bind_port),
                   std::strerror(g_udp.lastErrno()));
      return 2;
    }
    io.estimates = &g_udp;
    io.pois = &g_udp;
    io.commands = &g_udp;
    io.operator_link = &g_udp;
    io.param_link = &g_udp;
    g_link_stamps = true;
    g_telemetry.setLink(&g_udp);
    char peer[80] = "the flight controller's (system 1, component 1) address";
    if (opt.peer_host[0] != '\0')
      std::snprintf(peer, sizeof peer, "%s:%u", opt.peer_host, static_cast<unsigned>(opt.peer_port));
    static const char* const kStampNames[] = {"reception", "time_usec via TIMESYNC", "time_usec on CLOCK_MONOTONIC"};
    std::snprintf(io_line, sizeof io_line, "MAVLink/UDP bound %s:%u, peer %s; stamps: odometry %s, poi %s",
                  opt.bind_host, static_cast<unsigned>(g_udp.boundPort()), peer,
                  kStampNames[settings.stamp_source], kStampNames[settings.poi_stamp_source]);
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
  if (settings.operator_modes &&
      g_app->configureOperatorModes(settings.operator_config, &reason) != Status::kOk) {
    std::fprintf(stderr, "pampc-board: operator modes refused: %s\n", reason ? reason : "?");
    return 2;
  }
  if (g_app->rateLoop().configure(settings.vehicle) != Status::kOk) {
    std::fprintf(stderr, "pampc-board: vehicle parameters refused\n");
    return 2;
  }
  if (settings.hasHoverReference()) {
    const Vec3<Scalar> p(static_cast<Scalar>(hover_enu_m[0]), static_cast<Scalar>(hover_enu_m[1]),
                         static_cast<Scalar>(hover_enu_m[2]));
    if (g_app->setHoverReference(p, static_cast<Scalar>(hover_yaw_enu_rad), false) != Status::kOk) {
      std::fprintf(stderr, "pampc-board: hover reference refused\n");
      return 2;
    }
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
  // The telemetry log (hal/linux/telemetry_log.hpp), also started before mlockall.
  static std::string telemetry_path;
  if (opt.telemetry_log_path != nullptr) {
    if (std::strcmp(opt.telemetry_log_path, "none") != 0) telemetry_path = opt.telemetry_log_path;
  } else if (log_file != nullptr && log_file != stderr) {
    telemetry_path = std::string(opt.log_path) + ".telemetry.csv";
  }
  std::FILE* telemetry_file = nullptr;
  if (!telemetry_path.empty()) {
    telemetry_file = std::fopen(telemetry_path.c_str(), "w");
    if (telemetry_file == nullptr) {
      std::fprintf(stderr, "pampc-board: cannot open telemetry log '%s'\n", telemetry_path.c_str());
      return 2;
    }
    g_telemetry.startLog(telemetry_file);
  }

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
  std::fprintf(stderr, "pampc-board: parameters: %s\n", params_text);

  const rt::LoopStats stats = loop.run([](const rt::TickContext& ctx) {
    if (ctx.previous_overran) g_app->reportOverrun();
    const double now_s = g_clock.now_s();
    if (g_time.due(now_s) && g_app->timeRebaseSafe()) {
      g_app->rebaseTime(static_cast<Scalar>(g_time.rebase(now_s)));
#if PAMPC_BOARD_HAS_MAVLINK
      if (g_link_stamps) g_udp.setStampEpoch(g_time.epoch());
#endif
    }
    g_app->controlTick(g_time.seconds<Scalar>(now_s));
  });
  rt::removeStopSignals();
  drain.stop();
  g_telemetry.stopLog();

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
  const ControllerCounters& cc = g_app->controller().counters();
  std::fprintf(stderr,
               "pampc-board: output edge: %u commands non-finite and %u out of bounds before the "
               "clamp, %u clamped or replaced, %u replaced by the app; %u PAMPC, %u replayed, %u "
               "hover-hold ticks\n",
               cc.pre_clamp_non_finite, cc.pre_clamp_out_of_bounds, cc.output_clamped,
               c.commands_replaced, cc.pampc_ticks, cc.shifted_solution_ticks, cc.hover_hold_ticks);
  if (g_app->operatorModesOn())
    std::fprintf(stderr,
                 "pampc-board: operator modes: %u changes, %u requests (%u refused), ended in %s; "
                 "app time re-based %u times\n",
                 c.operator_transitions, c.operator_requests, c.operator_refusals,
                 operatorModeName(g_app->operatorModes().mode()), c.time_rebases);
#if PAMPC_BOARD_HAS_MAVLINK
  if (opt.io == IoKind::kMavlink) {
    const mavlink::UdpLinkCounters& u = g_udp.counters();
    std::fprintf(stderr,
                 "pampc-board: MAVLink: %u datagrams in, %u odometry (%u rejected), %u poi, %u "
                 "setpoints sent, %u heartbeats, %u idle commands withheld, %u withheld on "
                 "timeout, %u send errors; dropped: %u frames of another system, %u of another "
                 "component, %u datagrams of another host%s\n",
                 u.datagrams_in, u.odometry_in, u.odometry_rejected, u.poi_in, u.setpoints_out,
                 u.heartbeats_out, u.idle_withheld, u.commands_withheld, u.send_errors,
                 u.frames_wrong_system, u.frames_wrong_component, u.datagrams_wrong_address,
                 u.odometry_in == 0 ? "; NO ESTIMATE ARRIVED: controller stayed idle, no setpoints"
                                    : "");
    // Which stamp each estimate got, and the clock sync it came from (issue 12).
    const mavlink::TimeSync& sync = g_udp.timeSync();
    const mavlink::TimeSyncStats& ts = sync.stats();
    std::fprintf(stderr,
                 "pampc-board: stamps: odometry %u at the sender's time, %u at reception; poi %u / "
                 "%u; refused %u in the future, %u too old, %u zero; time sync %s, offset %.6f s, "
                 "rtt %.3f ms (last %.3f ms), %u requests, %u answers used, %u unknown, %u slow, "
                 "%u clock jumps; %u answers to the flight controller's requests\n",
                 u.odometry_stamped_sender, u.odometry_stamped_reception, u.poi_stamped_sender,
                 u.poi_stamped_reception, u.stamps_refused_future, u.stamps_refused_stale,
                 u.stamps_refused_zero, g_udp.timeSynced() ? "synced" : "NOT synced",
                 static_cast<double>(sync.offsetNs()) * 1e-9, static_cast<double>(sync.bestRttNs()) * 1e-6,
                 static_cast<double>(ts.last_rtt_ns) * 1e-6, ts.requests_out, ts.answers_accepted,
                 ts.answers_unknown_ts1, ts.answers_rtt_too_large, ts.resets, u.timesync_answers_out);
    g_udp.close();
  }
#endif
  if (log_file != nullptr && log_file != stderr) std::fclose(log_file);
  if (telemetry_file != nullptr) {
    std::fprintf(stderr, "pampc-board: telemetry: %llu records written to %s, %u dropped\n",
                 static_cast<unsigned long long>(g_telemetry.written()), telemetry_path.c_str(),
                 g_telemetry.droppedRecords());
    std::fclose(telemetry_file);
  }
  return 0;
}
