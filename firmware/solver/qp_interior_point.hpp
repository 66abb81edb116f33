// Primal-dual interior-point method (Mehrotra predictor-corrector) for OcpQpData on the
// stage-wise Riccati structure. Used by RiccatiQpSolver as the robust fallback when the
// active-set iteration cycles or hits its cap, and selectable as the method of its own.
//
// Formulation: inputs keep lb <= du <= ub as inequalities (an equality bound lb == ub fixes the
// input instead); each finite soft bound of node i >= 1 gets a slack with the quadratic
// penalty of ocp_qp.hpp (upper: x - ub <= s_u, s_u >= 0, cost 1/2 rho s_u^2; lower alike).
// Iterates stay primal feasible: dynamics are linear and the start is a rollout, so every
// Newton step satisfies them exactly; the slacks t = g(z) are evaluated, never integrated.
// One Newton step = one Riccati factorisation (the barrier adds D = y/t to R's diagonal, and
// the eliminated soft slacks add a diagonal term to Q) + one extra affine recursion for the
// corrector (same factor). The slack variables of the soft bounds are eliminated per
// component, so the Riccati sizes stay NX, NU.
#pragma once

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <limits>

#include "firmware/common/status.hpp"
#include "firmware/common/types.hpp"
#include "firmware/solver/ocp_qp.hpp"
#include "firmware/solver/qp_riccati_stage.hpp"

namespace pampc {

template <typename S, int NX, int NU, int NSB, int N_MAX>
class RiccatiInteriorPoint {
 public:
  using Data = OcpQpData<S, NX, NU, NSB, N_MAX>;
  static constexpr int kNsb = NSB > 0 ? NSB : 1;

  // Runs up to max_iterations Newton steps from a fixed interior start. kOk when the mean
  // complementarity is below tolerance * (initial one) and the dual residual below
  // sqrt(tolerance) * (1 + gradient scale).
  Status solve(const Data& qp, const Vec<S, NX>& dx0, int max_iterations, S tolerance,
               int& iterations, long& factorisations) {
    N_ = qp.horizon_nodes;
    iterations = 0;
    initialise(qp, dx0);
    S mu0 = S(1);
    for (int it = 0; it < max_iterations; ++it) {
      const int m = countInequalities(qp);
      const S mu = m > 0 ? complementarity(qp) / S(m) : S(0);
      if (!std::isfinite(mu)) return Status::kNonFiniteResult;
      S gscale = S(0);
      const S rd = dualResidual(qp, gscale);
      if (!std::isfinite(rd)) return Status::kNonFiniteResult;
      if (it == 0) mu0 = std::max(S(1), mu);
      // Relative stop: the active-set check that follows polishes the answer to round-off.
      if (mu <= tolerance * mu0 && rd <= std::sqrt(tolerance) * (S(1) + gscale) &&
          (m > 0 || it > 0)) {
        iterations = it;
        return Status::kOk;
      }
      iterations = it + 1;
      // Predictor (affine scaling): w = 0.
      setWeightsZero();
      ++factorisations;
      if (!factorise(qp)) return Status::kNotPositiveDefinite;
      computeStep(qp);
      S ap = S(1), ad = S(1);
      stepLengths(qp, S(1), ap, ad);
      if (m == 0) {
        applyStep(qp, S(1), S(1));
        continue;
      }
      const S mu_aff = complementarityAfter(qp, ap, ad) / S(m);
      const S ratio = mu > S(0) ? mu_aff / mu : S(0);
      const S sigma = std::min(S(1), ratio * ratio * ratio);
      // Corrector: w = (sigma mu - dt_aff dy_aff) / t, same factorisation.
      setCorrectorWeights(qp, sigma * mu);
      affineRecursion(qp);
      computeStep(qp);
      stepLengths(qp, S(0.995), ap, ad);
      applyStep(qp, ap, ad);
    }
    return Status::kMaxIterations;
  }

  const Vec<S, NU>& du(int i) const { return u_[i]; }
  const Vec<S, NX>& dx(int i) const { return x_[i]; }

  // Bound activity estimated from the interior point: dual above slack.
  int inputActivity(int i, int j) const {
    if (eq_[i][j]) return -1;
    if (has_lb_[i][j] && yl_[i](j) > tl_[i](j)) return -1;
    if (has_ub_[i][j] && yu_[i](j) > tu_[i](j)) return 1;
    return 0;
  }
  int softActivity(const Data& qp, int i, int k) const {
    if (i == 0 || k >= NSB) return 0;
    const S x = x_[i](qp.soft_index[k]);
    if (x > qp.xs_ub[i](k)) return 1;
    if (x < qp.xs_lb[i](k)) return -1;
    return 0;
  }

 private:
  using Stage = qp_detail::RiccatiStage<S, NX, NU>;

  void initialise(const Data& qp, const Vec<S, NX>& dx0) {
    for (int i = 0; i < N_; ++i) {
      for (int j = 0; j < NU; ++j) {
        const S lb = qp.du_lb[i](j), ub = qp.du_ub[i](j);
        has_lb_[i][j] = std::isfinite(lb);
        has_ub_[i][j] = std::isfinite(ub);
        eq_[i][j] = (lb == ub) ? 1 : 0;
        S u = S(0);
        if (eq_[i][j]) {
          u = lb;
          has_lb_[i][j] = has_ub_[i][j] = false;
        } else if (has_lb_[i][j] && has_ub_[i][j]) {
          const S margin = S(0.1) * (ub - lb);
          u = std::min(std::max(S(0), lb + margin), ub - margin);
        } else if (has_lb_[i][j]) {
          u = std::max(S(0), lb + S(1));
        } else if (has_ub_[i][j]) {
          u = std::min(S(0), ub - S(1));
        }
        u_[i](j) = u;
      }
      yl_[i].setOnes();
      yu_[i].setOnes();
    }
    zeroSteps();
    x_[0] = dx0;
    for (int i = 0; i < N_; ++i) {
      x_[i + 1].noalias() = qp.A[i] * x_[i];
      x_[i + 1].noalias() += qp.B[i] * u_[i];
      x_[i + 1] += qp.b[i];
    }
    for (int i = 0; i <= N_; ++i) {
      for (int k = 0; k < kNsb; ++k) {
        const bool active = i > 0 && k < NSB;
        has_sub_[i][k] = active && std::isfinite(qp.xs_ub[i](k));
        has_slb_[i][k] = active && std::isfinite(qp.xs_lb[i](k));
        su_[i](k) = S(0);
        sl_[i](k) = S(0);
        if (has_sub_[i][k]) su_[i](k) = std::max(S(0), x_[i](qp.soft_index[k]) - qp.xs_ub[i](k)) + S(1);
        if (has_slb_[i][k]) sl_[i](k) = std::max(S(0), qp.xs_lb[i](k) - x_[i](qp.soft_index[k])) + S(1);
      }
      y1_[i].setOnes();
      y2_[i].setOnes();
      y3_[i].setOnes();
      y4_[i].setOnes();
    }
    updateSlacks(qp);
  }

  void zeroSteps() {
    for (int i = 0; i < N_MAX; ++i) {
      dU_[i].setZero(); dtl_[i].setZero(); dtu_[i].setZero(); dyl_[i].setZero(); dyu_[i].setZero();
      wl_[i].setZero(); wu_[i].setZero(); tl_[i].setZero(); tu_[i].setZero();
    }
    for (int i = 0; i <= N_MAX; ++i) {
      dX_[i].setZero(); dSu_[i].setZero(); dSl_[i].setZero();
      dt1_[i].setZero(); dt2_[i].setZero(); dt3_[i].setZero(); dt4_[i].setZero();
      dy1_[i].setZero(); dy2_[i].setZero(); dy3_[i].setZero(); dy4_[i].setZero();
      t1_[i].setZero(); t2_[i].setZero(); t3_[i].setZero(); t4_[i].setZero();
      w1_[i].setZero(); w2_[i].setZero(); w3_[i].setZero(); w4_[i].setZero();
    }
  }

  // t = g(z) for every inequality.
  void updateSlacks(const Data& qp) {
    for (int i = 0; i < N_; ++i) {
      tl_[i] = u_[i] - qp.du_lb[i];
      tu_[i] = qp.du_ub[i] - u_[i];
    }
    for (int i = 1; i <= N_; ++i)
      for (int k = 0; k < NSB; ++k) {
        const S x = x_[i](qp.soft_index[k]);
        t1_[i](k) = qp.xs_ub[i](k) + su_[i](k) - x;
        t2_[i](k) = su_[i](k);
        t3_[i](k) = x - qp.xs_lb[i](k) + sl_[i](k);
        t4_[i](k) = sl_[i](k);
      }
  }

  int countInequalities(const Data&) const {
    int m = 0;
    for (int i = 0; i < N_; ++i)
      for (int j = 0; j < NU; ++j) m += (has_lb_[i][j] ? 1 : 0) + (has_ub_[i][j] ? 1 : 0);
    for (int i = 1; i <= N_; ++i)
      for (int k = 0; k < NSB; ++k) m += (has_sub_[i][k] ? 2 : 0) + (has_slb_[i][k] ? 2 : 0);
    return m;
  }

  S complementarity(const Data&) const { return complementarityAt(S(0), S(0), false); }
  S complementarityAfter(const Data&, S ap, S ad) const { return complementarityAt(ap, ad, true); }

  S complementarityAt(S ap, S ad, bool with_step) const {
    S sum = S(0);
    auto term = [&](S t, S dt, S y, S dy) {
      sum += with_step ? (t + ap * dt) * (y + ad * dy) : t * y;
    };
    for (int i = 0; i < N_; ++i)
      for (int j = 0; j < NU; ++j) {
        if (has_lb_[i][j]) term(tl_[i](j), dtl_[i](j), yl_[i](j), dyl_[i](j));
        if (has_ub_[i][j]) term(tu_[i](j), dtu_[i](j), yu_[i](j), dyu_[i](j));
      }
    for (int i = 1; i <= N_; ++i)
      for (int k = 0; k < NSB; ++k) {
        if (has_sub_[i][k]) {
          term(t1_[i](k), dt1_[i](k), y1_[i](k), dy1_[i](k));
          term(t2_[i](k), dt2_[i](k), y2_[i](k), dy2_[i](k));
        }
        if (has_slb_[i][k]) {
          term(t3_[i](k), dt3_[i](k), y3_[i](k), dy3_[i](k));
          term(t4_[i](k), dt4_[i](k), y4_[i](k), dy4_[i](k));
        }
      }
    return sum;
  }

  // Max-norm of the Lagrangian gradient in u and the slacks (the x rows define the costates).
  S dualResidual(const Data& qp, S& gscale) {
    S rd = S(0);
    gscale = S(0);
    Vec<S, NX> lam_next = qp.Q[N_] * x_[N_] + qp.q[N_];
    addSoftDuals(qp, N_, lam_next);
    for (int k = 0; k < NSB; ++k) rd = std::max(rd, softResidual(qp, N_, k));
    for (int i = N_ - 1; i >= 0; --i) {
      Vec<S, NU> gu = qp.R[i] * u_[i] + qp.S_ux[i] * x_[i] + qp.r[i];
      gu.noalias() += qp.B[i].transpose() * lam_next;
      gscale = std::max(gscale, gu.cwiseAbs().maxCoeff());
      for (int j = 0; j < NU; ++j) {
        if (eq_[i][j]) continue;
        S v = gu(j);
        if (has_lb_[i][j]) v -= yl_[i](j);
        if (has_ub_[i][j]) v += yu_[i](j);
        rd = std::max(rd, std::abs(v));
      }
      if (i == 0) break;
      Vec<S, NX> lam = qp.Q[i] * x_[i] + qp.q[i];
      lam.noalias() += qp.S_ux[i].transpose() * u_[i];
      lam.noalias() += qp.A[i].transpose() * lam_next;
      addSoftDuals(qp, i, lam);
      for (int k = 0; k < NSB; ++k) rd = std::max(rd, softResidual(qp, i, k));
      lam_next = lam;
    }
    return rd;
  }
  void addSoftDuals(const Data& qp, int i, Vec<S, NX>& g) const {
    for (int k = 0; k < NSB; ++k) {
      const int idx = qp.soft_index[k];
      if (has_sub_[i][k]) g(idx) += y1_[i](k);
      if (has_slb_[i][k]) g(idx) -= y3_[i](k);
    }
  }
  S softResidual(const Data& qp, int i, int k) const {
    S rd = S(0);
    if (has_sub_[i][k]) rd = std::max(rd, std::abs(qp.soft_rho(k) * su_[i](k) - y1_[i](k) - y2_[i](k)));
    if (has_slb_[i][k]) rd = std::max(rd, std::abs(qp.soft_rho(k) * sl_[i](k) - y3_[i](k) - y4_[i](k)));
    return rd;
  }

  void setWeightsZero() {
    for (int i = 0; i < N_; ++i) {
      wl_[i].setZero();
      wu_[i].setZero();
    }
    for (int i = 0; i <= N_; ++i) {
      w1_[i].setZero();
      w2_[i].setZero();
      w3_[i].setZero();
      w4_[i].setZero();
    }
  }
  void setCorrectorWeights(const Data&, S target) {
    for (int i = 0; i < N_; ++i)
      for (int j = 0; j < NU; ++j) {
        if (has_lb_[i][j]) wl_[i](j) = (target - dtl_[i](j) * dyl_[i](j)) / tl_[i](j);
        if (has_ub_[i][j]) wu_[i](j) = (target - dtu_[i](j) * dyu_[i](j)) / tu_[i](j);
      }
    for (int i = 1; i <= N_; ++i)
      for (int k = 0; k < NSB; ++k) {
        if (has_sub_[i][k]) {
          w1_[i](k) = (target - dt1_[i](k) * dy1_[i](k)) / t1_[i](k);
          w2_[i](k) = (target - dt2_[i](k) * dy2_[i](k)) / t2_[i](k);
        }
        if (has_slb_[i][k]) {
          w3_[i](k) = (target - dt3_[i](k) * dy3_[i](k)) / t3_[i](k);
          w4_[i](k) = (target - dt4_[i](k) * dy4_[i](k)) / t4_[i](k);
        }
      }
  }

  // Barrier Hessian diagonals (dQ, dR) and the linear terms of the Newton LQ subproblem
  // (gradient of the cost minus grad g' w, with the soft slacks eliminated).
  void stageTerms(const Data& qp, int i, bool hessian, Vec<S, NX>& dQ, Vec<S, NX>& qlin,
                  Vec<S, NU>& dR, Vec<S, NU>& rlin) const {
    qlin = qp.Q[i] * x_[i] + qp.q[i];
    if (i < N_) {
      qlin.noalias() += qp.S_ux[i].transpose() * u_[i];
      rlin = qp.R[i] * u_[i] + qp.S_ux[i] * x_[i] + qp.r[i];
      if (hessian) dR.setZero();
      for (int j = 0; j < NU; ++j) {
        if (has_lb_[i][j]) {
          if (hessian) dR(j) += yl_[i](j) / tl_[i](j);
          rlin(j) -= wl_[i](j);
        }
        if (has_ub_[i][j]) {
          if (hessian) dR(j) += yu_[i](j) / tu_[i](j);
          rlin(j) += wu_[i](j);
        }
      }
    }
    if (hessian) dQ.setZero();
    for (int k = 0; k < NSB; ++k) {
      const int idx = qp.soft_index[k];
      const S rho = qp.soft_rho(k);
      if (has_sub_[i][k]) {
        const S d1 = y1_[i](k) / t1_[i](k), d2 = y2_[i](k) / t2_[i](k);
        const S m = rho + d1 + d2;
        const S h = rho * su_[i](k) - w1_[i](k) - w2_[i](k);
        if (hessian) dQ(idx) += d1 - d1 * d1 / m;
        qlin(idx) += w1_[i](k) + d1 * h / m;
      }
      if (has_slb_[i][k]) {
        const S d3 = y3_[i](k) / t3_[i](k), d4 = y4_[i](k) / t4_[i](k);
        const S m = rho + d3 + d4;
        const S h = rho * sl_[i](k) - w3_[i](k) - w4_[i](k);
        if (hessian) dQ(idx) += d3 - d3 * d3 / m;
        qlin(idx) += -w3_[i](k) - d3 * h / m;
      }
    }
  }

  bool factorise(const Data& qp) {
    Vec<S, NX> dQ, qlin;
    Vec<S, NU> dR, rlin;
    stageTerms(qp, N_, true, dQ, qlin, dR, rlin);
    P_[N_] = qp.Q[N_];
    P_[N_].diagonal() += dQ;
    p_[N_] = qlin;
    const Vec<S, NX> zero_x = Vec<S, NX>::Zero();
    const Vec<S, NU> zero_u = Vec<S, NU>::Zero();
    for (int i = N_ - 1; i >= 0; --i) {
      stageTerms(qp, i, true, dQ, qlin, dR, rlin);
      const qp_detail::StageFixing<S, NU> fix{eq_[i], &zero_u};
      if (!qp_detail::riccatiStep<S, NX, NU>(qp.A[i], qp.B[i], zero_x, qp.Q[i], dQ, qlin,
                                             qp.S_ux[i], qp.R[i], dR, rlin, fix, P_[i + 1],
                                             p_[i + 1], i > 0, stage_[i], P_[i], p_[i]))
        return false;
    }
    return true;
  }

  // New right-hand side, same factorisation (corrector step).
  void affineRecursion(const Data& qp) {
    Vec<S, NX> dQ, qlin;
    Vec<S, NU> dR, rlin;
    stageTerms(qp, N_, false, dQ, qlin, dR, rlin);
    p_[N_] = qlin;
    for (int i = N_ - 1; i >= 0; --i) {
      stageTerms(qp, i, false, dQ, qlin, dR, rlin);
      Stage& st = stage_[i];
      st.g.noalias() = qp.B[i].transpose() * p_[i + 1];
      st.g += rlin;
      Mat<S, NU, 1> kk = st.g;
      for (int j = 0; j < NU; ++j)
        if (eq_[i][j]) kk(j) = S(0);
      qp_detail::forwardSubstitute<S, NU, 1>(st.L, kk);
      qp_detail::backwardSubstituteTransposed<S, NU, 1>(st.L, kk);
      st.k = -kk;
      if (i > 0) {
        p_[i].noalias() = qp.A[i].transpose() * p_[i + 1];
        p_[i] += qlin;
        p_[i].noalias() += st.G.transpose() * st.k;
      }
    }
  }

  // Newton step from the current factorisation: primal rollout, slack and dual steps.
  void computeStep(const Data& qp) {
    dX_[0].setZero();
    for (int i = 0; i < N_; ++i) {
      dU_[i].noalias() = stage_[i].K * dX_[i];
      dU_[i] += stage_[i].k;
      for (int j = 0; j < NU; ++j)
        if (eq_[i][j]) dU_[i](j) = S(0);
      dX_[i + 1].noalias() = qp.A[i] * dX_[i];
      dX_[i + 1].noalias() += qp.B[i] * dU_[i];
    }
    for (int i = 0; i < N_; ++i)
      for (int j = 0; j < NU; ++j) {
        if (has_lb_[i][j]) {
          dtl_[i](j) = dU_[i](j);
          dyl_[i](j) = wl_[i](j) - yl_[i](j) - yl_[i](j) / tl_[i](j) * dtl_[i](j);
        }
        if (has_ub_[i][j]) {
          dtu_[i](j) = -dU_[i](j);
          dyu_[i](j) = wu_[i](j) - yu_[i](j) - yu_[i](j) / tu_[i](j) * dtu_[i](j);
        }
      }
    for (int i = 1; i <= N_; ++i)
      for (int k = 0; k < NSB; ++k) {
        const S rho = qp.soft_rho(k);
        const S dx = dX_[i](qp.soft_index[k]);
        if (has_sub_[i][k]) {
          const S d1 = y1_[i](k) / t1_[i](k), d2 = y2_[i](k) / t2_[i](k);
          const S h = rho * su_[i](k) - w1_[i](k) - w2_[i](k);
          dSu_[i](k) = (d1 * dx - h) / (rho + d1 + d2);
          dt1_[i](k) = dSu_[i](k) - dx;
          dt2_[i](k) = dSu_[i](k);
          dy1_[i](k) = w1_[i](k) - y1_[i](k) - d1 * dt1_[i](k);
          dy2_[i](k) = w2_[i](k) - y2_[i](k) - d2 * dt2_[i](k);
        }
        if (has_slb_[i][k]) {
          const S d3 = y3_[i](k) / t3_[i](k), d4 = y4_[i](k) / t4_[i](k);
          const S h = rho * sl_[i](k) - w3_[i](k) - w4_[i](k);
          dSl_[i](k) = -(d3 * dx + h) / (rho + d3 + d4);
          dt3_[i](k) = dx + dSl_[i](k);
          dt4_[i](k) = dSl_[i](k);
          dy3_[i](k) = w3_[i](k) - y3_[i](k) - d3 * dt3_[i](k);
          dy4_[i](k) = w4_[i](k) - y4_[i](k) - d4 * dt4_[i](k);
        }
      }
  }

  // Largest steps (times tau) keeping slacks and duals non-negative.
  void stepLengths(const Data&, S tau, S& ap, S& ad) const {
    S max_p = S(1) / tau, max_d = S(1) / tau;  // so that tau * max <= 1
    auto limit = [](S v, S dv, S& a) {
      if (dv < S(0)) a = std::min(a, -v / dv);
    };
    for (int i = 0; i < N_; ++i)
      for (int j = 0; j < NU; ++j) {
        if (has_lb_[i][j]) {
          limit(tl_[i](j), dtl_[i](j), max_p);
          limit(yl_[i](j), dyl_[i](j), max_d);
        }
        if (has_ub_[i][j]) {
          limit(tu_[i](j), dtu_[i](j), max_p);
          limit(yu_[i](j), dyu_[i](j), max_d);
        }
      }
    for (int i = 1; i <= N_; ++i)
      for (int k = 0; k < NSB; ++k) {
        if (has_sub_[i][k]) {
          limit(t1_[i](k), dt1_[i](k), max_p);
          limit(t2_[i](k), dt2_[i](k), max_p);
          limit(y1_[i](k), dy1_[i](k), max_d);
          limit(y2_[i](k), dy2_[i](k), max_d);
        }
        if (has_slb_[i][k]) {
          limit(t3_[i](k), dt3_[i](k), max_p);
          limit(t4_[i](k), dt4_[i](k), max_p);
          limit(y3_[i](k), dy3_[i](k), max_d);
          limit(y4_[i](k), dy4_[i](k), max_d);
        }
      }
    ap = std::min(S(1), tau * max_p);
    ad = std::min(S(1), tau * max_d);
  }

  void applyStep(const Data& qp, S ap, S ad) {
    for (int i = 0; i < N_; ++i) {
      u_[i] += ap * dU_[i];
      for (int j = 0; j < NU; ++j) {
        if (has_lb_[i][j]) yl_[i](j) += ad * dyl_[i](j);
        if (has_ub_[i][j]) yu_[i](j) += ad * dyu_[i](j);
      }
    }
    // Re-simulate instead of x += ap dx: keeps the dynamics exact despite round-off.
    for (int i = 0; i < N_; ++i) {
      x_[i + 1].noalias() = qp.A[i] * x_[i];
      x_[i + 1].noalias() += qp.B[i] * u_[i];
      x_[i + 1] += qp.b[i];
    }
    for (int i = 1; i <= N_; ++i)
      for (int k = 0; k < NSB; ++k) {
        if (has_sub_[i][k]) {
          su_[i](k) += ap * dSu_[i](k);
          y1_[i](k) += ad * dy1_[i](k);
          y2_[i](k) += ad * dy2_[i](k);
        }
        if (has_slb_[i][k]) {
          sl_[i](k) += ap * dSl_[i](k);
          y3_[i](k) += ad * dy3_[i](k);
          y4_[i](k) += ad * dy4_[i](k);
        }
      }
    updateSlacks(qp);
  }

  int N_ = N_MAX;
  // Primal / dual iterate.
  std::array<Vec<S, NU>, N_MAX> u_, yl_, yu_, tl_, tu_, wl_, wu_, dU_, dtl_, dtu_, dyl_, dyu_;
  std::array<Vec<S, NX>, N_MAX + 1> x_, dX_;
  std::array<Vec<S, kNsb>, N_MAX + 1> su_, sl_, y1_, y2_, y3_, y4_, t1_, t2_, t3_, t4_;
  std::array<Vec<S, kNsb>, N_MAX + 1> w1_, w2_, w3_, w4_, dSu_, dSl_;
  std::array<Vec<S, kNsb>, N_MAX + 1> dt1_, dt2_, dt3_, dt4_, dy1_, dy2_, dy3_, dy4_;
  bool has_lb_[N_MAX][NU], has_ub_[N_MAX][NU];
  std::int8_t eq_[N_MAX][NU];
  bool has_sub_[N_MAX + 1][kNsb], has_slb_[N_MAX + 1][kNsb];
  // Factorisation.
  std::array<Stage, N_MAX> stage_;
  std::array<Mat<S, NX, NX>, N_MAX + 1> P_;
  std::array<Vec<S, NX>, N_MAX + 1> p_;
};

}  // namespace pampc
