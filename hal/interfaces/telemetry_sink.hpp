// Telemetry of what the MPC plans and how its solver does (issue 13), at a configured rate
// (FlightAppConfig::telemetry_every_ticks): the predicted positions at kPlanPoints nodes spread
// over the horizon, the point of interest's image position at each of them, the solver's
// status, its QP iterations and the tick's compute times. On the board it goes to the ground
// station as PAMPC_TELEMETRY (hal/linux/mavlink/pampc.xml) and into the on-board telemetry log.
// Plain arrays only: trivially copyable (it crosses a lock-free ring like LogRecord).
#pragma once

#include <cstdint>
#include <type_traits>

namespace pampc {
namespace hal {

template <typename S>
struct TelemetryRecord {
  static constexpr int kPlanPoints = 8;
  std::uint32_t tick_index = 0;
  S t_s = S(0);                       // tick time (HAL time base)
  std::uint8_t operator_mode = 255;   // OperatorMode; 255: the modes are off
  std::uint8_t cmd_source = 0;        // CommandSource of the command sent
  std::uint8_t solver_status = 0;     // Status of the feedback
  std::uint8_t solver_layer = 0;      // StatusLayer that decided it
  std::uint16_t fallback_reasons = 0;
  std::uint16_t qp_iterations = 0;    // of the feedback's QP
  float feedback_us = 0, prepare_us = 0, total_us = 0;
  std::uint8_t plan_points = 0;       // valid entries below (0: no plan yet)
  S plan_dt_s = S(0);                 // time between two plan points
  S plan_position_m[kPlanPoints][3] = {};  // world ENU
  S plan_poi_u_px[kPlanPoints] = {};  // relative to the principal point; NaN: not in front of the
  S plan_poi_v_px[kPlanPoints] = {};  // camera, or no point of interest
};

static_assert(std::is_trivially_copyable<TelemetryRecord<float>>::value, "TelemetryRecord must be POD");
static_assert(std::is_trivially_copyable<TelemetryRecord<double>>::value, "TelemetryRecord must be POD");

template <typename S>
class TelemetrySink {
 public:
  // Called from the loop thread after the tick's preparation; must not block.
  virtual void pushTelemetry(const TelemetryRecord<S>& record) = 0;

 protected:
  ~TelemetrySink() = default;
};

}  // namespace hal
}  // namespace pampc
