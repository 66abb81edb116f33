// The structured QP that one Gauss-Newton SQP iteration produces (multiple shooting):
//
//   min  sum_{i<N} 1/2 [dx_i; du_i]' [Q_i S_i'; S_i R_i] [dx_i; du_i] + [q_i; r_i]' [dx_i; du_i]
//        + 1/2 dx_N' Q_N dx_N + q_N' dx_N
//        + sum_{i<=N} sum_k 1/2 rho_k * max(0, dx_i[idx_k] - xs_ub_i[k])^2
//                          + 1/2 rho_k * max(0, xs_lb_i[k] - dx_i[idx_k])^2   (soft state bounds)
//   s.t. dx_0 = dx0 (given at feedback time: estimate minus current node 0)
//        dx_{i+1} = A_i dx_i + B_i du_i + b_i           (b_i: shooting defect)
//        du_lb_i <= du_i <= du_ub_i                     (hard input bounds, already shifted by u_i)
//
// The soft state bounds are the slack formulation with a quadratic slack penalty
// (min 1/2 rho s^2, x <= ub + s, s >= 0), eliminated: the QP is feasible for every dx0.
//
// Sizes are template constants; N (horizon nodes) is a runtime value <= N_MAX.
#pragma once

#include <array>
#include <type_traits>
#include <utility>

#include "firmware/common/status.hpp"
#include "firmware/common/types.hpp"
#include "firmware/model/dynamics_structure_kind.hpp"

namespace pampc {

template <typename S, int NX, int NU, int NSB, int N_MAX>
struct OcpQpData {
  static_assert(NX > 0 && NU > 0 && NSB >= 0 && N_MAX > 0, "bad QP dimensions");
  int horizon_nodes = N_MAX;  // N, 1 <= N <= N_MAX
  // Sparsity of every A_i. kQuadrotor (only with the quadrotor layout NX = 10, NU = 4):
  // A = [I Apq D; 0 Aqq 0; 0 Avq I] with D diagonal (what the RK4 quadrotor kernel produces),
  // so the Riccati recursion multiplies only by the 4 attitude columns. The entries outside
  // the pattern must be exactly those (RiccatiQpSolver::prepare() checks it).
  DynamicsStructure dynamics_structure = DynamicsStructure::kDense;

  std::array<Mat<S, NX, NX>, N_MAX> A;          // [N]   dynamics sensitivity d x_{i+1} / d x_i
  std::array<Mat<S, NX, NU>, N_MAX> B;          // [N]   d x_{i+1} / d u_i
  std::array<Vec<S, NX>, N_MAX> b;              // [N]   defect F(x_i, u_i) - x_{i+1}
  // Q and R must be symmetric: the solver reads their lower triangles; prepare() refuses
  // matrices that are asymmetric beyond rounding (1000 eps) with kInvalidArgument.
  std::array<Mat<S, NX, NX>, N_MAX + 1> Q;      // [N+1] state Hessian (Q_N terminal)
  std::array<Mat<S, NU, NX>, N_MAX> S_ux;       // [N]   cross term
  std::array<Mat<S, NU, NU>, N_MAX> R;          // [N]   input Hessian
  std::array<Vec<S, NX>, N_MAX + 1> q;          // [N+1] state gradient
  std::array<Vec<S, NU>, N_MAX> r;              // [N]   input gradient
  std::array<Vec<S, NU>, N_MAX> du_lb;          // [N]   input step lower bound (may be -inf)
  std::array<Vec<S, NU>, N_MAX> du_ub;          // [N]   input step upper bound (may be +inf)

  std::array<int, (NSB > 0 ? NSB : 1)> soft_index{};  // state component of each soft bound
  std::array<Vec<S, (NSB > 0 ? NSB : 1)>, N_MAX + 1> xs_lb;  // [N+1] soft lower bound on dx
  std::array<Vec<S, (NSB > 0 ? NSB : 1)>, N_MAX + 1> xs_ub;  // [N+1] soft upper bound on dx
  Vec<S, (NSB > 0 ? NSB : 1)> soft_rho;                      // quadratic slack penalty (> 0)
};

template <typename S, int NX, int NU, int N_MAX>
struct OcpQpSolution {
  std::array<Vec<S, NX>, N_MAX + 1> dx;   // [N+1]
  std::array<Vec<S, NU>, N_MAX> du;       // [N]
  std::array<Vec<S, NX>, N_MAX + 1> lam;  // [N+1] costate of the dynamics (lam_0: of dx_0 = dx0)
  std::array<Vec<S, NU>, N_MAX> mu_u;     // [N]   input-bound multipliers (+ upper, - lower)
  int iterations = 0;
};

// A QP solver that can skip its own finiteness pass over data its caller has checked offers
// Status prepareCheckedData(const Data&) beside prepare(const Data&) (RiccatiQp does).
template <class Qp, class Data, class = void>
struct QpTakesCheckedData : std::false_type {};
template <class Qp, class Data>
struct QpTakesCheckedData<
    Qp, Data, std::void_t<decltype(std::declval<Qp&>().prepareCheckedData(std::declval<const Data&>()))>>
    : std::true_type {};

}  // namespace pampc
