#include "hal/linux/rt_loop.hpp"

#include <errno.h>
#include <time.h>

namespace pampc {
namespace hal {
namespace rt {

bool RealTimeLoop::sleepUntil(std::int64_t due_ns) const {
  const std::int64_t raw = clock_.toRawNs(due_ns);
  timespec ts{};
  ts.tv_sec = static_cast<time_t>(raw / 1000000000LL);
  ts.tv_nsec = static_cast<long>(raw % 1000000000LL);
  for (;;) {
    const int err = clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME, &ts, nullptr);
    if (stopRequested()) return false;
    if (err == 0) return true;
    if (err != EINTR) return true;  // EINVAL cannot happen with a normalised timespec: do not spin
  }
}

void RealTimeLoop::account(TickContext& ctx, std::int64_t end_ns, LoopStats& stats,
                           std::int64_t& due_ns) const {
  ++stats.ticks;
  const std::int64_t latency = ctx.wake_ns - ctx.due_ns;
  if (latency > stats.max_wake_latency_ns) stats.max_wake_latency_ns = latency;
  const std::int64_t run = end_ns - ctx.wake_ns;
  if (run > stats.max_tick_ns) stats.max_tick_ns = run;

  due_ns += config_.period_ns;
  ctx.previous_overran = end_ns > due_ns;
  if (ctx.previous_overran) {
    ++stats.overruns;
    // Next due time: the first one still in the future.
    const std::int64_t missed = (end_ns - due_ns) / config_.period_ns + 1;
    stats.skipped_periods += static_cast<std::uint64_t>(missed);
    due_ns += missed * config_.period_ns;
  }
}

}  // namespace rt
}  // namespace hal
}  // namespace pampc
