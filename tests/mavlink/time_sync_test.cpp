// The TIMESYNC offset estimator and the stamp mapping (pure: times are arguments).
#include <gtest/gtest.h>

#include <cstdint>

#include "hal/linux/mavlink/stamp_map.hpp"
#include "hal/linux/mavlink/time_sync.hpp"

namespace pampc {
namespace mavlink {
namespace {

constexpr std::int64_t kMs = 1'000'000;
constexpr std::int64_t kOffsetNs = 1'234'567'000'000LL;  // the remote clock is 1234.567 s ahead

// One exchange: request at t0, the remote reads its clock after `up_ns`, the answer arrives
// `down_ns` later. Returns what onAnswer said; t advances by the round trip.
TimeSyncAnswer exchange(TimeSync& sync, std::int64_t& t, std::int64_t up_ns, std::int64_t down_ns) {
  const std::int64_t ts1 = sync.makeRequest(t);
  const std::int64_t tc1 = t + up_ns + kOffsetNs;
  t += up_ns + down_ns;
  return sync.onAnswer(tc1, ts1, t, true);
}

TEST(TimeSync, OneSymmetricExchangeGivesTheOffsetAndTheRoundTrip) {
  TimeSync sync;
  std::int64_t t = 5 * kMs;
  EXPECT_EQ(exchange(sync, t, 2 * kMs, 2 * kMs), TimeSyncAnswer::kAccepted);
  EXPECT_EQ(sync.offsetNs(), kOffsetNs);
  EXPECT_EQ(sync.stats().last_rtt_ns, 4 * kMs);
  EXPECT_FALSE(sync.synced(t)) << "one sample is not enough";
}

TEST(TimeSync, SyncedAfterFiveAnswersAndLostTenSecondsAfterTheLast) {
  TimeSync sync;
  std::int64_t t = 0;
  for (int i = 0; i < 4; ++i) {
    ASSERT_EQ(exchange(sync, t, kMs, kMs), TimeSyncAnswer::kAccepted);
    EXPECT_FALSE(sync.synced(t));
  }
  ASSERT_EQ(exchange(sync, t, kMs, kMs), TimeSyncAnswer::kAccepted);
  EXPECT_TRUE(sync.synced(t));
  EXPECT_TRUE(sync.synced(t + 10'000 * kMs));
  EXPECT_FALSE(sync.synced(t + 10'001 * kMs));
}

TEST(TimeSync, KeepsTheLeastDelayedSampleOfItsWindow) {
  TimeSync sync;
  std::int64_t t = 0;
  // Queued answers: 6 ms back, 0.5 ms up -> offset seen 2.75 ms low; one clean 0.2 + 0.2 ms.
  ASSERT_EQ(exchange(sync, t, kMs / 2, 6 * kMs), TimeSyncAnswer::kAccepted);
  EXPECT_EQ(sync.offsetNs(), kOffsetNs - 2'750'000);
  ASSERT_EQ(exchange(sync, t, kMs / 5, kMs / 5), TimeSyncAnswer::kAccepted);
  for (int i = 0; i < 5; ++i) ASSERT_EQ(exchange(sync, t, kMs / 2, 6 * kMs), TimeSyncAnswer::kAccepted);
  EXPECT_EQ(sync.offsetNs(), kOffsetNs) << "the 0.4 ms round trip, not a mean";
  EXPECT_EQ(sync.bestRttNs(), 2 * (kMs / 5));
  // Eight more delayed samples push the clean one out of the window.
  for (int i = 0; i < TimeSync::kWindow; ++i) ASSERT_EQ(exchange(sync, t, kMs / 2, 6 * kMs), TimeSyncAnswer::kAccepted);
  EXPECT_EQ(sync.offsetNs(), kOffsetNs - 2'750'000);
}

TEST(TimeSync, RefusesAnswersToRequestsItDidNotSendTwiceOrSlowOrForSomeoneElse) {
  TimeSync sync;
  std::int64_t t = 100 * kMs;
  const std::int64_t ts1 = sync.makeRequest(t);
  EXPECT_EQ(sync.onAnswer(t + kOffsetNs, ts1 + 1, t + kMs, true), TimeSyncAnswer::kUnknownTs1);
  EXPECT_EQ(sync.onAnswer(t + kOffsetNs, ts1, t + kMs, false), TimeSyncAnswer::kNotForUs);
  EXPECT_EQ(sync.onAnswer(t + kOffsetNs, ts1, t + 11 * kMs, true), TimeSyncAnswer::kRttTooLarge);
  EXPECT_EQ(sync.onAnswer(t + kOffsetNs, ts1, t + kMs, true), TimeSyncAnswer::kUnknownTs1)
      << "one answer per request: the slow one used it up";
  const std::int64_t ts2 = sync.makeRequest(t);
  EXPECT_EQ(sync.onAnswer(t + kOffsetNs, ts2, t - kMs, true), TimeSyncAnswer::kRttTooLarge) << "negative rtt";
  const TimeSyncStats& s = sync.stats();
  EXPECT_EQ(s.answers_unknown_ts1, 2u);
  EXPECT_EQ(s.answers_not_for_us, 1u);
  EXPECT_EQ(s.answers_rtt_too_large, 2u);
  EXPECT_EQ(s.answers_accepted, 0u);
  EXPECT_EQ(s.requests_out, 2u);
  EXPECT_EQ(sync.bestRttNs(), -1);
  EXPECT_FALSE(sync.synced(t));
}

TEST(TimeSync, ARemoteClockThatJumpsRestartsTheEstimateAfterThreeSamples) {
  TimeSync sync;
  std::int64_t t = 0;
  for (int i = 0; i < 6; ++i) ASSERT_EQ(exchange(sync, t, kMs, kMs), TimeSyncAnswer::kAccepted);
  ASSERT_TRUE(sync.synced(t));
  // The remote rebooted: its clock is now 1000 s behind what it was.
  auto jumped = [&] {
    const std::int64_t ts1 = sync.makeRequest(t);
    const std::int64_t tc1 = t + kMs + kOffsetNs - 1'000'000 * kMs;
    t += 2 * kMs;
    return sync.onAnswer(tc1, ts1, t, true);
  };
  EXPECT_EQ(jumped(), TimeSyncAnswer::kDeviating);
  EXPECT_FALSE(sync.synced(t)) << "one odd sample suspends the offset (stamps at reception)";
  EXPECT_TRUE(sync.requestDue(t + 100 * kMs)) << "and asks at the fast rate";
  EXPECT_EQ(jumped(), TimeSyncAnswer::kDeviating);
  EXPECT_EQ(sync.offsetNs(), kOffsetNs) << "two odd samples do not move the estimate";
  EXPECT_EQ(jumped(), TimeSyncAnswer::kAccepted);
  EXPECT_EQ(sync.offsetNs(), kOffsetNs - 1'000'000 * kMs);
  EXPECT_FALSE(sync.synced(t)) << "a restarted estimate converges again";
  EXPECT_EQ(sync.stats().resets, 1u);
  EXPECT_EQ(sync.stats().answers_deviating, 3u);
}

// A single odd sample (a delayed answer that slipped under the rtt limit, say) suspends the sync
// only until the next sample agrees again.
TEST(TimeSync, AnOddSampleFollowedByAGoodOneKeepsTheEstimate) {
  TimeSync sync;
  std::int64_t t = 0;
  for (int i = 0; i < 6; ++i) ASSERT_EQ(exchange(sync, t, kMs, kMs), TimeSyncAnswer::kAccepted);
  const std::int64_t ts1 = sync.makeRequest(t);
  t += 2 * kMs;
  ASSERT_EQ(sync.onAnswer(t + kOffsetNs + 500 * kMs, ts1, t, true), TimeSyncAnswer::kDeviating);
  EXPECT_FALSE(sync.synced(t));
  ASSERT_EQ(exchange(sync, t, kMs, kMs), TimeSyncAnswer::kAccepted);
  EXPECT_TRUE(sync.synced(t));
  EXPECT_EQ(sync.offsetNs(), kOffsetNs);
  EXPECT_EQ(sync.stats().resets, 0u);
}

// Values off the wire that would overflow the ns arithmetic: refused before it.
TEST(TimeSync, NegativeOrHugeRemoteTimesAreMalformedNotArithmetic) {
  TimeSync sync;
  std::int64_t t = 10 * kMs;
  std::int64_t ts1 = sync.makeRequest(t);
  EXPECT_EQ(sync.onAnswer(INT64_MIN, ts1, t + kMs, true), TimeSyncAnswer::kMalformed);
  ts1 = sync.makeRequest(t);
  EXPECT_EQ(sync.onAnswer(-1, ts1, t + kMs, true), TimeSyncAnswer::kMalformed);
  ts1 = sync.makeRequest(t);
  EXPECT_EQ(sync.onAnswer(INT64_MAX, ts1, t + kMs, true), TimeSyncAnswer::kMalformed) << "offset beyond 2^62";
  EXPECT_EQ(sync.stats().answers_malformed, 3u);
  for (int i = 0; i < 6; ++i) ASSERT_EQ(exchange(sync, t, kMs, kMs), TimeSyncAnswer::kAccepted);
  EXPECT_EQ(sync.offsetNs(), kOffsetNs);
}

TEST(TimeSync, AsksAtTenHertzUntilSyncedThenAtOneHertz) {
  TimeSync sync;
  std::int64_t t = 0;
  EXPECT_TRUE(sync.requestDue(t));
  (void)sync.makeRequest(t);
  EXPECT_FALSE(sync.requestDue(t + 99 * kMs));
  EXPECT_TRUE(sync.requestDue(t + 100 * kMs));
  std::int64_t last_request = t;
  for (int i = 0; i < 5; ++i) {
    last_request = t;
    ASSERT_EQ(exchange(sync, t, kMs, kMs), TimeSyncAnswer::kAccepted);
  }
  ASSERT_TRUE(sync.synced(t));
  EXPECT_FALSE(sync.requestDue(last_request + 999 * kMs));
  EXPECT_TRUE(sync.requestDue(last_request + 1000 * kMs));
}

TEST(TimeSync, RefusesParametersThatCannotWork) {
  TimeSyncParams p;
  EXPECT_TRUE(p.valid());
  p.samples_to_sync = TimeSync::kWindow + 1;
  EXPECT_FALSE(p.valid());
  p = TimeSyncParams{};
  p.slow_period_ns = p.fast_period_ns - 1;
  EXPECT_FALSE(p.valid());
  p = TimeSyncParams{};
  p.max_rtt_ns = 0;
  EXPECT_FALSE(p.valid());
}

TEST(StampMap, MapsTheSendersTimeAndRefusesZeroFutureAndStale) {
  const StampLimits limits;  // 5 ms ahead, 0.5 s old
  const std::int64_t now = 50'000 * kMs;
  const auto usec = [](std::int64_t board_ns) {
    return static_cast<std::uint64_t>((board_ns + kOffsetNs) / 1000);
  };
  std::int64_t out = -1;
  ASSERT_EQ(mapStamp(usec(now - 30 * kMs), kOffsetNs, now, limits, out), StampVerdict::kMapped);
  EXPECT_EQ(out, now - 30 * kMs);
  EXPECT_EQ(mapStamp(usec(now + 5 * kMs), kOffsetNs, now, limits, out), StampVerdict::kMapped);
  EXPECT_EQ(mapStamp(usec(now + 5 * kMs + 1000), kOffsetNs, now, limits, out), StampVerdict::kFuture);
  EXPECT_EQ(mapStamp(usec(now - 500 * kMs), kOffsetNs, now, limits, out), StampVerdict::kMapped);
  EXPECT_EQ(mapStamp(usec(now - 500 * kMs - 1000), kOffsetNs, now, limits, out), StampVerdict::kStale);
  EXPECT_EQ(mapStamp(0, kOffsetNs, now, limits, out), StampVerdict::kZero);
  EXPECT_EQ(mapStamp(~std::uint64_t{0}, kOffsetNs, now, limits, out), StampVerdict::kFuture) << "no overflow";
  // offsets at the sync's bound with the largest time_usec: no overflow, a defined verdict
  const std::int64_t big = std::int64_t(1) << 62;
  const std::uint64_t max_usec = static_cast<std::uint64_t>(INT64_MAX / 1000) - 1;
  EXPECT_EQ(mapStamp(max_usec, -big, now, limits, out), StampVerdict::kFuture);
  EXPECT_EQ(mapStamp(1, big, now, limits, out), StampVerdict::kStale);
  EXPECT_EQ(mapStamp(max_usec, big, INT64_MIN + 1, limits, out), StampVerdict::kFuture);
}

}  // namespace
}  // namespace mavlink
}  // namespace pampc
