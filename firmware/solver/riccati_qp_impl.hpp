// Member definitions of RiccatiQpSolver (riccati_qp.hpp, where the method and its contracts are
// described). Out of the class so that a translation unit that only uses the library's sizes
// (riccati_qp_instances.hpp) does not compile them again. Include this file to instantiate
// another size, or where the library's instances are defined (qp_instantiations.cpp).
#pragma once

#include "firmware/solver/riccati_qp.hpp"

namespace pampc {

template <typename S, int NX, int NU, int NSB, int N_MAX>
Status RiccatiQpSolver<S, NX, NU, NSB, N_MAX>::prepareImpl(const Data& qp, bool check_matrices) {
  prepared_ = false;
  const Status v = validate(qp, check_matrices);
  if (v != Status::kOk) return v;
  N_ = qp.horizon_nodes;
  sanitiseWorkingSet(qp);
  if (settings.method == QpMethod::kInteriorPoint) {
    prepared_ = true;  // nothing can be factorised ahead: the barrier changes H
    factor_valid_ = false;
    return Status::kOk;
  }
  const Status f = factoriseFrom(qp, N_);
  if (f != Status::kOk) {
    resetWorkingSet();
    factor_valid_ = false;
    return f;
  }
  prepared_ = true;
  return Status::kOk;
}

template <typename S, int NX, int NU, int NSB, int N_MAX>
Status RiccatiQpSolver<S, NX, NU, NSB, N_MAX>::validate(const Data& qp, bool check_matrices) const {
  const int N = qp.horizon_nodes;
  if (N < 1 || N > N_MAX) return Status::kInvalidArgument;
  for (int i = 0; i < N; ++i) {
    if (check_matrices &&
        (!qp.A[i].allFinite() || !qp.B[i].allFinite() || !qp.b[i].allFinite() ||
         !qp.Q[i].allFinite() || !qp.S_ux[i].allFinite() || !qp.R[i].allFinite() ||
         !qp.q[i].allFinite() || !qp.r[i].allFinite()))
      return Status::kNonFiniteInput;
    for (int j = 0; j < NU; ++j) {
      if (std::isnan(qp.du_lb[i](j)) || std::isnan(qp.du_ub[i](j)))
        return Status::kNonFiniteInput;
    }
  }
  if (check_matrices && (!qp.Q[N].allFinite() || !qp.q[N].allFinite()))
    return Status::kNonFiniteInput;
  // The Riccati step reads only the lower triangles of Q and R (ocp_qp.hpp): a matrix that
  // is asymmetric beyond rounding would silently stand for a different QP, so it is refused.
  if (check_matrices) {
    for (int i = 0; i <= N; ++i)
      if (!symmetricUpToRounding(qp.Q[i])) return Status::kInvalidArgument;
    for (int i = 0; i < N; ++i)
      if (!symmetricUpToRounding(qp.R[i])) return Status::kInvalidArgument;
  }
  if (check_matrices && quadrotorA(qp)) {
    for (int i = 0; i < N; ++i)
      if (!quadrotorPatternOfA(qp.A[i])) return Status::kInvalidArgument;
  }
  for (int k = 0; k < NSB; ++k) {
    if (!std::isfinite(qp.soft_rho(k))) return Status::kNonFiniteInput;
    for (int i = 0; i <= N; ++i)
      if (std::isnan(qp.xs_lb[i](k)) || std::isnan(qp.xs_ub[i](k)))
        return Status::kNonFiniteInput;
  }
  // Ordering / range checks after the finiteness checks.
  for (int i = 0; i < N; ++i)
    for (int j = 0; j < NU; ++j) {
      const S lb = qp.du_lb[i](j), ub = qp.du_ub[i](j);
      if (lb > ub || lb == std::numeric_limits<S>::infinity() ||
          ub == -std::numeric_limits<S>::infinity())
        return Status::kInvalidArgument;
    }
  for (int k = 0; k < NSB; ++k) {
    if (!(qp.soft_rho(k) > S(0))) return Status::kInvalidArgument;
    if (qp.soft_index[k] < 0 || qp.soft_index[k] >= NX) return Status::kInvalidArgument;
    for (int i = 0; i <= N; ++i)
      if (qp.xs_lb[i](k) > qp.xs_ub[i](k)) return Status::kInvalidArgument;
  }
  return Status::kOk;
}

template <typename S, int NX, int NU, int NSB, int N_MAX>
void RiccatiQpSolver<S, NX, NU, NSB, N_MAX>::sanitiseWorkingSet(const Data& qp) {
  // (the explicit capacity bounds tell the optimiser what validate() guarantees)
  for (int i = 0; i < N_ && i < N_MAX; ++i)
    for (int j = 0; j < NU; ++j) {
      if (ws_u_[i][j] < 0 && !std::isfinite(qp.du_lb[i](j))) ws_u_[i][j] = 0;
      if (ws_u_[i][j] > 0 && !std::isfinite(qp.du_ub[i](j))) ws_u_[i][j] = 0;
      if (qp.du_lb[i](j) == qp.du_ub[i](j) && ws_u_[i][j] == 0) ws_u_[i][j] = -1;
    }
  for (int i = 0; i <= N_ && i <= N_MAX; ++i)
    for (int k = 0; k < NSB; ++k) {
      if (i == 0) ws_s_[i][k] = 0;
      if (ws_s_[i][k] < 0 && !std::isfinite(qp.xs_lb[i](k))) ws_s_[i][k] = 0;
      if (ws_s_[i][k] > 0 && !std::isfinite(qp.xs_ub[i](k))) ws_s_[i][k] = 0;
    }
}

template <typename S, int NX, int NU, int NSB, int N_MAX>
void RiccatiQpSolver<S, NX, NU, NSB, N_MAX>::softTerms(const Data& qp, int i, Vec<S, NX>& dQ, Vec<S, NX>& qmod) const {
  dQ.setZero();
  qmod = qp.q[i];
  for (int k = 0; k < NSB; ++k) {
    const int s = ws_s_[i][k];
    if (s == 0) continue;
    const int idx = qp.soft_index[k];
    const S rho = qp.soft_rho(k);
    dQ(idx) += rho;
    qmod(idx) -= rho * (s > 0 ? qp.xs_ub[i](k) : qp.xs_lb[i](k));
  }
}

template <typename S, int NX, int NU, int NSB, int N_MAX>
Status RiccatiQpSolver<S, NX, NU, NSB, N_MAX>::factoriseFrom(const Data& qp, int from) {
  ++counters_.factorisations;
  Vec<S, NX> dQ, qmod;
  int start = from;
  if (from >= N_) {
    softTerms(qp, N_, dQ, qmod);
    P_[N_] = qp.Q[N_];
    P_[N_].diagonal() += dQ;
    p_[N_] = qmod;
    start = N_ - 1;
  }
  const Vec<S, NU> zero_u = Vec<S, NU>::Zero();
  for (int i = start; i >= 0; --i) {
    softTerms(qp, i, dQ, qmod);
    for (int j = 0; j < NU; ++j) {
      const int w = ws_u_[i][j];
      fixed_value_[i](j) = w > 0 ? qp.du_ub[i](j) : (w < 0 ? qp.du_lb[i](j) : S(0));
    }
    const qp_detail::StageFixing<S, NU> fix{ws_u_[i], &fixed_value_[i]};
    ++counters_.stage_factorisations;
    const bool ok =
        quadrotorA(qp)
            ? qp_detail::riccatiStep<S, NX, NU, kQuadrotorLayout>(
                  qp.A[i], qp.B[i], qp.b[i], qp.Q[i], dQ, qmod, qp.S_ux[i], qp.R[i], zero_u,
                  qp.r[i], fix, P_[i + 1], p_[i + 1], i > 0, stage_[i], P_[i], p_[i])
            : qp_detail::riccatiStep<S, NX, NU, false>(
                  qp.A[i], qp.B[i], qp.b[i], qp.Q[i], dQ, qmod, qp.S_ux[i], qp.R[i], zero_u,
                  qp.r[i], fix, P_[i + 1], p_[i + 1], i > 0, stage_[i], P_[i], p_[i]);
    if (!ok) return Status::kNotPositiveDefinite;
  }
  factor_valid_ = true;
  return Status::kOk;
}

template <typename S, int NX, int NU, int NSB, int N_MAX>
PAMPC_FLATTEN void RiccatiQpSolver<S, NX, NU, NSB, N_MAX>::rollout(const Data& qp, const Vec<S, NX>& dx0) {
  dx_[0] = dx0;
  for (int i = 0; i < N_; ++i) {
    const Stage& st = stage_[i];
    du_[i].noalias() = st.K * dx_[i];
    du_[i] += st.k;
    // Fixed rows equal their value exactly (K rows are zero there; avoid round-off).
    for (int j = 0; j < NU; ++j)
      if (ws_u_[i][j] != 0) du_[i](j) = fixed_value_[i](j);
    dx_[i + 1].noalias() = qp.A[i] * dx_[i];
    dx_[i + 1].noalias() += qp.B[i] * du_[i];
    dx_[i + 1] += qp.b[i];
    mu_[i].setZero();
    mu_scale_[i].setZero();
    for (int j = 0; j < NU; ++j) {
      if (ws_u_[i][j] == 0) continue;
      const S a = st.H.row(j).dot(du_[i]), b = st.G.row(j).dot(dx_[i]);
      mu_[i](j) = -(a + b + st.g(j));
      mu_scale_[i](j) = std::abs(a) + std::abs(b) + std::abs(st.g(j));
    }
  }
}

template <typename S, int NX, int NU, int NSB, int N_MAX>
PAMPC_FLATTEN int RiccatiQpSolver<S, NX, NU, NSB, N_MAX>::proposeWorkingSet(const Data& qp, S& violation) {
  const S tol = settings.tolerance;
  int count = 0;
  violation = S(0);
  for (int i = 0; i < N_; ++i) {
    for (int j = 0; j < NU; ++j) {
      const std::int8_t w = ws_u_[i][j];
      const S lb = qp.du_lb[i](j), ub = qp.du_ub[i](j);
      const S u = du_[i](j), m = mu_[i](j), mtol = tol * (S(1) + mu_scale_[i](j));
      std::int8_t nw = w;
      if (w == 0) {
        if (u > ub + tol * (S(1) + std::abs(ub))) {
          nw = 1;
          violation = std::max(violation, u - ub);
        } else if (u < lb - tol * (S(1) + std::abs(lb))) {
          nw = -1;
          violation = std::max(violation, lb - u);
        }
      } else if (lb != ub) {  // an equality bound stays fixed with any multiplier sign
        if (w > 0 && m < -mtol) {
          nw = 0;
          violation = std::max(violation, -m);
        } else if (w < 0 && m > mtol) {
          nw = 0;
          violation = std::max(violation, m);
        }
      }
      prop_u_[i][j] = nw;
      count += nw != w;
    }
  }
  for (int i = 1; i <= N_; ++i) {
    for (int k = 0; k < NSB; ++k) {
      const std::int8_t w = ws_s_[i][k];
      const S x = dx_[i](qp.soft_index[k]);
      const S lb = qp.xs_lb[i](k), ub = qp.xs_ub[i](k);
      const S tu = tol * (S(1) + std::abs(ub)), tl = tol * (S(1) + std::abs(lb));
      std::int8_t nw = w;
      // Hysteresis band around the bound: inside it both choices are optimal to within
      // the tolerance (the penalty is C^1), so keep the current one.
      if (x > ub + tu) {
        nw = 1;
      } else if (x < lb - tl) {
        nw = -1;
      } else if ((w > 0 && x < ub - tu) || (w < 0 && x > lb + tl)) {
        nw = 0;
      }
      if (nw != w) violation = std::max(violation, std::min(std::abs(x - ub), std::abs(x - lb)));
      prop_s_[i][k] = nw;
      count += nw != w;
    }
  }
  return count;
}

template <typename S, int NX, int NU, int NSB, int N_MAX>
int RiccatiQpSolver<S, NX, NU, NSB, N_MAX>::applyWorkingSet(bool all) {
  int highest = -1;
  for (int i = 0; i <= N_; ++i) {
    if (i >= 1) {
      for (int k = 0; k < NSB; ++k) {
        if (prop_s_[i][k] == ws_s_[i][k]) continue;
        ws_s_[i][k] = prop_s_[i][k];
        highest = i;
        if (!all) return highest;
      }
    }
    if (i < N_) {
      for (int j = 0; j < NU; ++j) {
        if (prop_u_[i][j] == ws_u_[i][j]) continue;
        ws_u_[i][j] = prop_u_[i][j];
        highest = i;
        if (!all) return highest;
      }
    }
  }
  return highest;
}

template <typename S, int NX, int NU, int NSB, int N_MAX>
PAMPC_FLATTEN void RiccatiQpSolver<S, NX, NU, NSB, N_MAX>::finishMultipliers(const Data& qp) {
  for (int i = 1; i <= N_; ++i) {
    lam_[i].noalias() = P_[i] * dx_[i];
    lam_[i] += p_[i];
  }
  // lam_0 from stationarity in dx_0: grad_x f_0 (incl. the hinge at dx0) + A_0' lam_1.
  for (int k = 0; k < NSB; ++k) {
    const S x = dx_[0](qp.soft_index[k]);
    ws_s_[0][k] = x > qp.xs_ub[0](k) ? 1 : (x < qp.xs_lb[0](k) ? -1 : 0);
  }
  lam_[0] = stageStateGradient(qp, 0);
  if (N_ > 0) lam_[0].noalias() += qp.A[0].transpose() * lam_[1];
}

template <typename S, int NX, int NU, int NSB, int N_MAX>
Vec<S, NX> RiccatiQpSolver<S, NX, NU, NSB, N_MAX>::stageStateGradient(const Data& qp, int i) const {
  Vec<S, NX> gx = qp.Q[i] * dx_[i] + qp.q[i];
  if (i < N_) gx.noalias() += qp.S_ux[i].transpose() * du_[i];
  for (int k = 0; k < NSB; ++k) {
    const int idx = qp.soft_index[k];
    const S x = dx_[i](idx);
    if (x > qp.xs_ub[i](k)) gx(idx) += qp.soft_rho(k) * (x - qp.xs_ub[i](k));
    if (x < qp.xs_lb[i](k)) gx(idx) += qp.soft_rho(k) * (x - qp.xs_lb[i](k));
  }
  return gx;
}

template <typename S, int NX, int NU, int NSB, int N_MAX>
void RiccatiQpSolver<S, NX, NU, NSB, N_MAX>::completeFromInputs(const Data& qp, const Vec<S, NX>& dx0) {
  dx_[0] = dx0;
  for (int i = 0; i < N_; ++i) {
    du_[i] = du_[i].cwiseMax(qp.du_lb[i]).cwiseMin(qp.du_ub[i]);
    dx_[i + 1].noalias() = qp.A[i] * dx_[i];
    dx_[i + 1].noalias() += qp.B[i] * du_[i];
    dx_[i + 1] += qp.b[i];
  }
  lam_[N_] = stageStateGradient(qp, N_);
  for (int i = N_ - 1; i >= 0; --i) {
    lam_[i] = stageStateGradient(qp, i);
    lam_[i].noalias() += qp.A[i].transpose() * lam_[i + 1];
    Vec<S, NU> gu = qp.R[i] * du_[i] + qp.S_ux[i] * dx_[i] + qp.r[i];
    gu.noalias() += qp.B[i].transpose() * lam_[i + 1];
    mu_[i] = -gu;
  }
}

template <typename S, int NX, int NU, int NSB, int N_MAX>
bool RiccatiQpSolver<S, NX, NU, NSB, N_MAX>::resultFinite() const {
  for (int i = 0; i <= N_; ++i)
    if (!dx_[i].allFinite() || !lam_[i].allFinite()) return false;
  for (int i = 0; i < N_; ++i)
    if (!du_[i].allFinite() || !mu_[i].allFinite()) return false;
  return true;
}

template <typename S, int NX, int NU, int NSB, int N_MAX>
Status RiccatiQpSolver<S, NX, NU, NSB, N_MAX>::solveInternal(const Data& qp, const Vec<S, NX>& dx0) {
  if (settings.method == QpMethod::kInteriorPoint) return solveWithInteriorPoint(qp, dx0);
  if (!factor_valid_) {
    const Status f = factoriseFrom(qp, N_);
    if (f != Status::kOk) return f;
  }
  // Block principal pivoting (Judice & Pires): exchange every wrong entry at once while the
  // number of wrong entries keeps falling (or within kPivotBudget non-improving tries), else
  // exchange a single entry by the least-index rule. A repeated working set (cycle) or the
  // iteration cap hands over to the interior-point fallback.
  constexpr int kHistory = 8;
  constexpr int kPivotBudget = 3;
  std::uint64_t history[kHistory] = {};
  int hist_n = 0;
  int best_count = std::numeric_limits<int>::max();
  int budget = kPivotBudget;
  S best_violation = std::numeric_limits<S>::infinity();
  for (int it = 0;; ++it) {
    rollout(qp, dx0);
    S violation;
    const int count = proposeWorkingSet(qp, violation);
    if (count == 0) {
      finishMultipliers(qp);
      counters_.last_active_set_iterations = it;
      return resultFinite() ? Status::kOk : Status::kNonFiniteResult;
    }
    if (violation < best_violation) {  // keep the best iterate for a kMaxIterations exit
      best_violation = violation;
      for (int i = 0; i < N_; ++i) best_du_[i] = du_[i];
    }
    bool all = true;
    if (count < best_count) {
      best_count = count;
      budget = kPivotBudget;
    } else if (budget > 0) {
      --budget;
    } else {
      all = false;
    }
    const int changed = applyWorkingSet(all);
    const std::uint64_t h = workingSetHash();
    bool cycling = false;
    for (int c = 0; c < hist_n && c < kHistory; ++c) cycling = cycling || history[c] == h;
    history[hist_n % kHistory] = h;
    ++hist_n;
    if (cycling || it + 1 >= settings.max_iterations) {
      counters_.last_active_set_iterations = it + 1;
      if (settings.fallback_to_interior_point) return solveWithInteriorPoint(qp, dx0);
      for (int i = 0; i < N_; ++i) du_[i] = best_du_[i];
      completeFromInputs(qp, dx0);
      factor_valid_ = false;  // the working set moved on; refactorise before reuse
      return resultFinite() ? Status::kMaxIterations : Status::kNonFiniteResult;
    }
    const Status f = factoriseFrom(qp, changed);
    if (f != Status::kOk) return f;
  }
}

template <typename S, int NX, int NU, int NSB, int N_MAX>
Status RiccatiQpSolver<S, NX, NU, NSB, N_MAX>::solveWithInteriorPoint(const Data& qp, const Vec<S, NX>& dx0) {
  counters_.last_used_fallback = true;
  int ipm_iterations = 0;
  const Status s = ipm_.solve(qp, dx0, settings.ipm_max_iterations, settings.ipm_tolerance,
                              ipm_iterations, counters_.ipm_factorisations);
  counters_.last_ipm_iterations = ipm_iterations;
  if (s != Status::kOk && s != Status::kMaxIterations) return s;
  // Identify the working set from the interior point.
  for (int i = 0; i < N_; ++i)
    for (int j = 0; j < NU; ++j) ws_u_[i][j] = static_cast<std::int8_t>(ipm_.inputActivity(i, j));
  for (int i = 0; i <= N_; ++i)
    for (int k = 0; k < NSB; ++k) ws_s_[i][k] = static_cast<std::int8_t>(ipm_.softActivity(qp, i, k));
  sanitiseWorkingSet(qp);
  const Status f = factoriseFrom(qp, N_);
  if (f == Status::kOk) {
    for (int polish = 0; polish < 2; ++polish) {
      rollout(qp, dx0);
      S violation;
      if (proposeWorkingSet(qp, violation) == 0) {
        finishMultipliers(qp);
        return resultFinite() ? Status::kOk : Status::kNonFiniteResult;
      }
      if (factoriseFrom(qp, applyWorkingSet(true)) != Status::kOk) break;
    }
  }
  // Polishing did not confirm: return the interior-point iterate (strictly inside the input
  // bounds), with multipliers from stationarity.
  for (int i = 0; i < N_; ++i) du_[i] = ipm_.du(i);
  completeFromInputs(qp, dx0);
  factor_valid_ = false;
  if (!resultFinite()) return Status::kNonFiniteResult;
  return s == Status::kOk ? Status::kOk : Status::kMaxIterations;
}

template <typename S, int NX, int NU, int NSB, int N_MAX>
bool RiccatiQpSolver<S, NX, NU, NSB, N_MAX>::quadrotorPatternOfA(const Mat<S, NX, NX>& A) {
  constexpr int P = QuadLayout::kPos, Q = QuadLayout::kQuat, V = QuadLayout::kVel;
  for (int c = 0; c < NX; ++c) {
    if (c >= Q && c < V) {
      continue;  // attitude columns: dense
    }
    for (int r = 0; r < NX; ++r) {
      S expected = S(0);
      if (r == c) expected = S(1);                               // p-p and v-v identity
      if (c >= V && r == c - V + P) expected = A(r, c);          // p-v diagonal: free
      if (A(r, c) != expected) return false;
    }
  }
  return true;
}

}  // namespace pampc
