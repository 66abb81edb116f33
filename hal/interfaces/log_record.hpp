// One fixed-size log record per control tick. Plain arrays only (no Eigen members), so it is
// trivially copyable: it crosses the lock-free ring by plain copy and is written out as one
// CSV row by a non-real-time consumer (hal/linux/log_csv.hpp).
#pragma once

#include <cstdint>
#include <type_traits>

#include "firmware/common/state_layout.hpp"

namespace pampc {
namespace hal {

// App-level flags of a tick (bit set), beside the controller's FallbackReason bits.
enum LogFlag : std::uint8_t {
  kLogFlagNone = 0,
  kLogFlagOverrun = 1u << 0,            // this tick's compute exceeded the budget
  kLogFlagCommandReplaced = 1u << 1,    // the controller's command was non-finite: replaced
  kLogFlagControllerInitTick = 1u << 2, // the controller was initialised during this tick
  kLogFlagOverrunReported = 1u << 3,    // a previous overrun was reported to the controller
};

template <typename S>
struct LogRecord {
  std::uint32_t tick_index;
  S t_tick_s;                   // tick time on the HAL time base

  // estimate as received
  S est_stamp_s;
  S est_x[kNx];                 // p (m), q (w,x,y,z), v (m/s), world
  std::uint8_t est_valid;

  // command as sent
  S cmd_thrust_m_s2;            // mass-normalised
  S cmd_bodyrate_rad_s[3];
  std::uint8_t cmd_source;      // CommandSource
  std::uint16_t fallback_reasons;  // FallbackReason bits
  std::uint8_t solver_status;   // Status of the feedback phase
  std::uint8_t prepare_status;  // Status of the preparation phase after this command
  std::uint8_t solver_layer;    // StatusLayer that decided solver_status
  std::uint8_t prepare_layer;   // StatusLayer that decided prepare_status

  // point of interest in the image, relative to the principal point (u right, v down)
  S poi_u_px;
  S poi_v_px;
  S poi_depth_m;                // along the optical axis; <= 0: behind the camera
  std::uint8_t poi_valid;       // the measurement was valid and the projection finite
  std::uint16_t feature_count;  // features tracked by the front end

  // compute time of this tick measured with the HAL clock
  float feedback_us;            // read inputs -> command sent
  float prepare_us;             // preparation phase
  float total_us;               // tick start -> end of preparation

  std::uint8_t flags;           // LogFlag bits
  std::uint8_t operator_mode;   // OperatorMode; kLogNoOperatorMode when the modes are off
};

constexpr std::uint8_t kLogNoOperatorMode = 255;

static_assert(std::is_trivially_copyable<LogRecord<float>>::value, "LogRecord must be POD");
static_assert(std::is_trivially_copyable<LogRecord<double>>::value, "LogRecord must be POD");

}  // namespace hal
}  // namespace pampc
