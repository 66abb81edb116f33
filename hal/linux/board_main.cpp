// pampc-board: the firmware app on the linux HAL, 100 Hz real-time loop.
//
//   pampc-board [--duration-s S] [--rate-hz HZ] [--priority P] [--cpu N] [--no-mlock]
//               [--log FILE|-|none] [--set NAME=VALUE ...]
//
// I/O is STAND-IN for now (hal/linux/standin_io.hpp): no estimator is connected, so the estimate
// is invalid, the controller never initialises and commands idle; commands are discarded (as if
// PX4 closed the rate loop). The MAVLink estimator / flight-controller link replaces the three
// stand-ins (issue 6). Everything else is what will fly: the loop, the privileges, the log.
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
hal::RingLogSink<Scalar, kLogRecords> g_log;
app::ControllerParameterStore<Scalar> g_params;
app::FlightApp<Scalar> g_app(app::FlightAppHal<Scalar>{&g_clock, &g_estimates, &g_pois, &g_commands,
                                                       nullptr, nullptr, &g_log});

struct Options {
  double duration_s = 0.0;  // 0: until SIGINT / SIGTERM
  double rate_hz = 100.0;
  int priority = 80;
  int cpu = -1;
  bool lock_memory = true;
  const char* log_path = "-";  // "-": stderr, "none": no log
};

void usage() {
  std::fprintf(stderr,
               "usage: pampc-board [--duration-s S] [--rate-hz HZ] [--priority P (0: no SCHED_FIFO)]\n"
               "                   [--cpu N] [--no-mlock] [--log FILE|-|none] [--set NAME=VALUE ...]\n");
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

  const char* reason = nullptr;
  if (g_app.configure(g_params.staged(), &reason) != Status::kOk) {
    std::fprintf(stderr, "pampc-board: controller parameters refused: %s\n", reason ? reason : "?");
    return 2;
  }
  if (g_app.rateLoop().configure(VehicleParams<Scalar>()) != Status::kOk) {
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
               "pampc-board: %.0f Hz, scalar %s, SCHED_FIFO %s, affinity %s, mlockall %s; I/O: "
               "STAND-IN (no estimator, commands discarded)\n",
               opt.rate_hz, sizeof(Scalar) == 4 ? "float" : "double", granted.fifo ? "on" : "off",
               granted.affinity ? "on" : "off", granted.memory_locked ? "on" : "off");

  const rt::LoopStats stats = loop.run([](const rt::TickContext& ctx) {
    if (ctx.previous_overran) g_app.reportOverrun();
    g_app.controlTick(static_cast<Scalar>(g_clock.now_s()));
  });
  rt::removeStopSignals();
  drain.stop();

  const app::FlightAppCounters& c = g_app.counters();
  std::fprintf(stderr,
               "pampc-board: stopped after %llu ticks: %llu loop overruns (%llu periods skipped, "
               "max wake latency %.0f us, max tick %.0f us), %u compute overruns, %llu commands "
               "sent, %u log records dropped\n",
               static_cast<unsigned long long>(stats.ticks),
               static_cast<unsigned long long>(stats.overruns),
               static_cast<unsigned long long>(stats.skipped_periods),
               static_cast<double>(stats.max_wake_latency_ns) * 1e-3,
               static_cast<double>(stats.max_tick_ns) * 1e-3, c.overruns,
               static_cast<unsigned long long>(g_commands.count()), g_log.droppedRecords());
  if (log_file != nullptr && log_file != stderr) std::fclose(log_file);
  return 0;
}
