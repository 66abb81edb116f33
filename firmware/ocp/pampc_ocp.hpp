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
#include "firmware/model/dynamics_structure_kind.hpp"
#include "firmware/model/perception_residual.hpp"
#include "firmware/model/quadrotor_dynamics.hpp"
#include "firmware/model/quaternion.hpp"
#include "firmware/common/state_layout.hpp"
#include "firmware/ocp/pampc_param_ranges.hpp"
#include "firmware/ocp/pampc_problem_data.hpp"

namespace pampc {

// Result of a PampcOcp setter: converts to Status, but is not [[nodiscard]]: the controller
// validates parameters before setting them and may ignore it. setHorizon returns a plain Status.
// why: for a value outside its range (pampc_param_ranges.hpp), the range entry's static message
// ("R_yaw must lie in (0, 1e8]"); nullptr otherwise.
struct OcpSetResult {
  Status status;
  const char* why = nullptr;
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
  // QuadrotorDynamics' Jacobian pattern, for the RK4 sensitivity kernel (dynamics_structure.hpp)
  static constexpr DynamicsStructure kDynamicsStructure = DynamicsStructure::kQuadrotor;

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

  PampcOcp();

  // ---- setters (validated; on refusal the previous value stays in force) ----

  // nodes in [1, N_MAX], dt_s > 0 and finite.
  Status setHorizon(int nodes, S dt_s);

  // integrator_substeps of pampc_param_ranges.hpp: [1, 16]
  OcpSetResult setIntegratorSubsteps(int substeps) {
    const ValueRange& range = kOcpSettingRanges[0];
    if (!contains(range, static_cast<double>(substeps))) return {Status::kInvalidArgument, range.message};
    substeps_ = substeps;
    return {Status::kOk};
  }

  // Every weight within its range of pampc_param_ranges.hpp (kWeightRanges).
  OcpSetResult setWeights(const PampcWeights<S>& w);

  // Every bound within its range (kBoundRanges), and min_thrust <= max_thrust.
  OcpSetResult setBounds(const PampcBounds<S>& b);

  // Every value within its range (kCameraRanges: fx, fy, min_depth_m > 0, fov_reach_deg in
  // (0, 90], each q_B_C component in [-1, 1], ...); q_B_C must be unit within 1e-3
  // (renormalised); the principal point inside the image and the field-of-view margin smaller
  // than its distance to every edge.
  OcpSetResult setCamera(const PampcCamera<S>& c);

  // node in [0, N_MAX] (node N is the terminal reference). The attitude is renormalised.
  OcpSetResult setReference(int node, const NodeReference<S>& ref);

  // node in [0, N_MAX - 1] (stage nodes only); count in [0, K_MAX]; weights >= 0.
  OcpSetResult setPoi(int node, const Poi& poi);

  OcpSetResult setPerceptionResidual(PerceptionResidualForm form) {
    if (form != PerceptionResidualForm::kBearing && form != PerceptionResidualForm::kImagePlane)
      return {Status::kInvalidArgument};
    residual_form_ = form;
    return {Status::kOk};
  }

  // Normalised (default) or per pixel: the unit of Q_perception and Q_perception_velocity
  // (pampc_problem_data.hpp). Refused (old unit kept) if the scaled weights overflow.
  OcpSetResult setPerceptionWeightUnit(PerceptionWeightUnit unit);

  OcpSetResult setPerceptionEnabled(bool enabled);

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
  bool holdFieldOfViewFrom(const State& x);
  bool fieldOfViewHeld() const { return fov_hold_; }

  // External acceleration of the model (world, m/s^2), constant over the horizon: the
  // disturbance observer's estimate. Takes effect at the next prepare(). kNonFiniteInput: kept.
  Status setExternalAcceleration(const Vec3<S>& a_ext_w_m_s2) {
    if (!a_ext_w_m_s2.allFinite()) return Status::kNonFiniteInput;
    dynamics_.external_accel_w_m_s2 = a_ext_w_m_s2;
    return Status::kOk;
  }

  // Thrust scale k of the model (v' = g + k c z_b + a_ext): the observer's estimate of the
  // vehicle's acceleration per commanded thrust (1 = the thrust map is right). Takes effect at
  // the next prepare(). Non-finite or not positive: kNonFiniteInput / kInvalidArgument, kept.
  Status setThrustScale(S k) {
    if (!std::isfinite(k)) return Status::kNonFiniteInput;
    if (!(k > S(0))) return Status::kInvalidArgument;
    dynamics_.thrust_scale = k;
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

  // The residual rows are written once (stateRows, perceptionRows below). stageResidual puts
  // them together as r and J, the NLP's definition (the Ipopt cross-check, SqpRti's generic
  // path, the finite-difference tests); stageGaussNewton as J'WJ and J'Wr for the RTI, which
  // never forms J. tests/ocp/pampc_gauss_newton_test.cpp holds the second to the first.
  void stageResidual(int i, const State& x, const Input& u, Vec<S, kNy>& r,
                     Mat<S, kNy, kNx>& dr_dx, Mat<S, kNy, kNu>& dr_du) const;

  void stageWeight(int i, Vec<S, kNy>& w) const { w = stage_w_[clampNode(i, N_MAX - 1)]; }

  // Optional fast path of ocp_concept.hpp: the Gauss-Newton blocks of stage i,
  //   [Q S'; S R] = J' W J,  [q; r] = J' W r_i,  J = [dr_dx dr_du]  (r_i, W_i as above),
  // written directly from the structure of the residual instead of through the zero-padded
  // 17 x 14 Jacobian: position, velocity and input rows are unit rows (diagonal terms only),
  // the attitude rows touch only q, and only the perception rows are dense. Equal to J'WJ of
  // stageResidual/stageWeight up to rounding (tests/ocp checks it).
  PAMPC_FLATTEN void stageGaussNewton(int i, const State& x, const Input& u,
                                      Mat<S, kNx, kNx>& Q, Mat<S, kNu, kNx>& S_ux,
                                      Mat<S, kNu, kNu>& R, Vec<S, kNx>& q, Vec<S, kNu>& r) const;

  // The same for the terminal residual: Q = J' W_N J, q = J' W_N r_N.
  void terminalGaussNewton(const State& x, Mat<S, kNx, kNx>& Q, Vec<S, kNx>& q) const;

  void terminalResidual(const State& x, Vec<S, kNyN>& r, Mat<S, kNyN, kNx>& dr_dx) const;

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

  bool isFinite() const;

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

  void storeReference(int node, const NodeReference<S>& ref);

  // rows 0-8: position, attitude, velocity (and their x-Jacobian; dr/du of these rows is 0).
  template <class R, class J>
  static void stateRows(const NodeData& n, const State& x, R&& r, J&& dr_dx);

  template <int M>
  static void symmetrise(Mat<S, M, M>& a);

  // Gauss-Newton blocks of rows 0-8 (weights w9): overwrites Q and q. Position and velocity
  // rows are unit rows: weight on the diagonal; the attitude rows: J_att' W J_att on q.
  template <class W9>
  static void stateGaussNewton(const NodeData& n, const State& x, const W9& w9,
                               Mat<S, kNx, kNx>& Q, Vec<S, kNx>& q);

  // The field-of-view rows cost nothing when unweighted or not held: skip them (and their rank
  // update).
  bool fieldOfViewWeighted() const { return fov_hold_ && weights_.Q_field_of_view > S(0); }

  // Q(p, q) += A' W A, q(p, q) += A' W r for R rows A [R x 7] on (p, q) with weights w [R].
  template <int R, typename JacobianRows, typename Weights, typename Residual>
  static void addPositionRows(const JacobianRows& A, const Weights& w, const Residual& res,
                              Mat<S, kNx, kNx>& Q, Vec<S, kNx>& q);

  Status applyCamera(const PampcCamera<S>& c);

  // The unit (header): normalised rows weighted as pixels when the weights are per pixel.
  void perceptionUnit(Vec3<S>& pos_unit, Vec2<S>& vel_unit) const;

  // Diagonal weights of one stage node (uses the cached decay factors); false if not finite.
  bool refreshNodeWeight(int i);

  bool refreshAllWeights();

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

// The capacities the firmware library compiles once (firmware/ocp/ocp_instantiations_*.cpp).
// Any other capacity: include pampc_ocp_impl.hpp, which holds the member definitions.
extern template class PampcOcp<float, 40>;
extern template class PampcOcp<double, 40>;
extern template class PampcOcp<float, 80>;
extern template class PampcOcp<double, 80>;
extern template class PampcOcp<float, 40, 2>;
extern template class PampcOcp<double, 40, 2>;

}  // namespace pampc
