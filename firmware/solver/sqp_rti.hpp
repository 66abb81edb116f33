// Gauss-Newton SQP with the real-time iteration (RTI) scheme, multiple shooting.
//
// One control tick:   feedback(x_hat)  -> command = input(0)
//                     shift()           (warm start for the next tick)
//                     prepare()         (integrate, linearise, QP prepare: no x_hat needed)
//
// prepare() builds the QP of firmware/solver/ocp_qp.hpp around the current trajectories
// (x_i, u_i): A_i, B_i from the RK4 sensitivities, defects b_i = F(x_i, u_i) - x_{i+1},
// Gauss-Newton Hessian J'WJ and gradient J'Wr of the residuals, input bounds and soft state
// bounds shifted to steps; then qp.prepare(). feedback() embeds dx0 = x_hat - x_0, solves the
// QP and applies the full step (x, u) += (dx, du).
//
// Quaternion norm: the NLP's map F is the plain RK4 map, which does not keep |q| = 1 exactly
// (about 1e-5 per 0.1 s step at 6 rad/s). The nodes are not projected after a step: projection
// and dynamics would disagree and the iteration could not converge below that drift. Only the
// initial state is normalised and the nodes follow F, so solveToConvergence reaches the NLP's
// KKT point (the one Ipopt finds). x_0 is re-anchored to the estimate every tick, so the drift
// stays bounded.
//
// Failure semantics: the step is written into a second buffer and becomes the active one only
// when it is finite, so after any failure the previous valid trajectories stay readable through
// state()/input(); the next QP then starts cold (resetWorkingSet()).
//
// Memory: everything is a fixed-size member sized by Ocp::kNmax; no heap. The object is large
// (hundreds of kB at N_max = 80): make it static or a member of a static object.
#pragma once

#include <array>
#include <cmath>
#include <utility>

#include "firmware/common/status.hpp"
#include "firmware/common/types.hpp"
#include "firmware/solver/gauss_newton.hpp"
#include "firmware/solver/ocp_concept.hpp"
#include "firmware/solver/ocp_qp.hpp"
#include "firmware/solver/qp_riccati_stage.hpp"
#include "firmware/solver/rk4_integrator.hpp"

#include "firmware/solver/riccati_qp_instances.hpp"  // riccati_qp.hpp + its extern instances

namespace pampc {

static_assert(qp_detail::QuadrotorLayout::kNx == kNx && qp_detail::QuadrotorLayout::kNu == kNu &&
                  qp_detail::QuadrotorLayout::kPos == sx::kPos &&
                  qp_detail::QuadrotorLayout::kQuat == sx::kQuat &&
                  qp_detail::QuadrotorLayout::kVel == sx::kVel,
              "the QP's quadrotor pattern must use the model's state layout");

// The default QP: the structured Riccati solver. Sizes other than the library's (20, 40, 80
// nodes) need firmware/solver/riccati_qp_impl.hpp in the translation unit that uses them.
template <class Ocp>
using DefaultQpFor = RiccatiQpSolver<typename Ocp::Scalar, Ocp::kNx, Ocp::kNu, Ocp::kNsb, Ocp::kNmax>;

template <class Ocp, class Qp = DefaultQpFor<Ocp>>
class SqpRti {
  static_assert(OcpDimensionsAreValid<Ocp>::value, "invalid OCP dimensions");

 public:
  using S = typename Ocp::Scalar;
  static constexpr int NX = Ocp::kNx;
  static constexpr int NU = Ocp::kNu;
  static constexpr int NY = Ocp::kNy;
  static constexpr int NYN = Ocp::kNyN;
  static constexpr int NSB = Ocp::kNsb;
  static constexpr int NMAX = Ocp::kNmax;
  static constexpr int NSB1 = NSB > 0 ? NSB : 1;
  using State = Vec<S, NX>;
  using Input = Vec<S, NU>;
  using QpData = OcpQpData<S, NX, NU, NSB, NMAX>;
  using QpSolution = OcpQpSolution<S, NX, NU, NMAX>;
  using Integrator = Rk4Integrator<Ocp>;

  // Forward simulation of a constant (hover) input from x0; the QP starts cold.
  Status initialise(const Ocp& ocp, const State& x0, const Input& u_hover);

  // Linearisation around the current trajectories and the QP's preparation phase.
  Status prepare(const Ocp& ocp);

  // The linearisation part of prepare() alone (builds qpData(); the QP is not prepared).
  Status linearise(const Ocp& ocp);

  // Solves the prepared QP for dx0 = x_hat - x_0 and applies the full step.
  Status feedback(const Ocp& ocp, const State& x_hat);

  // Drops node 0 and appends a node by simulating the last input; shifts the QP working set.
  void shift(const Ocp& ocp);

  // Moves the trajectories by fraction (in (0, 1)) of a node interval, for a tick period that is
  // not a whole number of nodes: x_i <- x_i + f (x_{i+1} - x_i) and, for the zero-order-hold
  // inputs, u_i <- (1 - f) u_i + f u_{i+1} (the constant closest to the shifted input over the
  // interval); the last node is extrapolated along the last interval, the last input held. The
  // QP working set stays (the same nodes still hold the same bounds, mostly). Outside (0, 1),
  // or not initialised: nothing. The interpolated quaternions are not renormalised (|q| falls
  // by O(theta^2) of the attitude change over a node): as after a step, the nodes follow the
  // NLP's map and only node 0 is re-anchored to the normalised estimate (header comment).
  void shiftByFraction(S fraction);

  // Full SQP: prepare/feedback with the same x_hat until the step's max-norm is below tol.
  Status solveToConvergence(const Ocp& ocp, const State& x_hat, int max_iterations, S tol);

  const State& state(int i) const { return traj_[active_].x[i]; }
  const Input& input(int i) const { return traj_[active_].u[i]; }
  int horizonNodes() const { return n_; }
  bool isInitialised() const { return initialised_; }
  // The layer that decided the status the last initialise / prepare / linearise / feedback /
  // solveToConvergence returned (kQp: the QP's own status, kMaxIterations being its cap; kSqp:
  // this iteration's checks or its cap; kOcp: the problem data were not finite).
  StatusLayer lastStatusLayer() const { return status_layer_; }
  int lastQpIterations() const { return qp_iterations_; }
  int lastSqpIterations() const { return sqp_iterations_; }
  const QpData& qpData() const { return qp_data_; }
  const QpSolution& qpSolution() const { return sol_; }
  Qp& qp() { return qp_; }
  const Qp& qp() const { return qp_; }

 private:
  struct Traj {
    std::array<State, NMAX + 1> x;  // [N+1] shooting nodes
    std::array<Input, NMAX> u;      // [N]   piecewise-constant inputs
  };

  // Records where a status was decided (lastStatusLayer) and returns it.
  Status from(StatusLayer layer, Status s) {
    status_layer_ = layer;
    return s;
  }
  // The same for linearise / prepare, whose status feedback reports while nothing is prepared.
  Status preparedFrom(StatusLayer layer, Status s) {
    prepare_layer_ = layer;
    prepare_status_ = s;
    return from(layer, s);
  }

  static bool trajectoryFinite(const Traj& t, int n) {
    S acc = S(0);
    for (int i = 0; i <= n; ++i) acc += t.x[i].sum();
    for (int i = 0; i < n; ++i) acc += t.u[i].sum();
    return std::isfinite(acc);
  }

  // Gauss-Newton blocks of stage i into qp_data_: the OCP's direct stageGaussNewton when it
  // has one (PampcOcp; OcpFormsStageGaussNewton, ocp_concept.hpp), else J'WJ accumulated from
  // stageResidual / stageWeight. The terminal blocks likewise.
  void stageGaussNewton(const Ocp& ocp, int i, const State& x, const Input& u) {
    if constexpr (OcpFormsStageGaussNewton<Ocp>::value) {
      ocp.stageGaussNewton(i, x, u, qp_data_.Q[i], qp_data_.S_ux[i], qp_data_.R[i],
                           qp_data_.q[i], qp_data_.r[i]);
    } else {
      Vec<S, NY> r, w;
      Mat<S, NY, NX> rx;
      Mat<S, NY, NU> ru;
      ocp.stageResidual(i, x, u, r, rx, ru);
      ocp.stageWeight(i, w);
      gn_.reset();
      gn_.addResidual(r, rx, &ru, w);
      gn_.finish();
      qp_data_.Q[i] = gn_.H.template topLeftCorner<NX, NX>();
      qp_data_.S_ux[i] = gn_.H.template bottomLeftCorner<NU, NX>();
      qp_data_.R[i] = gn_.H.template bottomRightCorner<NU, NU>();
      qp_data_.q[i] = gn_.g.template head<NX>();
      qp_data_.r[i] = gn_.g.template tail<NU>();
    }
  }
  void terminalGaussNewton(const Ocp& ocp, const State& x) {
    if constexpr (OcpFormsTerminalGaussNewton<Ocp>::value) {
      ocp.terminalGaussNewton(x, qp_data_.Q[n_], qp_data_.q[n_]);
    } else {
      Vec<S, NYN> rn, wn;
      Mat<S, NYN, NX> rnx;
      ocp.terminalResidual(x, rn, rnx);
      ocp.terminalWeight(wn);
      gn_.reset();
      gn_.addResidual(rn, rnx, static_cast<const Mat<S, NYN, NU>*>(nullptr), wn);
      gn_.finish();
      qp_data_.Q[n_] = gn_.H.template topLeftCorner<NX, NX>();
      qp_data_.q[n_] = gn_.g.template head<NX>();
    }
  }

  // linearise() has checked every matrix and vector of qp_data_ for finiteness (its running
  // sum `check`): a QP that offers it (QpTakesCheckedData, ocp_qp.hpp) skips its own second pass
  // over them.
  Status prepareQp() {
    if constexpr (QpTakesCheckedData<Qp, QpData>::value) {
      return qp_.prepareCheckedData(qp_data_);
    } else {
      return qp_.prepare(qp_data_);
    }
  }

  // Accepts a changed runtime horizon: a longer one is filled by simulating the last input.
  Status adoptHorizon(const Ocp& ocp) {
    const int n = ocp.horizonNodes();
    if (n < 1 || n > NMAX || !(ocp.dt() > S(0)) || ocp.integratorSubsteps() < 1)
      return Status::kInvalidArgument;
    if (n == n_) return Status::kOk;
    Traj& t = traj_[active_];
    for (int i = n_; i < n; ++i) {
      t.u[i] = t.u[n_ - 1];
      Integrator::simulate(ocp, t.x[i], t.u[i], t.x[i + 1]);
    }
    n_ = n;
    qp_.resetWorkingSet();
    return trajectoryFinite(t, n) ? Status::kOk : Status::kNonFiniteResult;
  }

  void softPenalty(const Ocp& ocp) {
    if constexpr (NSB > 0) {
      Vec<S, NSB> rho;
      ocp.softStatePenalty(rho);
      qp_data_.soft_rho = rho;
    } else {
      (void)ocp;
      qp_data_.soft_rho.setOnes();
    }
  }

  void softBounds(const Ocp& ocp, int i, const State& x, Vec<S, NSB1>& lb, Vec<S, NSB1>& ub) {
    if constexpr (NSB > 0) {
      Vec<S, NSB> l, u;
      ocp.softStateBounds(i, l, u);
      for (int k = 0; k < NSB; ++k) {
        const S xk = x[qp_data_.soft_index[k]];
        lb[k] = l[k] - xk;
        ub[k] = u[k] - xk;
      }
      qp_data_.xs_lb[i] = lb;
      qp_data_.xs_ub[i] = ub;
    } else {
      (void)ocp;
      (void)i;
      (void)x;
      (void)lb;
      (void)ub;
    }
  }

  std::array<Traj, 2> traj_;  // active and candidate trajectories
  int active_ = 0;
  int n_ = 0;
  bool initialised_ = false;
  bool prepared_ = false;
  Status prepare_status_ = Status::kNotInitialised;
  StatusLayer prepare_layer_ = StatusLayer::kSqp;  // the layer of prepare_status_
  StatusLayer status_layer_ = StatusLayer::kNone;
  S step_norm_ = S(0);
  int qp_iterations_ = 0;
  int sqp_iterations_ = 0;
  GaussNewtonStage<S, NX, NU> gn_;
  QpData qp_data_;
  QpSolution sol_;
  Qp qp_;
};

// The phases are defined outside the class, and so are not inline: for the sizes compiled
// once (sqp_rti_instances.hpp, extern) a translation unit that uses them does not instantiate
// and optimise the solver again, it calls the firmware library's copy. (Defined in the class,
// they would be implicitly inline, and an optimising compiler instantiates inline members of an
// extern template anyway, to inline them: every test and tool re-compiled the flattened
// kernels.)
template <class Ocp, class Qp>
Status SqpRti<Ocp, Qp>::initialise(const Ocp& ocp, const State& x0, const Input& u_hover) {
  initialised_ = false;
  prepared_ = false;
  const int n = ocp.horizonNodes();
  if (n < 1 || n > NMAX || !(ocp.dt() > S(0)) || ocp.integratorSubsteps() < 1)
    return from(StatusLayer::kOcp, Status::kInvalidArgument);
  if (!ocp.isFinite()) return from(StatusLayer::kOcp, Status::kNonFiniteInput);
  if (!x0.allFinite() || !u_hover.allFinite()) return from(StatusLayer::kSqp, Status::kNonFiniteInput);
  Traj& t = traj_[active_];
  t.x[0] = x0;
  ocp.normaliseState(t.x[0]);
  for (int i = 0; i < n; ++i) {
    t.u[i] = u_hover;
    Integrator::simulate(ocp, t.x[i], t.u[i], t.x[i + 1]);
  }
  if (!trajectoryFinite(t, n)) return from(StatusLayer::kSqp, Status::kNonFiniteResult);
  n_ = n;
  qp_.resetWorkingSet();
  initialised_ = true;
  return from(StatusLayer::kSqp, Status::kOk);
}

template <class Ocp, class Qp>
Status SqpRti<Ocp, Qp>::prepare(const Ocp& ocp) {
  const Status ls = linearise(ocp);
  if (ls != Status::kOk) return ls;
  const Status qs = prepareQp();
  if (!isUsable(qs)) {
    qp_.resetWorkingSet();
    return preparedFrom(StatusLayer::kQp, qs);
  }
  prepared_ = true;
  return preparedFrom(StatusLayer::kQp, Status::kOk);
}

template <class Ocp, class Qp>
Status SqpRti<Ocp, Qp>::linearise(const Ocp& ocp) {
  prepared_ = false;
  if (!initialised_) return preparedFrom(StatusLayer::kSqp, Status::kNotInitialised);
  if (!ocp.isFinite()) return preparedFrom(StatusLayer::kOcp, Status::kNonFiniteInput);
  const Status hs = adoptHorizon(ocp);
  // a horizon the OCP holds but this solver cannot (as initialise() says) is the OCP's; a
  // non-finite simulation of the appended nodes is this iteration's
  if (hs != Status::kOk)
    return preparedFrom(hs == Status::kInvalidArgument ? StatusLayer::kOcp : StatusLayer::kSqp, hs);
  const Traj& t = traj_[active_];
  const int n = n_;
  qp_data_.horizon_nodes = n;
  qp_data_.dynamics_structure = DynamicsStructureOf<Ocp>::value;  // the integrator's A pattern

  Vec<S, NSB1> slb, sub;
  Input lb, ub;
  State x_next;
  S check = S(0);  // NaN/Inf anywhere in the data propagates into this sum
  for (int k = 0; k < NSB; ++k) qp_data_.soft_index[k] = ocp.softStateIndex(k);
  softPenalty(ocp);

  for (int i = 0; i < n; ++i) {
    Integrator::simulateWithSensitivities(ocp, t.x[i], t.u[i], x_next, qp_data_.A[i],
                                          qp_data_.B[i]);
    qp_data_.b[i] = x_next - t.x[i + 1];

    stageGaussNewton(ocp, i, t.x[i], t.u[i]);

    ocp.inputBounds(i, lb, ub);
    qp_data_.du_lb[i] = lb - t.u[i];
    qp_data_.du_ub[i] = ub - t.u[i];
    softBounds(ocp, i, t.x[i], slb, sub);

    // A NaN or Inf in a residual Jacobian reaches the diagonal of J'WJ (w_k J_kj^2), and
    // |off-diagonal| <= sqrt(product of diagonals): the diagonals and gradients suffice.
    check += qp_data_.b[i].sum() + qp_data_.A[i].sum() + qp_data_.B[i].sum() +
             qp_data_.q[i].sum() + qp_data_.r[i].sum() + qp_data_.Q[i].diagonal().sum() +
             qp_data_.R[i].diagonal().sum();
  }
  terminalGaussNewton(ocp, t.x[n]);
  softBounds(ocp, n, t.x[n], slb, sub);
  check += qp_data_.q[n].sum() + qp_data_.Q[n].diagonal().sum();
  if (!std::isfinite(check)) {
    qp_.resetWorkingSet();
    return preparedFrom(StatusLayer::kSqp, Status::kNonFiniteResult);
  }
  return preparedFrom(StatusLayer::kSqp, Status::kOk);
}

template <class Ocp, class Qp>
Status SqpRti<Ocp, Qp>::feedback(const Ocp& /*ocp: the step needs only the prepared QP*/, const State& x_hat) {
  if (!initialised_) return from(StatusLayer::kSqp, Status::kNotInitialised);
  if (!x_hat.allFinite()) return from(StatusLayer::kSqp, Status::kNonFiniteInput);  // prepared QP stays valid
  if (!prepared_) {
    return isUsable(prepare_status_) ? from(StatusLayer::kSqp, Status::kNotInitialised)
                                     : from(prepare_layer_, prepare_status_);
  }
  const Traj& t = traj_[active_];
  const State dx0 = x_hat - t.x[0];
  const Status qs = qp_.solve(qp_data_, dx0, sol_);
  qp_iterations_ = sol_.iterations;
  if (!isUsable(qs)) {
    qp_.resetWorkingSet();
    return from(StatusLayer::kQp, qs);
  }
  Traj& c = traj_[1 - active_];
  const int n = n_;
  S check = S(0), step = S(0);
  for (int i = 0; i <= n; ++i) {
    c.x[i] = t.x[i] + sol_.dx[i];
    check += c.x[i].sum();
    step = std::max(step, sol_.dx[i].cwiseAbs().maxCoeff());
  }
  for (int i = 0; i < n; ++i) {
    c.u[i] = t.u[i] + sol_.du[i];
    check += c.u[i].sum();
    step = std::max(step, sol_.du[i].cwiseAbs().maxCoeff());
  }
  if (!std::isfinite(check) || !std::isfinite(step)) {
    qp_.resetWorkingSet();
    return from(StatusLayer::kSqp, Status::kNonFiniteResult);
  }
  active_ = 1 - active_;
  prepared_ = false;  // the linearisation belongs to the old trajectories
  step_norm_ = step;
  return from(StatusLayer::kQp, qs);
}

template <class Ocp, class Qp>
void SqpRti<Ocp, Qp>::shift(const Ocp& ocp) {
  if (!initialised_) return;
  Traj& t = traj_[active_];
  const int n = n_;
  for (int i = 0; i < n; ++i) t.x[i] = t.x[i + 1];
  for (int i = 0; i + 1 < n; ++i) t.u[i] = t.u[i + 1];
  State x_next;
  Integrator::simulate(ocp, t.x[n - 1], t.u[n - 1], x_next);
  if (x_next.allFinite()) t.x[n] = x_next;  // else keep the old end node (still finite)
  prepared_ = false;
  qp_.shiftWorkingSet();
}

template <class Ocp, class Qp>
void SqpRti<Ocp, Qp>::shiftByFraction(S fraction) {
  if (!initialised_ || !(fraction > S(0)) || !(fraction < S(1))) return;
  Traj& t = traj_[active_];
  const int n = n_;
  const State last_step = t.x[n] - t.x[n - 1];
  for (int i = 0; i < n; ++i) t.x[i] += fraction * (t.x[i + 1] - t.x[i]);
  t.x[n] += fraction * last_step;
  for (int i = 0; i + 1 < n; ++i) t.u[i] += fraction * (t.u[i + 1] - t.u[i]);
  prepared_ = false;
}

template <class Ocp, class Qp>
Status SqpRti<Ocp, Qp>::solveToConvergence(const Ocp& ocp, const State& x_hat, int max_iterations, S tol) {
  if (!x_hat.allFinite()) return from(StatusLayer::kSqp, Status::kNonFiniteInput);
  for (int it = 0; it < max_iterations; ++it) {
    const Status ps = prepare(ocp);
    if (!isUsable(ps)) return ps;
    const Status fs = feedback(ocp, x_hat);
    sqp_iterations_ = it + 1;
    if (!isUsable(fs)) return fs;
    if (step_norm_ < tol && fs == Status::kOk) return from(StatusLayer::kSqp, Status::kOk);
  }
  return from(StatusLayer::kSqp, Status::kMaxIterations);
}

}  // namespace pampc
