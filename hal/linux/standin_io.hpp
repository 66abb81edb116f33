// STAND-IN board I/O until the MAVLink estimator / flight-controller link exists (issue 6).
// None of these pretends to be a sensor: the estimate and the point of interest are always
// reported INVALID, so the controller never initialises and stays idle, and the commands go
// nowhere (counted). Replace them with the MAVLink sources and sink, nothing else changes.
#pragma once

#include <cstdint>

#include "hal/interfaces/command_sink.hpp"
#include "hal/interfaces/estimate_source.hpp"
#include "hal/interfaces/poi_source.hpp"

namespace pampc {
namespace hal {
namespace rt {

template <typename S>
class StandInNoEstimator final : public EstimateSource<S> {
 public:
  StateEstimate<S> latestEstimate() override { return StateEstimate<S>{}; }  // valid = false
};

template <typename S>
class StandInNoPoi final : public PoiSource<S> {
 public:
  PoiMeasurement<S> latestPoi() override { return PoiMeasurement<S>{}; }  // valid = false
};

// Discards every command but counts them; claims an external flight controller (so the app's
// rate loop and motor output stay off, as they will with PX4 behind MAVLink).
template <typename S>
class StandInDiscardCommands final : public CommandSink<S> {
 public:
  Status sendCommand(const RateCommand<S>& cmd) override {
    ++count_;
    last_ = cmd;
    return Status::kOk;
  }
  bool closesRateLoop() const override { return true; }
  std::uint64_t count() const { return count_; }
  const RateCommand<S>& last() const { return last_; }

 private:
  std::uint64_t count_ = 0;
  RateCommand<S> last_{};
};

}  // namespace rt
}  // namespace hal
}  // namespace pampc
