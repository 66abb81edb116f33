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
// Dense kernel: G is [NX x (NX + NU)].
template <class Ocp>
struct Rk4Integrator<Ocp, DynamicsStructure::kDense> {
  using S = typename Ocp::Scalar;
  static constexpr int NX = Ocp::kNx;
  static constexpr int NU = Ocp::kNu;
  using State = Vec<S, NX>;
  using Input = Vec<S, NU>;
  using MatA = Mat<S, NX, NX>;
  using MatB = Mat<S, NX, NU>;
  using Sens = Mat<S, NX, NX + NU>;  // [dx/dx0, dx/du]

  static void simulate(const Ocp& ocp, const State& x, const Input& u, S dt_s, int substeps,
                       State& x_next) {
    const S h = dt_s / S(substeps);
    const auto f = [&ocp, &u](S, const State& y, State& ydot) { ocp.dynamics(y, u, ydot); };
    State xs = x;  // a local: x_next may alias x
    for (int s = 0; s < substeps; ++s) rk4Step(f, h, xs);
    x_next = xs;
  }

  static void simulateWithSensitivities(const Ocp& ocp, const State& x, const Input& u, S dt_s,
                                        int substeps, State& x_next, MatA& A, MatB& B) {
    const S h = dt_s / S(substeps);
    State xs = x, k, ksum, xt;
    Sens G, K, Ksum, Gt;
    MatA fx;
    MatB fu;
    G.setZero();
    G.template leftCols<NX>().setIdentity();
    for (int s = 0; s < substeps; ++s) {
      // stage 1 (G = [I 0] on the first substep: K1 = [fx fu] without a product)
      ocp.dynamicsWithJacobians(xs, u, k, fx, fu);
      if (s == 0) {
        K.template leftCols<NX>() = fx;
        K.template rightCols<NU>() = fu;
      } else {
        derivative(fx, fu, G, K);
      }
      ksum = k;
      Ksum = K;
      // stages 2 and 3
      for (int stage = 0; stage < 2; ++stage) {
        xt = xs + (h / S(2)) * k;
        Gt = G + (h / S(2)) * K;
        ocp.dynamicsWithJacobians(xt, u, k, fx, fu);
        derivative(fx, fu, Gt, K);
        ksum += S(2) * k;
        Ksum += S(2) * K;
      }
      // stage 4
      xt = xs + h * k;
      Gt = G + h * K;
      ocp.dynamicsWithJacobians(xt, u, k, fx, fu);
      derivative(fx, fu, Gt, K);
      ksum += k;
      Ksum += K;
      xs += (h / S(6)) * ksum;
      G += (h / S(6)) * Ksum;
    }
    x_next = xs;
    A = G.template leftCols<NX>();
    B = G.template rightCols<NU>();
  }

  static void simulate(const Ocp& ocp, const State& x, const Input& u, State& x_next) {
    simulate(ocp, x, u, ocp.dt(), ocp.integratorSubsteps(), x_next);
  }
  static void simulateWithSensitivities(const Ocp& ocp, const State& x, const Input& u,
                                        State& x_next, MatA& A, MatB& B) {
    simulateWithSensitivities(ocp, x, u, ocp.dt(), ocp.integratorSubsteps(), x_next, A, B);
  }

 private:
  // K = fx G + [0 fu]
  static void derivative(const MatA& fx, const MatB& fu, const Sens& G, Sens& K) {
    K.noalias() = fx * G;
    K.template rightCols<NU>() += fu;
  }
};

// ---------------------------------------------------------------------------------------------
// Quadrotor kernel. Known parts of the sensitivity, for x = [p, q, v], u = [c, w]:
//   d/dp0: [I; 0; 0] (f does not depend on p),  d/dv0: [t I; 0; I] (q and v' do not depend on v),
//   dq/dv0 = 0, dq/dc = 0 (the attitude does not see v or c).
// What is carried: the sensitivity dx / dz w.r.t. z = [q0 (4), w (3), c (1)], stored transposed
// (one column per state row, so that the q rows and the v rows are each one contiguous block):
//   T  (8 x 8): columns q (4), v (3) and one zero pad column; f_x G is one 8 x 4 by 4 x 8
//               product, T_K = T_q J' with J = d[q'; v']/dq (padded);
//   Tp (8 x 4): the p rows (and a pad column). They are not carried through the RK4 stages:
//               since p' = v, the RK4 increment of p is h v + h^2/6 (kv1 + kv2 + kv3) (the
//               same algebra as the stages), so per substep Tp += h T_v + h^2/6 (K1+K2+K3)_v.
// f_x G reads only the q rows of G, so only those are formed at the stage points. The c entries
// of the q rows stay exactly 0, as does the pad column.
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

  static void simulate(const Ocp& ocp, const State& x, const Input& u, S dt_s, int substeps,
                       State& x_next) {
    Rk4Integrator<Ocp, DynamicsStructure::kDense>::simulate(ocp, x, u, dt_s, substeps, x_next);
  }
  static void simulate(const Ocp& ocp, const State& x, const Input& u, State& x_next) {
    simulate(ocp, x, u, ocp.dt(), ocp.integratorSubsteps(), x_next);
  }

  PAMPC_FLATTEN static void simulateWithSensitivities(
      const Ocp& ocp, const State& x, const Input& u, S dt_s, int substeps, State& x_next,
      MatA& A, MatB& B) {
    const S h = dt_s / S(substeps);
    const S h_2 = h / S(2), h_3 = h / S(3), h_6 = h / S(6), h2_6 = h * h / S(6);
    State xs = x, k, ksum, xt;
    SensT T, K, T_next;
    SensTq Tt_q;  // q columns at the stage point: all that f_x G reads
    SensTp Tp;
    T.setZero();
    T.template topLeftCorner<4, 4>().setIdentity();
    Tp.setZero();
    Jac J;
    J.qv_q_t.template rightCols<1>().setZero();
    for (int s = 0; s < substeps; ++s) {
      // stage 1; T_next accumulates T + h/6 (K1 + 2 K2 + 2 K3 + K4) as the stages come
      jacobians(ocp, xs, u, k, J);
      derivative(J, T.template leftCols<4>(), K);
      ksum = k;
      T_next = T + h_6 * K;
      Tp += h * T.template rightCols<4>() + h2_6 * K.template rightCols<4>();
      // stages 2 and 3
      for (int stage = 0; stage < 2; ++stage) {
        xt = xs + h_2 * k;
        Tt_q = T.template leftCols<4>() + h_2 * K.template leftCols<4>();
        jacobians(ocp, xt, u, k, J);
        derivative(J, Tt_q, K);
        ksum += S(2) * k;
        T_next += h_3 * K;
        Tp += h2_6 * K.template rightCols<4>();
      }
      // stage 4
      xt = xs + h * k;
      Tt_q = T.template leftCols<4>() + h * K.template leftCols<4>();
      jacobians(ocp, xt, u, k, J);
      derivative(J, Tt_q, K);
      ksum += k;
      T = T_next + h_6 * K;
      xs += h_6 * ksum;
    }
    x_next = xs;
    scatter(T, Tp, dt_s, A, B);
  }
  static void simulateWithSensitivities(const Ocp& ocp, const State& x, const Input& u,
                                        State& x_next, MatA& A, MatB& B) {
    simulateWithSensitivities(ocp, x, u, ocp.dt(), ocp.integratorSubsteps(), x_next, A, B);
  }

 private:
  static constexpr int P = sx::kPos, Q = sx::kQuat, V = sx::kVel;
  static constexpr int C = su::kThrust, W = su::kRate;
  static_assert(P == 0 && Q == 3 && V == 7 && C == 0 && W == 1, "layout assumed below");
  static constexpr int kColW = 4;    // rows of T: z = [q0 (4), w (3), c (1)]
  static constexpr int kColC = 7;
  using SensT = Mat<S, 8, 8>;        // (dx/dz)' for x rows [q (4), v (3), pad]
  using SensTq = Mat<S, 8, 4>;       // its q columns
  using SensTp = Mat<S, 8, 4>;       // (dp/dz)' and a pad column (T's pad column: stays 0)

  // The non-trivial Jacobian blocks: d[q'; v']/dq transposed (with a zero pad column), dq'/dw,
  // dv'/dc (everything else is 0 but dp'/dv = I).
  struct Jac {
    Mat<S, 4, 8> qv_q_t;
    Mat<S, 4, 3> q_w;
    Vec<S, 3> v_c;
  };

  static void jacobians(const Ocp& ocp, const State& x, const Input& u, State& xdot, Jac& J) {
    Mat<S, 7, 4> qv_q;
    if constexpr (HasAttitudeJacobians<Ocp>::value) {
      ocp.dynamicsWithAttitudeJacobians(x, u, xdot, qv_q, J.q_w, J.v_c);
    } else {
      MatA fx;
      MatB fu;
      ocp.dynamicsWithJacobians(x, u, xdot, fx, fu);
      qv_q = fx.template block<7, 4>(Q, Q);
      J.q_w = fu.template block<4, 3>(Q, W);
      J.v_c = fu.template block<3, 1>(V, C);
    }
    J.qv_q_t.template leftCols<7>() = qv_q.transpose();  // the pad column was zeroed by the caller
  }

  // K' = (f_x G + f_u)' on the q/v rows: q', v' depend on the state only through q; f_u enters
  // q' through w and v' through c. (The p rows, K_p = G_v, are folded into Tp, see above.)
  template <class TqBlock>
  static void derivative(const Jac& J, const TqBlock& T_q, SensT& K) {
    K.noalias() = T_q * J.qv_q_t;
    K.template block<3, 4>(kColW, 0) += J.q_w.transpose();
    K.template block<1, 3>(kColC, 4) += J.v_c.transpose();
  }

  static void scatter(const SensT& T, const SensTp& Tp, S dt_s, MatA& A, MatB& B) {
    A.setZero();
    A.template block<3, 3>(P, P).setIdentity();
    A.template block<3, 4>(P, Q) = Tp.template topLeftCorner<4, 3>().transpose();
    A.template block<7, 4>(Q, Q) = T.template topLeftCorner<4, 7>().transpose();
    A.template block<3, 3>(P, V).diagonal().setConstant(dt_s);
    A.template block<3, 3>(V, V).setIdentity();
    B.template block<3, 3>(P, W) = Tp.template block<3, 3>(kColW, 0).transpose();
    B.template block<7, 3>(Q, W) = T.template block<3, 7>(kColW, 0).transpose();
    B.template block<3, 1>(P, C) = Tp.template block<1, 3>(kColC, 0).transpose();
    B.template block<7, 1>(Q, C) = T.template block<1, 7>(kColC, 0).transpose();  // q: exactly 0
  }
};

}  // namespace pampc
