// TEST-ONLY dense solver of the structured QP of firmware/solver/ocp_qp.hpp, with the same API
// as RiccatiQpSolver: assembles the full KKT system (Eigen, heap) and handles the hard input
// bounds and the soft (piecewise-quadratic) state bounds by a primal-dual active-set iteration.
// It exists to check the SQP's linearisation independently of the product QP, and to inject
// faults (status, non-finite results) in the fallback tests.
#pragma once

#include <Eigen/Dense>
#include <limits>
#include <vector>

#include "firmware/common/status.hpp"
#include "firmware/solver/ocp_qp.hpp"

namespace pampc {
namespace test {

template <typename S, int NX, int NU, int NSB, int N_MAX>
class DenseTestQp {
 public:
  using Data = OcpQpData<S, NX, NU, NSB, N_MAX>;
  using Solution = OcpQpSolution<S, NX, NU, N_MAX>;
  struct Settings {
    int max_iterations = 50;
    S tolerance = S(1e-10);
  };
  Settings settings;

  // fault injection for the fallback tests
  Status force_prepare_status = Status::kOk;
  Status force_solve_status = Status::kOk;
  bool force_nan_solution = false;
  int resets = 0;
  int shifts = 0;
  int prepares = 0;

  Status prepare(const Data&) {
    ++prepares;
    return force_prepare_status;
  }
  void shiftWorkingSet() { ++shifts; }
  void resetWorkingSet() { ++resets; }

  Status solve(const Data& qp, const Vec<S, NX>& dx0, Solution& sol) {
    if (force_solve_status != Status::kOk && force_solve_status != Status::kMaxIterations)
      return force_solve_status;
    using MatD = Eigen::MatrixXd;
    using VecD = Eigen::VectorXd;
    const int n = qp.horizon_nodes;
    const int nxv = NX * (n + 1), nv = nxv + NU * n;
    auto ix = [&](int i) { return NX * i; };
    auto iu = [&](int i) { return nxv + NU * i; };
    // active sets: input bound (-1 lower, +1 upper), soft bound (-1, +1)
    std::vector<int> act_u(NU * n, 0), act_s((NSB > 0 ? NSB : 1) * (n + 1), 0);
    VecD z, lam;
    int it = 0;
    for (; it < settings.max_iterations; ++it) {
      MatD H = MatD::Zero(nv, nv);
      VecD g = VecD::Zero(nv);
      for (int i = 0; i <= n; ++i) {
        H.block(ix(i), ix(i), NX, NX) = qp.Q[i].template cast<double>();
        g.segment(ix(i), NX) = qp.q[i].template cast<double>();
        for (int k = 0; k < NSB; ++k) {
          const int a = act_s[NSB * i + k];
          if (a == 0) continue;
          const double rho = qp.soft_rho[k];
          const double bnd = a < 0 ? qp.xs_lb[i][k] : qp.xs_ub[i][k];
          const int j = ix(i) + qp.soft_index[k];
          H(j, j) += rho;
          g(j) -= rho * bnd;
        }
      }
      for (int i = 0; i < n; ++i) {
        H.block(iu(i), iu(i), NU, NU) = qp.R[i].template cast<double>();
        H.block(iu(i), ix(i), NU, NX) = qp.S_ux[i].template cast<double>();
        H.block(ix(i), iu(i), NX, NU) = qp.S_ux[i].transpose().template cast<double>();
        g.segment(iu(i), NU) = qp.r[i].template cast<double>();
      }
      int n_fixed = 0;
      for (int a : act_u) n_fixed += (a != 0);
      const int ne = NX * (n + 1) + n_fixed;
      MatD C = MatD::Zero(ne, nv);
      VecD d = VecD::Zero(ne);
      C.block(0, 0, NX, NX).setIdentity();
      d.head(NX) = dx0.template cast<double>();
      for (int i = 0; i < n; ++i) {
        const int row = NX * (i + 1);
        C.block(row, ix(i + 1), NX, NX).setIdentity();
        C.block(row, ix(i), NX, NX) = -qp.A[i].template cast<double>();
        C.block(row, iu(i), NX, NU) = -qp.B[i].template cast<double>();
        d.segment(row, NX) = qp.b[i].template cast<double>();
      }
      int row = NX * (n + 1);
      for (int i = 0; i < n; ++i)
        for (int j = 0; j < NU; ++j) {
          const int a = act_u[NU * i + j];
          if (a == 0) continue;
          C(row, iu(i) + j) = 1.0;
          d(row) = a < 0 ? qp.du_lb[i][j] : qp.du_ub[i][j];
          ++row;
        }
      MatD K = MatD::Zero(nv + ne, nv + ne);
      K.topLeftCorner(nv, nv) = H;
      K.topRightCorner(nv, ne) = C.transpose();
      K.bottomLeftCorner(ne, nv) = C;
      VecD rhs(nv + ne);
      rhs << -g, d;
      const VecD sln = K.partialPivLu().solve(rhs);
      z = sln.head(nv);
      lam = sln.tail(ne);
      // new active sets
      bool changed = false;
      row = NX * (n + 1);
      for (int i = 0; i < n; ++i)
        for (int j = 0; j < NU; ++j) {
          int& a = act_u[NU * i + j];
          const double v = z(iu(i) + j);
          int na = a;
          if (a == 0) {
            if (v > qp.du_ub[i][j] + 1e-12) na = 1;
            else if (v < qp.du_lb[i][j] - 1e-12) na = -1;
          } else {
            const double mu = lam(row++);
            if ((a > 0 && mu < 0) || (a < 0 && mu > 0)) na = 0;
          }
          if (na != a) changed = true;
          a = na;
        }
      for (int i = 0; i <= n; ++i)
        for (int k = 0; k < NSB; ++k) {
          const double v = z(ix(i) + qp.soft_index[k]);
          const int na = v < qp.xs_lb[i][k] ? -1 : (v > qp.xs_ub[i][k] ? 1 : 0);
          if (na != act_s[NSB * i + k]) changed = true;
          act_s[NSB * i + k] = na;
        }
      if (!changed) break;
    }
    for (int i = 0; i <= n; ++i) {
      sol.dx[i] = z.segment(ix(i), NX).template cast<S>();
      sol.lam[i] = lam.segment(NX * i, NX).template cast<S>();
    }
    for (int i = 0; i < n; ++i) {
      sol.du[i] = z.segment(iu(i), NU).template cast<S>();
      sol.mu_u[i].setZero();
    }
    if (force_nan_solution) sol.du[0][0] = std::numeric_limits<S>::quiet_NaN();
    sol.iterations = it + 1;
    if (force_solve_status == Status::kMaxIterations) return Status::kMaxIterations;
    return it < settings.max_iterations ? Status::kOk : Status::kMaxIterations;
  }
};

}  // namespace test
}  // namespace pampc
