// The HAL of the software-in-the-loop rig: the same interfaces as the board (hal/interfaces/),
// implemented as mailboxes the SIL runner fills and drains in lock-step simulated time.
//   SimClock        - wall-clock monotonic time: the app measures its real compute with it
//                     (the tick time itself is simulated time, passed by the runner)
//   SimEstimates    - the VIO model's latest estimate
//   SimPois         - the camera model's point of interest (tracked-feature centroid, ...)
//   SimGyro         - the IMU's body rate for the rate loop
//   SimCommands     - the command of the last control tick (the app closes the rate loop itself)
//   SimMotors       - the rotor thrusts of the last rate tick, for the Bullet vehicle
//   SimLog          - keeps every per-tick record of the app (host memory, drained by the runner)
#pragma once

#include <chrono>
#include <cstdint>
#include <vector>

#include "hal/interfaces/clock.hpp"
#include "hal/interfaces/command_sink.hpp"
#include "hal/interfaces/estimate_source.hpp"
#include "hal/interfaces/gyro_source.hpp"
#include "hal/interfaces/log_sink.hpp"
#include "hal/interfaces/motor_output.hpp"
#include "hal/interfaces/poi_source.hpp"

namespace pampc {
namespace hal {
namespace sim {

class SimClock final : public Clock {
 public:
  SimClock() : epoch_(std::chrono::steady_clock::now()) {}
  std::int64_t now_ns() const override {
    return std::chrono::duration_cast<std::chrono::nanoseconds>(std::chrono::steady_clock::now() - epoch_)
        .count();
  }

 private:
  std::chrono::steady_clock::time_point epoch_;
};

template <typename S>
class SimEstimates final : public EstimateSource<S> {
 public:
  StateEstimate<S> latestEstimate() override { return latest; }
  StateEstimate<S> latest{};
};

template <typename S>
class SimPois final : public PoiSource<S> {
 public:
  PoiMeasurement<S> latestPoi() override { return latest; }
  PoiMeasurement<S> latest{};
};

template <typename S>
class SimGyro final : public GyroSource<S> {
 public:
  GyroSample<S> latestGyro() override { return latest; }
  GyroSample<S> latest{};
};

template <typename S>
class SimCommands final : public CommandSink<S> {
 public:
  Status sendCommand(const RateCommand<S>& cmd) override {
    last = cmd;
    ++count;
    return Status::kOk;
  }
  bool closesRateLoop() const override { return false; }  // the app's own rate loop flies
  RateCommand<S> last{};
  std::uint64_t count = 0;
};

template <typename S>
class SimMotors final : public MotorOutput<S> {
 public:
  Status writeMotors(const MotorCommand<S>& cmd) override {
    last = cmd;
    ++count;
    return Status::kOk;
  }
  MotorCommand<S> last{};
  std::uint64_t count = 0;
};

template <typename S>
class SimLog final : public LogSink<S> {
 public:
  bool pushRecord(const LogRecord<S>& record) override {
    records.push_back(record);  // host only: the SIL keeps every record
    return true;
  }
  std::uint32_t droppedRecords() const override { return 0; }
  std::vector<LogRecord<S>> records;
};

}  // namespace sim
}  // namespace hal
}  // namespace pampc
