// pampc-timing: wall-clock statistics of the SQP-RTI tick (prepare + feedback) on the PAMPC OCP
// over a synthetic tick sequence (toolchain/timing/synthetic_scenario.hpp) or a SIL log.csv
// (--replay), idle or with busy worker threads on the other cores. Contract:
// ../../shared/DESIGN.md ("Timing analysis").
//
//   pampc-timing [--reference hover|circle] [--perception on|off] [--horizon-nodes N]
//                [--iterations K] [--load N] [--load-kind cpu|memory] [--pin CPU] [--fifo]
//                [--deadline-us D] [--scalar float|double] [--json]
//                [--callgrind-phase prepare|feedback|total]
//                [--shadow-phase none|prepare|feedback|total] [--replay LOG.csv]
//                [--adversarial [--seeds S] | --adversarial-case FAMILY:SEED]
//
// --adversarial: the feedback phase's worst case over an adversarial QP set (adversarial_set.hpp:
// estimates far from the prediction, input bounds tight around hover, a near-singular perception
// Hessian), S seeds per family (default 50): per family the median and maximum feedback time,
// the most working-set changes and interior-point iterations, fallbacks, statuses (unusable: the
// controller falls back) and whether every command of a usable status was finite and within the
// input bounds. Exit 3 if a cap was exceeded or such a command was not finite or out of bounds. --adversarial-case runs one case once (with --callgrind-phase
// feedback: its instructions).
//
// --replay LOG.csv: instead of the synthetic sequence, one tick per row of a pampc-sil log.csv
// (replay_log.hpp): PampcController (default ControllerParams, --horizon-nodes, --perception)
// gets the row's recorded estimate, its point of interest and its reference position / yaw as a
// hover setpoint; feedback(est, poi, t) is timed as "feedback", prepare(t) as "prepare". The
// controller initialises (untimed, like the SIL's init tick) at the first row with a usable
// estimate; rows before that are idle ticks. --iterations is ignored (ticks = rows).
// --shadow-phase (instruction counting, instructions-armhf.sh): every tick also copies the OCP
// and the solver into a scratch pair (before feedback and again before shift + prepare) and runs
// PHASE on the copy (none: the copies only). The copy runs exactly the instructions of the real
// phase, so the guest instruction count of a PHASE run minus that of a none run is PHASE's
// instructions over the K ticks; nothing else differs (no clocks, no statistics are taken).
//
// Each tick: feedback(x_hat) (timed: "feedback"), the plant (the model, integrated finely) and
// the next references (not timed), shift + prepare (timed: "prepare"). tick = dt = 0.1 s, so the
// shift moves by exactly one node. The estimate is the plant state plus seeded noise (1 mm, 1 mm/s).
// --callgrind-phase: under valgrind --tool=callgrind --collect-atstart=no, collects only the
// chosen phase of the measured ticks (instructions.sh divides by K).
// --load N: N background threads, pinned round-robin to the cores other than --pin (unpinned
// when --pin is not given). cpu: a floating-point loop in registers; memory: a read-modify-write
// stream over 64 MiB per worker (far larger than any L2/L3 here), which competes for the memory
// bus and the shared cache. --fifo: SCHED_FIFO for the measuring thread where permitted.
#include <alloca.h>
#include <pthread.h>
#include <sched.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <cerrno>
#include <cstdint>
#include <fstream>
#include <memory>
#include <random>
#include <string>
#include <thread>
#include <vector>

#if __has_include(<valgrind/callgrind.h>)
#include <valgrind/callgrind.h>
#define PAMPC_TOGGLE_COLLECT() CALLGRIND_TOGGLE_COLLECT
#else
#define PAMPC_TOGGLE_COLLECT() \
  do {                         \
  } while (0)
#endif

#include "firmware/control/pampc_controller.hpp"
#include "firmware/solver/sqp_rti_instances.hpp"
#include "toolchain/timing/adversarial_set.hpp"
#include "toolchain/timing/replay_log.hpp"
#include "toolchain/timing/synthetic_scenario.hpp"

namespace {

using Clock = std::chrono::steady_clock;
constexpr int kCap = 80;

struct Options {
  pampc::timing::ReferenceKind reference = pampc::timing::ReferenceKind::kHover;
  bool perception = true;
  int horizon_nodes = 20;
  int iterations = 10000;
  int load = 0;
  bool load_memory = false;  // --load-kind memory
  int pin = -1;
  bool fifo = false;
  double deadline_us = 10000;
  bool json = false;
  std::string scalar = (std::strcmp(PAMPC_STRINGIFY_SCALAR, "float") == 0) ? "float" : "double";
  std::string callgrind_phase;  // empty: none
  std::string shadow_phase;     // empty: off; none|prepare|feedback|total
  std::string replay_path;      // empty: synthetic sequence
  bool adversarial = false;      // --adversarial or --adversarial-case
  int seeds = 50;                // --seeds: adversarial cases per family
  bool adversarial_single = false;
  pampc::timing::AdversarialFamily adversarial_family = pampc::timing::AdversarialFamily::kNominal;
  int adversarial_seed = 0;
  bool adversarial_feedback = true;  // FAMILY:SEED:0 runs the case without its feedback
};

struct Stats {
  double mean = 0, std = 0, p50 = 0, p99 = 0, p999 = 0, max = 0;
};

Stats statsOf(std::vector<double> v) {
  Stats s;
  if (v.empty()) return s;
  double sum = 0;
  for (double x : v) sum += x;
  s.mean = sum / v.size();
  double var = 0;
  for (double x : v) var += (x - s.mean) * (x - s.mean);
  s.std = std::sqrt(var / v.size());
  std::sort(v.begin(), v.end());
  auto q = [&](double p) {
    const size_t i = static_cast<size_t>(std::ceil(p * v.size())) - 1;
    return v[std::min(v.size() - 1, std::max<size_t>(0, i))];
  };
  s.p50 = q(0.5);
  s.p99 = q(0.99);
  s.p999 = q(0.999);
  s.max = v.back();
  return s;
}

// Whether we run under user-mode emulation, and the evidence (empty when native). qemu-user
// fakes uname(), but not /proc/sys/kernel/arch (Linux >= 6.1: the real kernel's machine) and,
// in qemu 7.2, not /proc/cpuinfo for arm (an x86 host's "vendor_id" lines show through).
// PAMPC_EMULATED=0|1 overrides; QEMU_LD_PREFIX is what the emulator runner may set.
std::string emulationEvidence() {
  if (const char* e = std::getenv("PAMPC_EMULATED"))
    return std::strcmp(e, "0") != 0 ? "PAMPC_EMULATED is set" : "";
#if defined(__arm__) || defined(__aarch64__)
  {
    std::ifstream f("/proc/sys/kernel/arch");
    std::string arch;
    if (f >> arch && arch.rfind("arm", 0) != 0 && arch.rfind("aarch64", 0) != 0)
      return "ARM build on a " + arch + " kernel (/proc/sys/kernel/arch)";
  }
  {
    std::ifstream f("/proc/cpuinfo");
    std::string line;
    while (std::getline(f, line))
      if (line.rfind("vendor_id", 0) == 0) return "ARM build, x86 /proc/cpuinfo (" + line + ")";
  }
#endif
  if (std::getenv("QEMU_LD_PREFIX") != nullptr) return "QEMU_LD_PREFIX is set";
  return "";
}

bool pinTo(int cpu) {
  cpu_set_t set;
  CPU_ZERO(&set);
  CPU_SET(cpu, &set);
  return pthread_setaffinity_np(pthread_self(), sizeof(set), &set) == 0;
}

void usage() {
  std::fprintf(stderr,
               "usage: pampc-timing [--reference hover|circle] [--perception on|off]\n"
               "  [--horizon-nodes N (1..%d, default 20)] [--iterations K (default 10000)]\n"
               "  [--load N busy workers] [--load-kind cpu|memory (default cpu)] [--pin CPU]\n"
               "  [--fifo (SCHED_FIFO where permitted)] [--deadline-us D (default 10000)]\n"
               "  [--scalar float|double] [--json] [--callgrind-phase prepare|feedback|total]\n"
               "  [--shadow-phase none|prepare|feedback|total] [--replay LOG.csv]\n"
               "  [--adversarial [--seeds S (default 50)] | --adversarial-case FAMILY:SEED[:0]]\n"
               "  (families: nominal, estimate-jump, tight-bounds, ill-conditioned)\n",
               kCap);
}

bool parse(int argc, char** argv, Options& o) {
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    auto next = [&](const char*& v) {
      if (i + 1 >= argc) return false;
      v = argv[++i];
      return true;
    };
    const char* v = nullptr;
    if (a == "--json") {
      o.json = true;
    } else if (a == "--fifo") {
      o.fifo = true;
    } else if (a == "--adversarial") {
      o.adversarial = true;
    } else if (a == "--help" || a == "-h") {
      usage();
      std::exit(0);
    } else if (!next(v)) {
      std::fprintf(stderr, "pampc-timing: %s needs a value\n", a.c_str());
      return false;
    } else if (a == "--reference") {
      if (std::strcmp(v, "hover") == 0) o.reference = pampc::timing::ReferenceKind::kHover;
      else if (std::strcmp(v, "circle") == 0) o.reference = pampc::timing::ReferenceKind::kCircle;
      else return false;
    } else if (a == "--perception") {
      if (std::strcmp(v, "on") == 0) o.perception = true;
      else if (std::strcmp(v, "off") == 0) o.perception = false;
      else return false;
    } else if (a == "--horizon-nodes") {
      o.horizon_nodes = std::atoi(v);
      if (o.horizon_nodes < 1 || o.horizon_nodes > kCap) return false;
    } else if (a == "--iterations") {
      o.iterations = std::atoi(v);
      if (o.iterations < 1) return false;
    } else if (a == "--load") {
      o.load = std::atoi(v);
      if (o.load < 0 || o.load > 256) return false;
    } else if (a == "--load-kind") {
      if (std::strcmp(v, "cpu") == 0) o.load_memory = false;
      else if (std::strcmp(v, "memory") == 0) o.load_memory = true;
      else return false;
    } else if (a == "--pin") {
      o.pin = std::atoi(v);
      if (o.pin < 0) return false;
    } else if (a == "--deadline-us") {
      o.deadline_us = std::atof(v);
      if (!(o.deadline_us > 0)) return false;
    } else if (a == "--scalar") {
      o.scalar = v;
      if (o.scalar != "float" && o.scalar != "double") return false;
    } else if (a == "--callgrind-phase") {
      o.callgrind_phase = v;
      if (o.callgrind_phase != "prepare" && o.callgrind_phase != "feedback" &&
          o.callgrind_phase != "total")
        return false;
    } else if (a == "--shadow-phase") {
      o.shadow_phase = v;
      if (o.shadow_phase != "none" && o.shadow_phase != "prepare" &&
          o.shadow_phase != "feedback" && o.shadow_phase != "total")
        return false;
    } else if (a == "--replay") {
      o.replay_path = v;
      if (o.replay_path.empty()) return false;
    } else if (a == "--seeds") {
      o.seeds = std::atoi(v);
      if (o.seeds < 1 || o.seeds > 100000) return false;
    } else if (a == "--adversarial-case") {
      const std::string c = v;
      const std::size_t colon = c.find(':');
      if (colon == std::string::npos ||
          !pampc::timing::parseFamily(c.substr(0, colon), &o.adversarial_family))
        return false;
      o.adversarial_seed = std::atoi(c.c_str() + colon + 1);
      if (o.adversarial_seed < 0) return false;
      const std::size_t colon2 = c.find(':', colon + 1);  // FAMILY:SEED:0 = without the feedback
      if (colon2 != std::string::npos) {
        if (c.substr(colon2 + 1) != "0" && c.substr(colon2 + 1) != "1") return false;
        o.adversarial_feedback = c.substr(colon2 + 1) == "1";
      }
      o.adversarial = o.adversarial_single = true;
    } else {
      std::fprintf(stderr, "pampc-timing: unknown option %s\n", a.c_str());
      return false;
    }
  }
  return true;
}

struct Result {
  std::vector<double> prepare_us, feedback_us, total_us;
  int failures = 0;
  std::string error;
  // replay only
  int init_ticks = 0, idle_ticks = 0, fallback_ticks = 0;

  // One measured tick: the two phases' durations and their sum, in microseconds.
  template <class Duration>
  void recordTick(Duration feedback, Duration prepare) {
    const double fb = std::chrono::duration<double, std::micro>(feedback).count();
    const double pr = std::chrono::duration<double, std::micro>(prepare).count();
    feedback_us.push_back(fb);
    prepare_us.push_back(pr);
    total_us.push_back(fb + pr);
  }
};

template <typename S>
Result run(const Options& o) {
  using Ocp = pampc::PampcOcp<S, kCap>;
  using Solver = pampc::SqpRti<Ocp>;
  using Sc = pampc::timing::SyntheticScenario<S, kCap>;
  Result res;
  auto ocp = std::make_unique<Ocp>();
  auto sqp = std::make_unique<Solver>();
  Sc sc;
  sc.kind = o.reference;
  if (ocp->setHorizon(o.horizon_nodes, S(0.1)) != pampc::Status::kOk) {
    res.error = "horizon refused";
    return res;
  }
  (void)ocp->setPerceptionEnabled(o.perception);
  pampc::Vec<S, pampc::kNx> x;
  sc.setReferences(*ocp, 0.0);
  const pampc::Status s0 = sc.startConverged(*ocp, *sqp, x);
  if (s0 != pampc::Status::kOk) {
    res.error = std::string("initialisation failed: ") + pampc::toString(s0);
    return res;
  }
  std::mt19937 rng(42);
  std::normal_distribution<double> noise(0.0, 1e-3);
  res.prepare_us.reserve(o.iterations);
  res.feedback_us.reserve(o.iterations);
  res.total_us.reserve(o.iterations);
  const bool cg_fb = o.callgrind_phase == "feedback" || o.callgrind_phase == "total";
  const bool cg_pr = o.callgrind_phase == "prepare" || o.callgrind_phase == "total";
  // --shadow-phase: the scratch pair (allocated in every shadow mode, so it cancels too)
  const bool shadow = !o.shadow_phase.empty();
  // volatile: read every tick, so the compiler cannot unswitch the loop into one version per
  // mode (versions whose other instructions differ by a few per tick would not cancel)
  const volatile bool sh_fb = o.shadow_phase == "feedback" || o.shadow_phase == "total";
  const volatile bool sh_pr = o.shadow_phase == "prepare" || o.shadow_phase == "total";
  std::unique_ptr<Ocp> ocp_copy;
  std::unique_ptr<Solver> sqp_copy;
  if (shadow) {
    ocp_copy = std::make_unique<Ocp>(*ocp);
    sqp_copy = std::make_unique<Solver>(*sqp);
  }
  // no clock reads when counting instructions: their cost is not the controller's
  auto now = [shadow] { return shadow ? Clock::time_point{} : Clock::now(); };
  double t = 0;
  for (int k = 0; k < o.iterations; ++k) {
    pampc::Vec<S, pampc::kNx> x_hat = x;
    for (int j : {0, 1, 2, 7, 8, 9}) x_hat[j] += S(noise(rng));
    if (shadow) {
      *ocp_copy = *ocp;
      *sqp_copy = *sqp;
      if (sh_fb) (void)sqp_copy->feedback(*ocp_copy, x_hat);
    }
    if (cg_fb) PAMPC_TOGGLE_COLLECT();
    const auto t0 = now();
    const pampc::Status fs = sqp->feedback(*ocp, x_hat);
    const auto t1 = now();
    if (cg_fb) PAMPC_TOGGLE_COLLECT();
    if (!pampc::isUsable(fs)) ++res.failures;
    Sc::simulatePlant(*ocp, x, sqp->input(0), S(0.1));
    t += 0.1;
    sc.setReferences(*ocp, t);
    if (shadow) {
      *ocp_copy = *ocp;
      *sqp_copy = *sqp;
      if (sh_pr) {
        sqp_copy->shift(*ocp_copy);
        (void)sqp_copy->prepare(*ocp_copy);
      }
    }
    if (cg_pr) PAMPC_TOGGLE_COLLECT();
    const auto t2 = now();
    sqp->shift(*ocp);
    const pampc::Status ps = sqp->prepare(*ocp);
    const auto t3 = now();
    if (cg_pr) PAMPC_TOGGLE_COLLECT();
    if (!pampc::isUsable(ps)) ++res.failures;
    res.recordTick(t1 - t0, t3 - t2);
  }
  return res;
}

// --replay: one controller tick per log row (see the header comment).
template <typename S>
Result runReplay(const Options& o, const std::vector<pampc::timing::ReplayRow>& rows) {
  using Controller = pampc::PampcController<S>;
  Result res;
  auto ctrl = std::make_unique<Controller>();  // hundreds of kB: heap (host tool)
  pampc::ControllerParams<S> p;
  p.horizon_s = S(o.horizon_nodes) * p.dt_s;
  p.perception_enabled = o.perception;
  const char* why = nullptr;
  if (ctrl->configure(p, &why) != pampc::Status::kOk) {
    res.error = std::string("the controller refused its parameters: ") + (why ? why : "?");
    return res;
  }
  res.prepare_us.reserve(rows.size());
  res.feedback_us.reserve(rows.size());
  res.total_us.reserve(rows.size());
  bool have_ref = false;
  pampc::timing::ReplayRow last_ref;
  for (const pampc::timing::ReplayRow& r : rows) {
    const S t = S(r.t_s);
    pampc::StateEstimate<S> est;
    est.stamp_s = S(r.est_stamp_s);
    for (int i = 0; i < pampc::kNx; ++i) est.x[i] = S(r.est_x[i]);
    est.valid = r.est_valid;
    pampc::PoiMeasurement<S> poi;
    poi.stamp_s = S(r.poi_stamp_s);
    poi.position_w = pampc::Vec3<S>(S(r.poi_w_m[0]), S(r.poi_w_m[1]), S(r.poi_w_m[2]));
    poi.velocity_w = pampc::Vec3<S>(S(r.poi_v_m_s[0]), S(r.poi_v_m_s[1]), S(r.poi_v_m_s[2]));
    poi.tracked_features = static_cast<std::uint16_t>(std::min(r.tracked_features, 65535));
    poi.valid = r.poi_exists;
    // the hover setpoint, re-sent only when the logged reference changes (as the SIL does)
    if (!have_ref || std::memcmp(r.ref_p_m, last_ref.ref_p_m, sizeof r.ref_p_m) != 0 ||
        r.ref_yaw_rad != last_ref.ref_yaw_rad || r.ref_free_heading != last_ref.ref_free_heading) {
      ctrl->setHoverReference(pampc::Vec3<S>(S(r.ref_p_m[0]), S(r.ref_p_m[1]), S(r.ref_p_m[2])),
                              S(r.ref_yaw_rad), r.ref_free_heading);
      last_ref = r;
      have_ref = true;
    }
    if (!ctrl->isInitialised() && ctrl->initialise(est) == pampc::Status::kOk) ++res.init_ticks;
    const auto t0 = Clock::now();
    const pampc::RateCommand<S> cmd = ctrl->feedback(est, poi, t);
    const auto t1 = Clock::now();
    const pampc::Status ps = ctrl->prepare(t);
    const auto t2 = Clock::now();
    if (cmd.source == pampc::CommandSource::kIdle) ++res.idle_ticks;
    else if (cmd.source != pampc::CommandSource::kPampc) ++res.fallback_ticks;
    if (ctrl->isInitialised() && !pampc::isUsable(ps)) ++res.failures;
    if (cmd.fallback_reasons & pampc::kFallbackSolverFailed) ++res.failures;
    res.recordTick(t1 - t0, t2 - t1);
  }
  return res;
}

void printStatsJson(const char* name, const Stats& s, bool last) {
  std::printf("  \"%s\": {\"mean\": %.3f, \"std\": %.3f, \"p50\": %.3f, \"p99\": %.3f, "
              "\"p999\": %.3f, \"max\": %.3f}%s\n",
              name, s.mean, s.std, s.p50, s.p99, s.p999, s.max, last ? "" : ",");
}

void printStatsText(const char* name, const Stats& s) {
  std::printf("%-9s mean %9.2f  std %8.2f  p50 %9.2f  p99 %9.2f  p99.9 %9.2f  max %9.2f\n",
              name, s.mean, s.std, s.p50, s.p99, s.p999, s.max);
}

// One background worker: signals `ready` once it is loading the machine, then works until `stop`,
// counting rounds of work in `rounds` (proof it ran during the measurement).
void loadWorker(const std::atomic<bool>& stop, bool memory, std::atomic<int>& ready,
                std::atomic<std::uint64_t>& rounds) {
  if (!memory) {
    ready.fetch_add(1);
    volatile double sink = 1.0;
    while (!stop.load(std::memory_order_relaxed)) {
      for (int i = 0; i < 10000; ++i) sink = sink * 1.0000001 + 1e-9;
      rounds.fetch_add(1, std::memory_order_relaxed);
    }
    return;
  }
  constexpr std::size_t kBytes = std::size_t(64) << 20;  // 64 MiB: misses every cache level
  constexpr std::size_t kChunkWords = (std::size_t(1) << 20) / sizeof(std::uint64_t);  // 1 MiB
  std::vector<std::uint64_t> buf(kBytes / sizeof(std::uint64_t), 1);  // touched: pages resident
  ready.fetch_add(1);
  for (std::size_t base = 0; !stop.load(std::memory_order_relaxed);
       base = (base + kChunkWords) % buf.size()) {
    // one word per 64-byte line, so each access is a new line (bandwidth, not arithmetic)
    for (std::size_t i = base; i < base + kChunkWords; i += 8) buf[i] += 1;
    rounds.fetch_add(1, std::memory_order_relaxed);  // one round = 1 MiB streamed
  }
}

// ASCII histogram of `v` (us): 20 bins from the minimum to p99.9, the rest in one overflow row.
void printHistogram(const std::vector<double>& v, const Stats& s) {
  if (v.empty()) return;
  constexpr int kBins = 20, kWidth = 50;
  const double lo = *std::min_element(v.begin(), v.end());
  const double hi = std::max(s.p999, lo + 1e-3);
  const double w = (hi - lo) / kBins;
  int count[kBins + 1] = {};
  for (double x : v) count[x > hi ? kBins : std::min(kBins - 1, static_cast<int>((x - lo) / w))]++;
  const int peak = *std::max_element(count, count + kBins + 1);
  std::printf("histogram of total (us), %zu ticks:\n", v.size());
  for (int b = 0; b <= kBins; ++b) {
    const int bar = static_cast<int>(std::lround(double(count[b]) * kWidth / peak));
    if (b < kBins)
      std::printf("  %9.1f .. %9.1f |", lo + b * w, lo + (b + 1) * w);
    else
      std::printf("  %9.1f .. %9.1f |", hi, s.max);
    std::printf("%-*s %d\n", kWidth, std::string(static_cast<size_t>(bar), '#').c_str(), count[b]);
  }
}

// A string as JSON string content (quotes, backslashes, control characters escaped).
std::string jsonEscaped(const std::string& in) {
  std::string out;
  for (const unsigned char c : in) {
    if (c == '"' || c == '\\') {
      out += '\\';
      out += static_cast<char>(c);
    } else if (c < 0x20) {
      char b[8];
      std::snprintf(b, sizeof b, "\\u%04x", c);
      out += b;
    } else {
      out += static_cast<char>(c);
    }
  }
  return out;
}

// SCHED_FIFO for the calling thread; false (with errno in `err`) where not permitted.
bool requestFifo(int& err) {
  sched_param sp{};
  sp.sched_priority = std::min(80, sched_get_priority_max(SCHED_FIFO));
  err = pthread_setschedparam(pthread_self(), SCHED_FIFO, &sp);
  return err == 0;
}

void toggleCollect() { PAMPC_TOGGLE_COLLECT(); }

// --adversarial / --adversarial-case (see the header comment). Returns the exit code.
int runAdversarial(const Options& o, bool emulated) {
  namespace tm = pampc::timing;
  tm::AdversarialOptions ao;
  ao.horizon_nodes = o.horizon_nodes;
  ao.seeds = o.seeds;
  ao.single = o.adversarial_single;
  ao.single_family = o.adversarial_family;
  ao.single_seed = o.adversarial_seed;
  ao.single_feedback = o.adversarial_feedback;
  if (o.callgrind_phase == "feedback") ao.toggle_collect = toggleCollect;
  std::vector<tm::AdversarialCase> cases;
  tm::AdversarialCaps caps;
  std::string err;
  if (!tm::runAdversarialSet(o.scalar == "float", ao, &cases, &caps, &err)) {
    std::fprintf(stderr, "pampc-timing: %s\n", err.c_str());
    return 1;
  }
  auto capsHeld = [&caps](const tm::AdversarialCase& c) {
    return c.active_set_iterations <= caps.active_set_iterations &&
           c.ipm_iterations <= caps.ipm_iterations;
  };
  if (ao.single && !ao.single_feedback) {  // the baseline of an instruction difference
    std::printf("pampc-timing: adversarial case %s:%d without its feedback (baseline)\n",
                tm::familyName(ao.single_family), ao.single_seed);
    return 0;
  }
  if (ao.single) {
    const tm::AdversarialCase& c = cases.front();
    std::printf("pampc-timing: adversarial case %s:%d, N = %d, %s: feedback %.2f us, %d working-set "
                "changes, %d interior-point iterations, fallback %s, status %s, command %s\n",
                tm::familyName(c.family), c.seed, o.horizon_nodes, o.scalar.c_str(), c.feedback_us,
                c.active_set_iterations, c.ipm_iterations, c.fallback ? "yes" : "no",
                pampc::toString(c.status),
                c.command_within_bounds ? "finite, within bounds" : "NOT finite or out of bounds");
    return (capsHeld(c) && (!pampc::isUsable(c.status) || c.command_within_bounds)) ? 0 : 3;
  }
  struct FamilySummary {
    int cases = 0, max_as = 0, max_ipm = 0, fallbacks = 0, max_iterations = 0, unusable = 0;
    int bad_commands = 0, caps_exceeded = 0, worst_seed = 0;
    double p50_us = 0, max_us = 0;
  };
  FamilySummary fam[tm::kAdversarialFamilies];
  double worst_us = 0;
  const tm::AdversarialCase* worst = nullptr;
  for (int f = 0; f < tm::kAdversarialFamilies; ++f) {
    std::vector<double> us;
    FamilySummary& s = fam[f];
    for (const tm::AdversarialCase& c : cases) {
      if (static_cast<int>(c.family) != f) continue;
      ++s.cases;
      us.push_back(c.feedback_us);
      s.max_as = std::max(s.max_as, c.active_set_iterations);
      s.max_ipm = std::max(s.max_ipm, c.ipm_iterations);
      s.fallbacks += c.fallback;
      s.max_iterations += (c.status == pampc::Status::kMaxIterations);
      s.unusable += !pampc::isUsable(c.status);
      // a usable status must come with a finite command within the bounds; an unusable one is an
      // answer of its own (the controller falls back and keeps the old plan out of the output)
      s.bad_commands += pampc::isUsable(c.status) && !c.command_within_bounds;
      s.caps_exceeded += !capsHeld(c);
      if (c.feedback_us >= s.max_us) {
        s.max_us = c.feedback_us;
        s.worst_seed = c.seed;
      }
      if (c.feedback_us >= worst_us) {
        worst_us = c.feedback_us;
        worst = &c;
      }
    }
    s.p50_us = statsOf(us).p50;
  }
  int bad = 0, exceeded = 0;
  for (const FamilySummary& s : fam) {
    bad += s.bad_commands;
    exceeded += s.caps_exceeded;
  }
  if (o.json) {
    std::printf("{\n  \"adversarial\": true,\n  \"scalar\": \"%s\",\n  \"horizon_nodes\": %d,\n"
                "  \"seeds\": %d,\n  \"emulated\": %s,\n"
                "  \"caps\": {\"active_set_iterations\": %d, \"ipm_iterations\": %d, "
                "\"polish_rounds\": %d},\n  \"families\": [\n",
                o.scalar.c_str(), o.horizon_nodes, o.seeds, emulated ? "true" : "false",
                caps.active_set_iterations, caps.ipm_iterations, caps.polish_rounds);
    for (int f = 0; f < tm::kAdversarialFamilies; ++f) {
      const FamilySummary& s = fam[f];
      std::printf("    {\"family\": \"%s\", \"cases\": %d, \"feedback_p50_us\": %.3f, "
                  "\"feedback_max_us\": %.3f, \"worst_seed\": %d, \"max_active_set_iterations\": %d, "
                  "\"max_ipm_iterations\": %d, \"fallbacks\": %d, \"max_iterations_status\": %d, "
                  "\"unusable\": %d, \"bad_commands\": %d, \"caps_exceeded\": %d}%s\n",
                  tm::familyName(static_cast<tm::AdversarialFamily>(f)), s.cases, s.p50_us, s.max_us,
                  s.worst_seed, s.max_as, s.max_ipm, s.fallbacks, s.max_iterations, s.unusable,
                  s.bad_commands, s.caps_exceeded, f + 1 < tm::kAdversarialFamilies ? "," : "");
    }
    std::printf("  ],\n  \"worst_feedback_us\": %.3f,\n  \"worst_case\": \"%s:%d\",\n"
                "  \"caps_held\": %s,\n  \"commands_ok\": %s\n}\n",
                worst_us, worst ? tm::familyName(worst->family) : "", worst ? worst->seed : 0,
                exceeded == 0 ? "true" : "false", bad == 0 ? "true" : "false");
  } else {
    std::printf("pampc-timing: adversarial feedback set, N = %d, %s, %d seeds per family, feedback "
                "time = minimum of %d runs per case%s\n", o.horizon_nodes, o.scalar.c_str(),
                o.seeds, ao.repeats, emulated ? ", EMULATED (times are the emulator's)" : "");
    std::printf("caps: %d working-set changes, %d interior-point iterations, %d polish rounds\n",
                caps.active_set_iterations, caps.ipm_iterations, caps.polish_rounds);
    std::printf("%-16s %5s %8s %8s %5s %6s %6s %9s %8s %8s %7s\n", "family", "cases", "p50_us",
                "max_us", "worst", "ws_max", "ipm_max", "fallbacks", "max_iter", "unusable",
                "bad_cmd");
    for (int f = 0; f < tm::kAdversarialFamilies; ++f) {
      const FamilySummary& s = fam[f];
      std::printf("%-16s %5d %8.2f %8.2f %5d %6d %6d %9d %8d %8d %7d\n",
                  tm::familyName(static_cast<tm::AdversarialFamily>(f)), s.cases, s.p50_us, s.max_us,
                  s.worst_seed, s.max_as, s.max_ipm, s.fallbacks, s.max_iterations, s.unusable,
                  s.bad_commands);
    }
    std::printf("worst feedback %.2f us (%s:%d); caps held: %s; every usable command finite and "
                "within bounds: %s\n", worst_us, worst ? tm::familyName(worst->family) : "?",
                worst ? worst->seed : 0, exceeded == 0 ? "yes" : "NO", bad == 0 ? "yes" : "NO");
  }
  return (exceeded == 0 && bad == 0) ? 0 : 3;
}

// The whole tool; main() only fixes the stack's alignment first.
__attribute__((noinline)) int timingMain(int argc, char** argv) {
  Options o;
  if (!parse(argc, argv, o)) {
    usage();
    return 2;
  }
  const std::string emulation = emulationEvidence();
  const bool emulated = !emulation.empty();
  const bool replay = !o.replay_path.empty();
  if (o.adversarial) {
    if (replay || !o.shadow_phase.empty() || o.load > 0 ||
        (!o.callgrind_phase.empty() && o.callgrind_phase != "feedback")) {
      std::fprintf(stderr, "pampc-timing: --adversarial takes neither --replay, --shadow-phase nor "
                           "--load; its --callgrind-phase is feedback\n");
      return 2;
    }
    if (emulated)
      std::fprintf(stderr, "pampc-timing: EMULATED (%s): wall times are the emulator's, not the "
                           "target's\n", emulation.c_str());
    return runAdversarial(o, emulated);
  }
  std::vector<pampc::timing::ReplayRow> rows;
  bool replay_measured_poi = false;
  if (replay) {
    std::string err;
    if (!pampc::timing::readReplayLog(o.replay_path, rows, err, &replay_measured_poi)) {
      std::fprintf(stderr, "pampc-timing: %s\n", err.c_str());
      return 1;
    }
    if (!replay_measured_poi)  // an older log: say that the replay is not what the firmware saw
      std::fprintf(stderr, "pampc-timing: %s has no poi_meas_* columns: replaying the true point "
                   "of interest (no VIO drift, no POI faults)\n", o.replay_path.c_str());
    if (o.horizon_nodes > pampc::kDefaultHorizonCapacity) {
      std::fprintf(stderr, "pampc-timing: --replay runs PampcController (at most %d nodes)\n",
                   pampc::kDefaultHorizonCapacity);
      return 2;
    }
    if (!o.shadow_phase.empty() || !o.callgrind_phase.empty()) {
      std::fprintf(stderr, "pampc-timing: --shadow-phase / --callgrind-phase are synthetic-only\n");
      return 2;
    }
    o.iterations = static_cast<int>(rows.size());
  }
  if (emulated)  // said first and plainly (stderr, so --json output stays one object)
    std::fprintf(stderr, "pampc-timing: EMULATED (%s): wall times are the emulator's, not the "
                         "target's\n", emulation.c_str());
  bool pinned = true;
  if (o.pin >= 0) pinned = pinTo(o.pin);
  std::atomic<bool> stop{false};
  std::atomic<std::uint64_t> load_passes{0};
  std::atomic<int> load_ready{0};
  std::vector<std::thread> workers;
  const int ncpu = static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
  if (o.load > 0 && o.pin >= 0 && ncpu < 2)
    std::fprintf(stderr, "pampc-timing: one CPU only: load workers share the measured core\n");
  for (int w = 0; w < o.load; ++w) {
    // worker w on the w-th core after --pin, skipping --pin itself (so never the measured core)
    const int cpu = (o.pin >= 0 && ncpu > 1) ? (o.pin + 1 + w % (ncpu - 1)) % ncpu : -1;
    workers.emplace_back([&stop, &load_ready, &load_passes, cpu, &o] {
      if (cpu >= 0) pinTo(cpu);
      loadWorker(stop, o.load_memory, load_ready, load_passes);
    });
  }
  // measure only once every worker loads the machine (the memory ones first fill their buffer)
  while (load_ready.load() < o.load) std::this_thread::sleep_for(std::chrono::milliseconds(1));
  // FIFO after the workers start: they inherit SCHED_OTHER and must not starve the machine.
  bool fifo = false;
  if (o.fifo) {
    int err = 0;
    fifo = requestFifo(err);
    if (!fifo)
      std::fprintf(stderr, "pampc-timing: SCHED_FIFO refused (%s): measuring with SCHED_OTHER\n",
                   std::strerror(err));
  }
  const Result r = replay ? ((o.scalar == "float") ? runReplay<float>(o, rows)
                                                   : runReplay<double>(o, rows))
                          : ((o.scalar == "float") ? run<float>(o) : run<double>(o));
  stop = true;
  for (auto& w : workers) w.join();
  if (o.load > 0 && load_passes.load() == 0)
    std::fprintf(stderr, "pampc-timing: WARNING: the load workers did no work during the run\n");
  if (!r.error.empty()) {
    std::fprintf(stderr, "pampc-timing: %s\n", r.error.c_str());
    return 1;
  }
  if (!o.shadow_phase.empty()) {  // instruction counting: no statistics (data-dependent work)
    std::printf("pampc-timing: shadow phase %s, %d ticks, solver failures %d%s\n",
                o.shadow_phase.c_str(), o.iterations, r.failures, emulated ? ", EMULATED" : "");
    return 0;
  }
  const Stats sp = statsOf(r.prepare_us), sf = statsOf(r.feedback_us), st = statsOf(r.total_us);
  int misses = 0;
  for (double v : r.total_us) misses += (v > o.deadline_us);
  const char* ref = replay ? "replay"
                    : o.reference == pampc::timing::ReferenceKind::kHover ? "hover" : "circle";
  if (o.json) {
    std::printf("{\n");
    printStatsJson("prepare_us", sp, false);
    printStatsJson("feedback_us", sf, false);
    printStatsJson("total_us", st, false);
    std::printf("  \"iterations\": %d,\n  \"horizon_nodes\": %d,\n  \"load\": %d,\n"
                "  \"deadline_us\": %.1f,\n  \"deadline_misses\": %d,\n  \"scalar\": \"%s\",\n"
                "  \"emulated\": %s,\n  \"reference\": \"%s\",\n  \"perception\": %s,\n"
                "  \"pin\": %d,\n  \"pinned\": %s,\n  \"solver_failures\": %d,\n"
                "  \"load_kind\": \"%s\",\n  \"fifo\": %s,\n",
                o.iterations, o.horizon_nodes, o.load, o.deadline_us, misses, o.scalar.c_str(),
                emulated ? "true" : "false", ref, o.perception ? "true" : "false", o.pin,
                (o.pin >= 0 && pinned) ? "true" : "false", r.failures,
                o.load_memory ? "memory" : "cpu", fifo ? "true" : "false");
    std::printf("  \"emulation_evidence\": \"%s\",\n  \"source\": \"%s\"",
                jsonEscaped(emulation).c_str(), replay ? "replay" : "synthetic");
    if (replay)
      std::printf(",\n  \"replay_file\": \"%s\",\n  \"rows\": %zu,\n  \"init_ticks\": %d,\n"
                  "  \"idle_ticks\": %d,\n  \"fallback_ticks\": %d,\n  \"replay_poi\": \"%s\"",
                  jsonEscaped(o.replay_path).c_str(), rows.size(), r.init_ticks, r.idle_ticks,
                  r.fallback_ticks, replay_measured_poi ? "delivered" : "true");
    std::printf("\n}\n");
  } else {
    std::printf("pampc-timing: SQP-RTI on PAMPC, reference %s, perception %s, N = %d, %s, "
                "%d ticks, load %d (%s, %llu worker rounds), pin %d%s, SCHED_FIFO %s\n",
                ref, o.perception ? "on" : "off", o.horizon_nodes, o.scalar.c_str(), o.iterations,
                o.load, o.load_memory ? "memory" : "cpu",
                static_cast<unsigned long long>(load_passes.load()), o.pin,
                (o.pin >= 0 && !pinned) ? " (pinning refused)" : "", fifo ? "on" : "off");
    if (replay)
      std::printf("replay of %s: %zu rows = ticks, %d initialisation, %d idle (before it), "
                  "%d fallback; point of interest: %s\n", o.replay_path.c_str(), rows.size(),
                  r.init_ticks, r.idle_ticks, r.fallback_ticks,
                  replay_measured_poi ? "as delivered (poi_meas_*)" : "true position (old log)");
    if (emulated)
      std::printf("EMULATED (%s): running under user-mode emulation (qemu); these times say "
                  "nothing about the target board\n", emulation.c_str());
    std::printf("times in microseconds\n");
    printStatsText("prepare", sp);
    printStatsText("feedback", sf);
    printStatsText("total", st);
    printHistogram(r.total_us, st);
    std::printf("deadline %.0f us: %d misses; solver failures: %d\n", o.deadline_us, misses,
                r.failures);
  }
  return 0;
}

}  // namespace

// Where the stack starts depends on the length of argv and the environment, and instruction
// counts can depend on alignment (aligned / unaligned paths in memcpy and vector code). Starting
// the tool at a fixed offset in a 4 KiB page removes that source from the differences of
// instructions-armhf.sh. (On armhf a dependence on the environment's size of ~2-4 instructions
// per tick remains, cause not found; the script runs every count with the same environment.)
int main(int argc, char** argv) {
  const auto sp = reinterpret_cast<std::uintptr_t>(__builtin_frame_address(0));
  void* pad = alloca(sp & 4095u);
  asm volatile("" : : "r"(pad) : "memory");  // keep the alloca
  return timingMain(argc, argv);
}
