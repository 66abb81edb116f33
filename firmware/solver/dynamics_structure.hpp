// Optional sparsity hint an OCP may give the integrator about its dynamics' Jacobians.
//
// kDense (default): no assumption, the sensitivity recursion uses the full Jacobians.
// kQuadrotor: the layout of firmware/common/state_layout.hpp, x = [p(3), q(4), v(3)],
//   u = [c, w(3)], with f_p = v, f_q = f_q(q, w), f_v = f_v(q, c). Translation invariance and
//   the decoupling of the attitude from v and c let the RK4 sensitivities skip most of the
//   dense product (about 200 instead of 1400 multiply-adds per RK4 stage).
//   Only entries inside that pattern are read from dynamicsWithJacobians; a test checks that an
//   OCP which opts in really has zeros elsewhere (quadrotorPatternHolds below).
//
// An OCP opts in with a member
//   static constexpr DynamicsStructure kDynamicsStructure = DynamicsStructure::kQuadrotor;
// or by specialising DynamicsStructureOf<Ocp> (for an OCP type one cannot edit).
#pragma once

#include <type_traits>

#include "firmware/common/types.hpp"
#include "firmware/common/state_layout.hpp"
#include "firmware/model/dynamics_structure_kind.hpp"

namespace pampc {

template <class Ocp, class = void>
struct DynamicsStructureOf {
  static constexpr DynamicsStructure value = DynamicsStructure::kDense;
};

template <class Ocp>
struct DynamicsStructureOf<Ocp, std::void_t<decltype(Ocp::kDynamicsStructure)>> {
  static constexpr DynamicsStructure value = Ocp::kDynamicsStructure;
};

// True when the Jacobians have no non-zero outside the kQuadrotor pattern (for tests).
template <typename S>
bool quadrotorPatternHolds(const Mat<S, kNx, kNx>& dfdx, const Mat<S, kNx, kNu>& dfdu) {
  for (int r = 0; r < kNx; ++r) {
    for (int c = 0; c < kNx; ++c) {
      bool allowed = false;
      if (r < sx::kQuat) allowed = (c == sx::kVel + r);                      // p' = v
      else if (r < sx::kVel) allowed = (c >= sx::kQuat && c < sx::kVel);    // q'(q)
      else allowed = (c >= sx::kQuat && c < sx::kVel);                      // v'(q)
      if (!allowed && dfdx(r, c) != S(0)) return false;
      if (r < sx::kQuat && c == sx::kVel + r && dfdx(r, c) != S(1)) return false;
    }
    for (int c = 0; c < kNu; ++c) {
      bool allowed = false;
      if (r >= sx::kQuat && r < sx::kVel) allowed = (c >= su::kRate);       // q'(w)
      else if (r >= sx::kVel) allowed = (c == su::kThrust);                // v'(c)
      if (!allowed && dfdu(r, c) != S(0)) return false;
    }
  }
  return true;
}

}  // namespace pampc
