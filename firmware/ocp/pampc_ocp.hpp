// The PAMPC optimal control problem (paper Sec. IV) in the form firmware/solver/ocp_concept.hpp
// asks for: dynamics, Gauss-Newton residuals with diagonal weights, input bounds, soft velocity
// bounds. Nothing here allocates; every setter validates and keeps the old value on refusal.
//
// Stage residual r_i(x, u) (kNy = 13 + 7 K_MAX rows), referenced to NodeReference i:
//   rows 0-2    position p - p_ref                               weight Q_pos_xy, Q_pos_xy, Q_pos_z
//   rows 3-5    attitude (see below)                             weight Q_attitude (x3)
//   rows 6-8    velocity v - v_ref                               weight Q_velocity (x3)
//   rows 9+7k   point k: image position rows (3, normalised)     weight Q_perception * w_k * unit (x3)
//   rows 12+7k  point k: field of view (2, sine of the angle outside the image less its margin)
//                                                                weight Q_field_of_view (x2)
//   rows 14+7k  point k: image velocity rows (2, 1/s)            weight Q_perception_velocity * w_k * unit (x2)
//   rows 9+7K   input u - u_ref: thrust, wx, wy, wz              weight R_thrust, R_pitchroll x2, R_yaw
// The perception rows are model/perception_residual.hpp in the selected form (setPerceptionResidual):
// the bearing (default; its only minimum is the point on the optical axis in front) or the
// paper's image coordinates (third row 0). The field-of-view rows are zero inside the image
// (less PampcCamera::fov_margin_px) and grow outside: a soft constraint, not a preference.
// unit (setPerceptionWeightUnit): 1 for normalised weights (default); for weights per pixel,
// fx^2, fy^2, fx fy on the x, y and third position rows and fx^2, fy^2 on the velocity rows:
// the weighted rows are then pixels (near the axis b_x = u/fx to first order), while the rows
// themselves, their Jacobians and the solver's scaling stay normalised.
// Terminal residual r_N(x) (kNyN = 9): rows 0-8 as above (position, attitude, velocity), weight
// = stage state weight * terminal_state_scale.
// Perception rows of point k are computed only when active: perception enabled, k < count of the
// node's PoiSet and weight_k > 0; otherwise the rows, their Jacobians and their weights are 0.
// Perception references are 0 (image centre, at rest). Projection: model/camera_projection.hpp in
// normalised coordinates (fx = fy = 1); both residual forms are finite and bounded for any
// point, behind the camera included.
// Exponential scaling: state rows (and terminal) * exp(-state_cost_exponential * t_i), perception
// rows * exp(-perception_cost_exponential * t_i), t_i = i * dt; input rows are not scaled.
//
// Attitude residual (3 rows), chosen per node:
//   heading tracked (default):  r = 2 vec(q_ref^-1 (x) sigma q),  sigma = sign(q_ref . q) (+1 at 0)
//     = 2 sin(theta/2) * axis of the error rotation in the reference frame, ~ the rotation vector
//     for small errors. sigma is the hemisphere alignment: q and -q give the same residual. It is
//     linear in q (its Jacobian is a constant per node), smooth everywhere except at a 180 deg
//     error, where sigma switches (no 3-vector of SO(3) avoids that).
//   free heading (NodeReference::free_heading):  r = R(q) e_z - R(q_ref) e_z
//     the error of the body z axis (thrust direction) in world frame: only tilt is penalised, it
//     is invariant to a rotation of the vehicle about its own z axis (heading), quadratic in q
//     (so q and -q agree, no alignment needed) and smooth everywhere. For small errors its squared
//     norm equals the tilt part of the squared rotation vector, so Q_attitude means the same in
//     both modes. kNy stays the same in both modes.
#pragma once

#include <array>
#include <cmath>

#include "firmware/common/flatten.hpp"
#include "firmware/common/status.hpp"
#include "firmware/common/types.hpp"
#include "firmware/model/camera_projection.hpp"
#include "firmware/model/perception_residual.hpp"
#include "firmware/model/quadrotor_dynamics.hpp"
#include "firmware/model/quaternion.hpp"
#include "firmware/model/state_layout.hpp"
#include "firmware/ocp/pampc_problem_data.hpp"

namespace pampc {

// Result of a PampcOcp setter: converts to Status, but is not [[nodiscard]]: the controller
// validates parameters before setting them and may ignore it. setHorizon returns a plain Status.
struct OcpSetResult {
  Status status;
  constexpr operator Status() const { return status; }  // NOLINT: implicit on purpose
};

template <typename S, int N_MAX, int K_MAX = 1>
class PampcOcp {
  static_assert(N_MAX > 0 && K_MAX > 0, "PampcOcp needs N_MAX >= 1 and K_MAX >= 1");

 public:
  using Scalar = S;
  static constexpr int kNx = ::pampc::kNx;
  static constexpr int kNu = ::pampc::kNu;
  static constexpr int kNmax = N_MAX;
  static constexpr int kPoiMax = K_MAX;
  static constexpr int kNsb = 3;  // soft bounds on vx, vy, vz

  // residual layout (row indices)
  static constexpr int kRowPos = 0;
  static constexpr int kRowAtt = 3;
  static constexpr int kRowVel = 6;
  static constexpr int kRowPoi = 9;
  static constexpr int kPoiPositionRows = 3;
  static constexpr int kPoiFovRows = 2;
  static constexpr int kPoiPqRows = kPoiPositionRows + kPoiFovRows;  // rows on (p, q) only
  static constexpr int kPoiVelocityRows = 2;
  static constexpr int kRowsPerPoi = kPoiPqRows + kPoiVelocityRows;
  static constexpr int kRowInput = kRowPoi + kRowsPerPoi * K_MAX;
  static constexpr int kNy = kRowInput + kNu;
  static constexpr int kNyN = 9;
  static constexpr int rowPoiPosition(int k) { return kRowPoi + kRowsPerPoi * k; }
  static constexpr int rowPoiFov(int k) { return kRowPoi + kRowsPerPoi * k + kPoiPositionRows; }
  static constexpr int rowPoiVelocity(int k) { return kRowPoi + kRowsPerPoi * k + kPoiPqRows; }

  using State = Vec<S, kNx>;
  using Input = Vec<S, kNu>;
  using Poi = PoiSet<S, K_MAX>;

  PampcOcp() {
    NodeReference<S> hover;
    hover.x_ref.template segment<4>(sx::kQuat) = quat::identity<S>();
    hover.u_ref[su::kThrust] = dynamics_.gravity_m_s2;
    for (int i = 0; i <= N_MAX; ++i) storeReference(i, hover);
    for (Poi& p : pois_) clearPoi(p);
    (void)applyCamera(camera_params_);
    refreshAllWeights();
  }

  // ---- setters (validated; on refusal the previous value stays in force) ----

  // nodes in [1, N_MAX], dt_s > 0 and finite.
  Status setHorizon(int nodes, S dt_s) {
    if (!std::isfinite(dt_s)) return Status::kNonFiniteInput;
    if (nodes < 1 || nodes > N_MAX || !(dt_s > S(0))) return Status::kInvalidArgument;
    const int old_n = nodes_;
    const S old_dt = dt_s_;
    nodes_ = nodes;
    dt_s_ = dt_s;
    if (!refreshAllWeights()) {
      nodes_ = old_n;
      dt_s_ = old_dt;
      refreshAllWeights();
      return Status::kInvalidArgument;
    }
    return Status::kOk;
  }

  OcpSetResult setIntegratorSubsteps(int substeps) {
    if (substeps < 1 || substeps > 16) return {Status::kInvalidArgument};
    substeps_ = substeps;
    return {Status::kOk};
  }

  OcpSetResult setWeights(const PampcWeights<S>& w) {
    const S all[] = {w.Q_pos_xy, w.Q_pos_z, w.Q_attitude, w.Q_velocity, w.Q_perception,
                     w.Q_perception_velocity, w.R_thrust, w.R_pitchroll, w.R_yaw,
                     w.state_cost_exponential, w.perception_cost_exponential,
                     w.terminal_state_scale, w.Q_field_of_view};
    for (S v : all)
      if (!std::isfinite(v)) return {Status::kNonFiniteInput};
    const S non_negative[] = {w.Q_pos_xy, w.Q_pos_z, w.Q_attitude, w.Q_velocity,
                              w.Q_perception, w.Q_perception_velocity, w.R_thrust,
                              w.R_pitchroll, w.R_yaw, w.terminal_state_scale, w.Q_field_of_view};
    for (S v : non_negative)
      if (v < S(0)) return {Status::kInvalidArgument};
    const PampcWeights<S> old = weights_;
    weights_ = w;
    if (!refreshAllWeights()) {  // e.g. a strongly negative decay overflows exp()
      weights_ = old;
      refreshAllWeights();
      return {Status::kInvalidArgument};
    }
    return {Status::kOk};
  }

  OcpSetResult setBounds(const PampcBounds<S>& b) {
    const S all[] = {b.min_thrust, b.max_thrust, b.max_bodyrate_xy, b.max_bodyrate_z,
                     b.max_velocity, b.velocity_slack_weight};
    for (S v : all)
      if (!std::isfinite(v)) return {Status::kNonFiniteInput};
    if (b.min_thrust < S(0) || b.min_thrust > b.max_thrust || !(b.max_bodyrate_xy > S(0)) ||
        !(b.max_bodyrate_z > S(0)) || !(b.max_velocity > S(0)) ||
        !(b.velocity_slack_weight > S(0)))
      return {Status::kInvalidArgument};
    bounds_ = b;
    return {Status::kOk};
  }

  // q_B_C must be unit within 1e-3 (renormalised), fx, fy, min_depth_m > 0; the principal point
  // inside the image and the field-of-view margin smaller than its distance to every edge;
  // fov_reach_deg in (0, 90].
  OcpSetResult setCamera(const PampcCamera<S>& c) {
    const S image[] = {c.width_px, c.height_px, c.cx_px, c.cy_px, c.fov_margin_px, c.fov_band_px, c.fov_reach_deg};
    for (S v : image)
      if (!std::isfinite(v)) return {Status::kNonFiniteInput};
    if (!(c.fov_margin_px >= S(0)) || !(c.fov_band_px >= S(0))) return {Status::kInvalidArgument};
    if (!(c.fov_reach_deg > S(0)) || !(c.fov_reach_deg <= S(90))) return {Status::kInvalidArgument};
    if (!std::isfinite(c.fx) || !std::isfinite(c.fy)) return {Status::kNonFiniteInput};
    if (!(c.fx > S(0)) || !(c.fy > S(0))) return {Status::kInvalidArgument};
    return {applyCamera(c)};
  }

  // node in [0, N_MAX] (node N is the terminal reference). The attitude is renormalised.
  OcpSetResult setReference(int node, const NodeReference<S>& ref) {
    if (node < 0 || node > N_MAX) return {Status::kInvalidArgument};
    if (!ref.x_ref.allFinite() || !ref.u_ref.allFinite()) return {Status::kNonFiniteInput};
    if (!(ref.x_ref.template segment<4>(sx::kQuat).norm() > S(1e-3)))
      return {Status::kInvalidArgument};
    storeReference(node, ref);
    return {Status::kOk};
  }

  // node in [0, N_MAX - 1] (stage nodes only); count in [0, K_MAX]; weights >= 0.
  OcpSetResult setPoi(int node, const Poi& poi) {
    if (node < 0 || node >= N_MAX || poi.count < 0 || poi.count > K_MAX)
      return {Status::kInvalidArgument};
    for (int k = 0; k < poi.count; ++k) {
      if (!poi.position_w[k].allFinite() || !poi.velocity_w[k].allFinite() ||
          !std::isfinite(poi.weight[k]))
        return {Status::kNonFiniteInput};
      if (poi.weight[k] < S(0)) return {Status::kInvalidArgument};
    }
    Poi& p = pois_[node];
    clearPoi(p);
    p.count = poi.count;
    for (int k = 0; k < poi.count; ++k) {
      p.position_w[k] = poi.position_w[k];
      p.velocity_w[k] = poi.velocity_w[k];
      p.weight[k] = poi.weight[k];
    }
    refreshNodeWeight(node);
    return {Status::kOk};
  }

  OcpSetResult setPerceptionResidual(PerceptionResidualForm form) {
    if (form != PerceptionResidualForm::kBearing && form != PerceptionResidualForm::kImagePlane)
      return {Status::kInvalidArgument};
    residual_form_ = form;
    return {Status::kOk};
  }

  // Normalised (default) or per pixel: the unit of Q_perception and Q_perception_velocity
  // (pampc_problem_data.hpp). Refused (old unit kept) if the scaled weights overflow.
  OcpSetResult setPerceptionWeightUnit(PerceptionWeightUnit unit) {
    if (unit != PerceptionWeightUnit::kNormalised && unit != PerceptionWeightUnit::kPixel)
      return {Status::kInvalidArgument};
    const PerceptionWeightUnit old = weight_unit_;
    weight_unit_ = unit;
    if (!refreshAllWeights()) {
      weight_unit_ = old;
      refreshAllWeights();
      return {Status::kInvalidArgument};
    }
    return {Status::kOk};
  }

  OcpSetResult setPerceptionEnabled(bool enabled) {
    perception_enabled_ = enabled;
    refreshAllWeights();
    return {Status::kOk};
  }

  // ---- read access ----
  const PampcWeights<S>& weights() const { return weights_; }
  const PampcBounds<S>& bounds() const { return bounds_; }
  const PampcCamera<S>& camera() const { return camera_params_; }
  // the projection the residual uses (normalised coordinates, fx = fy = 1)
  const CameraModel<S>& cameraModel() const { return camera_; }
  bool perceptionEnabled() const { return perception_enabled_; }
  PerceptionResidualForm perceptionResidual() const { return residual_form_; }
  PerceptionWeightUnit perceptionWeightUnit() const { return weight_unit_; }
  const NodeReference<S>& reference(int node) const { return refs_[clampNode(node, N_MAX)]; }
  const Poi& poi(int node) const { return pois_[clampNode(node, N_MAX - 1)]; }
  const QuadrotorDynamics<S>& model() const { return dynamics_; }

  // The field-of-view rows hold a point in view; they do not bring one in (the bearing rows do:
  // perception_residual.hpp). Holds while a weighted point of node 0, seen from x, lies within
  // the rows' reach of the image; otherwise the rows are skipped at every node until the next
  // call. Call before prepare() (the controller does, from the shifted plan's first state).
  // Returns whether it holds. Without a call it holds (an OCP on its own sees every row).
  bool holdFieldOfViewFrom(const State& x) {
    fov_hold_ = false;
    if (!(weights_.Q_field_of_view > S(0))) return false;
    const Poi& poi = pois_[0];
    const Input u_any = Input::Zero();  // the position rows depend on neither u nor v
    for (int k = 0; k < K_MAX; ++k) {
      if (!(stage_w_[0][rowPoiFov(k)] > S(0))) continue;
      PerceptionRows<S> pr;
      perceptionRows(camera_, residual_form_, image_, x, u_any, poi.position_w[k], poi.velocity_w[k], pr, true);
      if (pr.fov_within_reach) fov_hold_ = true;
    }
    return fov_hold_;
  }
  bool fieldOfViewHeld() const { return fov_hold_; }

  // External acceleration of the model (world, m/s^2), constant over the horizon: the
  // disturbance observer's estimate. Takes effect at the next prepare(). kNonFiniteInput: kept.
  Status setExternalAcceleration(const Vec3<S>& a_ext_w_m_s2) {
    if (!a_ext_w_m_s2.allFinite()) return Status::kNonFiniteInput;
    dynamics_.external_accel_w_m_s2 = a_ext_w_m_s2;
    return Status::kOk;
  }

  // ---- ocp_concept.hpp ----
  int horizonNodes() const { return nodes_; }
  S dt() const { return dt_s_; }
  int integratorSubsteps() const { return substeps_; }

  void dynamics(const State& x, const Input& u, State& xdot) const { dynamics_.evaluate(x, u, xdot); }
  void dynamicsWithJacobians(const State& x, const Input& u, State& xdot, Mat<S, kNx, kNx>& dfdx,
                             Mat<S, kNx, kNu>& dfdu) const {
    dynamics_.evaluateWithJacobians(x, u, xdot, dfdx, dfdu);
  }

  // optional (rk4_integrator.hpp, kQuadrotor kernel): only the non-zero Jacobian blocks
  void dynamicsWithAttitudeJacobians(const State& x, const Input& u, State& xdot,
                                     Mat<S, 7, 4>& dqv_dq, Mat<S, 4, 3>& dq_dw,
                                     Vec<S, 3>& dv_dc) const {
    dynamics_.evaluateWithAttitudeJacobians(x, u, xdot, dqv_dq, dq_dw, dv_dc);
  }

  void stageResidual(int i, const State& x, const Input& u, Vec<S, kNy>& r,
                     Mat<S, kNy, kNx>& dr_dx, Mat<S, kNy, kNu>& dr_du) const {
    i = clampNode(i, N_MAX - 1);
    dr_dx.setZero();
    dr_du.setZero();
    stateRows(node_[i], x, r.template head<9>(), dr_dx.template topRows<9>());
    const Poi& poi = pois_[i];
    const Vec<S, kNy>& w = stage_w_[i];
    for (int k = 0; k < K_MAX; ++k) {
      const int row = rowPoiPosition(k);
      const int row_v = rowPoiVelocity(k);
      if (!poiActive(w, k)) {
        r.template segment<kRowsPerPoi>(row).setZero();
        continue;
      }
      PerceptionRows<S> pr;
      perceptionRows(camera_, residual_form_, image_, x, u, poi.position_w[k], poi.velocity_w[k], pr,
                     fieldOfViewWeighted());
      r.template segment<kPoiPqRows>(row) = pr.r_pq;
      r.template segment<2>(row_v) = pr.r_vel;
      dr_dx.template block<kPoiPqRows, 7>(row, 0) = pr.dpq;  // on neither v nor u
      dr_dx.template block<2, kNx>(row_v, 0) = pr.dvel_dx;
      dr_du.template block<2, 3>(row_v, su::kRate) = pr.dvel_dw;  // not on thrust
    }
    r.template segment<kNu>(kRowInput) = u - refs_[i].u_ref;
    dr_du.template block<kNu, kNu>(kRowInput, 0).setIdentity();
  }

  void stageWeight(int i, Vec<S, kNy>& w) const { w = stage_w_[clampNode(i, N_MAX - 1)]; }

  // Optional fast path of ocp_concept.hpp: the Gauss-Newton blocks of stage i,
  //   [Q S'; S R] = J' W J,  [q; r] = J' W r_i,  J = [dr_dx dr_du]  (r_i, W_i as above),
  // written directly from the structure of the residual instead of through the zero-padded
  // 17 x 14 Jacobian: position, velocity and input rows are unit rows (diagonal terms only),
  // the attitude rows touch only q, and only the perception rows are dense. Equal to J'WJ of
  // stageResidual/stageWeight up to rounding (tests/ocp checks it).
  PAMPC_FLATTEN void stageGaussNewton(int i, const State& x, const Input& u,
                                      Mat<S, kNx, kNx>& Q, Mat<S, kNu, kNx>& S_ux,
                                      Mat<S, kNu, kNu>& R, Vec<S, kNx>& q, Vec<S, kNu>& r) const {
    i = clampNode(i, N_MAX - 1);
    const Vec<S, kNy>& w = stage_w_[i];
    stateGaussNewton(node_[i], x, w.template head<9>(), Q, q);
    S_ux.setZero();
    R.setZero();
    r.setZero();
    const Poi& poi = pois_[i];
    for (int k = 0; k < K_MAX; ++k) {
      const int row = rowPoiPosition(k);
      const int row_v = rowPoiVelocity(k);
      if (!poiActive(w, k)) continue;
      PerceptionRows<S> pr;
      const bool fov = fieldOfViewWeighted();
      perceptionRows(camera_, residual_form_, image_, x, u, poi.position_w[k], poi.velocity_w[k], pr, fov);
      // Each block of rows as one low-rank update J' (W J) (one pass over Q), with J held
      // transposed so that its columns are contiguous and the products vectorise.
      const Vec2<S> wd = w.template segment<2>(row_v);  // image velocity rows: on x and w, not thrust
      if (pr.fov_active) {  // bearing + field of view near the border: rank 5 on (p, q)
        addPositionRows<kPoiPqRows>(pr.dpq, w.template segment<kPoiPqRows>(row), pr.r_pq, Q, q);
      } else {  // bearing only: rank 3 (the field-of-view rows and their Jacobian are zero)
        addPositionRows<kPoiPositionRows>(pr.dpq.template topRows<kPoiPositionRows>(),
                                          w.template segment<kPoiPositionRows>(row),
                                          pr.r_pq.template head<kPoiPositionRows>(), Q, q);
      }
      const Mat<S, kNx, 2> ax = pr.dvel_dx.transpose();  // [kNx x 2]
      const Mat<S, 3, 2> aw = pr.dvel_dw.transpose();    // [3 x 2]
      const Mat<S, kNx, 2> wax = ax * wd.asDiagonal();
      const Mat<S, 3, 2> waw = aw * wd.asDiagonal();
      Q.noalias() += ax * wax.transpose();
      q.noalias() += wax * pr.r_vel;
      S_ux.template bottomRows<3>().noalias() += waw * ax.transpose();
      R.template bottomRightCorner<3, 3>().noalias() += waw * aw.transpose();
      r.template tail<3>().noalias() += waw * pr.r_vel;
    }
    // J'(WJ) is symmetric only up to rounding: make it exact, as the generic path is.
    symmetrise(Q);
    symmetrise(R);
    const Vec<S, kNu> wu = w.template segment<kNu>(kRowInput);
    R.diagonal() += wu;
    r += wu.cwiseProduct(u - refs_[i].u_ref);
  }

  // The same for the terminal residual: Q = J' W_N J, q = J' W_N r_N.
  void terminalGaussNewton(const State& x, Mat<S, kNx, kNx>& Q, Vec<S, kNx>& q) const {
    stateGaussNewton(node_[nodes_], x, terminal_w_, Q, q);
    symmetrise(Q);
  }

  void terminalResidual(const State& x, Vec<S, kNyN>& r, Mat<S, kNyN, kNx>& dr_dx) const {
    dr_dx.setZero();
    stateRows(node_[nodes_], x, r.template head<9>(), dr_dx.template topRows<9>());
  }

  void terminalWeight(Vec<S, kNyN>& w) const { w = terminal_w_; }

  void inputBounds(int /*i*/, Vec<S, kNu>& lb, Vec<S, kNu>& ub) const {
    lb << bounds_.min_thrust, -bounds_.max_bodyrate_xy, -bounds_.max_bodyrate_xy,
        -bounds_.max_bodyrate_z;
    ub << bounds_.max_thrust, bounds_.max_bodyrate_xy, bounds_.max_bodyrate_xy,
        bounds_.max_bodyrate_z;
  }

  int softStateIndex(int k) const { return sx::kVel + k; }

  void softStateBounds(int /*i*/, Vec<S, kNsb>& lb, Vec<S, kNsb>& ub) const {
    ub.setConstant(bounds_.max_velocity);
    lb = -ub;
  }

  void softStatePenalty(Vec<S, kNsb>& rho) const { rho.setConstant(bounds_.velocity_slack_weight); }

  void normaliseState(State& x) const {
    Vec4<S> q = x.template segment<4>(sx::kQuat);
    if (quat::normalise(q)) x.template segment<4>(sx::kQuat) = q;
  }

  bool isFinite() const {
    if (!std::isfinite(dt_s_) || !terminal_w_.allFinite()) return false;
    for (int i = 0; i <= nodes_; ++i) {
      if (!refs_[i].x_ref.allFinite() || !refs_[i].u_ref.allFinite()) return false;
    }
    for (int i = 0; i < nodes_; ++i) {
      if (!stage_w_[i].allFinite()) return false;
      const Poi& p = pois_[i];
      for (int k = 0; k < K_MAX; ++k)
        if (!p.position_w[k].allFinite() || !p.velocity_w[k].allFinite()) return false;
    }
    return true;
  }

 private:
  // Per-node data derived from the reference once, at setReference().
  struct NodeData {
    Vec3<S> p_ref;
    Vec3<S> v_ref;
    Vec4<S> q_ref;          // unit
    Mat<S, 3, 4> att_jac;   // d 2 vec(q_ref^-1 (x) q) / d q (constant)
    Vec3<S> z_ref;          // R(q_ref) e_z
    bool free_heading;
  };

  static int clampNode(int i, int hi) { return i < 0 ? 0 : (i > hi ? hi : i); }

  // any row of point k weighted at this node (else its rows are skipped: zero)
  static bool poiActive(const Vec<S, kNy>& w, int k) {
    return w.template segment<kRowsPerPoi>(rowPoiPosition(k)).maxCoeff() > S(0);
  }

  static void clearPoi(Poi& p) {
    for (int k = 0; k < K_MAX; ++k) {
      p.position_w[k].setZero();
      p.velocity_w[k].setZero();
      p.weight[k] = S(0);
    }
    p.count = 0;
  }

  void storeReference(int node, const NodeReference<S>& ref) {
    refs_[node] = ref;
    Vec4<S> q = ref.x_ref.template segment<4>(sx::kQuat);
    q.normalize();
    refs_[node].x_ref.template segment<4>(sx::kQuat) = q;
    NodeData& n = node_[node];
    n.p_ref = ref.x_ref.template segment<3>(sx::kPos);
    n.v_ref = ref.x_ref.template segment<3>(sx::kVel);
    n.q_ref = q;
    // vec(conj(a) (x) b) = a_w b_v - b_w a_v - a_v x b_v
    const Vec3<S> av = q.template tail<3>();
    n.att_jac.col(0) = S(-2) * av;
    n.att_jac.template rightCols<3>() = S(2) * (q[0] * Mat3<S>::Identity() - skew(av));
    n.z_ref = quat::toRotationMatrix(q).col(2);
    n.free_heading = ref.free_heading;
  }

  // rows 0-8: position, attitude, velocity (and their x-Jacobian; dr/du of these rows is 0).
  template <class R, class J>
  static void stateRows(const NodeData& n, const State& x, R&& r, J&& dr_dx) {
    r.template segment<3>(kRowPos) = x.template segment<3>(sx::kPos) - n.p_ref;
    dr_dx.template block<3, 3>(kRowPos, sx::kPos).setIdentity();
    r.template segment<3>(kRowVel) = x.template segment<3>(sx::kVel) - n.v_ref;
    dr_dx.template block<3, 3>(kRowVel, sx::kVel).setIdentity();
    const Vec4<S> q = x.template segment<4>(sx::kQuat);
    if (!n.free_heading) {
      const S sigma = (n.q_ref.dot(q) < S(0)) ? S(-1) : S(1);
      r.template segment<3>(kRowAtt) = sigma * (n.att_jac * q);
      dr_dx.template block<3, 4>(kRowAtt, sx::kQuat) = sigma * n.att_jac;
    } else {
      const S qw = q[0], qx = q[1], qy = q[2], qz = q[3];
      r.template segment<3>(kRowAtt) =
          Vec3<S>(S(2) * (qw * qy + qx * qz), S(2) * (qy * qz - qw * qx),
                  S(1) - S(2) * (qx * qx + qy * qy)) - n.z_ref;
      Mat<S, 3, 4> j;
      j << S(2) * qy, S(2) * qz, S(2) * qw, S(2) * qx,
          S(-2) * qx, S(-2) * qw, S(2) * qz, S(2) * qy,
          S(0), S(-4) * qx, S(-4) * qy, S(0);
      dr_dx.template block<3, 4>(kRowAtt, sx::kQuat) = j;
    }
  }

  template <int M>
  static void symmetrise(Mat<S, M, M>& a) {
    for (int c = 0; c < M; ++c)
      for (int r = c + 1; r < M; ++r) {
        const S m = S(0.5) * (a(r, c) + a(c, r));
        a(r, c) = m;
        a(c, r) = m;
      }
  }

  // Gauss-Newton blocks of rows 0-8 (weights w9): overwrites Q and q. Position and velocity
  // rows are unit rows: weight on the diagonal; the attitude rows: J_att' W J_att on q.
  template <class W9>
  static void stateGaussNewton(const NodeData& n, const State& x, const W9& w9,
                               Mat<S, kNx, kNx>& Q, Vec<S, kNx>& q) {
    Vec<S, 9> r9;
    Mat<S, 9, kNx> j9 = Mat<S, 9, kNx>::Zero();
    stateRows(n, x, r9, j9);
    Q.setZero();
    q.setZero();
    for (int k = 0; k < 3; ++k) {
      Q(sx::kPos + k, sx::kPos + k) = w9[kRowPos + k];
      q[sx::kPos + k] = w9[kRowPos + k] * r9[kRowPos + k];
      Q(sx::kVel + k, sx::kVel + k) = w9[kRowVel + k];
      q[sx::kVel + k] = w9[kRowVel + k] * r9[kRowVel + k];
    }
    const Mat<S, 3, 4> ja = j9.template block<3, 4>(kRowAtt, sx::kQuat);
    const Mat<S, 3, 4> wja = w9.template segment<3>(kRowAtt).asDiagonal() * ja;
    Q.template block<4, 4>(sx::kQuat, sx::kQuat).noalias() = ja.transpose() * wja;
    q.template segment<4>(sx::kQuat).noalias() = wja.transpose() * r9.template segment<3>(kRowAtt);
  }

  // The field-of-view rows cost nothing when unweighted or not held: skip them (and their rank
  // update).
  bool fieldOfViewWeighted() const { return fov_hold_ && weights_.Q_field_of_view > S(0); }

  // Q(p, q) += A' W A, q(p, q) += A' W r for R rows A [R x 7] on (p, q) with weights w [R].
  template <int R, typename JacobianRows, typename Weights, typename Residual>
  static void addPositionRows(const JacobianRows& A, const Weights& w, const Residual& res,
                              Mat<S, kNx, kNx>& Q, Vec<S, kNx>& q) {
    const Mat<S, 7, R> a = A.transpose();  // [7 x R]: columns contiguous, products vectorise
    const Mat<S, 7, R> wa = a * w.asDiagonal();
    Q.template topLeftCorner<7, 7>().noalias() += a * wa.transpose();
    q.template head<7>().noalias() += wa * res;
  }

  Status applyCamera(const PampcCamera<S>& c) {
    CameraModel<S> cam;  // normalised image coordinates: fx = fy = 1
    Status st = cam.setExtrinsics(c.p_B_C, c.q_B_C);
    if (st != Status::kOk) return st;
    st = cam.setMinDepth(c.min_depth_m);
    if (st != Status::kOk) return st;
    const S tan_right = (c.width_px - c.cx_px - c.fov_margin_px) / c.fx;
    const S tan_left = (c.cx_px - c.fov_margin_px) / c.fx;
    const S tan_down = (c.height_px - c.cy_px - c.fov_margin_px) / c.fy;
    const S tan_up = (c.cy_px - c.fov_margin_px) / c.fy;
    if (!(tan_right > S(0)) || !(tan_left > S(0)) || !(tan_down > S(0)) || !(tan_up > S(0)))
      return Status::kInvalidArgument;  // the margin leaves no image, or cx / cy outside it
    ImageBounds<S> im = ImageBounds<S>::fromTangents(tan_right, tan_left, tan_down, tan_up);
    im.setReach(std::sin(c.fov_reach_deg * S(3.14159265358979323846 / 180.0)));
    if (c.fov_band_px > S(0)) {
      const S band_right = tan_right - c.fov_band_px / c.fx, band_left = tan_left - c.fov_band_px / c.fx;
      const S band_down = tan_down - c.fov_band_px / c.fy, band_up = tan_up - c.fov_band_px / c.fy;
      if (!(band_right > S(0)) || !(band_left > S(0)) || !(band_down > S(0)) || !(band_up > S(0)))
        return Status::kInvalidArgument;  // margin + band leave no image
      im.setBand(band_right, band_left, band_down, band_up);
    }
    const PampcCamera<S> old = camera_params_;
    camera_params_ = c;
    camera_params_.q_B_C = cam.q_B_C();
    if (!refreshAllWeights()) {  // weights per pixel scale with fx, fy: they may overflow
      camera_params_ = old;
      refreshAllWeights();
      return Status::kInvalidArgument;
    }
    image_ = im;
    camera_ = cam;
    return Status::kOk;
  }

  // The unit (header): normalised rows weighted as pixels when the weights are per pixel.
  void perceptionUnit(Vec3<S>& pos_unit, Vec2<S>& vel_unit) const {
    pos_unit.setOnes();
    vel_unit.setOnes();
    if (weight_unit_ != PerceptionWeightUnit::kPixel) return;
    const S fx = camera_params_.fx, fy = camera_params_.fy;
    pos_unit << fx * fx, fy * fy, fx * fy;
    vel_unit << fx * fx, fy * fy;
  }

  // Diagonal weights of one stage node (uses the cached decay factors); false if not finite.
  bool refreshNodeWeight(int i) {
    const PampcWeights<S>& q = weights_;
    const S ks = state_decay_[i];
    const S kp = perception_decay_[i];
    Vec<S, kNy>& w = stage_w_[i];
    w.template head<9>() << q.Q_pos_xy, q.Q_pos_xy, q.Q_pos_z, q.Q_attitude, q.Q_attitude,
        q.Q_attitude, q.Q_velocity, q.Q_velocity, q.Q_velocity;
    w.template head<9>() *= ks;
    const Poi& p = pois_[i];
    Vec3<S> pos_unit;
    Vec2<S> vel_unit;
    perceptionUnit(pos_unit, vel_unit);
    for (int k = 0; k < K_MAX; ++k) {
      const bool active = perception_enabled_ && k < p.count;
      const S wk = active ? p.weight[k] * kp : S(0);
      w.template segment<kPoiPositionRows>(rowPoiPosition(k)) = (q.Q_perception * wk) * pos_unit;
      // a constraint, not a preference: neither the point's weight nor the decay scales it
      w.template segment<kPoiFovRows>(rowPoiFov(k))
          .setConstant(active && p.weight[k] > S(0) ? q.Q_field_of_view : S(0));
      w.template segment<kPoiVelocityRows>(rowPoiVelocity(k)) = (q.Q_perception_velocity * wk) * vel_unit;
    }
    w.template segment<kNu>(kRowInput) << q.R_thrust, q.R_pitchroll, q.R_pitchroll, q.R_yaw;
    return w.allFinite();
  }

  bool refreshAllWeights() {
    bool ok = true;
    for (int i = 0; i < N_MAX; ++i) {
      const S t = S(i) * dt_s_;
      state_decay_[i] = std::exp(-weights_.state_cost_exponential * t);
      perception_decay_[i] = std::exp(-weights_.perception_cost_exponential * t);
    }
    for (int i = 0; i < N_MAX; ++i) ok = refreshNodeWeight(i) && ok;
    // the perception weights in their unit, whether or not a node has a point now
    Vec3<S> pos_unit;
    Vec2<S> vel_unit;
    perceptionUnit(pos_unit, vel_unit);
    ok = ok && (weights_.Q_perception * pos_unit).allFinite() &&
         (weights_.Q_perception_velocity * vel_unit).allFinite();
    const PampcWeights<S>& q = weights_;
    const S kt = q.terminal_state_scale *
                 std::exp(-q.state_cost_exponential * S(nodes_) * dt_s_);
    terminal_w_ << q.Q_pos_xy, q.Q_pos_xy, q.Q_pos_z, q.Q_attitude, q.Q_attitude, q.Q_attitude,
        q.Q_velocity, q.Q_velocity, q.Q_velocity;
    terminal_w_ *= kt;
    return ok && terminal_w_.allFinite();
  }

  QuadrotorDynamics<S> dynamics_;
  PampcWeights<S> weights_;
  PampcBounds<S> bounds_;
  PampcCamera<S> camera_params_;
  CameraModel<S> camera_;
  ImageBounds<S> image_;  // the image less its margin, normalised (from camera_params_)
  int nodes_ = (N_MAX < 20 ? N_MAX : 20);
  S dt_s_ = S(0.1);
  int substeps_ = 1;
  bool perception_enabled_ = true;
  bool fov_hold_ = true;  // holdFieldOfViewFrom()
  PerceptionResidualForm residual_form_ = PerceptionResidualForm::kBearing;
  PerceptionWeightUnit weight_unit_ = PerceptionWeightUnit::kNormalised;
  std::array<NodeReference<S>, N_MAX + 1> refs_;  // [N_MAX + 1] as set (attitude renormalised)
  std::array<NodeData, N_MAX + 1> node_;          // [N_MAX + 1] derived from refs_
  std::array<Poi, N_MAX> pois_;                   // [N_MAX] stage nodes only
  std::array<Vec<S, kNy>, N_MAX> stage_w_;        // [N_MAX] diagonal stage weights
  std::array<S, N_MAX> state_decay_;              // [N_MAX] exp(-state_cost_exponential t_i)
  std::array<S, N_MAX> perception_decay_;         // [N_MAX] exp(-perception_cost_exponential t_i)
  Vec<S, kNyN> terminal_w_;
};

}  // namespace pampc
