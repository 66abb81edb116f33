// Periodic real-time loop: absolute deadlines on CLOCK_MONOTONIC (clock_nanosleep with
// TIMER_ABSTIME, so the period does not drift with the tick's own run time), overrun
// detection and counting, and a clean stop from a flag or a signal (see stop_signal.hpp).
//
// Tick i is due at start + i * period. A tick overruns when it ends after the next tick's due
// time; the loop then skips the periods already missed (no burst of catch-up ticks), counts
// them, and tells the next tick (TickContext::previous_overran) so the app can fall back.
#pragma once

#include <atomic>
#include <cstdint>

#include "hal/linux/monotonic_clock.hpp"

namespace pampc {
namespace hal {
namespace rt {

struct LoopConfig {
  std::int64_t period_ns = 10000000;  // 100 Hz
  std::uint64_t max_ticks = 0;        // stop after this many ticks; 0: until requestStop()
};

struct TickContext {
  std::uint64_t index = 0;       // 0, 1, 2, ... (ticks run, skipped periods not included)
  std::int64_t due_ns = 0;       // scheduled start on the clock's time base
  std::int64_t wake_ns = 0;      // actual start on the clock's time base
  bool previous_overran = false; // the previous tick ended after this tick's due time
};

struct LoopStats {
  std::uint64_t ticks = 0;
  std::uint64_t overruns = 0;          // ticks that ended after the next due time
  std::uint64_t skipped_periods = 0;   // due times dropped because they had passed
  std::int64_t max_wake_latency_ns = 0;  // wake_ns - due_ns, worst case
  std::int64_t max_tick_ns = 0;          // run time of the tick callback, worst case
};

class RealTimeLoop {
 public:
  RealTimeLoop(const MonotonicClock& clock, const LoopConfig& config)
      : clock_(clock), config_(config) {}

  // Runs tick(const TickContext&) periodically on the calling thread until requestStop() or
  // max_ticks. The first tick is due one period after the call.
  template <class TickFn>
  LoopStats run(TickFn&& tick) {
    LoopStats stats;
    TickContext ctx;
    std::int64_t due_ns = clock_.now_ns() + config_.period_ns;
    while (!stopRequested() && (config_.max_ticks == 0 || stats.ticks < config_.max_ticks)) {
      if (!sleepUntil(due_ns)) break;  // interrupted by a stop request
      ctx.due_ns = due_ns;
      ctx.wake_ns = clock_.now_ns();
      tick(static_cast<const TickContext&>(ctx));
      const std::int64_t end_ns = clock_.now_ns();
      account(ctx, end_ns, stats, due_ns);
      ++ctx.index;
    }
    return stats;
  }

  // Thread-safe and async-signal-safe (a lock-free atomic store).
  void requestStop() { stop_.store(true, std::memory_order_relaxed); }
  bool stopRequested() const { return stop_.load(std::memory_order_relaxed); }

  const LoopConfig& config() const { return config_; }

 private:
  static_assert(std::atomic<bool>::is_always_lock_free, "stop flag must be signal-safe");

  // Absolute sleep; true when the due time was reached, false when a stop was requested.
  bool sleepUntil(std::int64_t due_ns) const;
  // Updates the statistics and the next due time (skipping missed periods) after a tick.
  void account(TickContext& ctx, std::int64_t end_ns, LoopStats& stats, std::int64_t& due_ns) const;

  const MonotonicClock& clock_;
  LoopConfig config_;
  std::atomic<bool> stop_{false};
};

}  // namespace rt
}  // namespace hal
}  // namespace pampc
