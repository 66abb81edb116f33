// The controller's counters of what each tick commanded and why (ControllerCounters).
#pragma once

#include <cstdint>

#include "firmware/control/output_edge.hpp"
#include "firmware/messages/controller_io.hpp"

namespace pampc {

// Adds one tick's command to the counters: its source and every fallback reason and edge flag.
inline void countCommand(ControllerCounters& c, CommandSource source, std::uint16_t reasons,
                         const OutputEdgeResult& edge) {
  switch (source) {
    case CommandSource::kPampc: ++c.pampc_ticks; break;
    case CommandSource::kShiftedSolution: ++c.shifted_solution_ticks; break;
    case CommandSource::kHoverHold: ++c.hover_hold_ticks; break;
    case CommandSource::kIdle: ++c.idle_ticks; break;
  }
  if (reasons & kFallbackSolverFailed) ++c.solver_failures;
  if (reasons & kFallbackEstimateNonFinite) ++c.estimate_non_finite;
  if (reasons & kFallbackEstimateStale) ++c.estimate_stale;
  if (reasons & kFallbackEstimateInvalid) ++c.estimate_invalid;
  if (reasons & kFallbackDeadlineOverrun) ++c.deadline_overruns;
  if (reasons & kFallbackReferenceNonFinite) ++c.reference_non_finite;
  if (edge.clamped) ++c.output_clamped;
  if (edge.flags & kEdgeNonFinite) ++c.pre_clamp_non_finite;
  if (edge.flags & kEdgeOutOfBounds) ++c.pre_clamp_out_of_bounds;
}

}  // namespace pampc
