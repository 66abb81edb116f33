// Status codes returned by every firmware step. Callers must read them ([[nodiscard]]).
#pragma once

#include <cstdint>

namespace pampc {

enum class [[nodiscard]] Status : std::uint8_t {
  kOk = 0,
  kMaxIterations,        // iteration cap hit; the returned result is usable but not converged
  kNotPositiveDefinite,  // a factorisation met a non-positive pivot (ill-conditioned problem)
  kNonFiniteInput,       // an input (estimate, reference, parameter) was NaN/Inf
  kNonFiniteResult,      // the computation produced NaN/Inf; the previous valid result is kept
  kInvalidArgument,      // out-of-range argument (e.g. horizon beyond capacity)
  kNotInitialised,       // called before a successful initialise()
};

constexpr const char* toString(Status s) {
  switch (s) {
    case Status::kOk: return "ok";
    case Status::kMaxIterations: return "max_iterations";
    case Status::kNotPositiveDefinite: return "not_positive_definite";
    case Status::kNonFiniteInput: return "non_finite_input";
    case Status::kNonFiniteResult: return "non_finite_result";
    case Status::kInvalidArgument: return "invalid_argument";
    case Status::kNotInitialised: return "not_initialised";
  }
  return "unknown";
}

// Which layer of the stack decided a status: Status says why, StatusLayer says where. "The QP
// hit its iteration cap" is (kQp, kMaxIterations), "the SQP hit its cap" (kSqp, kMaxIterations).
enum class StatusLayer : std::uint8_t {
  kNone = 0,    // the solver was not asked (an estimate, reference or overrun fallback)
  kQp,          // the QP solver: its caps, a factorisation, its own result check
  kSqp,         // the SQP iteration: initialisation, linearisation, the step, its own cap
  kOcp,         // the problem data: a non-finite reference, parameter or point
  kController,  // the controller's own checks (plan outside the bounds, not initialised, injected)
  kApp,         // the flight app around the controller (a command it had to replace)
};

constexpr const char* toString(StatusLayer l) {
  switch (l) {
    case StatusLayer::kNone: return "none";
    case StatusLayer::kQp: return "qp";
    case StatusLayer::kSqp: return "sqp";
    case StatusLayer::kOcp: return "ocp";
    case StatusLayer::kController: return "controller";
    case StatusLayer::kApp: return "app";
  }
  return "unknown";
}

// A solve that returned kOk or kMaxIterations produced a step that may be applied.
constexpr bool isUsable(Status s) { return s == Status::kOk || s == Status::kMaxIterations; }

}  // namespace pampc
