// The feedback phase's worst case (issue 15): SQP-RTI feedback (QP solve + step) on QPs chosen
// to make the active-set method work hardest, in double and float, over seeds. pampc-timing
// --adversarial runs it. Each case starts from the same converged, prepared hover-to-hover
// problem (SyntheticScenario, perception on) and changes it:
//   nominal          the estimate is the prediction plus 1 mm / 1 mm/s of noise (the reference);
//   estimate-jump    the estimate is far from the prediction (up to 3 m, 4 m/s and 60 deg of
//                    tilt): many input bounds switch at once;
//   tight-bounds     the same jumps with input bounds tight around hover (thrust 8-11.5 m/s^2,
//                    0.5 rad/s roll/pitch, 0.3 rad/s yaw): nearly every input on a bound;
//   ill-conditioned  perception weights x1000, input weights x0.001, the point 0.6 m in front of
//                    the camera, jumps up to 0.5 m: a near-singular perception Hessian.
// The feedback of a case is timed `repeats` times from the same prepared copy; its time is the
// minimum (the case's own cost, with the machine's noise removed). Host code.
#pragma once

#include <string>
#include <vector>

#include "firmware/common/status.hpp"

namespace pampc {
namespace timing {

enum class AdversarialFamily { kNominal = 0, kEstimateJump, kTightBounds, kIllConditioned };
constexpr int kAdversarialFamilies = 4;
const char* familyName(AdversarialFamily f);
bool parseFamily(const std::string& name, AdversarialFamily* f);

struct AdversarialOptions {
  int horizon_nodes = 20;
  int seeds = 50;   // cases per family
  int repeats = 5;  // timed feedbacks per case (minimum kept)
  // one case only (for instruction counts): family and seed; seeds/repeats then ignored
  bool single = false;
  AdversarialFamily single_family = AdversarialFamily::kNominal;
  int single_seed = 0;
  // false: everything but the feedback itself (the copies, the clock reads), so that the
  // instructions of one case are I(true) - I(false) under an instruction counter (qemu-arm)
  bool single_feedback = true;
  void (*toggle_collect)() = nullptr;  // called around the timed feedback (callgrind); may be null
};

struct AdversarialCase {
  AdversarialFamily family = AdversarialFamily::kNominal;
  int seed = 0;
  double feedback_us = 0;         // minimum over the repeats
  int active_set_iterations = 0;  // working-set changes of the QP (cap: max_iterations)
  int ipm_iterations = 0;         // interior-point iterations of the fallback (cap: ipm_max_iterations)
  bool fallback = false;          // the interior-point fallback ran
  Status status = Status::kOk;    // of SqpRti::feedback
  bool command_finite = false;    // the first input of the plan after the step (on an unusable
                                  // status the kept plan, made under the base problem's bounds)
  bool command_within_bounds = false;
};

struct AdversarialCaps {
  int active_set_iterations = 0;
  int ipm_iterations = 0;
  int polish_rounds = 2;  // fixed in RiccatiQpSolver::solveWithInteriorPoint
};

// Runs the set in the given scalar; false (and *error) if the base problem could not be set up.
bool runAdversarialSet(bool in_float, const AdversarialOptions& o, std::vector<AdversarialCase>* out,
                       AdversarialCaps* caps, std::string* error);

}  // namespace timing
}  // namespace pampc
