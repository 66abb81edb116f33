// LogSink on a lock-free SPSC ring: the loop thread pushes, one drain thread pops (popRecord).
// Firmware-clean (no heap, no locks); make it a static object, it holds N records.
#pragma once

#include <cstdint>

#include "hal/interfaces/log_sink.hpp"
#include "hal/interfaces/spsc_ring.hpp"

namespace pampc {
namespace hal {

template <typename S, std::uint32_t N>
class RingLogSink final : public LogSink<S> {
 public:
  bool pushRecord(const LogRecord<S>& record) override { return ring_.push(record); }
  std::uint32_t droppedRecords() const override { return ring_.dropped(); }

  // Consumer side (one thread only).
  bool popRecord(LogRecord<S>& out) { return ring_.pop(out); }
  std::uint32_t pending() const { return ring_.size(); }

 private:
  SpscRing<LogRecord<S>, N> ring_;
};

}  // namespace hal
}  // namespace pampc
