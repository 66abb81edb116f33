// Named scalar parameters (controller weights, bounds, ...), settable at runtime.
// Names follow DESIGN.md (Q_pos_xy, max_thrust, ...); a vector element is named with its index
// after a dot (p_B_C.0, q_B_C.3). Values are double whatever the firmware scalar is.
//
// Threading: get/set from the loop thread only, between ticks. A store does not apply what is
// set: its owner applies the complete set between ticks through the controller's validated
// configure() (the board once, after reading its parameter file). generation() tells an owner
// that polls it whether anything was set since it last looked.
#pragma once

#include <cstdint>

#include "firmware/common/status.hpp"

namespace pampc {
namespace hal {

class ParameterStore {
 public:
  // kOk and the value; kInvalidArgument for an unknown name (value untouched).
  virtual Status get(const char* name, double* value) const = 0;
  // kOk; kNonFiniteInput for NaN/Inf; kInvalidArgument for an unknown name or a value outside
  // the parameter's declared range. On any error the stored value is unchanged.
  virtual Status set(const char* name, double value) = 0;
  // Incremented by every successful set().
  virtual std::uint32_t generation() const = 0;

 protected:
  ~ParameterStore() = default;
};

}  // namespace hal
}  // namespace pampc
