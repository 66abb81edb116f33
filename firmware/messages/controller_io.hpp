// Plain messages that cross the controller's boundary. Every message carries its timestamp
// (seconds on the controller's monotonic clock) and its validity. The HAL produces and
// consumes exactly these types, on the board and in the SIL.
#pragma once

#include <array>
#include <cstdint>

#include "firmware/common/status.hpp"
#include "firmware/common/types.hpp"
#include "firmware/common/state_layout.hpp"

namespace pampc {

template <typename S>
struct StateEstimate {
  S stamp_s = S(0);                          // time of validity of the estimate
  Vec<S, kNx> x = Vec<S, kNx>::Zero();       // p (m), q (w,x,y,z), v (m/s), world frame
  Vec3<S> bodyrate_rad_s = Vec3<S>::Zero();  // measured body rates (for the rate loop)
  bool valid = false;                        // false: the estimator says it is lost
  // Counts the estimator's own resets (MAVLink ODOMETRY reset_counter, wrapping at 256): a
  // change says the estimate jumped on purpose (VIO re-initialised), so the controller's
  // disturbance observer does not take the jump for a force.
  std::uint8_t reset_counter = 0;
};

// The point of interest as the perception front end sees it: the world position of the tracked
// features' centroid (or a fixed / moving point), with its velocity.
// Optionally also the features as separate clusters (two light spots, two piles): each
// cluster's centroid and weight (e.g. its share of the features), heaviest first. A controller
// with room for K > 1 points (PampcController K_MAX) keeps up to K of them in view, each with
// its own field-of-view rows; one with K = 1, or cluster_count 0, flies position_w.
template <typename S>
struct PoiMeasurement {
  static constexpr int kClustersMax = 4;
  S stamp_s = S(0);
  Vec3<S> position_w = Vec3<S>::Zero();  // m
  Vec3<S> velocity_w = Vec3<S>::Zero();  // m/s (of every cluster too)
  std::uint16_t tracked_features = 0;    // how many features the front end tracks now
  bool valid = false;                    // false: no point of interest this tick
  int cluster_count = 0;                                   // [0, kClustersMax]
  std::array<Vec3<S>, kClustersMax> cluster_position_w{};  // m
  std::array<S, kClustersMax> cluster_weight{};            // >= 0, relative
};

// Which law produced a command.
enum class CommandSource : std::uint8_t {
  kPampc = 0,           // fresh solver output
  kShiftedSolution,     // last valid solution, shifted in time (fallback while fresh)
  kHoverHold,           // conservative hover / attitude-hold law (fallback)
  kIdle,                // not armed / not initialised: minimum thrust, zero rates
};

// Why the controller fell back this tick (bit set).
enum FallbackReason : std::uint16_t {
  kFallbackNone = 0,
  kFallbackSolverFailed = 1u << 0,
  kFallbackEstimateNonFinite = 1u << 1,
  kFallbackEstimateStale = 1u << 2,
  kFallbackEstimateInvalid = 1u << 3,
  kFallbackDeadlineOverrun = 1u << 4,
  kFallbackReferenceNonFinite = 1u << 5,
};

// What the output edge found in the command before its clamp (bit set): the figure that can
// fail, unlike the command that leaves (always finite and within bounds).
enum OutputEdgeFlag : std::uint8_t {
  kEdgeNone = 0,
  kEdgeNonFinite = 1u << 0,   // a thrust or rate was NaN / inf (replaced)
  kEdgeOutOfBounds = 1u << 1, // a finite thrust or rate lay outside its bound (clamped)
};

// Collective thrust + body rates: the form of rpg_quadrotor_control's ControlCommand and of
// PX4's offboard body-rate setpoint. Always finite and within the configured bounds.
template <typename S>
struct RateCommand {
  S stamp_s = S(0);
  S thrust_m_s2 = S(0);                      // mass-normalised collective thrust
  Vec3<S> bodyrate_rad_s = Vec3<S>::Zero();  // body frame
  // Feed-forward body angular acceleration (rad/s^2, body frame) for the rate loop: the slope of
  // the planned rates over the first shooting interval. Zero when the fallback law commands.
  Vec3<S> angular_accel_rad_s2 = Vec3<S>::Zero();
  CommandSource source = CommandSource::kIdle;
  std::uint16_t fallback_reasons = kFallbackNone;
  Status solver_status = Status::kNotInitialised;
  StatusLayer status_layer = StatusLayer::kController;  // where solver_status was decided
  std::uint8_t edge_flags = kEdgeNone;  // OutputEdgeFlag bits: what was clamped or replaced
};

// What the controller did, counted since configure(). One tick = one feedback() call; a
// fallback tick increments every counter whose reason bit was set in that tick's command.
struct ControllerCounters {
  std::uint32_t ticks = 0;
  std::uint32_t pampc_ticks = 0;            // source kPampc
  std::uint32_t shifted_solution_ticks = 0;  // source kShiftedSolution
  std::uint32_t hover_hold_ticks = 0;       // source kHoverHold
  std::uint32_t idle_ticks = 0;             // source kIdle (not initialised)
  std::uint32_t solver_failures = 0;        // kFallbackSolverFailed
  std::uint32_t estimate_non_finite = 0;    // kFallbackEstimateNonFinite
  std::uint32_t estimate_stale = 0;         // kFallbackEstimateStale
  std::uint32_t estimate_invalid = 0;       // kFallbackEstimateInvalid
  std::uint32_t deadline_overruns = 0;      // kFallbackDeadlineOverrun
  std::uint32_t reference_non_finite = 0;   // kFallbackReferenceNonFinite (ticks)
  std::uint32_t reference_refused = 0;      // non-finite references refused (calls)
  std::uint32_t poi_dropped = 0;            // ticks whose point of interest was unusable (no fallback)
  std::uint32_t poi_held = 0;               // of those, ticks flown on the last usable one (poi_hold_s)
  std::uint32_t prepare_failures = 0;       // prepare() returned a non-usable status
  std::uint32_t reinitialisations = 0;      // solver re-initialised from the estimate
  std::uint32_t init_from_hover = 0;        // first solves that failed to the reference and were
                                            // converged to a hover at the estimate instead
  std::uint32_t disturbance_resets = 0;     // estimator resets seen by the disturbance observer
  std::uint32_t estimator_resets = 0;       // reset_counter changes of the estimate (re-initialised)
  std::uint32_t output_clamped = 0;         // output edge had to clamp or replace a command
  // Before the clamp, by the command's source (kPampc and kShiftedSolution: the solver's own):
  std::uint32_t pre_clamp_non_finite = 0;    // commands with a non-finite thrust or rate
  std::uint32_t pre_clamp_out_of_bounds = 0; // finite commands outside the bounds (> 1e-4 relative)
};

// Four rotor thrusts (N) for the motors, X configuration, after the mixer.
template <typename S>
struct MotorCommand {
  S stamp_s = S(0);
  std::array<S, 4> thrust_n{};
  bool saturated = false;
};

}  // namespace pampc
