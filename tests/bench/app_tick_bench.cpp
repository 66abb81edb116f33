// The app's control tick (FlightApp<S> with the real controller, perception on, the model plant
// flying hover-to-hover jumps of 1.5 m every 3 s with a point of interest in view) with the
// telemetry of the plan off, at its default rate (every 10th tick) and on every tick: what the
// telemetry costs the loop (issue 13 asks for within 5 % at its rate). The telemetry sink
// encodes each record as the board's link does (PAMPC_TELEMETRY, NED) into a buffer; only the
// socket's sendto is left out. Thread CPU time per tick, float and double.
// Run: app_tick_bench --benchmark_repetitions=5 --benchmark_report_aggregates_only=true
#include <benchmark/benchmark.h>

#include <time.h>

#include <cstdint>
#include <memory>

#include "firmware/app/flight_app_types.hpp"
#include "firmware/model/quadrotor_dynamics.hpp"
#include "hal/linux/mavlink/frame.hpp"
#include "hal/linux/mavlink/px4_adapter.hpp"

namespace pampc {
namespace {

double threadSeconds() {
  timespec ts;
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
  return ts.tv_sec + 1e-9 * ts.tv_nsec;
}

class BenchClock final : public hal::Clock {
 public:
  std::int64_t now_ns() const override {
    timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return static_cast<std::int64_t>(ts.tv_sec) * 1000000000 + ts.tv_nsec;
  }
};

template <typename S>
struct Inputs final : hal::EstimateSource<S>, hal::PoiSource<S>, hal::CommandSink<S> {
  StateEstimate<S> est{};
  PoiMeasurement<S> poi{};
  RateCommand<S> last{};
  StateEstimate<S> latestEstimate() override { return est; }
  PoiMeasurement<S> latestPoi() override { return poi; }
  Status sendCommand(const RateCommand<S>& c) override {
    last = c;
    return Status::kOk;
  }
  bool closesRateLoop() const override { return true; }
};

// Encodes the record as UdpBoardIo::pushTelemetry does, without the socket.
template <typename S>
struct EncodingSink final : hal::TelemetrySink<S> {
  mavlink::Encoder encoder{1, 191};
  std::uint8_t frame[mavlink::kMaxFrameLength];
  std::size_t bytes = 0;
  void pushTelemetry(const hal::TelemetryRecord<S>& r) override {
    const mavlink::PampcTelemetry m = mavlink::telemetryToMessage(r);
    bytes += encoder.encode(m, frame, sizeof frame);
  }
};

template <typename S>
void AppTick(benchmark::State& state) {
  const int every = static_cast<int>(state.range(0));  // 0: telemetry off
  BenchClock clock;
  auto in = std::make_unique<Inputs<S>>();
  auto sink = std::make_unique<EncodingSink<S>>();
  app::FlightAppHal<S> hal{&clock, in.get(), in.get(), in.get()};
  hal.telemetry = sink.get();
  app::FlightAppConfig<S> config;
  config.telemetry_every_ticks = every;
  config.compute_budget_s = S(1);  // no overrun fallbacks in a benchmark
  auto app = std::make_unique<app::FlightApp<S>>(hal, config);
  const char* why = nullptr;
  if (app->configure(ControllerParams<S>(), &why) != Status::kOk) {
    state.SkipWithError("configure refused");
    return;
  }
  QuadrotorDynamics<S> f;
  Vec<S, kNx> x = Vec<S, kNx>::Zero();
  x[sx::kQuat] = S(1);
  x[sx::kPos + 2] = S(1);
  in->poi.valid = true;
  in->poi.position_w = Vec3<S>(S(4), S(0), S(0));
  in->poi.tracked_features = 30;
  long tick = 0;
  double seconds = 0;
  for (auto _ : state) {
    const S t = S(0.01) * static_cast<S>(tick);
    if (tick % 300 == 0)  // a new hover point every 3 s: the solver works
      (void)app->setHoverReference(Vec3<S>((tick / 300) % 2 ? S(1.5) : S(0), S(0), S(1)), S(0), false);
    in->est.stamp_s = t;
    in->est.x = x;
    in->est.valid = true;
    in->poi.stamp_s = t;
    const double t0 = threadSeconds();
    app->controlTick(t);
    seconds += threadSeconds() - t0;
    Vec<S, kNu> u;
    u << in->last.thrust_m_s2, in->last.bodyrate_rad_s;
    for (int i = 0; i < 10; ++i) {
      Vec<S, kNx> xdot;
      f.evaluate(x, u, xdot);
      x += S(0.001) * xdot;
      x.template segment<4>(sx::kQuat).normalize();
    }
    ++tick;
  }
  state.counters["tick_us"] = benchmark::Counter(1e6 * seconds / static_cast<double>(tick));
  state.counters["telemetry_bytes"] = static_cast<double>(sink->bytes);
  benchmark::DoNotOptimize(sink->bytes);
}

BENCHMARK(AppTick<double>)->Name("AppTick/double/telemetry_every")->Arg(0)->Arg(10)->Arg(1)->Iterations(3000);
BENCHMARK(AppTick<float>)->Name("AppTick/float/telemetry_every")->Arg(0)->Arg(10)->Arg(1)->Iterations(3000);

}  // namespace
}  // namespace pampc
