// Lock-free single-producer / single-consumer ring of trivially copyable records.
// The producer (the real-time loop) never blocks: when the ring is full the record is dropped
// and counted. The consumer (a non-real-time drain) pops in order.
//
// Indices run freely (unsigned wrap-around) and are masked into a power-of-two buffer, so all
// N slots are usable. Memory order: the producer publishes a slot with a release store of
// head_, the consumer reads it after an acquire load of head_, and hands the slot back with a
// release store of tail_ (acquired by the producer before it reuses the slot).
#pragma once

#include <atomic>
#include <cstdint>
#include <type_traits>

namespace pampc {
namespace hal {

template <typename T, std::uint32_t N>
class SpscRing {
  static_assert(N >= 2 && (N & (N - 1u)) == 0u, "capacity must be a power of two");
  static_assert(std::is_trivially_copyable<T>::value, "records cross the ring by plain copy");
  static_assert(std::atomic<std::uint32_t>::is_always_lock_free, "needs lock-free 32-bit atomics");

 public:
  static constexpr std::uint32_t kCapacity = N;

  // Producer side. Returns false (and counts the drop) when full; never blocks.
  bool push(const T& record) {
    const std::uint32_t head = head_.load(std::memory_order_relaxed);
    const std::uint32_t tail = tail_.load(std::memory_order_acquire);
    if (head - tail >= N) {
      dropped_.fetch_add(1u, std::memory_order_relaxed);
      return false;
    }
    slots_[head & kMask] = record;
    head_.store(head + 1u, std::memory_order_release);
    return true;
  }

  // Consumer side. Returns false when empty.
  bool pop(T& out) {
    const std::uint32_t tail = tail_.load(std::memory_order_relaxed);
    const std::uint32_t head = head_.load(std::memory_order_acquire);
    if (head == tail) return false;
    out = slots_[tail & kMask];
    tail_.store(tail + 1u, std::memory_order_release);
    return true;
  }

  // Either side; a snapshot that may be stale by the time it is read.
  std::uint32_t size() const {
    return head_.load(std::memory_order_acquire) - tail_.load(std::memory_order_acquire);
  }
  // Records dropped because the ring was full, since construction.
  std::uint32_t dropped() const { return dropped_.load(std::memory_order_relaxed); }
  // Records accepted by push() since construction.
  std::uint32_t pushed() const { return head_.load(std::memory_order_acquire); }

 private:
  static constexpr std::uint32_t kMask = N - 1u;
  // Producer and consumer indices on separate cache lines (no false sharing).
  alignas(64) std::atomic<std::uint32_t> head_{0};  // next slot to write (producer)
  alignas(64) std::atomic<std::uint32_t> tail_{0};  // next slot to read (consumer)
  alignas(64) std::atomic<std::uint32_t> dropped_{0};
  T slots_[N];
};

}  // namespace hal
}  // namespace pampc
