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

#include "firmware/common/types.hpp"
#include "firmware/model/state_layout.hpp"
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
    State xs = x, k1, k2, k3, k4, xt;
    for (int s = 0; s < substeps; ++s) {
      ocp.dynamics(xs, u, k1);
      xt = xs + (h / S(2)) * k1;
      ocp.dynamics(xt, u, k2);
      xt = xs + (h / S(2)) * k2;
      ocp.dynamics(xt, u, k3);
      xt = xs + h * k3;
      ocp.dynamics(xt, u, k4);
      xs += (h / S(6)) * (k1 + S(2) * (k2 + k3) + k4);
    }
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
// What is carried: the sensitivity G = dx / dz w.r.t. z = [q0 (4), w (3), c (1)], one 10 x 8
// matrix (rows p, q, v; the q rows of the c column stay exactly 0), so that the RK4 stage
// updates are single contiguous vector operations and f_x G is one 7 x 4 by 4 x 8 product.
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

  static void simulateWithSensitivities(const Ocp& ocp, const State& x, const Input& u, S dt_s,
                                        int substeps, State& x_next, MatA& A, MatB& B) {
    const S h = dt_s / S(substeps);
    State xs = x, k, ksum, xt;
    Sens G, K, Ksum, Gt;
    G.setZero();
    G.template block<4, 4>(Q, 0).setIdentity();
    Jac J;
    for (int s = 0; s < substeps; ++s) {
      jacobians(ocp, xs, u, k, J);
      derivative(J, G, K);
      ksum = k;
      Ksum = K;
      for (int stage = 0; stage < 2; ++stage) {
        xt = xs + (h / S(2)) * k;
        Gt = G + (h / S(2)) * K;
        jacobians(ocp, xt, u, k, J);
        derivative(J, Gt, K);
        ksum += S(2) * k;
        Ksum += S(2) * K;
      }
      xt = xs + h * k;
      Gt = G + h * K;
      jacobians(ocp, xt, u, k, J);
      derivative(J, Gt, K);
      ksum += k;
      Ksum += K;
      xs += (h / S(6)) * ksum;
      G += (h / S(6)) * Ksum;
    }
    x_next = xs;
    scatter(G, dt_s, A, B);
  }
  static void simulateWithSensitivities(const Ocp& ocp, const State& x, const Input& u,
                                        State& x_next, MatA& A, MatB& B) {
    simulateWithSensitivities(ocp, x, u, ocp.dt(), ocp.integratorSubsteps(), x_next, A, B);
  }

 private:
  static constexpr int P = sx::kPos, Q = sx::kQuat, V = sx::kVel;
  static constexpr int C = su::kThrust, W = su::kRate;
  static_assert(P == 0 && Q == 3 && V == 7 && C == 0 && W == 1, "layout assumed below");
  using Sens = Mat<S, NX, 8>;  // columns [q0 (4), w (3), c (1)]

  // The non-trivial Jacobian blocks: d[q'; v']/dq, dq'/dw, dv'/dc (everything else is 0 but
  // dp'/dv = I).
  struct Jac {
    Mat<S, 7, 4> qv_q;
    Mat<S, 4, 3> q_w;
    Vec<S, 3> v_c;
  };

  static void jacobians(const Ocp& ocp, const State& x, const Input& u, State& xdot, Jac& J) {
    if constexpr (HasAttitudeJacobians<Ocp>::value) {
      ocp.dynamicsWithAttitudeJacobians(x, u, xdot, J.qv_q, J.q_w, J.v_c);
    } else {
      MatA fx;
      MatB fu;
      ocp.dynamicsWithJacobians(x, u, xdot, fx, fu);
      J.qv_q = fx.template block<7, 4>(Q, Q);
      J.q_w = fu.template block<4, 3>(Q, W);
      J.v_c = fu.template block<3, 1>(V, C);
    }
  }

  // K = fx G + fu, using only the blocks of the pattern: p' = v, and q', v' (rows 3-9) depend
  // on the state only through q; fu enters q' through w and v' through c.
  static void derivative(const Jac& J, const Sens& G, Sens& K) {
    K.template topRows<3>() = G.template bottomRows<3>();
    K.template bottomRows<7>().noalias() = J.qv_q * G.template middleRows<4>(Q);
    K.template block<4, 3>(Q, 4) += J.q_w;
    K.template block<3, 1>(V, 7) += J.v_c;
  }

  static void scatter(const Sens& G, S dt_s, MatA& A, MatB& B) {
    A.setZero();
    A.template block<3, 3>(P, P).setIdentity();
    A.template middleCols<4>(Q) = G.template leftCols<4>();
    A.template block<3, 3>(P, V).diagonal().setConstant(dt_s);
    A.template block<3, 3>(V, V).setIdentity();
    B.template middleCols<3>(W) = G.template middleCols<3>(4);
    B.col(C) = G.col(7);  // its q rows are exactly 0
  }
};

}  // namespace pampc
