// Test-side helpers for the structured QP: random OCP QPs and an independent dense KKT
// solve/check of the same QP (dense Eigen matrices are fine in tests).
#pragma once

// The firmware rules define EIGEN_NO_MALLOC for everything that links pampc_firmware; this
// translation unit needs dynamic dense matrices for the reference solve.
#undef EIGEN_NO_MALLOC

#include <Eigen/Dense>
#include <cmath>
#include <limits>
#include <random>
#include <string>

#include "firmware/solver/ocp_qp.hpp"

namespace pampc {
namespace qptest {

constexpr int kNx = 10;
constexpr int kNu = 4;
constexpr int kNsb = 3;
constexpr int kNmax = 20;

template <typename S>
using Data = OcpQpData<S, kNx, kNu, kNsb, kNmax>;
template <typename S>
using Solution = OcpQpSolution<S, kNx, kNu, kNmax>;

using MatX = Eigen::MatrixXd;
using VecX = Eigen::VectorXd;

struct RandomQpOptions {
  int horizon_nodes = 20;
  bool psd_q = false;          // rank-deficient state Hessian (R stays PD)
  bool input_bounds = true;
  bool soft_bounds = true;
  double infinite_bound_probability = 0.15;
  double bound_scale = 1.0;    // typical |bound|
  double dx0_scale = 2.0;
};

// One random OCP QP (double) and an initial state. Time-varying data at every stage.
inline void makeRandomQp(std::mt19937& rng, const RandomQpOptions& o, Data<double>& qp,
                         Eigen::Matrix<double, kNx, 1>& dx0) {
  std::normal_distribution<double> nd(0.0, 1.0);
  std::uniform_real_distribution<double> ud(0.0, 1.0);
  const double inf = std::numeric_limits<double>::infinity();
  auto randn = [&](int r, int c) {
    MatX m(r, c);
    for (int i = 0; i < r; ++i)
      for (int j = 0; j < c; ++j) m(i, j) = nd(rng);
    return m;
  };
  const int N = o.horizon_nodes;
  qp.horizon_nodes = N;
  auto hessian = [&](int n, int nu) {
    // [Q S'; S R] = L L' / rank (+ 0.1 I on the input block): PSD overall, R PD.
    const int rank = o.psd_q ? 6 : n + 2;
    const MatX L = randn(n, rank);
    MatX W = L * L.transpose() / double(rank);
    W.bottomRightCorner(nu, nu) += 0.1 * MatX::Identity(nu, nu);
    return W;
  };
  for (int i = 0; i <= N; ++i) {
    if (i < N) {
      const MatX W = hessian(kNx + kNu, kNu);
      qp.Q[i] = W.topLeftCorner(kNx, kNx);
      qp.S_ux[i] = W.bottomLeftCorner(kNu, kNx);
      qp.R[i] = W.bottomRightCorner(kNu, kNu);
      qp.A[i] = MatX::Identity(kNx, kNx) * 0.95 + 0.25 * randn(kNx, kNx) / std::sqrt(double(kNx));
      qp.B[i] = 0.5 * randn(kNx, kNu);
      qp.b[i] = 0.1 * randn(kNx, 1);
      qp.r[i] = randn(kNu, 1);
      for (int j = 0; j < kNu; ++j) {
        double lb = -o.bound_scale * (0.1 + 0.9 * ud(rng));
        double ub = o.bound_scale * (0.1 + 0.9 * ud(rng));
        if (!o.input_bounds || ud(rng) < o.infinite_bound_probability) lb = -inf;
        if (!o.input_bounds || ud(rng) < o.infinite_bound_probability) ub = inf;
        qp.du_lb[i](j) = lb;
        qp.du_ub[i](j) = ub;
      }
    } else {
      const MatX W = hessian(kNx, 0);
      qp.Q[i] = W;
    }
    qp.q[i] = randn(kNx, 1);
    for (int k = 0; k < kNsb; ++k) {
      double lb = -(0.5 + 2.5 * ud(rng));
      double ub = 0.5 + 2.5 * ud(rng);
      if (!o.soft_bounds || ud(rng) < o.infinite_bound_probability) lb = -inf;
      if (!o.soft_bounds || ud(rng) < o.infinite_bound_probability) ub = inf;
      qp.xs_lb[i](k) = lb;
      qp.xs_ub[i](k) = ub;
    }
  }
  // Distinct soft components (velocity-like: among the last five states).
  int first = static_cast<int>(ud(rng) * 3.0);
  for (int k = 0; k < kNsb; ++k) qp.soft_index[k] = 5 + first + k;
  for (int k = 0; k < kNsb; ++k) qp.soft_rho(k) = 1.0 + 49.0 * ud(rng);
  dx0 = o.dx0_scale * randn(kNx, 1);
}

// Same QP in another scalar type.
template <typename T, typename F>
Data<T> castQp(const Data<F>& d) {
  Data<T> o;
  o.horizon_nodes = d.horizon_nodes;
  for (int i = 0; i < kNmax; ++i) {
    o.A[i] = d.A[i].template cast<T>();
    o.B[i] = d.B[i].template cast<T>();
    o.b[i] = d.b[i].template cast<T>();
    o.S_ux[i] = d.S_ux[i].template cast<T>();
    o.R[i] = d.R[i].template cast<T>();
    o.r[i] = d.r[i].template cast<T>();
    o.du_lb[i] = d.du_lb[i].template cast<T>();
    o.du_ub[i] = d.du_ub[i].template cast<T>();
  }
  for (int i = 0; i <= kNmax; ++i) {
    o.Q[i] = d.Q[i].template cast<T>();
    o.q[i] = d.q[i].template cast<T>();
    o.xs_lb[i] = d.xs_lb[i].template cast<T>();
    o.xs_ub[i] = d.xs_ub[i].template cast<T>();
  }
  o.soft_index = d.soft_index;
  o.soft_rho = d.soft_rho.template cast<T>();
  return o;
}

// A working set as a solver reports it: input [N][NU] in {-1,0,+1}, soft [N+1][NSB].
struct WorkingSet {
  int u[kNmax][kNu] = {};
  int s[kNmax + 1][kNsb] = {};
};

// Dense solution in the solver's conventions.
struct DenseSolution {
  bool solved = false;
  Eigen::Matrix<double, kNx, 1> dx[kNmax + 1];
  Eigen::Matrix<double, kNu, 1> du[kNmax];
  Eigen::Matrix<double, kNx, 1> lam[kNmax + 1];
  Eigen::Matrix<double, kNu, 1> mu[kNmax];
  double kkt_residual = 0.0;
};

// Dense equality-constrained QP for a given working set: active input bounds are equalities,
// active soft bounds add their quadratic penalty; solved by dense LU of the full KKT matrix.
// Multiplier conventions of the solver: L = f + sum lam_{i+1}'(A x_i + B u_i + b_i - x_{i+1})
// + lam_0'(dx0 - x_0) + mu'(u - bound)  ->  lam = -nu (dynamics), mu = +nu (bounds).
inline DenseSolution denseKktSolve(const Data<double>& qp, const Eigen::Matrix<double, kNx, 1>& dx0,
                                   const WorkingSet& ws) {
  const int N = qp.horizon_nodes;
  const int nxv = (N + 1) * kNx, n = nxv + N * kNu;
  auto xo = [&](int i) { return i * kNx; };
  auto uo = [&](int i) { return nxv + i * kNu; };
  int nfix = 0;
  for (int i = 0; i < N; ++i)
    for (int j = 0; j < kNu; ++j) nfix += ws.u[i][j] != 0 ? 1 : 0;
  const int m = (N + 1) * kNx + nfix;
  MatX H = MatX::Zero(n, n);
  VecX h = VecX::Zero(n);
  MatX E = MatX::Zero(m, n);
  VecX e = VecX::Zero(m);
  for (int i = 0; i <= N; ++i) {
    H.block(xo(i), xo(i), kNx, kNx) = qp.Q[i];
    h.segment(xo(i), kNx) = qp.q[i];
    for (int k = 0; k < kNsb; ++k) {
      if (ws.s[i][k] == 0) continue;
      const int idx = xo(i) + qp.soft_index[k];
      const double bound = ws.s[i][k] > 0 ? qp.xs_ub[i](k) : qp.xs_lb[i](k);
      H(idx, idx) += qp.soft_rho(k);
      h(idx) -= qp.soft_rho(k) * bound;
    }
    if (i < N) {
      H.block(uo(i), uo(i), kNu, kNu) = qp.R[i];
      H.block(uo(i), xo(i), kNu, kNx) = qp.S_ux[i];
      H.block(xo(i), uo(i), kNx, kNu) = qp.S_ux[i].transpose();
      h.segment(uo(i), kNu) = qp.r[i];
    }
  }
  E.block(0, 0, kNx, kNx).setIdentity();
  e.segment(0, kNx) = dx0;
  for (int i = 0; i < N; ++i) {
    const int row = (i + 1) * kNx;
    E.block(row, xo(i + 1), kNx, kNx).setIdentity();
    E.block(row, xo(i), kNx, kNx) = -qp.A[i];
    E.block(row, uo(i), kNx, kNu) = -qp.B[i];
    e.segment(row, kNx) = qp.b[i];
  }
  int row = (N + 1) * kNx;
  for (int i = 0; i < N; ++i)
    for (int j = 0; j < kNu; ++j) {
      if (ws.u[i][j] == 0) continue;
      E(row, uo(i) + j) = 1.0;
      e(row) = ws.u[i][j] > 0 ? qp.du_ub[i](j) : qp.du_lb[i](j);
      ++row;
    }
  MatX K = MatX::Zero(n + m, n + m);
  K.topLeftCorner(n, n) = H;
  K.topRightCorner(n, m) = E.transpose();
  K.bottomLeftCorner(m, n) = E;
  VecX rhs(n + m);
  rhs << -h, e;
  const VecX sol = K.partialPivLu().solve(rhs);
  DenseSolution d;
  d.kkt_residual = (K * sol - rhs).lpNorm<Eigen::Infinity>();
  d.solved = sol.allFinite();
  for (int i = 0; i <= N; ++i) d.dx[i] = sol.segment(xo(i), kNx);
  for (int i = 0; i < N; ++i) d.du[i] = sol.segment(uo(i), kNu);
  // x_0 = dx0 row multiplier: E row is +x_0, solver's lam_0 multiplies (dx0 - x_0).
  d.lam[0] = -sol.segment(n, kNx);
  for (int i = 0; i < N; ++i) d.lam[i + 1] = -sol.segment(n + (i + 1) * kNx, kNx);
  row = n + (N + 1) * kNx;
  for (int i = 0; i < N; ++i) {
    d.mu[i].setZero();
    for (int j = 0; j < kNu; ++j) {
      if (ws.u[i][j] == 0) continue;
      d.mu[i](j) = sol(row++);
    }
  }
  return d;
}

// Independent optimality certificate of a dense solution for the working set it was built
// with: primal feasibility, multiplier signs, soft-bound consistency, KKT residual. Since the
// QP is convex, passing this proves the point is the optimum. Returns "" or the first failure.
inline std::string checkKkt(const Data<double>& qp, const WorkingSet& ws, const DenseSolution& d,
                            double tol) {
  if (!d.solved) return "dense solve not finite";
  if (!(d.kkt_residual <= tol)) return "dense KKT residual " + std::to_string(d.kkt_residual);
  const int N = qp.horizon_nodes;
  for (int i = 0; i < N; ++i)
    for (int j = 0; j < kNu; ++j) {
      const double u = d.du[i](j), m = d.mu[i](j);
      const std::string where = " at stage " + std::to_string(i) + " input " + std::to_string(j);
      if (u > qp.du_ub[i](j) + tol || u < qp.du_lb[i](j) - tol) return "input bound violated" + where;
      const bool equality = qp.du_lb[i](j) == qp.du_ub[i](j);
      if (!equality && ws.u[i][j] > 0 && m < -tol) return "upper multiplier negative" + where;
      if (!equality && ws.u[i][j] < 0 && m > tol) return "lower multiplier positive" + where;
      if (ws.u[i][j] == 0 && m != 0.0) return "free input has multiplier" + where;
    }
  for (int i = 0; i <= N; ++i)
    for (int k = 0; k < kNsb; ++k) {
      const double x = d.dx[i](qp.soft_index[k]);
      const double lb = qp.xs_lb[i](k), ub = qp.xs_ub[i](k);
      const std::string where = " at node " + std::to_string(i) + " soft " + std::to_string(k);
      if (ws.s[i][k] > 0 && x < ub - tol) return "upper soft penalty active but not violated" + where;
      if (ws.s[i][k] < 0 && x > lb + tol) return "lower soft penalty active but not violated" + where;
      if (ws.s[i][k] == 0 && (x > ub + tol || x < lb - tol)) return "soft bound violated without penalty" + where;
    }
  return "";
}

}  // namespace qptest
}  // namespace pampc
