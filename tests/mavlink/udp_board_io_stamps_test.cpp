// What a stamp means on the board (issue 12): the sender's time of validity mapped through
// TIMESYNC into the HAL clock, the fallback to reception, the refusals, and the answers to the
// flight controller's own requests. The flight controller here is a socket in this process
// whose clock is the board's + 1234.567 s; its odometry is valid 30 ms before it is sent.
#include <gtest/gtest.h>

#include <time.h>

#include <cmath>
#include <cstdint>

#include "hal/linux/mavlink/udp_board_io.hpp"
#include "tests/mavlink/udp_test_peer.hpp"
#include "tests/support/allocation_counter.hpp"

namespace pampc {
namespace mavlink {
namespace {

constexpr std::int64_t kMs = 1'000'000;
constexpr std::int64_t kOffsetNs = 1'234'567'000'000LL;  // the flight controller's clock - the board's
constexpr std::int64_t kLatencyNs = 30 * kMs;             // odometry valid 30 ms before it is sent

UdpLinkParams<double> stampParams() {
  UdpLinkParams<double> p;
  p.bind_address = "127.0.0.1";
  p.bind_port = 0;
  p.thrust_map.hover_thrust_normalised = 0.5;
  p.kernel_rx_time = false;  // the manual clock is not the kernel's: time answers when read
  return p;
}

Odometry odometryValidAt(std::int64_t sender_ns) {
  StateEstimate<double> est;
  est.valid = true;
  est.x << 1, 2, 3, 1, 0, 0, 0, 0, 0, 0;
  return estimateToOdometry(est, static_cast<std::uint64_t>(sender_ns / 1000));
}

RateCommand<double> idleCommand() {
  RateCommand<double> c;
  c.source = CommandSource::kIdle;  // not sent: only the heartbeat and TIMESYNC leave
  return c;
}

// The board and its flight controller on a manual clock.
class Rig {
 public:
  explicit Rig(const UdpLinkParams<double>& p = stampParams()) {
    EXPECT_EQ(io.open(p), Status::kOk);
    fc.send(Heartbeat{}, io.boundPort());  // the board learns where the flight controller is
    settle();
    io.poll();
  }
  // n request / answer rounds: the answer is read 1 ms after the request and answered 1 ms
  // later (symmetric), with tc1 on the flight controller's clock, unless tweaked.
  void syncRounds(int n, std::int64_t ts1_error = 0, std::int64_t back_ns = kMs) {
    for (int i = 0; i < n; ++i) {
      clock.advance(0.1);  // the 10 Hz request period
      (void)io.sendCommand(idleCommand());
      settle();
      for (const Frame& f : fc.drain()) {
        Timesync req;
        if (!decode(f, req) || req.tc1 != 0) continue;
        clock.t_ns += kMs;
        Timesync answer;
        answer.tc1 = clock.t_ns + kOffsetNs;
        answer.ts1 = req.ts1 + ts1_error;
        answer.target_system = f.sysid;
        answer.target_component = f.compid;
        fc.send(answer, io.boundPort());
        clock.t_ns += back_ns;
        settle();
        io.poll();
      }
    }
  }
  // ODOMETRY valid at board time board_ns, on the flight controller's clock; the estimate read.
  StateEstimate<double> odometryAt(std::int64_t board_ns) {
    fc.send(odometryValidAt(board_ns + kOffsetNs), io.boundPort());
    settle();
    return io.latestEstimate();
  }
  ManualClock clock;
  UdpBoardIo<double> io{clock};
  Peer fc;  // system 1, component 1: PX4
};

TEST(UdpBoardIoStamps, DeliversTheSendersTimeOfValidityThroughTimesyncWithAClockOffset) {
  Rig rig;
  rig.syncRounds(5);
  ASSERT_TRUE(rig.io.timeSynced());
  EXPECT_EQ(rig.io.timeSync().offsetNs(), kOffsetNs);
  EXPECT_EQ(rig.io.timeSync().stats().last_rtt_ns, 2 * kMs);
  EXPECT_EQ(rig.io.timeSync().stats().answers_accepted, 5u);
  const std::int64_t valid_ns = rig.clock.t_ns - kLatencyNs;
  const StateEstimate<double> est = rig.odometryAt(valid_ns);
  ASSERT_TRUE(est.valid);
  const double truth_s = static_cast<double>(valid_ns) * 1e-9;
  EXPECT_NEAR(est.stamp_s, truth_s, 1e-3) << "within 1 ms of the time of validity";
  EXPECT_NEAR(est.stamp_s, truth_s, 2e-6) << "exactly, up to time_usec's microsecond";
  EXPECT_EQ(rig.io.counters().odometry_stamped_sender, 1u);
  EXPECT_EQ(rig.io.counters().odometry_stamped_reception, 0u);
}

TEST(UdpBoardIoStamps, StampsAtReceptionBeforeTheSyncThirtyMillisecondsOff) {
  Rig rig;
  rig.syncRounds(4);  // one answer short of synced
  ASSERT_FALSE(rig.io.timeSynced());
  const std::int64_t valid_ns = rig.clock.t_ns - kLatencyNs;
  const StateEstimate<double> est = rig.odometryAt(valid_ns);
  ASSERT_TRUE(est.valid);
  EXPECT_DOUBLE_EQ(est.stamp_s, rig.clock.now_s()) << "reception, as before issue 12";
  EXPECT_NEAR(est.stamp_s - static_cast<double>(valid_ns) * 1e-9, 0.030, 1e-6);
  EXPECT_EQ(rig.io.counters().odometry_stamped_reception, 1u);
  rig.syncRounds(1);
  EXPECT_TRUE(rig.io.timeSynced());
  EXPECT_NEAR(rig.odometryAt(rig.clock.t_ns - kLatencyNs).stamp_s, rig.clock.now_s() - 0.030, 2e-6);
  // No answer for lost_after_ns (10 s): back to reception.
  rig.clock.advance(10.5);
  EXPECT_FALSE(rig.io.timeSynced());
  EXPECT_DOUBLE_EQ(rig.odometryAt(rig.clock.t_ns - kLatencyNs).stamp_s, rig.clock.now_s());
  EXPECT_EQ(rig.io.counters().odometry_stamped_reception, 2u);
  EXPECT_EQ(rig.io.counters().odometry_stamped_sender, 1u);
}

TEST(UdpBoardIoStamps, StampSourceZeroStampsAtReceptionAndAsksForNoTimesync) {
  UdpLinkParams<double> p = stampParams();
  p.stamp_source = StampSource::kReception;
  Rig rig(p);
  for (int i = 0; i < 5; ++i) {
    rig.clock.advance(0.1);
    (void)rig.io.sendCommand(idleCommand());
  }
  settle();
  EXPECT_EQ(Peer::count(rig.fc.drain(), kTimesyncDef.id), 0);
  EXPECT_EQ(rig.io.timeSync().stats().requests_out, 0u);
  const StateEstimate<double> est = rig.odometryAt(rig.clock.t_ns - kLatencyNs);
  EXPECT_DOUBLE_EQ(est.stamp_s, rig.clock.now_s());
  EXPECT_EQ(rig.io.counters().odometry_stamped_reception, 1u);
}

TEST(UdpBoardIoStamps, RefusesStampsFromTheFutureTooOldOrZeroAndKeepsTheLastGoodOne) {
  Rig rig;
  rig.syncRounds(5);
  ASSERT_TRUE(rig.io.timeSynced());
  const std::int64_t good_ns = rig.clock.t_ns - kLatencyNs;
  ASSERT_TRUE(rig.odometryAt(good_ns).valid);
  const double good_s = static_cast<double>(good_ns) * 1e-9;
  const std::int64_t now = rig.clock.t_ns;
  // the tolerance is 5 ms plus the sync's error bound, half the round trip in use (2 ms here)
  ASSERT_EQ(rig.io.timeSync().bestRttNs(), 2 * kMs);
  EXPECT_NEAR(rig.odometryAt(now + 6 * kMs + 1000).stamp_s, good_s, 2e-6) << "6 ms + 1 us ahead: refused";
  EXPECT_NEAR(rig.odometryAt(now - 600 * kMs).stamp_s, good_s, 2e-6) << "0.6 s old: refused";
  rig.fc.send(odometryValidAt(0), rig.io.boundPort());  // time_usec 0
  settle();
  EXPECT_NEAR(rig.io.latestEstimate().stamp_s, good_s, 2e-6);
  const UdpLinkCounters& c = rig.io.counters();
  EXPECT_EQ(c.stamps_refused_future, 1u);
  EXPECT_EQ(c.stamps_refused_stale, 1u);
  EXPECT_EQ(c.stamps_refused_zero, 1u);
  EXPECT_EQ(c.odometry_rejected, 3u);
  EXPECT_EQ(c.odometry_in, 1u);
  // Within the limits: 4 ms ahead and 0.45 s old are flown.
  EXPECT_NEAR(rig.odometryAt(now + 4 * kMs).stamp_s, static_cast<double>(now + 4 * kMs) * 1e-9, 2e-6);
  EXPECT_NEAR(rig.odometryAt(now - 450 * kMs).stamp_s, static_cast<double>(now - 450 * kMs) * 1e-9, 2e-6);
  // Only refusals for estimate_timeout_s: the estimate goes invalid (the app falls back).
  rig.clock.advance(0.05);
  (void)rig.odometryAt(rig.clock.t_ns + 50 * kMs);
  rig.clock.advance(0.06);
  (void)rig.odometryAt(rig.clock.t_ns + 50 * kMs);
  EXPECT_FALSE(rig.io.latestEstimate().valid);
}

TEST(UdpBoardIoStamps, AnswersWithAnUnknownTs1OrASlowRoundTripDoNotSync) {
  Rig unknown;
  unknown.syncRounds(6, /*ts1_error=*/1);
  EXPECT_FALSE(unknown.io.timeSynced());
  EXPECT_EQ(unknown.io.timeSync().stats().answers_unknown_ts1, 6u);
  EXPECT_DOUBLE_EQ(unknown.odometryAt(unknown.clock.t_ns - kLatencyNs).stamp_s, unknown.clock.now_s());

  Rig slow;
  slow.syncRounds(6, 0, /*back_ns=*/10 * kMs);  // 11 ms round trip > max_rtt 10 ms
  EXPECT_FALSE(slow.io.timeSynced());
  EXPECT_EQ(slow.io.timeSync().stats().answers_rtt_too_large, 6u);
  EXPECT_EQ(slow.io.counters().odometry_stamped_sender, 0u);
}

TEST(UdpBoardIoStamps, AnswersTheFlightControllersTimesyncRequestsWithTheHalClock) {
  Rig rig;
  (void)rig.fc.drain();
  Timesync req;
  req.tc1 = 0;
  req.ts1 = 777'000'000'000LL;  // PX4: hrt_absolute_time() * 1000
  rig.fc.send(req, rig.io.boundPort());
  Timesync other = req;
  other.target_system = 42;  // for another system: not answered
  rig.fc.send(other, rig.io.boundPort());
  settle();
  rig.io.poll();
  settle();
  int answers = 0;
  for (const Frame& f : rig.fc.drain()) {
    Timesync a;
    if (!decode(f, a)) continue;
    ++answers;
    EXPECT_EQ(a.tc1, rig.clock.t_ns);
    EXPECT_EQ(a.ts1, req.ts1);
    EXPECT_EQ(a.target_system, 1);
    EXPECT_EQ(a.target_component, 1);
  }
  EXPECT_EQ(answers, 1);
  EXPECT_EQ(rig.io.counters().timesync_answers_out, 1u);
  EXPECT_EQ(rig.io.counters().timesync_requests_not_for_us, 1u);
}

PampcPoi poiValidAt(std::int64_t sender_ns) {
  PoiMeasurement<double> m;
  m.position_w = Vec3<double>(3, 1, 0.5);
  m.tracked_features = 12;
  m.valid = true;
  return measurementToPoi(m, static_cast<std::uint64_t>(sender_ns / 1000));
}

TEST(UdpBoardIoStamps, PoiStampsOnTheBoardsMonotonicClockOrTheFlightControllersOrAtReception) {
  constexpr std::int64_t kEpochNs = 5'000'000'000'000LL;  // CLOCK_MONOTONIC at the HAL clock's 0
  UdpLinkParams<double> p = stampParams();
  p.poi_stamp_source = StampSource::kBoardMonotonic;
  p.board_monotonic_epoch_ns = kEpochNs;
  Rig board(p);
  const std::int64_t valid_ns = board.clock.t_ns - 20 * kMs;
  board.fc.send(poiValidAt(valid_ns + kEpochNs), board.io.boundPort());
  settle();
  EXPECT_NEAR(board.io.latestPoi().stamp_s, static_cast<double>(valid_ns) * 1e-9, 2e-6);
  EXPECT_EQ(board.io.counters().poi_stamped_sender, 1u);

  p.poi_stamp_source = StampSource::kSenderTimesync;  // on the flight controller's clock: reception until synced
  Rig fc(p);
  fc.fc.send(poiValidAt(fc.clock.t_ns - 20 * kMs + kOffsetNs), fc.io.boundPort());
  settle();
  EXPECT_DOUBLE_EQ(fc.io.latestPoi().stamp_s, fc.clock.now_s());
  fc.syncRounds(5);
  fc.fc.send(poiValidAt(fc.clock.t_ns - 20 * kMs + kOffsetNs), fc.io.boundPort());
  settle();
  EXPECT_NEAR(fc.io.latestPoi().stamp_s, fc.clock.now_s() - 0.020, 2e-6);
  EXPECT_EQ(fc.io.counters().poi_stamped_reception, 1u);
  EXPECT_EQ(fc.io.counters().poi_stamped_sender, 1u);

  Rig reception;  // the default: reception
  reception.fc.send(poiValidAt(reception.clock.t_ns - 20 * kMs + kOffsetNs), reception.io.boundPort());
  settle();
  EXPECT_DOUBLE_EQ(reception.io.latestPoi().stamp_s, reception.clock.now_s());
}

TEST(UdpBoardIoStamps, MappedStampsFollowTheAppTimeEpoch) {
  Rig rig;
  rig.syncRounds(5);
  rig.io.setStampEpoch(rig.clock.now_s() - 1.0);  // the app's epoch 1 s ago
  const StateEstimate<double> est = rig.odometryAt(rig.clock.t_ns - kLatencyNs);
  EXPECT_NEAR(est.stamp_s, 1.0 - 0.030, 2e-6);
  rig.io.setStampEpoch(rig.clock.now_s());  // re-based to now: the stored stamp moves with it
  EXPECT_NEAR(rig.io.latestEstimate().stamp_s, -0.030, 2e-6);
}

TEST(UdpBoardIoStamps, RefusesStampParametersOutOfRange) {
  for (int k = 0; k < 5; ++k) {
    UdpLinkParams<double> p = stampParams();
    if (k == 0) p.stamp_source = StampSource::kBoardMonotonic;  // the board's clock is no ODOMETRY source
    if (k == 1) p.poi_stamp_source = static_cast<StampSource>(3);  // no such source
    if (k == 2) p.stamp_max_age_s = 0.0;
    if (k == 3) p.stamp_future_tolerance_s = -1.0;
    if (k == 4) p.time_sync.max_rtt_ns = 0;
    ManualClock clock;
    UdpBoardIo<double> io(clock);
    EXPECT_EQ(io.open(p), Status::kInvalidArgument) << k;
  }
}

TEST(UdpBoardIoStamps, SyncingAndMappingAllocateNothing) {
  Rig rig;
  const Odometry first = odometryValidAt(rig.clock.t_ns + kOffsetNs);
  (void)first;
  test::AllocationScope scope;
  for (int k = 0; k < 8; ++k) {
    rig.clock.advance(0.1);
    const std::int64_t ts1 = rig.clock.t_ns;  // the request's ts1: the manual clock at sending
    (void)rig.io.sendCommand(idleCommand());
    rig.clock.t_ns += kMs;
    Timesync answer;
    answer.tc1 = rig.clock.t_ns + kOffsetNs;
    answer.ts1 = ts1;
    answer.target_system = 1;
    answer.target_component = 191;
    rig.fc.send(answer, rig.io.boundPort());
    rig.fc.send(odometryValidAt(rig.clock.t_ns - kLatencyNs + kOffsetNs), rig.io.boundPort());
    rig.clock.t_ns += kMs;
    settle();
    (void)rig.io.latestEstimate();
  }
  EXPECT_EQ(scope.allocations(), 0u);
  EXPECT_TRUE(rig.io.timeSynced());
  EXPECT_GT(rig.io.counters().odometry_stamped_sender, 0u);
}

// The real clock: the board reads its socket only when the loop asks (here 8 ms after the
// answer came), as on the board. With the kernel's arrival stamps the round trip is the
// link's; without them it carries the 8 ms wait and half of it lands in the offset.
class RealClock final : public hal::Clock {
 public:
  std::int64_t now_ns() const override {
    timespec ts{};
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return static_cast<std::int64_t>(ts.tv_sec) * 1000000000LL + ts.tv_nsec;
  }
};

struct RealSync {
  std::int64_t offset_error_ns = 0;
  std::int64_t rtt_ns = -1;
  bool synced = false;
};

RealSync syncOnTheRealClock(bool kernel_rx_time) {
  RealClock clock;
  UdpBoardIo<double> io(clock);
  UdpLinkParams<double> p = stampParams();
  p.kernel_rx_time = kernel_rx_time;
  p.time_sync.max_rtt_ns = 20 * kMs;  // let the late reading through, to measure what it does
  EXPECT_EQ(io.open(p), Status::kOk);
  Peer fc;
  fc.send(Heartbeat{}, io.boundPort());
  settle();
  io.poll();
  for (int i = 0; i < 12; ++i) {
    ::usleep(100000);  // the 10 Hz request period
    (void)io.sendCommand(idleCommand());
    for (int wait = 0; wait < 50; ++wait) {  // the flight controller answers at once
      bool answered = false;
      for (const Frame& f : fc.drain()) {
        Timesync req;
        if (!decode(f, req) || req.tc1 != 0) continue;
        Timesync answer;
        answer.tc1 = clock.now_ns() + kOffsetNs;
        answer.ts1 = req.ts1;
        answer.target_system = f.sysid;
        answer.target_component = f.compid;
        fc.send(answer, io.boundPort());
        answered = true;
      }
      if (answered) break;
      ::usleep(100);
    }
    ::usleep(8000);  // the rest of the tick: nobody reads the socket
    io.poll();
  }
  RealSync r;
  r.synced = io.timeSynced();
  r.offset_error_ns = io.timeSync().offsetNs() - kOffsetNs;
  r.rtt_ns = io.timeSync().bestRttNs();
  return r;
}

TEST(UdpBoardIoStamps, TimesTimesyncAnswersByTheirArrivalNotByTheLoopsReading) {
  const RealSync kernel = syncOnTheRealClock(true);
  const RealSync read = syncOnTheRealClock(false);
  std::printf("offset error: kernel arrival stamps %.3f ms (rtt %.3f ms); read time %.3f ms (rtt %.3f ms)\n",
              double(kernel.offset_error_ns) * 1e-6, double(kernel.rtt_ns) * 1e-6,
              double(read.offset_error_ns) * 1e-6, double(read.rtt_ns) * 1e-6);
  ASSERT_TRUE(kernel.synced);
  EXPECT_LT(std::llabs(kernel.offset_error_ns), kMs);
  EXPECT_LT(kernel.rtt_ns, 4 * kMs);  // the least delayed of 8 on a loaded 2-core machine
  ASSERT_TRUE(read.synced);
  EXPECT_GT(read.rtt_ns, 7 * kMs) << "the wait for the next reading is in the round trip";
  EXPECT_LT(read.offset_error_ns, -3 * kMs) << "and half of it in the offset";
}

}  // namespace
}  // namespace mavlink
}  // namespace pampc
