// What the SQP solver needs from an optimal control problem. SqpRti<Ocp> is written against
// this contract; firmware/ocp/pampc_ocp.hpp implements it for PAMPC, and tests implement it for
// small problems. Nothing here allocates; all sizes are compile-time constants.
//
// NLP solved (Gauss-Newton, multiple shooting, N = horizonNodes() intervals of dt() seconds):
//   min  sum_{i=0}^{N-1} 1/2 r_i(x_i, u_i)' W_i r_i(x_i, u_i) + 1/2 r_N(x_N)' W_N r_N(x_N)
//        + sum_{i=0}^{N} sum_k 1/2 rho_k max(0, x_i[idx_k] - ub_k)^2 + 1/2 rho_k max(0, lb_k - x_i[idx_k])^2
//   s.t. x_0 = x_hat, x_{i+1} = F(x_i, u_i) (RK4 of dynamics over dt), lb_u <= u_i <= ub_u.
//
// An Ocp type provides:
//   using Scalar = float | double;
//   static constexpr int kNx, kNu;     // state / input dimension
//   static constexpr int kNy;          // stage residual rows
//   static constexpr int kNyN;         // terminal residual rows
//   static constexpr int kNsb;         // soft-bounded state components (may be 0)
//   static constexpr int kNmax;        // horizon capacity (N_max)
//   int horizonNodes() const;          // N, 1 <= N <= kNmax
//   Scalar dt() const;                 // shooting interval (s)
//   int integratorSubsteps() const;    // RK4 steps per interval (>= 1)
//   void dynamics(const Vec<S,kNx>& x, const Vec<S,kNu>& u, Vec<S,kNx>& xdot) const;
//   void dynamicsWithJacobians(const Vec<S,kNx>& x, const Vec<S,kNu>& u, Vec<S,kNx>& xdot,
//                              Mat<S,kNx,kNx>& dfdx, Mat<S,kNx,kNu>& dfdu) const;
//   void stageResidual(int i, const Vec<S,kNx>& x, const Vec<S,kNu>& u, Vec<S,kNy>& r,
//                      Mat<S,kNy,kNx>& dr_dx, Mat<S,kNy,kNu>& dr_du) const;   // r = y - y_ref
//   void stageWeight(int i, Vec<S,kNy>& w) const;                    // diagonal of W_i, >= 0
//   void terminalResidual(const Vec<S,kNx>& x, Vec<S,kNyN>& r, Mat<S,kNyN,kNx>& dr_dx) const;
//   void terminalWeight(Vec<S,kNyN>& w) const;
//   void inputBounds(int i, Vec<S,kNu>& lb, Vec<S,kNu>& ub) const;  // hard
//   int softStateIndex(int k) const;                                 // k < kNsb
//   void softStateBounds(int i, Vec<S,kNsb>& lb, Vec<S,kNsb>& ub) const;
//   void softStatePenalty(Vec<S,kNsb>& rho) const;                   // > 0
//   void normaliseState(Vec<S,kNx>& x) const;   // project onto the manifold (unit quaternion)
//   bool isFinite() const;                      // all references / parameters finite
// Optionally (SqpRti uses them when present, else J'WJ from the residuals above):
//   void stageGaussNewton(int i, const Vec<S,kNx>& x, const Vec<S,kNu>& u, Mat<S,kNx,kNx>& Q,
//                         Mat<S,kNu,kNx>& S, Mat<S,kNu,kNu>& R, Vec<S,kNx>& q, Vec<S,kNu>& r) const;
//   void terminalGaussNewton(const Vec<S,kNx>& x, Mat<S,kNx,kNx>& Q, Vec<S,kNx>& q) const;
//     the Gauss-Newton blocks J'WJ, J'Wr of stageResidual / terminalResidual formed directly
//     (an OCP that knows its residuals' sparsity does it in a fraction of the generic cost).
#pragma once

#include <type_traits>
#include <utility>

#include "firmware/common/types.hpp"

namespace pampc {

template <class Ocp>
struct OcpDimensionsAreValid {
  static constexpr bool value = Ocp::kNx > 0 && Ocp::kNu > 0 && Ocp::kNy > 0 &&
                                Ocp::kNyN > 0 && Ocp::kNsb >= 0 && Ocp::kNmax > 0;
};

// The optional members above, as traits that SqpRti tests with `if constexpr` (the call site
// then says which form it takes).
template <class Ocp, class = void>
struct OcpFormsStageGaussNewton : std::false_type {};
template <class Ocp>
struct OcpFormsStageGaussNewton<
    Ocp, std::void_t<decltype(std::declval<const Ocp&>().stageGaussNewton(
             0, std::declval<const Vec<typename Ocp::Scalar, Ocp::kNx>&>(),
             std::declval<const Vec<typename Ocp::Scalar, Ocp::kNu>&>(),
             std::declval<Mat<typename Ocp::Scalar, Ocp::kNx, Ocp::kNx>&>(),
             std::declval<Mat<typename Ocp::Scalar, Ocp::kNu, Ocp::kNx>&>(),
             std::declval<Mat<typename Ocp::Scalar, Ocp::kNu, Ocp::kNu>&>(),
             std::declval<Vec<typename Ocp::Scalar, Ocp::kNx>&>(),
             std::declval<Vec<typename Ocp::Scalar, Ocp::kNu>&>()))>> : std::true_type {};

template <class Ocp, class = void>
struct OcpFormsTerminalGaussNewton : std::false_type {};
template <class Ocp>
struct OcpFormsTerminalGaussNewton<
    Ocp, std::void_t<decltype(std::declval<const Ocp&>().terminalGaussNewton(
             std::declval<const Vec<typename Ocp::Scalar, Ocp::kNx>&>(),
             std::declval<Mat<typename Ocp::Scalar, Ocp::kNx, Ocp::kNx>&>(),
             std::declval<Vec<typename Ocp::Scalar, Ocp::kNx>&>()))>> : std::true_type {};

}  // namespace pampc
