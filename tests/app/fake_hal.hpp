// Test doubles of the HAL interfaces for the app tests. No heap: they can live inside an
// AllocationScope. Every call that matters is appended to a shared event trace (one char each),
// so tests can check the order of feedback / command / prepare / log within a tick.
#pragma once

#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstring>

#include "hal/interfaces/clock.hpp"
#include "hal/interfaces/command_sink.hpp"
#include "hal/interfaces/estimate_source.hpp"
#include "hal/interfaces/gyro_source.hpp"
#include "hal/interfaces/log_sink.hpp"
#include "hal/interfaces/motor_output.hpp"
#include "hal/interfaces/operator_link.hpp"
#include "hal/interfaces/parameter_link.hpp"
#include "hal/interfaces/telemetry_sink.hpp"
#include "hal/interfaces/poi_source.hpp"

namespace pampc {
namespace test {

struct EventTrace {
  static constexpr int kCapacity = 64;
  char events[kCapacity + 1] = {};
  int count = 0;
  void add(char e) {
    if (count < kCapacity) events[count++] = e;
  }
  void clear() { *this = EventTrace{}; }
};

// Each read advances time by step_ns (a stand-in for compute time between reads).
class FakeClock final : public hal::Clock {
 public:
  std::int64_t now_ns() const override {
    const std::int64_t t = t_ns;
    t_ns += step_ns;
    return t;
  }
  mutable std::int64_t t_ns = 0;
  std::int64_t step_ns = 1000;  // 1 us per read
};

template <typename S>
class FakeEstimates final : public hal::EstimateSource<S> {
 public:
  StateEstimate<S> latestEstimate() override { return next; }
  StateEstimate<S> next{};
};

template <typename S>
class FakePois final : public hal::PoiSource<S> {
 public:
  PoiMeasurement<S> latestPoi() override { return next; }
  PoiMeasurement<S> next{};
};

template <typename S>
class FakeGyro final : public hal::GyroSource<S> {
 public:
  hal::GyroSample<S> latestGyro() override { return next; }
  hal::GyroSample<S> next{};
};

template <typename S>
class FakeCommands final : public hal::CommandSink<S> {
 public:
  explicit FakeCommands(EventTrace* trace = nullptr) : trace_(trace) {}
  Status sendCommand(const RateCommand<S>& cmd) override {
    if (trace_) trace_->add('C');
    last = cmd;
    ++count;
    if (!std::isfinite(cmd.thrust_m_s2) || !cmd.bodyrate_rad_s.allFinite()) ++non_finite;
    return Status::kOk;
  }
  bool closesRateLoop() const override { return external_rate_loop; }
  RateCommand<S> last{};
  std::uint32_t count = 0;
  std::uint32_t non_finite = 0;
  bool external_rate_loop = false;

 private:
  EventTrace* trace_;
};

template <typename S>
class FakeMotors final : public hal::MotorOutput<S> {
 public:
  Status writeMotors(const MotorCommand<S>& cmd) override {
    last = cmd;
    ++count;
    return Status::kOk;
  }
  MotorCommand<S> last{};
  std::uint32_t count = 0;
};

// Keeps the last record and counts them (fixed storage: no heap).
template <typename S>
class FakeLog final : public hal::LogSink<S> {
 public:
  explicit FakeLog(EventTrace* trace = nullptr) : trace_(trace) {}
  bool pushRecord(const hal::LogRecord<S>& r) override {
    if (trace_) trace_->add('L');
    last = r;
    ++count;
    return true;
  }
  std::uint32_t droppedRecords() const override { return 0; }
  hal::LogRecord<S> last{};
  std::uint32_t count = 0;

 private:
  EventTrace* trace_;
};

// A scripted operator link: requests queued by the test, PX4's mode set by the test, answers and
// mode changes recorded (fixed storage).
template <typename S>
class FakeOperatorLink final : public hal::OperatorLink<S> {
 public:
  static constexpr int kCapacity = 64;
  struct Answer {
    OperatorRequestKind kind;
    Status result;
    const char* reason;
  };
  struct Change {
    OperatorMode from, to;
    const char* reason;
  };

  void push(const OperatorRequest<S>& r) {
    if (queued_ < kCapacity) queue_[queued_++] = r;
  }
  bool nextRequest(OperatorRequest<S>& out) override {
    if (read_ >= queued_) {
      read_ = queued_ = 0;
      return false;
    }
    out = queue_[read_++];
    return true;
  }
  VehicleModeReport vehicleMode() const override { return mode; }
  void answerRequest(const OperatorRequest<S>& r, Status result, const char* reason) override {
    if (answers < kCapacity) answer[answers++] = Answer{r.kind, result, reason};
  }
  void announceMode(OperatorMode from, OperatorMode to, const char* reason) override {
    if (changes < kCapacity) change[changes++] = Change{from, to, reason};
  }

  VehicleModeReport mode{};
  Answer answer[kCapacity] = {};
  int answers = 0;
  Change change[kCapacity] = {};
  int changes = 0;

 private:
  OperatorRequest<S> queue_[kCapacity];
  int queued_ = 0, read_ = 0;
};

// A scripted parameter link: requests queued by the test; PARAM_VALUEs and refusals recorded.
template <typename S>
class FakeParamLink final : public hal::ParameterLink<S> {
 public:
  static constexpr int kCapacity = 256;
  struct Value {
    char id[17];
    double value;
    int index, count;
  };
  struct Refusal {
    char id[17];
    const char* reason;
  };
  void push(hal::ParamRequestKind kind, const char* id, double value = 0.0, int index = -1) {
    if (queued_ >= 16) return;
    hal::ParamRequest& r = queue_[queued_++];
    r = hal::ParamRequest{};
    r.kind = kind;
    std::snprintf(r.id, sizeof r.id, "%s", id);
    r.value = value;
    r.index = index;
  }
  bool nextParamRequest(hal::ParamRequest& out) override {
    if (read_ >= queued_) {
      read_ = queued_ = 0;
      return false;
    }
    out = queue_[read_++];
    return true;
  }
  void sendParamValue(const char* id, double value, int index, int count) override {
    if (values >= kCapacity) return;
    Value& v = value_[values++];
    std::snprintf(v.id, sizeof v.id, "%.16s", id);
    v.value = value;
    v.index = index;
    v.count = count;
  }
  void refuseParam(const char* id, const char* reason) override {
    if (refusals >= kCapacity) return;
    Refusal& r = refusal_[refusals++];
    std::snprintf(r.id, sizeof r.id, "%.16s", id);
    r.reason = reason;
  }
  Value value_[kCapacity] = {};
  int values = 0;
  Refusal refusal_[kCapacity] = {};
  int refusals = 0;

 private:
  hal::ParamRequest queue_[16];
  int queued_ = 0, read_ = 0;
};

// Keeps the last telemetry record and counts them.
template <typename S>
class FakeTelemetry final : public hal::TelemetrySink<S> {
 public:
  void pushTelemetry(const hal::TelemetryRecord<S>& r) override {
    last = r;
    ++count;
  }
  hal::TelemetryRecord<S> last{};
  std::uint32_t count = 0;
};

}  // namespace test
}  // namespace pampc
