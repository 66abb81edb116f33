// The linux loop runner. Timing on these shared machines is noisy: the tests assert on counts
// and on overrun reporting with generous margins, never on tight timing.
#include "hal/linux/rt_loop.hpp"

#include <gtest/gtest.h>
#include <linux/capability.h>
#include <signal.h>
#include <sys/resource.h>
#include <sys/syscall.h>
#include <sys/wait.h>
#include <time.h>
#include <unistd.h>

#include <chrono>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <string>
#include <thread>
#include <vector>

#include "hal/linux/monotonic_clock.hpp"
#include "hal/linux/rt_privileges.hpp"
#include "hal/linux/stop_signal.hpp"
#include "tests/support/sanitizer.hpp"

namespace {

using namespace pampc::hal::rt;

constexpr std::int64_t k100HzNs = 10000000;

void sleepForNs(std::int64_t ns) { std::this_thread::sleep_for(std::chrono::nanoseconds(ns)); }

TEST(RealTimeLoop, RunsAHundredHertzTickForTwoSecondsWithTheExpectedTickCount) {
  MonotonicClock clock;
  RealTimeLoop loop(clock, LoopConfig{k100HzNs, 0});
  std::uint64_t calls = 0;
  std::uint64_t bad_index = 0;
  std::int64_t first_due_ns = 0, last_due_ns = 0;
  LoopStats stats;
  // On its own thread, with SCHED_FIFO where this machine permits it (as the board runs it;
  // a refusal is fine here and not logged): the loop sleeps between ticks, it starves nobody.
  // The tick stops the loop once its due time is 2 s after the first one.
  std::thread runner([&] {
    (void)acquireRealTime(RtRequest{20, -1, false}, nullptr);
    stats = loop.run([&](const TickContext& ctx) {
      if (ctx.index != calls) ++bad_index;
      if (calls == 0) first_due_ns = ctx.due_ns;
      last_due_ns = ctx.due_ns;
      ++calls;
      if (ctx.due_ns - first_due_ns >= 2000000000LL - k100HzNs) loop.requestStop();
    });
  });
  runner.join();

  EXPECT_EQ(stats.ticks, calls);
  EXPECT_EQ(bad_index, 0u);
  // 200 ticks nominal. A loaded machine delays wake-ups (those periods are skipped, never
  // caught up in a burst): only a generous lower bound on the ticks that ran.
  EXPECT_GE(calls, 60u);
  EXPECT_LE(calls, 200u);
  // Absolute deadlines: due times are exact multiples of the period, ran or skipped.
  EXPECT_EQ((last_due_ns - first_due_ns) % k100HzNs, 0);
  EXPECT_EQ(static_cast<std::uint64_t>((last_due_ns - first_due_ns) / k100HzNs) + 1,
            stats.ticks + stats.skipped_periods);
  EXPECT_LE(stats.overruns, stats.skipped_periods);
  std::printf("[ info ] 2 s at 100 Hz: %llu ticks, %llu overruns, max wake latency %.0f us\n",
              static_cast<unsigned long long>(stats.ticks),
              static_cast<unsigned long long>(stats.overruns), stats.max_wake_latency_ns * 1e-3);
}

TEST(RealTimeLoop, ReportsAnOverrunWhenATickSleepsPastItsDeadlineAndSkipsTheMissedPeriods) {
  MonotonicClock clock;
  RealTimeLoop loop(clock, LoopConfig{k100HzNs, 20});
  std::vector<bool> told_overran;
  const LoopStats stats = loop.run([&](const TickContext& ctx) {
    told_overran.push_back(ctx.previous_overran);
    if (ctx.index == 5) sleepForNs(35000000);  // 3.5 periods
  });
  ASSERT_EQ(stats.ticks, 20u);
  ASSERT_EQ(told_overran.size(), 20u);
  EXPECT_GE(stats.overruns, 1u);
  EXPECT_TRUE(told_overran[6]) << "the tick after the long one must be told";
  EXPECT_GE(stats.skipped_periods, 3u);  // 35 ms past a 10 ms period: at least 3 due times gone
  EXPECT_GE(stats.max_tick_ns, 35000000);
}

TEST(RealTimeLoop, StopsCleanlyOnSigterm) {
  MonotonicClock clock;
  RealTimeLoop loop(clock, LoopConfig{k100HzNs, 0});
  ASSERT_TRUE(installStopSignals(&loop));
  std::thread killer([] {
    sleepForNs(300000000LL);
    kill(getpid(), SIGTERM);
  });
  const LoopStats stats = loop.run([](const TickContext&) {});
  killer.join();
  removeStopSignals();
  EXPECT_TRUE(loop.stopRequested());
  EXPECT_GE(stats.ticks, 5u);
  EXPECT_LE(stats.ticks, 150u);  // ~30 nominal; generous for a loaded machine
}

// ---- degraded mode: run a child without real-time privileges ----

// Drops CAP_SYS_NICE and CAP_IPC_LOCK from the effective and permitted sets (as root in a
// container we would otherwise still be allowed), and sets RLIMIT_RTPRIO and RLIMIT_MEMLOCK to 0
// (what refuses an unprivileged user). Returns false if the kernel refused.
bool dropRealTimePrivileges() {
  const rlimit zero{0, 0};
  if (setrlimit(RLIMIT_RTPRIO, &zero) != 0) return false;
  if (setrlimit(RLIMIT_MEMLOCK, &zero) != 0) return false;
  __user_cap_header_struct hdr{};
  hdr.version = _LINUX_CAPABILITY_VERSION_3;
  hdr.pid = 0;
  __user_cap_data_struct data[2]{};
  if (syscall(SYS_capget, &hdr, data) != 0) return false;
  const unsigned bits = (1u << CAP_SYS_NICE) | (1u << CAP_IPC_LOCK);  // both < 32
  data[0].effective &= ~bits;
  data[0].permitted &= ~bits;
  data[0].inheritable &= ~bits;
  return syscall(SYS_capset, &hdr, data) == 0;
}

struct ChildResult {
  int exit_code = -1;
  std::vector<std::string> lines;  // what the child wrote to stderr
};

// Runs body() in a forked child with stderr captured; body's return value is the exit code.
template <class Body>
ChildResult runInChild(Body body) {
  int fds[2];
  if (pipe(fds) != 0) return {};
  std::fflush(stdout);
  std::fflush(stderr);
  const pid_t pid = fork();
  if (pid == 0) {
    close(fds[0]);
    dup2(fds[1], STDERR_FILENO);
    close(fds[1]);
    const int code = body();
    std::fflush(stderr);
    _exit(code);
  }
  close(fds[1]);
  std::string text;
  char buf[512];
  ssize_t n;
  while ((n = read(fds[0], buf, sizeof buf)) > 0) text.append(buf, static_cast<size_t>(n));
  close(fds[0]);
  int status = 0;
  waitpid(pid, &status, 0);
  ChildResult r;
  r.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
  size_t start = 0;
  while (start < text.size()) {
    size_t end = text.find('\n', start);
    if (end == std::string::npos) end = text.size();
    if (end > start) r.lines.push_back(text.substr(start, end - start));
    start = end + 1;
  }
  return r;
}

int countContaining(const std::vector<std::string>& lines, const char* what) {
  int n = 0;
  for (const auto& l : lines)
    if (l.find(what) != std::string::npos) ++n;
  return n;
}

// Child exit codes.
constexpr int kChildOk = 0, kChildCouldNotDrop = 10, kChildWrongGrant = 11, kChildWrongTicks = 12;

TEST(RealTimePrivileges, WithoutThemEachRefusalLogsOneLineAndTheLoopStillRuns) {
#if PAMPC_TEST_UNDER_ASAN
  GTEST_SKIP() << "AddressSanitizer intercepts mlockall as a no-op that reports success";
#endif
  const ChildResult r = runInChild([] {
    if (!dropRealTimePrivileges()) return kChildCouldNotDrop;
    const RtGranted g = acquireRealTime(RtRequest{50, 0, true});
    if (g.fifo || g.memory_locked || !g.affinity) return kChildWrongGrant;
    MonotonicClock clock;
    RealTimeLoop loop(clock, LoopConfig{k100HzNs, 30});
    std::uint64_t calls = 0;
    const LoopStats stats = loop.run([&](const TickContext&) { ++calls; });
    return (stats.ticks == 30u && calls == 30u) ? kChildOk : kChildWrongTicks;
  });
  ASSERT_NE(r.exit_code, kChildCouldNotDrop) << "could not drop the privileges for this test";
  EXPECT_EQ(r.exit_code, kChildOk);
  EXPECT_EQ(r.lines.size(), 2u) << "one line per refused privilege (SCHED_FIFO, mlockall)";
  EXPECT_EQ(countContaining(r.lines, "SCHED_FIFO priority 50 refused"), 1);
  EXPECT_EQ(countContaining(r.lines, "mlockall"), 1);
  EXPECT_EQ(countContaining(r.lines, "affinity"), 0);
  for (const auto& l : r.lines) {
    std::printf("[ info ] child said: %s\n", l.c_str());
    EXPECT_NE(l.find("pampc-rt: "), std::string::npos);
    EXPECT_NE(l.find("running"), std::string::npos) << "says how it degrades";
  }
}

TEST(RealTimePrivileges, AnImpossibleCpuIsRefusedWithOneLineAndNothingElseIsAsked) {
  const ChildResult r = runInChild([] {
    const RtGranted g = acquireRealTime(RtRequest{0, 1000, false});
    return (!g.affinity && !g.fifo && !g.memory_locked) ? kChildOk : kChildWrongGrant;
  });
  EXPECT_EQ(r.exit_code, kChildOk);
  ASSERT_EQ(r.lines.size(), 1u);
  EXPECT_NE(r.lines[0].find("CPU affinity to CPU 1000 refused"), std::string::npos);
}

TEST(RealTimePrivileges, WhenPermittedTheyAreGrantedSilently) {
  // Only meaningful where this process may use SCHED_FIFO and lock memory; else say so.
  const ChildResult r = runInChild([] {
    const RtGranted g = acquireRealTime(RtRequest{10, 0, true});
    MonotonicClock clock;
    RealTimeLoop loop(clock, LoopConfig{k100HzNs, 10});
    const LoopStats stats = loop.run([](const TickContext&) {});
    if (stats.ticks != 10u) return kChildWrongTicks;
    return (g.fifo ? 1 : 0) | (g.memory_locked ? 2 : 0) | (g.affinity ? 4 : 0) | 0x20;
  });
  ASSERT_GE(r.exit_code, 0x20);
  const int granted = r.exit_code & 7;
  const int refusals = ((granted & 1) ? 0 : 1) + ((granted & 2) ? 0 : 1) + ((granted & 4) ? 0 : 1);
  EXPECT_EQ(static_cast<int>(r.lines.size()), refusals);
  if (refusals > 0) std::printf("[ info ] this machine refused %d privilege(s)\n", refusals);
}

}  // namespace
