// The thrust chain checked once: the controller's thrust bounds (mass-normalised, m/s^2)
// against what the vehicle's motors can give. The MPC plans within [min_thrust, max_thrust];
// the mixer turns that into four motor thrusts within [motor_min_thrust_n, motor_max_thrust_n]
// for a vehicle of mass_kg. If max_thrust is above 4 motor_max_thrust_n / mass_kg, every plan
// that uses the top of the range asks for thrust that is not there (the mixer clips it and the
// plan is wrong from then on); if min_thrust is below 4 motor_min_thrust_n / mass_kg, the
// same at idle. A relative tolerance of 1e-3 lets the rounded defaults (19.62 against
// 4 x 2.06 / 0.42 = 19.619) pass. The board adds PX4's hover map (hal/linux/board_params.cpp).
#pragma once

#include <cmath>

#include "firmware/common/status.hpp"
#include "firmware/control/vehicle_params.hpp"
#include "firmware/ocp/pampc_problem_data.hpp"

namespace pampc {

// Relative slack of the thrust-chain comparisons.
constexpr double kThrustChainTolerance = 1e-3;

// The vehicle's collective thrust range (m/s^2): 4 motors at their limits over the mass.
template <typename S>
S vehicleMaxThrust_m_s2(const VehicleParams<S>& v) {
  return S(4) * v.motor_max_thrust_n / v.mass_kg;
}
template <typename S>
S vehicleMinThrust_m_s2(const VehicleParams<S>& v) {
  return S(4) * v.motor_min_thrust_n / v.mass_kg;
}

// kOk when [min_thrust, max_thrust] lies within the vehicle's range; kInvalidArgument with a
// reason that names the keys otherwise (both sets must already be valid on their own).
template <typename S>
Status validateThrustChain(const PampcBounds<S>& b, const VehicleParams<S>& v, const char** reason) {
  const char* dummy = nullptr;
  const char** why = reason ? reason : &dummy;
  *why = "ok";
  const S tol = S(kThrustChainTolerance);
  const S top = vehicleMaxThrust_m_s2(v), idle = vehicleMinThrust_m_s2(v);
  if (!std::isfinite(top) || !std::isfinite(idle) || !std::isfinite(b.max_thrust) || !std::isfinite(b.min_thrust)) {
    *why = "thrust chain: a thrust bound or vehicle parameter is NaN or infinite";
    return Status::kNonFiniteInput;
  }
  if (b.max_thrust > top * (S(1) + tol)) {
    *why = "max_thrust (m/s^2) exceeds what the motors give: 4 x motor_max_thrust_n / mass_kg";
    return Status::kInvalidArgument;
  }
  if (b.min_thrust < idle * (S(1) - tol)) {
    *why = "min_thrust (m/s^2) is below the motors' idle: 4 x motor_min_thrust_n / mass_kg";
    return Status::kInvalidArgument;
  }
  return Status::kOk;
}

}  // namespace pampc
