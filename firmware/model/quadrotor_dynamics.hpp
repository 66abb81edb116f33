// Quadrotor dynamics of paper Eq. 3 with mass-normalised thrust:
//   p' = v,  v' = g + R(q) [0, 0, k c] + a_ext,  q' = 1/2 Lambda(w) q  (Lambda as printed in the paper)
// a_ext (world, m/s^2) and the thrust scale k (1 by default: the commanded thrust c is the
// acceleration) are the disturbance observer's estimates of what the model misses (a_ext 0 by
// default). a_ext is constant over the horizon, so it appears in no Jacobian; k scales the
// thrust's (dv'/dc, dv'/dq).
// which is q' = 1/2 q (x) [0, w] for body rates w. The quaternion is not renormalised here;
// the integrator's caller decides when to renormalise.
#pragma once

#include "firmware/common/types.hpp"
#include "firmware/common/state_layout.hpp"
#include "firmware/model/quaternion.hpp"

namespace pampc {

template <typename S>
struct QuadrotorDynamics {
  using State = Vec<S, kNx>;
  using Input = Vec<S, kNu>;
  using StateJac = Mat<S, kNx, kNx>;
  using InputJac = Mat<S, kNx, kNu>;

  S gravity_m_s2 = S(9.81);
  Vec3<S> external_accel_w_m_s2 = Vec3<S>::Zero();  // a_ext above
  S thrust_scale = S(1);  // k above: acceleration per commanded mass-normalised thrust

  // xdot = f(x, u). The same body as evaluateWithAttitudeJacobians, instantiated without the
  // Jacobian blocks: they are not computed (not merely dropped by the optimiser).
  void evaluate(const State& x, const Input& u, State& xdot) const {
    rightHandSide<false>(x, u, xdot, nullptr, nullptr, nullptr);
  }

  // xdot and only the non-trivial Jacobian blocks (the rest of df/dx, df/du is 0, except
  // dp'/dv = I): dqv_dq = d[q'; v']/dq (7x4), dq_dw = dq'/dw (4x3), dv_dc = dv'/dc (3).
  // The RK4 sensitivity kernel reads exactly these, so nothing zero is written or copied.
  void evaluateWithAttitudeJacobians(const State& x, const Input& u, State& xdot,
                                     Mat<S, 7, 4>& dqv_dq, Mat<S, 4, 3>& dq_dw,
                                     Vec<S, 3>& dv_dc) const {
    rightHandSide<true>(x, u, xdot, &dqv_dq, &dq_dw, &dv_dc);
  }

  // xdot and its exact Jacobians A = df/dx, B = df/du in dense storage: the blocks above,
  // scattered, and dp'/dv = I.
  void evaluateWithJacobians(const State& x, const Input& u, State& xdot, StateJac& dfdx,
                             InputJac& dfdu) const {
    Mat<S, 7, 4> dqv_dq;
    Mat<S, 4, 3> dq_dw;
    Vec<S, 3> dv_dc;
    evaluateWithAttitudeJacobians(x, u, xdot, dqv_dq, dq_dw, dv_dc);
    dfdx.setZero();
    dfdu.setZero();
    dfdx.template block<3, 3>(sx::kPos, sx::kVel).setIdentity();
    static_assert(sx::kVel == sx::kQuat + 4, "q' and v' rows are adjacent");
    dfdx.template block<7, 4>(sx::kQuat, sx::kQuat) = dqv_dq;
    dfdu.template block<4, 3>(sx::kQuat, su::kRate) = dq_dw;
    dfdu.template block<3, 1>(sx::kVel, su::kThrust) = dv_dc;
  }

 private:
  // Eq. 3 written once; kBlocks picks whether the three Jacobian blocks are computed (then the
  // pointers are non-null).
  template <bool kBlocks>
  void rightHandSide(const State& x, const Input& u, State& xdot, Mat<S, 7, 4>* dqv_dq,
                     Mat<S, 4, 3>* dq_dw, Vec<S, 3>* dv_dc) const {
    const Vec4<S> q = x.template segment<4>(sx::kQuat);
    const S qw = q[0], qx = q[1], qy = q[2], qz = q[3];
    const S c = thrust_scale * u[su::kThrust], wx = u[su::kRate], wy = u[su::kRate + 1], wz = u[su::kRate + 2];
    xdot.template segment<3>(sx::kPos) = x.template segment<3>(sx::kVel);
    // 1/2 q (x) [0, w]
    xdot[sx::kQuat + 0] = S(0.5) * (-qx * wx - qy * wy - qz * wz);
    xdot[sx::kQuat + 1] = S(0.5) * (qw * wx + qy * wz - qz * wy);
    xdot[sx::kQuat + 2] = S(0.5) * (qw * wy - qx * wz + qz * wx);
    xdot[sx::kQuat + 3] = S(0.5) * (qw * wz + qx * wy - qy * wx);
    // R(q) e_z k c (1 * c is c exactly: k = 1 flies as the model without k)
    const Vec3<S> z_b = quat::bodyZAxisInWorld(q);
    xdot[sx::kVel + 0] = z_b[0] * c + external_accel_w_m_s2[0];
    xdot[sx::kVel + 1] = z_b[1] * c + external_accel_w_m_s2[1];
    xdot[sx::kVel + 2] = z_b[2] * c - gravity_m_s2 + external_accel_w_m_s2[2];
    if constexpr (kBlocks) {
      const S hwx = S(0.5) * wx, hwy = S(0.5) * wy, hwz = S(0.5) * wz;
      const S hqw = S(0.5) * qw, hqx = S(0.5) * qx, hqy = S(0.5) * qy, hqz = S(0.5) * qz;
      *dv_dc = thrust_scale * z_b;
      // rows q' (0-3): 1/2 Lambda(w); rows v' (4-6): d(R e_z c)/dq
      dqv_dq->template topRows<4>() << S(0), -hwx, -hwy, -hwz,
                                       hwx, S(0), hwz, -hwy,
                                       hwy, -hwz, S(0), hwx,
                                       hwz, hwy, -hwx, S(0);
      dqv_dq->template bottomRows<3>() = quat::bodyZAxisInWorldJacobian(q, c);
      *dq_dw << -hqx, -hqy, -hqz,
                hqw, -hqz, hqy,
                hqz, hqw, -hqx,
                -hqy, hqx, hqw;
    }
  }
};

}  // namespace pampc
