// Physical parameters of the vehicle used by the body-rate loop and the mixer.
// Defaults: the paper's vehicle (Falanga et al. 2018, Sec. V-A): 0.42 kg take-off weight,
// 220 mm motor-to-motor diagonal, thrust-to-weight ~2. The paper gives no inertia or rotor
// constants; the values below are estimates for a vehicle of that size (documented as such).
#pragma once

#include <cmath>
#include <cstring>

#include "firmware/common/status.hpp"
#include "firmware/common/types.hpp"
#include "firmware/common/value_range.hpp"

namespace pampc {

template <typename S>
struct VehicleParams {
  S mass_kg = S(0.42);
  // Principal moments of inertia about body x, y, z (kg m^2). Estimate: four ~30 g motors at
  // 0.11 m plus a compact body; not given by the paper.
  Vec3<S> inertia_kg_m2 = Vec3<S>(S(0.0013), S(0.0013), S(0.0023));
  // Distance from the centre of mass to each rotor axis (m): half the 220 mm diagonal. The
  // rotors sit at (+-l/sqrt2, +-l/sqrt2, 0), i.e. 0.0778 m along body x and y each.
  S arm_length_m = S(0.11);
  // Reaction (yaw) torque per newton of rotor thrust (N m / N = m). Estimate for ~3" props.
  S rotor_torque_constant_m = S(0.0125);
  S motor_min_thrust_n = S(0.0);  // per motor
  // per motor: thrust-to-weight 2 -> 4 * 2.06 N = 2 * 0.42 kg * 9.81 m/s^2
  S motor_max_thrust_n = S(2.06);
};

// Ranges by the board file's names (hal/linux/board_params.hpp): the one source of validate()
// below and the board's line check.
inline constexpr ValueRange kVehicleRanges[] = {
    PAMPC_RANGE_ABOVE("mass_kg", 0),
    PAMPC_RANGE_ABOVE("inertia_kg_m2.x", 0),
    PAMPC_RANGE_ABOVE("inertia_kg_m2.y", 0),
    PAMPC_RANGE_ABOVE("inertia_kg_m2.z", 0),
    PAMPC_RANGE_ABOVE("arm_length_m", 0),
    PAMPC_RANGE_ABOVE("rotor_torque_constant_m", 0),
    PAMPC_RANGE_AT_LEAST("motor_min_thrust_n", 0),
    PAMPC_RANGE_ABOVE("motor_max_thrust_n", 0),  // and > motor_min_thrust_n (a relation)
};

namespace detail {
// The member of VehicleParams by its name (as kVehicleRanges); nullptr if none.
template <typename S>
S* vehicleSlot(VehicleParams<S>& v, const char* name) {
  struct Entry {
    const char* name;
    S* slot;
  };
  const Entry table[] = {
      {"mass_kg", &v.mass_kg},
      {"inertia_kg_m2.x", &v.inertia_kg_m2[0]},
      {"inertia_kg_m2.y", &v.inertia_kg_m2[1]},
      {"inertia_kg_m2.z", &v.inertia_kg_m2[2]},
      {"arm_length_m", &v.arm_length_m},
      {"rotor_torque_constant_m", &v.rotor_torque_constant_m},
      {"motor_min_thrust_n", &v.motor_min_thrust_n},
      {"motor_max_thrust_n", &v.motor_max_thrust_n},
  };
  for (const Entry& e : table)
    if (std::strcmp(e.name, name) == 0) return e.slot;
  return nullptr;
}
}  // namespace detail

// Readable refusal of bad vehicle parameters (reason may be null).
template <typename S>
Status validate(const VehicleParams<S>& v, const char** reason) {
  const char* dummy = nullptr;
  const char** why = reason ? reason : &dummy;
  *why = "ok";
  const S all[] = {v.mass_kg, v.inertia_kg_m2[0], v.inertia_kg_m2[1], v.inertia_kg_m2[2],
                   v.arm_length_m, v.rotor_torque_constant_m, v.motor_min_thrust_n,
                   v.motor_max_thrust_n};
  for (S x : all) {
    if (!std::isfinite(x)) {
      *why = "a vehicle parameter is NaN or infinite";
      return Status::kNonFiniteInput;
    }
  }
  const ValueRange* bad =
      firstOutside<S>(kVehicleRanges, detail::SlotReader<S, VehicleParams<S>, &detail::vehicleSlot<S>>{v});
  if (bad != nullptr) {
    *why = bad->message;
    return Status::kInvalidArgument;
  }
  if (!(v.motor_max_thrust_n > v.motor_min_thrust_n)) {
    *why = "motor thrust limits must satisfy 0 <= min < max (N)";
    return Status::kInvalidArgument;
  }
  return Status::kOk;
}

}  // namespace pampc
