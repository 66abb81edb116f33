// ParameterStore over the controller's parameter set (firmware/control/controller_params.hpp):
// set() writes by name into a STAGED copy (names as setParameter(): DESIGN.md names, vector
// elements as p_B_C.0..2 / q_B_C.0..3); the app applies the staged set at a point between
// ticks with FlightAppT::configure(store.staged(), &reason), which validates the complete set
// and keeps the old one in force on refusal. A value is only checked for being finite and
// known here; consistency (min < max, unit quaternion, ...) is judged on the complete set.
#pragma once

#include <cstdint>

#include "firmware/control/controller_params.hpp"
#include "hal/interfaces/parameter_store.hpp"

namespace pampc {
namespace app {

template <typename S>
class ControllerParameterStore final : public hal::ParameterStore {
 public:
  explicit ControllerParameterStore(const ControllerParams<S>& initial = ControllerParams<S>())
      : staged_(initial) {}

  Status get(const char* name, double* value) const override {
    return getParameter(staged_, name, value) ? Status::kOk : Status::kInvalidArgument;
  }
  Status set(const char* name, double value) override {
    const Status s = setParameter(staged_, name, value);
    if (s == Status::kOk) ++generation_;
    return s;
  }
  std::uint32_t generation() const override { return generation_; }

  const ControllerParams<S>& staged() const { return staged_; }

 private:
  ControllerParams<S> staged_;
  std::uint32_t generation_ = 0;
};

}  // namespace app
}  // namespace pampc
