// The non-real-time consumer of the app's log ring: one thread that wakes every poll period,
// pops every pending record and writes it as a CSV row (log_csv.hpp) to a FILE* (a file or
// stderr). stop() drains what is left, then reports the drop count once.
// Start it BEFORE acquireRealTime(lock_memory): its stack is then locked by MCL_CURRENT and no
// new mapping has to be locked later.
#pragma once

#include <atomic>
#include <chrono>
#include <cstdint>
#include <cstdio>
#include <thread>

#include "hal/interfaces/ring_log_sink.hpp"
#include "hal/linux/log_csv.hpp"

namespace pampc {
namespace hal {
namespace rt {

template <typename S, std::uint32_t N>
class LogDrain {
 public:
  LogDrain(RingLogSink<S, N>& sink, std::FILE* out, int poll_ms = 20)
      : sink_(sink), out_(out), poll_ms_(poll_ms) {}
  ~LogDrain() { stop(); }
  LogDrain(const LogDrain&) = delete;
  LogDrain& operator=(const LogDrain&) = delete;

  void start() {
    if (thread_.joinable()) return;
    running_.store(true);
    writeCsvHeader(out_);
    thread_ = std::thread([this] { loop(); });
  }

  // Joins the thread after a last drain. Safe to call twice.
  void stop() {
    if (!thread_.joinable()) return;
    running_.store(false);
    thread_.join();
    drainAll();
    std::fflush(out_);
  }

  std::uint64_t written() const { return written_.load(); }

 private:
  void loop() {
    while (running_.load()) {
      drainAll();
      std::fflush(out_);
      std::this_thread::sleep_for(std::chrono::milliseconds(poll_ms_));
    }
  }
  void drainAll() {
    LogRecord<S> r;
    while (sink_.popRecord(r)) {
      writeCsvRow(out_, r);
      written_.fetch_add(1);
    }
  }

  RingLogSink<S, N>& sink_;
  std::FILE* out_;
  int poll_ms_;
  std::atomic<bool> running_{false};
  std::atomic<std::uint64_t> written_{0};
  std::thread thread_;
};

}  // namespace rt
}  // namespace hal
}  // namespace pampc
