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

  Status prepareImpl(const Data& qp, bool check_matrices);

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
  static bool quadrotorPatternOfA(const Mat<S, NX, NX>& A);

  // check_matrices false: the caller vouches for A, B, b, Q, S, R, q, r (prepareCheckedData).
  Status validate(const Data& qp, bool check_matrices) const;

  // Drop working-set entries that the data cannot support (infinite bound) and the stage-0
  // soft entries (dx_0 is given: its penalty is a constant of the QP).
  void sanitiseWorkingSet(const Data& qp);

  // Soft-penalty diagonal and gradient terms of node i for the current working set.
  void softTerms(const Data& qp, int i, Vec<S, NX>& dQ, Vec<S, NX>& qmod) const;

  // Backward pass from node `from` (N: terminal included) down to stage 0.
  Status factoriseFrom(const Data& qp, int from);

  // Forward rollout of the current factorisation; mu on fixed rows.
  PAMPC_FLATTEN void rollout(const Data& qp, const Vec<S, NX>& dx0);

  // Proposed working set from the current primal/dual iterate (into prop_*; not applied).
  // Returns the number of proposed changes and measures how far the iterate is from optimal.
  // Tolerances are relative: bounds to (1 + |bound|), multipliers to the magnitude of the
  // terms they are summed from, so that round-off cannot flip an entry back and forth.
  PAMPC_FLATTEN int proposeWorkingSet(const Data& qp, S& violation);

  // Applies all proposed changes (block exchange) or only the first one in the fixed order
  // node 0..N (Murty's least-index rule: guarantees termination of block principal pivoting
  // on strictly convex problems, Judice & Pires 1994). Returns the highest changed node.
  int applyWorkingSet(bool all);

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
  PAMPC_FLATTEN void finishMultipliers(const Data& qp);

  // grad_x of stage i's cost (quadratic + true hinge penalty) at the current iterate.
  Vec<S, NX> stageStateGradient(const Data& qp, int i) const;

  // From inputs du_ alone: project into the bounds, re-simulate dx, and compute costates and
  // input multipliers from stationarity (used for non-converged exits).
  void completeFromInputs(const Data& qp, const Vec<S, NX>& dx0);

  bool resultFinite() const;

  Status solveInternal(const Data& qp, const Vec<S, NX>& dx0);

  // Interior point from scratch, then one active-set check with the identified working set
  // (exact answer when the identification is right, which the check proves).
  Status solveWithInteriorPoint(const Data& qp, const Vec<S, NX>& dx0);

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
