// Explicit Runge-Kutta 4 over one shooting interval, x_next = F(x, u), with the exact forward
// sensitivities A = dF/dx, B = dF/du of the discrete map: the RK4 stages themselves are
// differentiated (variational equation of each stage), so A and B are exact up to rounding
// for the map that the NLP uses, whatever the step size.
//
// Per substep of length h, with G = d(x)/d(x0, u) carried along:
//   k1 = f(x),            K1 = fx(x)  G            + fu(x)
//   k2 = f(x + h/2 k1),   K2 = fx(x2) (G + h/2 K1) + fu(x2)      (same for k3 with k2)
//   k4 = f(x + h k3),     K4 = fx(x4) (G + h K3)   + fu(x4)
//   x += h/6 (k1 + 2 k2 + 2 k3 + k4),  G += h/6 (K1 + 2 K2 + 2 K3 + K4)
// The input is held constant over the interval (zero-order hold).
//
// Two kernels compute fx G + fu: a dense one for any OCP, and one for the quadrotor layout
// (see dynamics_structure.hpp) that never multiplies by known zeros.
// The quaternion is not renormalised here: F is the plain RK4 map, which the NLP uses.
#pragma once

#include <type_traits>

#include "firmware/common/flatten.hpp"
#include "firmware/common/types.hpp"
#include "firmware/common/state_layout.hpp"
#include "firmware/model/rk4_step.hpp"
#include "firmware/solver/dynamics_structure.hpp"

namespace pampc {

template <class Ocp, DynamicsStructure kStructure = DynamicsStructureOf<Ocp>::value>
struct Rk4Integrator;

// ---------------------------------------------------------------------------------------------
// Dense kernel, for any OCP: the sensitivity G = dx/d[x0, u] is carried whole, NX x (NX + NU).
template <class Ocp>
struct Rk4Integrator<Ocp, DynamicsStructure::kDense> {
  using S = typename Ocp::Scalar;
  static constexpr int NX = Ocp::kNx;
  static constexpr int NU = Ocp::kNu;
  using State = Vec<S, NX>;
  using Input = Vec<S, NU>;
  using MatA = Mat<S, NX, NX>;
  using MatB = Mat<S, NX, NU>;
  using Sens = Mat<S, NX, NX + NU>;  // NX x (NX + NU): G = [dx/dx0, dx/du]

  // x_next = F(x, u): `substeps` RK4 steps of h = dt_s / substeps with u held (rk4Step).
  static void simulate(const Ocp& ocp, const State& x, const Input& u, S dt_s, int substeps,
                       State& x_next) {
    const S h = dt_s / S(substeps);
    const auto f = [&ocp, &u](S, const State& y, State& ydot) { ocp.dynamics(y, u, ydot); };
    State x_sub = x;  // NX: the state at the current substep; a local, x_next may alias x
    for (int s = 0; s < substeps; ++s) rk4Step(f, h, x_sub);
    x_next = x_sub;
  }

  // x_next = F(x, u) and A = dF/dx, B = dF/du, by the recursion of the file comment:
  //   K_i = f_x(x_i) G_i + [0 f_u(x_i)],
  //   G_1 = G,  G_i = G + h/2 K_{i-1} (i = 2, 3),  G_4 = G + h K_3,
  //   G += h/6 (K_1 + 2 K_2 + 2 K_3 + K_4),  G = [I 0] at the start; [A B] = G at the end.
  static void simulateWithSensitivities(const Ocp& ocp, const State& x, const Input& u, S dt_s,
                                        int substeps, State& x_next, MatA& A, MatB& B) {
    const S h = dt_s / S(substeps);
    State x_sub = x;  // NX: the state at the start of the current substep
    State k;          // NX: k_i = f(x_i), the RK4 slope at the current stage point
    State k_sum;      // NX: k_1 + 2 k_2 + 2 k_3 + k_4, accumulated stage by stage
    State x_stage;    // NX: the stage point x_i = x_sub + (h/2 or h) k_{i-1}
    Sens sens;            // NX x (NX + NU): G = d x_sub / d[x0, u]
    Sens sens_slope;      // NX x (NX + NU): K_i = f_x G_i + [0 f_u] at the current stage point
    Sens sens_slope_sum;  // NX x (NX + NU): K_1 + 2 K_2 + 2 K_3 + K_4
    Sens sens_at_stage;   // NX x (NX + NU): G_i = G + (h/2 or h) K_{i-1}
    MatA fx;  // NX x NX: df/dx at the current stage point
    MatB fu;  // NX x NU: df/du at the current stage point
    sens.setZero();
    sens.template leftCols<NX>().setIdentity();
    for (int s = 0; s < substeps; ++s) {
      // stage 1 (G = [I 0] on the first substep: K1 = [fx fu] without a product)
      ocp.dynamicsWithJacobians(x_sub, u, k, fx, fu);
      if (s == 0) {
        sens_slope.template leftCols<NX>() = fx;
        sens_slope.template rightCols<NU>() = fu;
      } else {
        sensitivitySlope(fx, fu, sens, sens_slope);
      }
      k_sum = k;
      sens_slope_sum = sens_slope;
      // stages 2 and 3
      for (int stage = 0; stage < 2; ++stage) {
        x_stage = x_sub + (h / S(2)) * k;
        sens_at_stage = sens + (h / S(2)) * sens_slope;
        ocp.dynamicsWithJacobians(x_stage, u, k, fx, fu);
        sensitivitySlope(fx, fu, sens_at_stage, sens_slope);
        k_sum += S(2) * k;
        sens_slope_sum += S(2) * sens_slope;
      }
      // stage 4
      x_stage = x_sub + h * k;
      sens_at_stage = sens + h * sens_slope;
      ocp.dynamicsWithJacobians(x_stage, u, k, fx, fu);
      sensitivitySlope(fx, fu, sens_at_stage, sens_slope);
      k_sum += k;
      sens_slope_sum += sens_slope;
      x_sub += (h / S(6)) * k_sum;
      sens += (h / S(6)) * sens_slope_sum;
    }
    x_next = x_sub;
    A = sens.template leftCols<NX>();
    B = sens.template rightCols<NU>();
  }

  // The same with the OCP's shooting interval dt() and integratorSubsteps().
  static void simulate(const Ocp& ocp, const State& x, const Input& u, State& x_next) {
    simulate(ocp, x, u, ocp.dt(), ocp.integratorSubsteps(), x_next);
  }
  static void simulateWithSensitivities(const Ocp& ocp, const State& x, const Input& u,
                                        State& x_next, MatA& A, MatB& B) {
    simulateWithSensitivities(ocp, x, u, ocp.dt(), ocp.integratorSubsteps(), x_next, A, B);
  }

 private:
  // The variational equation at one stage point: K = f_x G + [0 f_u]
  // (fx: NX x NX, fu: NX x NU, G and K: NX x (NX + NU)).
  static void sensitivitySlope(const MatA& fx, const MatB& fu, const Sens& G, Sens& K) {
    K.noalias() = fx * G;
    K.template rightCols<NU>() += fu;
  }
};

// ---------------------------------------------------------------------------------------------
// Quadrotor kernel. Known parts of the sensitivity, for x = [p, q, v], u = [c, w]:
//   d/dp0: [I; 0; 0] (f does not depend on p),  d/dv0: [t I; 0; I] (q and v' do not depend on v),
//   dq/dv0 = 0, dq/dc = 0 (the attitude does not see v or c).
// What is carried: the sensitivity dx/dz w.r.t. z = [q0 (4), w (3), c (1)], stored transposed
// (rows are z, one column per state row, so that the q rows and the v rows of dx/dz are each
// one contiguous block). Every sensitivity name below ends in _t for "transposed":
//   sens_qv_t (8 x 8): (d[q; v]/dz)', columns q (4), v (3) and one zero pad column. f_x G is
//       one 8 x 4 by 4 x 8 product: slope_qv_t = sens_q_t dqv_dq_t, with
//       dqv_dq_t = (d[q'; v']/dq)' (4 x 8, padded);
//   sens_p_t (8 x 4): (dp/dz)' and a pad column. The p rows are not carried through the RK4
//       stages: since p' = v, the RK4 increment of p is h v + h^2/6 (kv1 + kv2 + kv3) (the
//       same algebra as the stages), so per substep
//           sens_p_t += h sens_v_t + h^2/6 (K1 + K2 + K3)_v.
// f_x G reads only the q columns of sens_qv_t (the q rows of G), so only those are formed at
// the stage points. The c row of the q columns stays exactly 0, as does the pad column.
// Does the OCP offer the quadrotor Jacobian blocks directly (see PampcOcp::
// dynamicsWithAttitudeJacobians)? Otherwise the kernel extracts them from the dense Jacobians.
template <class Ocp, class = void>
struct HasAttitudeJacobians : std::false_type {};
template <class Ocp>
struct HasAttitudeJacobians<
    Ocp, std::void_t<decltype(std::declval<const Ocp&>().dynamicsWithAttitudeJacobians(
             std::declval<const Vec<typename Ocp::Scalar, kNx>&>(),
             std::declval<const Vec<typename Ocp::Scalar, kNu>&>(),
             std::declval<Vec<typename Ocp::Scalar, kNx>&>(),
             std::declval<Mat<typename Ocp::Scalar, 7, 4>&>(),
             std::declval<Mat<typename Ocp::Scalar, 4, 3>&>(),
             std::declval<Vec<typename Ocp::Scalar, 3>&>()))>> : std::true_type {};

template <class Ocp>
struct Rk4Integrator<Ocp, DynamicsStructure::kQuadrotor> {
  using S = typename Ocp::Scalar;
  static_assert(Ocp::kNx == kNx && Ocp::kNu == kNu, "quadrotor kernel needs the quadrotor layout");
  static constexpr int NX = kNx;
  static constexpr int NU = kNu;
  using State = Vec<S, NX>;
  using Input = Vec<S, NU>;
  using MatA = Mat<S, NX, NX>;
  using MatB = Mat<S, NX, NU>;

  // x_next = F(x, u), the dense kernel's (without sensitivities there is nothing to skip).
  static void simulate(const Ocp& ocp, const State& x, const Input& u, S dt_s, int substeps,
                       State& x_next) {
    Rk4Integrator<Ocp, DynamicsStructure::kDense>::simulate(ocp, x, u, dt_s, substeps, x_next);
  }
  static void simulate(const Ocp& ocp, const State& x, const Input& u, State& x_next) {
    simulate(ocp, x, u, ocp.dt(), ocp.integratorSubsteps(), x_next);
  }

  // x_next = F(x, u) and A = dF/dx, B = dF/du: the dense kernel's recursion on the transposed
  // q/v blocks (see above), per substep
  //   K_i' = G_i,q' dqv_dq_t + [0; dq_dw'; dv_dc'],  G_i,q' = G_q' + (0, h/2 or h) K_{i-1,q}'
  //   G_qv' += h/6 (K_1' + 2 K_2' + 2 K_3' + K_4'),  G_p' += h G_v' + h^2/6 (K_1 + K_2 + K_3)_v'
  // then scatter() places them, with the known blocks, into A and B.
  PAMPC_FLATTEN static void simulateWithSensitivities(
      const Ocp& ocp, const State& x, const Input& u, S dt_s, int substeps, State& x_next,
      MatA& A, MatB& B) {
    const S h = dt_s / S(substeps);
    const S h_2 = h / S(2), h_3 = h / S(3), h_6 = h / S(6), h_sq_6 = h * h / S(6);
    State x_sub = x;  // NX: the state at the start of the current substep
    State k;          // NX: k_i = f(x_i), the RK4 slope at the current stage point
    State k_sum;      // NX: k_1 + 2 k_2 + 2 k_3 + k_4
    State x_stage;    // NX: the stage point x_i = x_sub + (h/2 or h) k_{i-1}
    SensQvT sens_qv_t;       // 8 x 8: (d[q; v]/dz)' at the start of the substep
    SensQvT slope_qv_t;      // 8 x 8: K_i' = (d[q'; v']/dz)' at the current stage point
    SensQvT sens_qv_t_next;  // 8 x 8: sens_qv_t + h/6 (K1 + 2 K2 + 2 K3)', K4 still to add
    SensQT sens_q_t_at_stage;  // 8 x 4: (dq/dz)' at the stage point: all that f_x G reads
    SensPT sens_p_t;           // 8 x 4: (dp/dz)' (and the pad column)
    sens_qv_t.setZero();
    sens_qv_t.template topLeftCorner<4, 4>().setIdentity();
    sens_p_t.setZero();
    AttitudeJacobians J;
    J.dqv_dq_t.template rightCols<1>().setZero();
    for (int s = 0; s < substeps; ++s) {
      // stage 1; sens_qv_t_next accumulates sens_qv_t + h/6 (K1 + 2 K2 + 2 K3 + K4)' as the
      // stages come
      attitudeJacobians(ocp, x_sub, u, k, J);
      sensitivitySlope(J, sens_qv_t.template leftCols<4>(), slope_qv_t);
      k_sum = k;
      sens_qv_t_next = sens_qv_t + h_6 * slope_qv_t;
      sens_p_t += h * sens_qv_t.template rightCols<4>() +
                  h_sq_6 * slope_qv_t.template rightCols<4>();
      // stages 2 and 3
      for (int stage = 0; stage < 2; ++stage) {
        x_stage = x_sub + h_2 * k;
        sens_q_t_at_stage =
            sens_qv_t.template leftCols<4>() + h_2 * slope_qv_t.template leftCols<4>();
        attitudeJacobians(ocp, x_stage, u, k, J);
        sensitivitySlope(J, sens_q_t_at_stage, slope_qv_t);
        k_sum += S(2) * k;
        sens_qv_t_next += h_3 * slope_qv_t;
        sens_p_t += h_sq_6 * slope_qv_t.template rightCols<4>();
      }
      // stage 4
      x_stage = x_sub + h * k;
      sens_q_t_at_stage = sens_qv_t.template leftCols<4>() + h * slope_qv_t.template leftCols<4>();
      attitudeJacobians(ocp, x_stage, u, k, J);
      sensitivitySlope(J, sens_q_t_at_stage, slope_qv_t);
      k_sum += k;
      sens_qv_t = sens_qv_t_next + h_6 * slope_qv_t;
      x_sub += h_6 * k_sum;
    }
    x_next = x_sub;
    scatter(sens_qv_t, sens_p_t, dt_s, A, B);
  }
  static void simulateWithSensitivities(const Ocp& ocp, const State& x, const Input& u,
                                        State& x_next, MatA& A, MatB& B) {
    simulateWithSensitivities(ocp, x, u, ocp.dt(), ocp.integratorSubsteps(), x_next, A, B);
  }

 private:
  static constexpr int kP = sx::kPos, kQ = sx::kQuat, kV = sx::kVel;  // state offsets
  static constexpr int kC = su::kThrust, kW = su::kRate;              // input offsets
  static_assert(kP == 0 && kQ == 3 && kV == 7 && kC == 0 && kW == 1, "layout assumed below");
  static constexpr int kZw = 4;  // z = [q0 (4), w (3), c (1)]: rows of the _t sensitivities
  static constexpr int kZc = 7;
  using SensQvT = Mat<S, 8, 8>;  // 8 x 8: (d[q; v]/dz)', columns q (4), v (3), pad
  using SensQT = Mat<S, 8, 4>;   // 8 x 4: (dq/dz)', the q columns of SensQvT
  using SensPT = Mat<S, 8, 4>;   // 8 x 4: (dp/dz)' and a pad column (stays 0, as in SensQvT)

  // The non-trivial Jacobian blocks of f (everything else is 0 but dp'/dv = I), named as in
  // PampcOcp::dynamicsWithAttitudeJacobians.
  struct AttitudeJacobians {
    Mat<S, 4, 8> dqv_dq_t;  // 4 x 8: (d[q'; v']/dq)' and a zero pad column
    Mat<S, 4, 3> dq_dw;     // 4 x 3: dq'/dw
    Vec<S, 3> dv_dc;        // 3: dv'/dc
  };

  // xdot = f(x, u) and the blocks of J at (x, u): from the OCP's attitude Jacobians if it has
  // them, else cut out of the dense f_x, f_u. J.dqv_dq_t's pad column is left as it was.
  static void attitudeJacobians(const Ocp& ocp, const State& x, const Input& u, State& xdot,
                                AttitudeJacobians& J) {
    Mat<S, 7, 4> dqv_dq;  // 7 x 4: d[q'; v']/dq at (x, u)
    if constexpr (HasAttitudeJacobians<Ocp>::value) {
      ocp.dynamicsWithAttitudeJacobians(x, u, xdot, dqv_dq, J.dq_dw, J.dv_dc);
    } else {
      MatA fx;  // NX x NX: df/dx
      MatB fu;  // NX x NU: df/du
      ocp.dynamicsWithJacobians(x, u, xdot, fx, fu);
      dqv_dq = fx.template block<7, 4>(kQ, kQ);
      J.dq_dw = fu.template block<4, 3>(kQ, kW);
      J.dv_dc = fu.template block<3, 1>(kV, kC);
    }
    J.dqv_dq_t.template leftCols<7>() = dqv_dq.transpose();  // pad column zeroed by the caller
  }

  // slope_qv_t = K' = (f_x G + f_u)' on the q/v rows (8 x 8), from sens_q_t = G_q' (8 x 4):
  //   K' = G_q' dqv_dq_t + [0; dq_dw' in rows w, cols q; dv_dc' in row c, cols v]
  // (q', v' depend on the state only through q; f_u enters q' through w and v' through c. The
  // p rows, K_p = G_v, are folded into sens_p_t, see above.)
  template <class SensQBlock>
  static void sensitivitySlope(const AttitudeJacobians& J, const SensQBlock& sens_q_t,
                               SensQvT& slope_qv_t) {
    slope_qv_t.noalias() = sens_q_t * J.dqv_dq_t;
    slope_qv_t.template block<3, 4>(kZw, 0) += J.dq_dw.transpose();
    slope_qv_t.template block<1, 3>(kZc, 4) += J.dv_dc.transpose();
  }

  // [A B] = dx/d[x0, u] from the carried blocks and the known ones (dt_s = h * substeps):
  //   A = [I  G_p,q0  dt I; 0  G_q,q0  0; 0  G_v,q0  I],  B = [G_:,c  G_:,w]  (G_q,c = 0)
  static void scatter(const SensQvT& sens_qv_t, const SensPT& sens_p_t, S dt_s, MatA& A,
                      MatB& B) {
    A.setZero();
    A.template block<3, 3>(kP, kP).setIdentity();
    A.template block<3, 4>(kP, kQ) = sens_p_t.template topLeftCorner<4, 3>().transpose();
    A.template block<7, 4>(kQ, kQ) = sens_qv_t.template topLeftCorner<4, 7>().transpose();
    A.template block<3, 3>(kP, kV).diagonal().setConstant(dt_s);
    A.template block<3, 3>(kV, kV).setIdentity();
    B.template block<3, 3>(kP, kW) = sens_p_t.template block<3, 3>(kZw, 0).transpose();
    B.template block<7, 3>(kQ, kW) = sens_qv_t.template block<3, 7>(kZw, 0).transpose();
    B.template block<3, 1>(kP, kC) = sens_p_t.template block<1, 3>(kZc, 0).transpose();
    B.template block<7, 1>(kQ, kC) = sens_qv_t.template block<1, 7>(kZc, 0).transpose();  // q: 0
  }
};

}  // namespace pampc
