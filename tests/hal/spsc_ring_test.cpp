#include "hal/interfaces/spsc_ring.hpp"

#include <gtest/gtest.h>

#include <atomic>
#include <cstdint>
#include <memory>
#include <thread>

#include "hal/interfaces/log_record.hpp"
#include "hal/interfaces/ring_log_sink.hpp"

namespace {

using pampc::hal::LogRecord;
using pampc::hal::RingLogSink;
using pampc::hal::SpscRing;

// Every field of the record carries the same sequence number, so a torn copy (fields of two
// different records) is detectable on the consumer side.
LogRecord<double> stamped(std::uint32_t seq) {
  LogRecord<double> r{};
  const double v = static_cast<double>(seq);
  r.tick_index = seq;
  r.t_tick_s = v;
  r.est_stamp_s = v;
  for (double& x : r.est_x) x = v;
  r.cmd_thrust_m_s2 = v;
  for (double& w : r.cmd_bodyrate_rad_s) w = v;
  r.poi_u_px = v;
  r.poi_v_px = v;
  r.poi_depth_m = v;
  r.feature_count = static_cast<std::uint16_t>(seq & 0xffffu);
  r.total_us = static_cast<float>(seq & 0xffffu);
  return r;
}

bool consistent(const LogRecord<double>& r) {
  const double v = static_cast<double>(r.tick_index);
  bool ok = r.t_tick_s == v && r.est_stamp_s == v && r.cmd_thrust_m_s2 == v && r.poi_u_px == v &&
            r.poi_v_px == v && r.poi_depth_m == v &&
            r.feature_count == static_cast<std::uint16_t>(r.tick_index & 0xffffu) &&
            r.total_us == static_cast<float>(r.tick_index & 0xffffu);
  for (double x : r.est_x) ok = ok && x == v;
  for (double w : r.cmd_bodyrate_rad_s) ok = ok && w == v;
  return ok;
}

TEST(SpscRing, PopsRecordsInTheOrderTheyWerePushed) {
  SpscRing<int, 8> ring;
  for (int i = 0; i < 5; ++i) ASSERT_TRUE(ring.push(i));
  EXPECT_EQ(ring.size(), 5u);
  for (int i = 0; i < 5; ++i) {
    int v = -1;
    ASSERT_TRUE(ring.pop(v));
    EXPECT_EQ(v, i);
  }
  int v = -1;
  EXPECT_FALSE(ring.pop(v));
  EXPECT_EQ(v, -1);  // untouched when empty
}

TEST(SpscRing, UsesAllSlotsAndCountsEveryDropWhenFull) {
  SpscRing<int, 4> ring;
  for (int i = 0; i < 4; ++i) EXPECT_TRUE(ring.push(i));
  EXPECT_FALSE(ring.push(100));
  EXPECT_FALSE(ring.push(101));
  EXPECT_EQ(ring.dropped(), 2u);
  EXPECT_EQ(ring.pushed(), 4u);
  // The dropped records never appear; the accepted ones are intact and in order.
  for (int i = 0; i < 4; ++i) {
    int v = -1;
    ASSERT_TRUE(ring.pop(v));
    EXPECT_EQ(v, i);
  }
  EXPECT_TRUE(ring.push(7));  // space again after the consumer caught up
  EXPECT_EQ(ring.dropped(), 2u);
}

TEST(SpscRing, KeepsOrderAcrossManyWrapArounds) {
  SpscRing<std::uint32_t, 8> ring;
  std::uint32_t next_in = 0, next_out = 0;
  for (int round = 0; round < 1000; ++round) {
    const int n = 1 + round % 8;  // varying fill levels cross the wrap point everywhere
    for (int k = 0; k < n; ++k) ASSERT_TRUE(ring.push(next_in++));
    std::uint32_t v = 0;
    while (ring.pop(v)) ASSERT_EQ(v, next_out++);
  }
  EXPECT_EQ(next_in, next_out);
  EXPECT_EQ(ring.dropped(), 0u);
}

TEST(SpscRing, TwoThreadsExchangeOneHundredThousandRecordsWithoutLossOrTearing) {
  constexpr std::uint32_t kRecords = 100000;
  // Larger than the record count: no drop is possible whatever the scheduling.
  auto sink = std::make_unique<RingLogSink<double, 131072>>();
  std::atomic<bool> done{false};
  std::uint32_t received = 0, torn = 0, out_of_order = 0;

  std::thread consumer([&] {
    LogRecord<double> r;
    std::uint32_t expected = 0;
    for (;;) {
      const bool finished = done.load(std::memory_order_acquire);
      bool any = false;
      while (sink->popRecord(r)) {
        any = true;
        if (!consistent(r)) ++torn;
        if (r.tick_index != expected) ++out_of_order;
        expected = r.tick_index + 1;
        ++received;
      }
      if (finished && !any) break;
      if (!any) std::this_thread::yield();
    }
  });
  std::thread producer([&] {
    for (std::uint32_t i = 0; i < kRecords; ++i) (void)sink->pushRecord(stamped(i));
    done.store(true, std::memory_order_release);
  });
  producer.join();
  consumer.join();

  EXPECT_EQ(sink->droppedRecords(), 0u);
  EXPECT_EQ(received, kRecords);
  EXPECT_EQ(torn, 0u);
  EXPECT_EQ(out_of_order, 0u);
}

TEST(SpscRing, SmallRingUnderContentionDeliversAnOrderedSubsetAndCountsTheRest) {
  constexpr std::uint32_t kRecords = 100000;
  auto sink = std::make_unique<RingLogSink<double, 64>>();
  std::atomic<bool> done{false};
  std::uint32_t received = 0, torn = 0, not_increasing = 0;

  std::thread consumer([&] {
    LogRecord<double> r;
    bool first = true;
    std::uint32_t last = 0;
    for (;;) {
      const bool finished = done.load(std::memory_order_acquire);
      bool any = false;
      while (sink->popRecord(r)) {
        any = true;
        if (!consistent(r)) ++torn;
        if (!first && r.tick_index <= last) ++not_increasing;
        first = false;
        last = r.tick_index;
        ++received;
      }
      if (finished && !any) break;
    }
  });
  for (std::uint32_t i = 0; i < kRecords; ++i) (void)sink->pushRecord(stamped(i));
  done.store(true, std::memory_order_release);
  consumer.join();

  EXPECT_EQ(received + sink->droppedRecords(), kRecords);  // every record either came or was counted
  EXPECT_EQ(torn, 0u);
  EXPECT_EQ(not_increasing, 0u);
}

}  // namespace
