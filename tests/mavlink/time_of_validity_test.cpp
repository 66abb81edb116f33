// End to end (issue 12): the board's MAVLink link delivers the sender's time of validity.
// The sender is a separate process whose clock is CLOCK_MONOTONIC + 1234.567 s and whose
// odometry is valid 30 ms before it is sent: mavlink_fake_vehicle (our codec) or
// timesync_sender.js (node-mavlink). It answers the board's TIMESYNC requests. UdpBoardIo runs
// on the HAL's MonotonicClock, as on the board, read every 0.2 ms here.
// Truth: the offset is known by construction (1234.567 s + the HAL clock's epoch on
// CLOCK_MONOTONIC); the age of an estimate when read is its latency (30 ms) plus the time it
// spent on the way (loopback: well under 1 ms), so the median of (read time - stamp - 30 ms)
// is the stamp's error, positive by the transit. About 4 s per run.
#include <gtest/gtest.h>

#include <fcntl.h>
#include <signal.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <map>
#include <string>
#include <vector>

#include "hal/linux/mavlink/udp_board_io.hpp"
#include "hal/linux/monotonic_clock.hpp"

extern char** environ;

namespace pampc {
namespace {

constexpr double kClockOffsetS = 1234.567;
constexpr double kLatencyS = 0.030;
constexpr std::int64_t kMs = 1'000'000;

enum class Sender { kFakeVehicle, kNodeMavlink };

struct StampRun {
  std::string failure;                  // set when the run itself could not happen
  bool synced = false;
  std::int64_t offset_error_ns = 0;     // estimated - true offset
  std::int64_t best_rtt_ns = -1;
  std::vector<double> sender_errors_s;  // read time - stamp - latency, stamped from time_usec
  std::vector<double> reception_errors_s;
  mavlink::UdpLinkCounters counters{};
  std::map<std::string, std::string> sender_report;
};

int reported(const StampRun& r, const char* key) {
  const auto it = r.sender_report.find(key);
  return it == r.sender_report.end() ? -1 : std::atoi(it->second.c_str());
}

double median(std::vector<double> v) {
  if (v.empty()) return NAN;
  std::nth_element(v.begin(), v.begin() + v.size() / 2, v.end());
  return v[v.size() / 2];
}

std::map<std::string, std::string> readKeyValues(const std::string& path) {
  std::map<std::string, std::string> kv;
  std::ifstream in(path);
  std::string line;
  while (std::getline(in, line)) {
    const auto eq = line.find('=');
    if (eq != std::string::npos) kv[line.substr(0, eq)] = line.substr(eq + 1);
  }
  return kv;
}

pid_t spawn(const std::vector<std::string>& args, const std::string& stdout_path) {
  std::vector<char*> argv;
  for (const std::string& a : args) argv.push_back(const_cast<char*>(a.c_str()));
  argv.push_back(nullptr);
  posix_spawn_file_actions_t io;
  posix_spawn_file_actions_init(&io);
  posix_spawn_file_actions_addopen(&io, STDOUT_FILENO, stdout_path.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
  pid_t pid = -1;
  if (posix_spawnp(&pid, argv[0], &io, nullptr, argv.data(), environ) != 0) pid = -1;
  posix_spawn_file_actions_destroy(&io);
  return pid;
}

StampRun measure(Sender sender, mavlink::StampSource stamp_source, double seconds = 4.0) {
  StampRun run;
  hal::rt::MonotonicClock clock;
  mavlink::UdpBoardIo<double> io(clock);
  mavlink::UdpLinkParams<double> p;
  p.bind_address = "127.0.0.1";
  p.bind_port = 0;
  p.thrust_map.hover_thrust_normalised = 0.5;
  p.stamp_source = stamp_source;
  if (io.open(p) != Status::kOk) {
    run.failure = "cannot open the link";
    return run;
  }
  const std::string port = std::to_string(io.boundPort());
  const std::string dir = "/tmp/pampc_tov_" + std::to_string(::getpid());
  const std::string report = dir + "_report.txt", out = dir + "_stdout.txt";
  char offset[32], latency[32];
  std::snprintf(offset, sizeof offset, "%.6f", kClockOffsetS);
  std::snprintf(latency, sizeof latency, "%.3f", kLatencyS);
  const pid_t pid =
      sender == Sender::kFakeVehicle
          ? spawn({PAMPC_FAKE_VEHICLE, "--app-port", port, "--report", report, "--clock-offset-s", offset,
                   "--latency-s", latency, "--poi", "none", "--duration-s", "30"}, out)
          : spawn({"node", PAMPC_TSYNC_JS, PAMPC_NPM_PREFIX, port, offset, latency}, out);
  if (pid < 0) {
    run.failure = "cannot start the sender";
    return run;
  }
  RateCommand<double> idle;
  idle.source = CommandSource::kIdle;  // not sent: heartbeats and TIMESYNC requests go out
  const double t_end = clock.now_s() + seconds;
  double next_tick = 0.0;
  std::uint32_t seen_sender = 0, seen_reception = 0;
  while (clock.now_s() < t_end) {
    const StateEstimate<double> est = io.latestEstimate();
    const double read_s = clock.now_s();
    const mavlink::UdpLinkCounters& c = io.counters();
    if (c.odometry_stamped_sender != seen_sender) {
      run.sender_errors_s.push_back(read_s - static_cast<double>(est.stamp_s) - kLatencyS);
    } else if (c.odometry_stamped_reception != seen_reception) {
      run.reception_errors_s.push_back(read_s - static_cast<double>(est.stamp_s) - kLatencyS);
    }
    seen_sender = c.odometry_stamped_sender;
    seen_reception = c.odometry_stamped_reception;
    if (read_s >= next_tick) {  // the control loop's 100 Hz
      (void)io.sendCommand(idle);
      next_tick = read_s + 0.01;
    }
    ::usleep(200);
  }
  ::kill(pid, SIGTERM);
  int status = 0;
  ::waitpid(pid, &status, 0);
  run.sender_report = readKeyValues(sender == Sender::kFakeVehicle ? report : out);
  std::remove(report.c_str());
  std::remove(out.c_str());
  run.synced = io.timeSynced();
  const std::int64_t true_offset_ns = std::llround(kClockOffsetS * 1e9) + clock.epochRawNs();
  run.offset_error_ns = io.timeSync().offsetNs() - true_offset_ns;
  run.best_rtt_ns = io.timeSync().bestRttNs();
  run.counters = io.counters();
  if (!WIFEXITED(status) || WEXITSTATUS(status) != 0) run.failure = "the sender did not exit cleanly";
  return run;
}

void print(const char* label, const StampRun& r) {
  std::printf("%s: synced %d, offset error %.3f ms, rtt %.3f ms; stamp error median %.3f ms over %zu "
              "(sender's time), %.3f ms over %zu (reception)\n",
              label, int(r.synced), double(r.offset_error_ns) * 1e-6, double(r.best_rtt_ns) * 1e-6,
              median(r.sender_errors_s) * 1e3, r.sender_errors_s.size(),
              median(r.reception_errors_s) * 1e3, r.reception_errors_s.size());
}

void expectTimeOfValidity(const StampRun& r) {
  ASSERT_TRUE(r.failure.empty()) << r.failure;
  ASSERT_TRUE(r.synced);
  EXPECT_LT(std::llabs(r.offset_error_ns), kMs) << "the clock offset within 1 ms";
  ASSERT_GT(r.sender_errors_s.size(), 200u);
  EXPECT_LT(std::fabs(median(r.sender_errors_s)), 1e-3) << "the stamp within 1 ms of the time of validity";
  // Before the sync converged (5 answers at 10 Hz: ~0.5 s), stamps at reception, 30 ms off.
  ASSERT_GT(r.reception_errors_s.size(), 5u);
  EXPECT_NEAR(median(r.reception_errors_s), -kLatencyS, 2e-3);
  EXPECT_EQ(r.counters.stamps_refused_future + r.counters.stamps_refused_stale + r.counters.stamps_refused_zero, 0u);
}

TEST(MavlinkTimeOfValidity, FakeVehicleWithAClockOffsetAndLatencyIsStampedAtItsTimeOfValidity) {
  const StampRun r = measure(Sender::kFakeVehicle, mavlink::StampSource::kSenderTimesync);
  print("fake vehicle, stamp_source 1", r);
  expectTimeOfValidity(r);
  // The board answered the vehicle's own requests (PX4 syncs with its companions).
  EXPECT_GE(reported(r, "timesync_answers_in"), 2);
  EXPECT_GT(r.counters.timesync_answers_out, 1u);
}

TEST(MavlinkTimeOfValidity, NodeMavlinkSenderWithAClockOffsetAndLatencyIsStampedAtItsTimeOfValidity) {
  const StampRun r = measure(Sender::kNodeMavlink, mavlink::StampSource::kSenderTimesync);
  print("node-mavlink sender, stamp_source 1", r);
  expectTimeOfValidity(r);
  EXPECT_GE(reported(r, "timesync_answers_in"), 2);
  EXPECT_GT(reported(r, "timesync_answered"), 5);
}

TEST(MavlinkTimeOfValidity, WithStampSourceZeroTheSameSenderIsThirtyMillisecondsOff) {
  const StampRun r = measure(Sender::kFakeVehicle, mavlink::StampSource::kReception, 2.0);
  print("fake vehicle, stamp_source 0", r);
  ASSERT_TRUE(r.failure.empty()) << r.failure;
  EXPECT_TRUE(r.sender_errors_s.empty());
  ASSERT_GT(r.reception_errors_s.size(), 100u);
  EXPECT_NEAR(median(r.reception_errors_s), -kLatencyS, 2e-3);
  EXPECT_EQ(r.counters.odometry_stamped_sender, 0u);
}

}  // namespace
}  // namespace pampc
