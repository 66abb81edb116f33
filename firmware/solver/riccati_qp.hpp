// Structured QP solver for OcpQpData (see ocp_qp.hpp for the QP): a primal-dual active-set
// method on the stage-wise Riccati recursion, with an interior-point fallback.
//
// Why this shape: the KKT matrix of the QP does not depend on dx0, only its right-hand side
// does. prepare() therefore runs the whole backward Riccati pass (gains K_i, k_i and the
// cost-to-go P_i, p_i, including the affine terms from b, q, r) for the working set predicted
// from the previous solution. solve(dx0) rolls the gains forward (du_i = K_i dx_i + k_i,
// dx_{i+1} = A dx + B du + b) and checks the working set:
//   - a free input outside its bound becomes fixed at that bound,
//   - a fixed input whose multiplier has the wrong sign becomes free (mu from the costate
//     lam_{i+1} = P_{i+1} dx_{i+1} + p_{i+1}: mu = -(H du + G dx + g) on fixed rows),
//   - a soft state bound is "active" when violated (its hinge^2 penalty adds rho to the
//     diagonal of Q_i and -rho*bound to q_i; the penalty is C^1 so this is a semismooth
//     Newton step on it).
// When nothing changes, the iterate is the exact optimum (all KKT conditions hold to round-off).
// Otherwise the backward pass is redone only from the highest changed stage down to 0 and the
// rollout repeated (primal-dual active set / semismooth Newton iterations). The active-set
// iteration can cycle on problems that are not M-matrix-like; a repeated working set (hash
// of the last few sets) or the iteration cap switches to a Mehrotra interior-point method on
// the same Riccati structure (qp_interior_point.hpp), whose active set then seeds one more
// active-set check, so the answer is again exact when the identification is right.
// The exchange rule is block principal pivoting (all wrong entries at once while their number
// falls, else one entry by the least-index rule), which terminates on strictly convex problems;
// the cycle check and the fallback are a second line of defence.
//
// Contracts:
//   - prepare(qp) validates the data (finite, bounds ordered, soft penalties > 0) and
//     factorises. solve() needs the same, unchanged qp object.
//   - solve() writes into internal storage and copies to the caller's Solution only on a usable
//     status (kOk, kMaxIterations). On any other status the caller's Solution is untouched.
//   - kMaxIterations returns the best iterate found, projected into the input bounds, with dx
//     re-simulated through the dynamics so that it is consistent.
//   - On a failed solve the working set is reset (the next solve starts cold).
// Nothing allocates; the object is large (per-stage factors), create it once (static storage).
#pragma once

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <limits>
#include <type_traits>

#include "firmware/common/flatten.hpp"
#include "firmware/common/status.hpp"
#include "firmware/common/types.hpp"
#include "firmware/solver/ocp_qp.hpp"
#include "firmware/solver/qp_interior_point.hpp"
#include "firmware/solver/qp_riccati_stage.hpp"

namespace pampc {

enum class QpMethod : std::uint8_t {
  kActiveSet = 0,     // factorise in prepare(), substitute in solve(); IPM fallback
  kInteriorPoint = 1  // Mehrotra IPM from scratch in every solve (for comparison)
};

template <typename S, int NX, int NU, int NSB, int N_MAX>
class RiccatiQpSolver {
 public:
  using Data = OcpQpData<S, NX, NU, NSB, N_MAX>;
  using Solution = OcpQpSolution<S, NX, NU, N_MAX>;
  static constexpr int kNsb = NSB > 0 ? NSB : 1;  // storage size of soft-bound arrays

  struct Settings {
    // Cap on working-set changes (refactorisations) per solve before the fallback / the
    // kMaxIterations exit.
    int max_iterations = 40;
    // Absolute tolerance on bound violation (input units) and on multiplier sign; also the
    // hysteresis band of the working-set switches (prevents round-off flip-flops).
    S tolerance = std::is_same<S, float>::value ? S(1e-5) : S(1e-10);
    QpMethod method = QpMethod::kActiveSet;
    bool fallback_to_interior_point = true;
    int ipm_max_iterations = 60;
    // IPM stops at mean complementarity below this (then the active-set check polishes).
    S ipm_tolerance = std::is_same<S, float>::value ? S(1e-5) : S(1e-10);
  };
  Settings settings;

  struct Counters {
    long factorisations = 0;        // backward passes (full in prepare, partial in solve)
    long stage_factorisations = 0;  // stage steps of those passes (cost measure)
    long ipm_factorisations = 0;    // backward passes made by the interior-point fallback
    int last_active_set_iterations = 0;
    int last_ipm_iterations = 0;
    bool last_used_fallback = false;
  };

  RiccatiQpSolver() {
    resetWorkingSet();
    // The quadrotor Riccati step updates one upper entry of P in place before mirroring over
    // it: start from defined values (init time only).
    for (auto& P : P_) P.setZero();
  }

  Status prepare(const Data& qp) { return prepareImpl(qp, true); }

  // prepare() for a caller that has already checked every matrix and vector of qp for
  // finiteness (SqpRti::linearise does, in one running sum): skips that second pass over the
  // matrices (~35k instructions at N = 20). The horizon, the bounds (NaN, ordering) and the
  // soft penalties are still validated. Non-finite matrices passed here are not detected
  // before the factorisation; use prepare() for data from anywhere else.
  Status prepareCheckedData(const Data& qp) { return prepareImpl(qp, false); }

  Status solve(const Data& qp, const Vec<S, NX>& dx0, Solution& sol) {
    counters_.last_active_set_iterations = 0;
    counters_.last_ipm_iterations = 0;
    counters_.last_used_fallback = false;
    if (!prepared_ || qp.horizon_nodes != N_) return Status::kNotInitialised;
    if (!qp_detail::allFinite<S, NX>(dx0)) return Status::kNonFiniteInput;
    const Status s = solveInternal(qp, dx0);
    if (!isUsable(s)) {
      resetWorkingSet();
      factor_valid_ = false;
      return s;
    }
    copyOut(sol);
    return s;
  }

  // Warm start for the next tick: the working set of node i+1 becomes that of node i (the
  // last node keeps its own). Takes effect in the next prepare().
  void shiftWorkingSet() {
    for (int i = 0; i + 1 < N_MAX; ++i)
      for (int j = 0; j < NU; ++j) ws_u_[i][j] = ws_u_[i + 1][j];
    for (int i = 0; i < N_MAX; ++i)
      for (int k = 0; k < kNsb; ++k) ws_s_[i][k] = ws_s_[i + 1][k];
    factor_valid_ = false;
  }

  // Cold start: every bound inactive.
  void resetWorkingSet() {
    // memset: GCC 12's -Wstringop-overflow misreads nested range-for loops over ws_s_ once
    // prepare() is inlined into a caller (a false "region of size 0").
    std::memset(ws_u_, 0, sizeof(ws_u_));
    std::memset(ws_s_, 0, sizeof(ws_s_));
    factor_valid_ = false;
  }

  // Working set after the last solve: -1 lower bound active, +1 upper, 0 free / inactive.
  int inputWorkingSet(int i, int j) const { return ws_u_[i][j]; }
  int softWorkingSet(int i, int k) const { return ws_s_[i][k]; }
  const Counters& counters() const { return counters_; }
  void resetCounters() { counters_ = Counters{}; }

 private:
  using Stage = qp_detail::RiccatiStage<S, NX, NU>;
  using Ipm = RiccatiInteriorPoint<S, NX, NU, NSB, N_MAX>;

  Status prepareImpl(const Data& qp, bool check_matrices) {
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

  // The structured Riccati products exist for the quadrotor layout only; other sizes ignore
  // the flag (their A is used dense).
  using QuadLayout = qp_detail::QuadrotorLayout;
  static constexpr bool kQuadrotorLayout = (NX == QuadLayout::kNx && NU == QuadLayout::kNu);
  static bool quadrotorA(const Data& qp) {
    return kQuadrotorLayout && qp.dynamics_structure == DynamicsStructure::kQuadrotor;
  }
  // |m_rc - m_cr| within 1000 eps of the entries' scale (their size, or the geometric mean of
  // the two diagonal entries: products like J'WJ computed in two orders differ by that much).
  template <int M>
  static bool symmetricUpToRounding(const Mat<S, M, M>& m) {
    const S tol = S(1000) * std::numeric_limits<S>::epsilon();
    for (int c = 0; c < M; ++c)
      for (int r = c + 1; r < M; ++r) {
        const S scale = std::max({std::abs(m(r, c)), std::abs(m(c, r)),
                                  std::sqrt(std::abs(m(r, r)) * std::abs(m(c, c)))});
        if (!(std::abs(m(r, c) - m(c, r)) <= tol * scale)) return false;
      }
    return true;
  }
  // Every entry of A outside the kQuadrotor pattern has its exact value (0; 1 on the p-p and
  // v-v diagonals; 0 off the diagonal of the p-v block).
  static bool quadrotorPatternOfA(const Mat<S, NX, NX>& A) {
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

  // check_matrices false: the caller vouches for A, B, b, Q, S, R, q, r (prepareCheckedData).
  Status validate(const Data& qp, bool check_matrices) const {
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

  // Drop working-set entries that the data cannot support (infinite bound) and the stage-0
  // soft entries (dx_0 is given: its penalty is a constant of the QP).
  void sanitiseWorkingSet(const Data& qp) {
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

  // Soft-penalty diagonal and gradient terms of node i for the current working set.
  void softTerms(const Data& qp, int i, Vec<S, NX>& dQ, Vec<S, NX>& qmod) const {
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

  // Backward pass from node `from` (N: terminal included) down to stage 0.
  Status factoriseFrom(const Data& qp, int from) {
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

  // Forward rollout of the current factorisation; mu on fixed rows.
  PAMPC_FLATTEN void rollout(const Data& qp, const Vec<S, NX>& dx0) {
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

  // Proposed working set from the current primal/dual iterate (into prop_*; not applied).
  // Returns the number of proposed changes and measures how far the iterate is from optimal.
  // Tolerances are relative: bounds to (1 + |bound|), multipliers to the magnitude of the
  // terms they are summed from, so that round-off cannot flip an entry back and forth.
  PAMPC_FLATTEN int proposeWorkingSet(const Data& qp, S& violation) {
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

  // Applies all proposed changes (block exchange) or only the first one in the fixed order
  // node 0..N (Murty's least-index rule: guarantees termination of block principal pivoting
  // on strictly convex problems, Judice & Pires 1994). Returns the highest changed node.
  int applyWorkingSet(bool all) {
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

  static std::uint64_t hashStep(std::uint64_t h, std::uint64_t v) {
    h ^= v + 0x9e3779b97f4a7c15ULL + (h << 6) + (h >> 2);
    return h;
  }
  std::uint64_t workingSetHash() const {
    std::uint64_t h = 1469598103934665603ULL;
    for (int i = 0; i < N_; ++i)
      for (int j = 0; j < NU; ++j) h = hashStep(h, static_cast<std::uint64_t>(ws_u_[i][j] + 2));
    for (int i = 1; i <= N_; ++i)
      for (int k = 0; k < NSB; ++k) h = hashStep(h, static_cast<std::uint64_t>(ws_s_[i][k] + 2));
    return h;
  }

  // Costates of the current (converged) iterate and the stage-0 soft state.
  PAMPC_FLATTEN void finishMultipliers(const Data& qp) {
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

  // grad_x of stage i's cost (quadratic + true hinge penalty) at the current iterate.
  Vec<S, NX> stageStateGradient(const Data& qp, int i) const {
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

  // From inputs du_ alone: project into the bounds, re-simulate dx, and compute costates and
  // input multipliers from stationarity (used for non-converged exits).
  void completeFromInputs(const Data& qp, const Vec<S, NX>& dx0) {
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

  bool resultFinite() const {
    for (int i = 0; i <= N_; ++i)
      if (!dx_[i].allFinite() || !lam_[i].allFinite()) return false;
    for (int i = 0; i < N_; ++i)
      if (!du_[i].allFinite() || !mu_[i].allFinite()) return false;
    return true;
  }

  Status solveInternal(const Data& qp, const Vec<S, NX>& dx0) {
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

  // Interior point from scratch, then one active-set check with the identified working set
  // (exact answer when the identification is right, which the check proves).
  Status solveWithInteriorPoint(const Data& qp, const Vec<S, NX>& dx0) {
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

  void copyOut(Solution& sol) const {
    for (int i = 0; i <= N_; ++i) {
      sol.dx[i] = dx_[i];
      sol.lam[i] = lam_[i];
    }
    for (int i = 0; i < N_; ++i) {
      sol.du[i] = du_[i];
      sol.mu_u[i] = mu_[i];
    }
    sol.iterations = counters_.last_active_set_iterations + counters_.last_ipm_iterations;
  }

  int N_ = N_MAX;
  bool prepared_ = false;
  bool factor_valid_ = false;  // stage_/P_/p_ match ws_u_/ws_s_ and the prepared data

  std::int8_t ws_u_[N_MAX][NU];        // [N]   input working set (-1 lower, +1 upper, 0 free)
  std::int8_t ws_s_[N_MAX + 1][kNsb];  // [N+1] soft working set (-1 lower, +1 upper violated)
  std::int8_t prop_u_[N_MAX][NU];        // proposed next working set (see proposeWorkingSet)
  std::int8_t prop_s_[N_MAX + 1][kNsb];

  std::array<Stage, N_MAX> stage_;             // [N]   factors and gains
  std::array<Vec<S, NU>, N_MAX> fixed_value_;  // [N]   values of fixed inputs
  std::array<Mat<S, NX, NX>, N_MAX + 1> P_;    // [N+1] cost-to-go Hessian (P_0 unused)
  std::array<Vec<S, NX>, N_MAX + 1> p_;        // [N+1] cost-to-go gradient

  // Iterate (internal; copied to the caller only on a usable status).
  std::array<Vec<S, NX>, N_MAX + 1> dx_;
  std::array<Vec<S, NU>, N_MAX> du_;
  std::array<Vec<S, NX>, N_MAX + 1> lam_;
  std::array<Vec<S, NU>, N_MAX> mu_;
  std::array<Vec<S, NU>, N_MAX> mu_scale_;  // magnitude of the terms summed into mu_ (round-off)
  std::array<Vec<S, NU>, N_MAX> best_du_;

  Ipm ipm_;
  Counters counters_;
};

}  // namespace pampc
