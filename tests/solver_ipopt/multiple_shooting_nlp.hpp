// The SQP's NLP, transcribed for Ipopt (the independent optimiser): the same multiple shooting
// (plain RK4 map F over each interval with the OCP's substeps), the same cost
// 1/2 sum r'Wr + 1/2 r_N'W_N r_N, the same hard input bounds, and the soft state bounds as
// slack variables: x[idx] + s_lo >= lb, x[idx] - s_up <= ub, s >= 0, cost 1/2 rho s^2
// (which equals the SQP's 1/2 rho max(0, .)^2 at the optimum over s).
// Exact first derivatives: residual Jacobians from the OCP, dF/d(x, u) from the RK4 step of the
// augmented system [x; G] (referenceRk4 below: independent of the product's structured kernel). Hessian: the
// Gauss-Newton Hessian of the cost (J'WJ per stage, rho on the slacks) without the constraint
// curvature (gauss_newton_hessian = true), or Ipopt's limited-memory quasi-Newton. Neither
// changes the KKT point Ipopt converges to, only how fast.
#pragma once

#include <IpTNLP.hpp>

#include <Eigen/Dense>
#include <vector>

#include "firmware/model/rk4_step.hpp"

namespace pampc {
namespace test {

// The shooting map and its dense sensitivities G = dx/d[x0, u], as the RK4 step of
// firmware/model/rk4_step.hpp on the augmented system y = [x; vec(G)],
//   x' = f(x, u),  G' = f_x G + [0 f_u]:
// the code base's one RK4 formula, but none of firmware/solver/rk4_integrator.hpp's structured
// sensitivity kernels, which this oracle checks.
template <class Ocp>
void referenceRk4(const Ocp& ocp, const Eigen::Matrix<double, Ocp::kNx, 1>& x0,
                  const Eigen::Matrix<double, Ocp::kNu, 1>& u,
                  Eigen::Matrix<double, Ocp::kNx, 1>& x1,
                  Eigen::Matrix<double, Ocp::kNx, Ocp::kNx + Ocp::kNu>& J) {
  constexpr int NX = Ocp::kNx, NU = Ocp::kNu, NZ = NX + NU;
  constexpr int NA = NX + NX * NZ;  // x and the column-major G
  using V = Eigen::Matrix<double, NX, 1>;
  using M = Eigen::Matrix<double, NX, NZ>;
  using A = Eigen::Matrix<double, NA, 1>;
  const auto augmented = [&ocp, &u](double, const A& y, A& ydot) {
    const V x = y.template head<NX>();
    const Eigen::Map<const M> G(y.data() + NX);
    V xdot;
    Eigen::Matrix<double, NX, NX> fx;
    Eigen::Matrix<double, NX, NU> fu;
    ocp.dynamicsWithJacobians(x, u, xdot, fx, fu);
    ydot.template head<NX>() = xdot;
    Eigen::Map<M> Gdot(ydot.data() + NX);
    Gdot = fx * G;
    Gdot.template rightCols<NU>() += fu;
  };
  A y;
  y.template head<NX>() = x0;
  Eigen::Map<M> G0(y.data() + NX);
  G0.setZero();
  G0.template leftCols<NX>().setIdentity();
  const int m = ocp.integratorSubsteps();
  const double h = ocp.dt() / m;
  for (int s = 0; s < m; ++s) rk4Step(augmented, h, y);
  x1 = y.template head<NX>();
  J = Eigen::Map<const M>(y.data() + NX);
}

template <class Ocp>
class MultipleShootingNlp : public Ipopt::TNLP {
 public:
  static constexpr int NX = Ocp::kNx, NU = Ocp::kNu, NY = Ocp::kNy, NYN = Ocp::kNyN;
  static constexpr int NSB = Ocp::kNsb;
  using V = Eigen::Matrix<double, NX, 1>;
  using U = Eigen::Matrix<double, NU, 1>;

  MultipleShootingNlp(const Ocp& ocp, const V& x_hat, const U& u_init)
      : ocp_(ocp), x_hat_(x_hat), u_init_(u_init), n_(ocp.horizonNodes()) {}

  bool gauss_newton_hessian = true;

  std::vector<V> x_opt;
  std::vector<U> u_opt;
  double f_opt = 0;
  Ipopt::SolverReturn status = Ipopt::INTERNAL_ERROR;

  bool get_nlp_info(Ipopt::Index& n, Ipopt::Index& m, Ipopt::Index& nnz_jac,
                    Ipopt::Index& nnz_h, IndexStyleEnum& style) override {
    n = numVars();
    m = NX * (n_ + 1) + 2 * NSB * (n_ + 1);
    nnz_jac = NX + n_ * (NX + NX * NX + NX * NU) + 2 * 2 * NSB * (n_ + 1);
    nnz_h = gauss_newton_hessian
                ? n_ * ((NX + NU) * (NX + NU + 1) / 2) + NX * (NX + 1) / 2 + 2 * NSB * (n_ + 1)
                : 0;
    style = C_STYLE;
    return true;
  }

  bool get_bounds_info(Ipopt::Index n, Ipopt::Number* xl, Ipopt::Number* xu, Ipopt::Index m,
                       Ipopt::Number* gl, Ipopt::Number* gu) override {
    const double inf = 2e19;
    for (int j = 0; j < n; ++j) {
      xl[j] = -inf;
      xu[j] = inf;
    }
    for (int i = 0; i < n_; ++i) {
      Eigen::Matrix<double, NU, 1> lb, ub;
      ocp_.inputBounds(i, lb, ub);
      for (int j = 0; j < NU; ++j) {
        xl[iu(i) + j] = lb[j];
        xu[iu(i) + j] = ub[j];
      }
    }
    for (int j = is(0, 0); j < n; ++j) xl[j] = 0.0;  // slacks
    int row = 0;
    for (int j = 0; j < NX * (n_ + 1); ++j, ++row) gl[row] = gu[row] = 0.0;
    for (int i = 0; i <= n_; ++i) {
      Eigen::Matrix<double, NSB, 1> lb, ub;
      ocp_.softStateBounds(i, lb, ub);
      for (int k = 0; k < NSB; ++k) {
        gl[row] = lb[k];  // x + s_lo >= lb
        gu[row++] = inf;
        gl[row] = -inf;  // x - s_up <= ub
        gu[row++] = ub[k];
      }
    }
    return row == m;
  }

  bool get_starting_point(Ipopt::Index n, bool, Ipopt::Number* w, bool, Ipopt::Number*,
                          Ipopt::Number*, Ipopt::Index, bool, Ipopt::Number*) override {
    for (int j = 0; j < n; ++j) w[j] = 0.0;
    V x = x_hat_;
    for (int i = 0; i <= n_; ++i) {
      Eigen::Map<V>(w + ix(i)) = x;
      if (i == n_) break;
      Eigen::Map<U>(w + iu(i)) = u_init_;
      V x1;
      Eigen::Matrix<double, NX, NX + NU> J;
      referenceRk4(ocp_, x, u_init_, x1, J);
      x = x1;
    }
    return true;
  }

  bool eval_f(Ipopt::Index, const Ipopt::Number* w, bool, Ipopt::Number& f) override {
    f = 0;
    for (int i = 0; i < n_; ++i) {
      Eigen::Matrix<double, NY, 1> r, wt;
      Eigen::Matrix<double, NY, NX> rx;
      Eigen::Matrix<double, NY, NU> ru;
      ocp_.stageResidual(i, xv(w, i), uv(w, i), r, rx, ru);
      ocp_.stageWeight(i, wt);
      f += 0.5 * r.dot(wt.cwiseProduct(r));
    }
    Eigen::Matrix<double, NYN, 1> r, wt;
    Eigen::Matrix<double, NYN, NX> rx;
    ocp_.terminalResidual(xv(w, n_), r, rx);
    ocp_.terminalWeight(wt);
    f += 0.5 * r.dot(wt.cwiseProduct(r));
    Eigen::Matrix<double, NSB, 1> rho;
    ocp_.softStatePenalty(rho);
    for (int i = 0; i <= n_; ++i)
      for (int k = 0; k < NSB; ++k)
        f += 0.5 * rho[k] * (w[is(i, k)] * w[is(i, k)] + w[is(i, k) + 1] * w[is(i, k) + 1]);
    return true;
  }

  bool eval_grad_f(Ipopt::Index n, const Ipopt::Number* w, bool, Ipopt::Number* g) override {
    for (int j = 0; j < n; ++j) g[j] = 0;
    for (int i = 0; i < n_; ++i) {
      Eigen::Matrix<double, NY, 1> r, wt;
      Eigen::Matrix<double, NY, NX> rx;
      Eigen::Matrix<double, NY, NU> ru;
      ocp_.stageResidual(i, xv(w, i), uv(w, i), r, rx, ru);
      ocp_.stageWeight(i, wt);
      const Eigen::Matrix<double, NY, 1> wr = wt.cwiseProduct(r);
      Eigen::Map<V>(g + ix(i)) += rx.transpose() * wr;
      Eigen::Map<U>(g + iu(i)) += ru.transpose() * wr;
    }
    Eigen::Matrix<double, NYN, 1> r, wt;
    Eigen::Matrix<double, NYN, NX> rx;
    ocp_.terminalResidual(xv(w, n_), r, rx);
    ocp_.terminalWeight(wt);
    Eigen::Map<V>(g + ix(n_)) += rx.transpose() * wt.cwiseProduct(r);
    Eigen::Matrix<double, NSB, 1> rho;
    ocp_.softStatePenalty(rho);
    for (int i = 0; i <= n_; ++i)
      for (int k = 0; k < NSB; ++k) {
        g[is(i, k)] = rho[k] * w[is(i, k)];
        g[is(i, k) + 1] = rho[k] * w[is(i, k) + 1];
      }
    return true;
  }

  bool eval_g(Ipopt::Index, const Ipopt::Number* w, bool, Ipopt::Index, Ipopt::Number* g) override {
    Eigen::Map<V> g0(g);
    g0 = xv(w, 0) - x_hat_;
    for (int i = 0; i < n_; ++i) {
      V x1;
      Eigen::Matrix<double, NX, NX + NU> J;
      referenceRk4(ocp_, xv(w, i), uv(w, i), x1, J);
      Eigen::Map<V>(g + NX * (i + 1)) = xv(w, i + 1) - x1;
    }
    int row = NX * (n_ + 1);
    for (int i = 0; i <= n_; ++i)
      for (int k = 0; k < NSB; ++k) {
        const double xk = w[ix(i) + ocp_.softStateIndex(k)];
        g[row++] = xk + w[is(i, k)];
        g[row++] = xk - w[is(i, k) + 1];
      }
    return true;
  }

  bool eval_jac_g(Ipopt::Index, const Ipopt::Number* w, bool, Ipopt::Index, Ipopt::Index,
                  Ipopt::Index* irow, Ipopt::Index* jcol, Ipopt::Number* val) override {
    int e = 0;
    if (val == nullptr) {
      for (int j = 0; j < NX; ++j, ++e) {
        irow[e] = j;
        jcol[e] = ix(0) + j;
      }
      for (int i = 0; i < n_; ++i) {
        const int r0 = NX * (i + 1);
        for (int j = 0; j < NX; ++j, ++e) {
          irow[e] = r0 + j;
          jcol[e] = ix(i + 1) + j;
        }
        for (int a = 0; a < NX; ++a)
          for (int c = 0; c < NX + NU; ++c, ++e) {
            irow[e] = r0 + a;
            jcol[e] = c < NX ? ix(i) + c : iu(i) + (c - NX);
          }
      }
      int row = NX * (n_ + 1);
      for (int i = 0; i <= n_; ++i)
        for (int k = 0; k < NSB; ++k) {
          for (int t = 0; t < 2; ++t, ++row) {
            irow[e] = row;
            jcol[e++] = ix(i) + ocp_.softStateIndex(k);
            irow[e] = row;
            jcol[e++] = is(i, k) + t;
          }
        }
      return true;
    }
    for (int j = 0; j < NX; ++j) val[e++] = 1.0;
    for (int i = 0; i < n_; ++i) {
      V x1;
      Eigen::Matrix<double, NX, NX + NU> J;
      referenceRk4(ocp_, xv(w, i), uv(w, i), x1, J);
      for (int j = 0; j < NX; ++j) val[e++] = 1.0;
      for (int a = 0; a < NX; ++a)
        for (int c = 0; c < NX + NU; ++c) val[e++] = -J(a, c);
    }
    for (int i = 0; i <= n_; ++i)
      for (int k = 0; k < NSB; ++k) {
        val[e++] = 1.0;
        val[e++] = 1.0;
        val[e++] = 1.0;
        val[e++] = -1.0;
      }
    return true;
  }

  bool eval_h(Ipopt::Index, const Ipopt::Number* w, bool, Ipopt::Number obj_factor, Ipopt::Index,
              const Ipopt::Number*, bool, Ipopt::Index, Ipopt::Index* irow, Ipopt::Index* jcol,
              Ipopt::Number* val) override {
    if (!gauss_newton_hessian) return false;
    constexpr int NZ = NX + NU;
    int e = 0;
    auto zidx = [&](int i, int a) { return a < NX ? ix(i) + a : iu(i) + (a - NX); };
    Eigen::Matrix<double, NSB, 1> rho;
    ocp_.softStatePenalty(rho);
    for (int i = 0; i < n_; ++i) {
      Eigen::Matrix<double, NZ, NZ> H;
      if (val != nullptr) {
        Eigen::Matrix<double, NY, 1> r, wt;
        Eigen::Matrix<double, NY, NX> rx;
        Eigen::Matrix<double, NY, NU> ru;
        ocp_.stageResidual(i, xv(w, i), uv(w, i), r, rx, ru);
        ocp_.stageWeight(i, wt);
        Eigen::Matrix<double, NY, NZ> J;
        J << rx, ru;
        H = J.transpose() * wt.asDiagonal() * J;
      }
      for (int a = 0; a < NZ; ++a)
        for (int b = 0; b <= a; ++b, ++e) {  // zidx is increasing in a: (a, b) is lower
          if (val == nullptr) {
            irow[e] = zidx(i, a);
            jcol[e] = zidx(i, b);
          } else {
            val[e] = obj_factor * H(a, b);
          }
        }
    }
    {
      Eigen::Matrix<double, NX, NX> H;
      if (val != nullptr) {
        Eigen::Matrix<double, NYN, 1> r, wt;
        Eigen::Matrix<double, NYN, NX> rx;
        ocp_.terminalResidual(xv(w, n_), r, rx);
        ocp_.terminalWeight(wt);
        H = rx.transpose() * wt.asDiagonal() * rx;
      }
      for (int a = 0; a < NX; ++a)
        for (int b = 0; b <= a; ++b, ++e) {
          if (val == nullptr) {
            irow[e] = ix(n_) + a;
            jcol[e] = ix(n_) + b;
          } else {
            val[e] = obj_factor * H(a, b);
          }
        }
    }
    for (int i = 0; i <= n_; ++i)
      for (int k = 0; k < NSB; ++k)
        for (int t = 0; t < 2; ++t, ++e) {
          if (val == nullptr) {
            irow[e] = jcol[e] = is(i, k) + t;
          } else {
            val[e] = obj_factor * rho[k];
          }
        }
    return true;
  }

  void finalize_solution(Ipopt::SolverReturn st, Ipopt::Index, const Ipopt::Number* w,
                         const Ipopt::Number*, const Ipopt::Number*, Ipopt::Index,
                         const Ipopt::Number*, const Ipopt::Number*, Ipopt::Number f,
                         const Ipopt::IpoptData*, Ipopt::IpoptCalculatedQuantities*) override {
    status = st;
    f_opt = f;
    x_opt.resize(n_ + 1);
    u_opt.resize(n_);
    for (int i = 0; i <= n_; ++i) x_opt[i] = xv(w, i);
    for (int i = 0; i < n_; ++i) u_opt[i] = uv(w, i);
  }

 private:
  int numVars() const { return NX * (n_ + 1) + NU * n_ + 2 * NSB * (n_ + 1); }
  int ix(int i) const { return NX * i; }
  int iu(int i) const { return NX * (n_ + 1) + NU * i; }
  int is(int i, int k) const { return NX * (n_ + 1) + NU * n_ + 2 * (NSB * i + k); }
  V xv(const double* w, int i) const { return Eigen::Map<const V>(w + ix(i)); }
  U uv(const double* w, int i) const { return Eigen::Map<const U>(w + iu(i)); }

  const Ocp& ocp_;
  V x_hat_;
  U u_init_;
  int n_;
};

}  // namespace test
}  // namespace pampc
