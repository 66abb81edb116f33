// A small quadrotor OCP for the solver tests (independent of firmware/ocp/pampc_ocp.hpp):
// quadrotor dynamics of firmware/model, stage residuals on position, quaternion, velocity and
// input against per-node references, and an optional perception-like residual (the (y, z)
// components of the unit bearing to a point, in body frame), whose Jacobian comes from Eigen's
// forward-mode AutoDiff (fixed-size derivatives: no heap).
#pragma once

#include <array>
#include <cmath>

#include <unsupported/Eigen/AutoDiff>

#include "firmware/common/types.hpp"
#include "firmware/model/quadrotor_dynamics.hpp"
#include "firmware/model/quaternion.hpp"
#include "firmware/solver/dynamics_structure.hpp"

namespace pampc {
namespace test {

template <typename S, int N_MAX, DynamicsStructure kStructure = DynamicsStructure::kQuadrotor>
class TestQuadOcp {
 public:
  using Scalar = S;
  static constexpr int kNx = pampc::kNx;
  static constexpr int kNu = pampc::kNu;
  static constexpr int kNy = 16;   // p 3, q 4, v 3, u 4, bearing 2
  static constexpr int kNyN = 10;  // p, q, v
  static constexpr int kNsb = 3;   // velocity
  static constexpr int kNmax = N_MAX;
  static constexpr DynamicsStructure kDynamicsStructure = kStructure;

  using State = Vec<S, kNx>;
  using Input = Vec<S, kNu>;

  TestQuadOcp() {
    State x = State::Zero();
    x[sx::kQuat] = S(1);
    for (auto& r : x_ref_) r = x;
    for (auto& r : u_ref_) r = Input(S(9.81), S(0), S(0), S(0));
    w_stage_ << S(200), S(200), S(500), S(50), S(50), S(50), S(50), S(10), S(10), S(10), S(1),
        S(1), S(1), S(1), S(0), S(0);
    w_terminal_ = w_stage_.template head<kNyN>();
    poi_w_ = Vec3<S>(S(4), S(0), S(0));
  }

  // --- configuration used by the tests
  bool setHorizon(int nodes, S dt_s) {
    if (nodes < 1 || nodes > N_MAX || !(dt_s > S(0))) return false;
    n_ = nodes;
    dt_ = dt_s;
    return true;
  }
  void setSubsteps(int s) { substeps_ = s; }
  void setReference(int i, const State& x, const Input& u) {
    x_ref_[i] = x;
    if (i < N_MAX) u_ref_[i] = u;
  }
  void setAllReferences(const State& x, const Input& u) {
    for (int i = 0; i <= N_MAX; ++i) setReference(i, x, u);
  }
  void setPerceptionWeight(S w) { w_stage_[14] = w_stage_[15] = w; }
  void setPoi(const Vec3<S>& p) { poi_w_ = p; }
  void setVelocityBound(S v) { v_max_ = v; }
  void setThrustBounds(S lo, S hi) { c_min_ = lo; c_max_ = hi; }

  // --- the OCP contract (firmware/solver/ocp_concept.hpp)
  int horizonNodes() const { return n_; }
  S dt() const { return dt_; }
  int integratorSubsteps() const { return substeps_; }

  void dynamics(const State& x, const Input& u, State& xdot) const { model_.evaluate(x, u, xdot); }
  void dynamicsWithJacobians(const State& x, const Input& u, State& xdot, Mat<S, kNx, kNx>& fx,
                             Mat<S, kNx, kNu>& fu) const {
    model_.evaluateWithJacobians(x, u, xdot, fx, fu);
  }

  void stageResidual(int i, const State& x, const Input& u, Vec<S, kNy>& r,
                     Mat<S, kNy, kNx>& rx, Mat<S, kNy, kNu>& ru) const {
    r.setZero();
    rx.setZero();
    ru.setZero();
    r.template head<kNx>() = x - x_ref_[i];
    rx.template topLeftCorner<kNx, kNx>().setIdentity();
    r.template segment<kNu>(kNx) = u - u_ref_[i];
    ru.template block<kNu, kNu>(kNx, 0).setIdentity();
    if (w_stage_[14] != S(0)) bearing(x, r, rx);
  }
  void stageWeight(int, Vec<S, kNy>& w) const { w = w_stage_; }
  void terminalResidual(const State& x, Vec<S, kNyN>& r, Mat<S, kNyN, kNx>& rx) const {
    r = x - x_ref_[n_];
    rx.setIdentity();
  }
  void terminalWeight(Vec<S, kNyN>& w) const { w = w_terminal_; }
  void inputBounds(int, Input& lb, Input& ub) const {
    lb << c_min_, -S(6), -S(6), -S(2);
    ub << c_max_, S(6), S(6), S(2);
  }
  int softStateIndex(int k) const { return sx::kVel + k; }
  void softStateBounds(int, Vec<S, kNsb>& lb, Vec<S, kNsb>& ub) const {
    lb.setConstant(-v_max_);
    ub.setConstant(v_max_);
  }
  void softStatePenalty(Vec<S, kNsb>& rho) const { rho.setConstant(S(1000)); }
  void normaliseState(State& x) const {
    Vec4<S> q = x.template segment<4>(sx::kQuat);
    if (quat::normalise(q)) x.template segment<4>(sx::kQuat) = q;
  }
  bool isFinite() const { return poi_w_.allFinite() && std::isfinite(dt_); }

 private:
  // (y, z) of the unit bearing b = R(q)' (p_f - p) / |.| in body frame, with AutoDiff over x.
  void bearing(const State& x, Vec<S, kNy>& r, Mat<S, kNy, kNx>& rx) const {
    using Ad = Eigen::AutoDiffScalar<Eigen::Matrix<S, kNx, 1>>;
    Eigen::Matrix<Ad, kNx, 1> xa;
    for (int j = 0; j < kNx; ++j) xa[j] = Ad(x[j], kNx, j);
    const Ad qw = xa[3], qx = xa[4], qy = xa[5], qz = xa[6];
    const Ad dx = Ad(poi_w_[0]) - xa[0], dy = Ad(poi_w_[1]) - xa[1], dz = Ad(poi_w_[2]) - xa[2];
    // rows 1 and 2 of R(q)' = columns 1 and 2 of R(q)
    const Ad by = S(2) * (qx * qy - qw * qz) * dx + (S(1) - S(2) * (qx * qx + qz * qz)) * dy +
                  S(2) * (qy * qz + qw * qx) * dz;
    const Ad bz = S(2) * (qx * qz + qw * qy) * dx + S(2) * (qy * qz - qw * qx) * dy +
                  (S(1) - S(2) * (qx * qx + qy * qy)) * dz;
    const Ad n = sqrt(dx * dx + dy * dy + dz * dz + Ad(S(1e-2)));
    const Ad s0 = by / n, s1 = bz / n;
    r[14] = s0.value();
    r[15] = s1.value();
    rx.row(14) = s0.derivatives().transpose();
    rx.row(15) = s1.derivatives().transpose();
  }

  QuadrotorDynamics<S> model_;
  int n_ = N_MAX;
  S dt_ = S(0.1);
  int substeps_ = 1;
  std::array<State, N_MAX + 1> x_ref_;
  std::array<Input, N_MAX> u_ref_;
  Vec<S, kNy> w_stage_;
  Vec<S, kNyN> w_terminal_;
  Vec3<S> poi_w_;
  S v_max_ = S(6);
  S c_min_ = S(2), c_max_ = S(19.62);
};

}  // namespace test
}  // namespace pampc
