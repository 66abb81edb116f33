// Where the app's per-tick log records go. The real-time side only pushes; a non-real-time
// consumer drains (see ring_log_sink.hpp for the lock-free ring implementation).
#pragma once

#include <cstdint>

#include "hal/interfaces/log_record.hpp"

namespace pampc {
namespace hal {

template <typename S>
class LogSink {
 public:
  // Never blocks. Returns false when the record was dropped (sink full); drops are counted.
  virtual bool pushRecord(const LogRecord<S>& record) = 0;
  // Records dropped since construction.
  virtual std::uint32_t droppedRecords() const = 0;

 protected:
  ~LogSink() = default;
};

}  // namespace hal
}  // namespace pampc
