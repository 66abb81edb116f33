// Member definitions of PampcOcp (pampc_ocp.hpp, where the residual, the weights and the setters'
// contracts are described). Out of the class so that a translation unit that only uses the
// library's capacities (the extern declarations at the end of pampc_ocp.hpp) does not compile
// them again. Include this file to instantiate another capacity, or where the library's
// instances are defined.
#pragma once

#include "firmware/ocp/pampc_ocp.hpp"

namespace pampc {

template <typename S, int N_MAX, int K_MAX>
PampcOcp<S, N_MAX, K_MAX>::PampcOcp() {
  NodeReference<S> hover;
  hover.x_ref.template segment<4>(sx::kQuat) = quat::identity<S>();
  hover.u_ref[su::kThrust] = dynamics_.gravity_m_s2;
  for (int i = 0; i <= N_MAX; ++i) storeReference(i, hover);
  for (Poi& p : pois_) clearPoi(p);
  (void)applyCamera(camera_params_);
  refreshAllWeights();
}

template <typename S, int N_MAX, int K_MAX>
Status PampcOcp<S, N_MAX, K_MAX>::setHorizon(int nodes, S dt_s) {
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

template <typename S, int N_MAX, int K_MAX>
OcpSetResult PampcOcp<S, N_MAX, K_MAX>::setWeights(const PampcWeights<S>& w) {
  const S all[] = {w.Q_pos_xy, w.Q_pos_z, w.Q_attitude, w.Q_velocity, w.Q_perception,
                   w.Q_perception_velocity, w.R_thrust, w.R_pitchroll, w.R_yaw,
                   w.state_cost_exponential, w.perception_cost_exponential,
                   w.terminal_state_scale, w.Q_field_of_view};
  for (S v : all)
    if (!std::isfinite(v)) return {Status::kNonFiniteInput};
  if (const ValueRange* bad = outOfRange(w)) return {Status::kInvalidArgument, bad->message};
  const PampcWeights<S> old = weights_;
  weights_ = w;
  if (!refreshAllWeights()) {  // e.g. a strongly negative decay overflows exp()
    weights_ = old;
    refreshAllWeights();
    return {Status::kInvalidArgument};
  }
  return {Status::kOk};
}

template <typename S, int N_MAX, int K_MAX>
OcpSetResult PampcOcp<S, N_MAX, K_MAX>::setBounds(const PampcBounds<S>& b) {
  const S all[] = {b.min_thrust, b.max_thrust, b.max_bodyrate_xy, b.max_bodyrate_z,
                   b.max_velocity, b.velocity_slack_weight};
  for (S v : all)
    if (!std::isfinite(v)) return {Status::kNonFiniteInput};
  if (const ValueRange* bad = outOfRange(b)) return {Status::kInvalidArgument, bad->message};
  if (b.min_thrust > b.max_thrust) return {Status::kInvalidArgument};
  bounds_ = b;
  return {Status::kOk};
}

template <typename S, int N_MAX, int K_MAX>
OcpSetResult PampcOcp<S, N_MAX, K_MAX>::setCamera(const PampcCamera<S>& c) {
  const S all[] = {c.width_px, c.height_px, c.cx_px, c.cy_px, c.fov_margin_px, c.fov_band_px,
                   c.fov_reach_deg, c.fx, c.fy, c.min_depth_m};
  for (S v : all)
    if (!std::isfinite(v)) return {Status::kNonFiniteInput};
  if (!c.p_B_C.allFinite() || !c.q_B_C.allFinite()) return {Status::kNonFiniteInput};
  if (const ValueRange* bad = outOfRange(c)) return {Status::kInvalidArgument, bad->message};
  return {applyCamera(c)};
}

template <typename S, int N_MAX, int K_MAX>
OcpSetResult PampcOcp<S, N_MAX, K_MAX>::setReference(int node, const NodeReference<S>& ref) {
  if (node < 0 || node > N_MAX) return {Status::kInvalidArgument};
  if (!ref.x_ref.allFinite() || !ref.u_ref.allFinite()) return {Status::kNonFiniteInput};
  if (!(ref.x_ref.template segment<4>(sx::kQuat).norm() > S(1e-3)))
    return {Status::kInvalidArgument};
  storeReference(node, ref);
  return {Status::kOk};
}

template <typename S, int N_MAX, int K_MAX>
OcpSetResult PampcOcp<S, N_MAX, K_MAX>::setPoi(int node, const Poi& poi) {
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

template <typename S, int N_MAX, int K_MAX>
OcpSetResult PampcOcp<S, N_MAX, K_MAX>::setPerceptionWeightUnit(PerceptionWeightUnit unit) {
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

template <typename S, int N_MAX, int K_MAX>
OcpSetResult PampcOcp<S, N_MAX, K_MAX>::setPerceptionEnabled(bool enabled) {
  perception_enabled_ = enabled;
  refreshAllWeights();
  return {Status::kOk};
}

template <typename S, int N_MAX, int K_MAX>
bool PampcOcp<S, N_MAX, K_MAX>::holdFieldOfViewFrom(const State& x) {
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

template <typename S, int N_MAX, int K_MAX>
void PampcOcp<S, N_MAX, K_MAX>::stageResidual(int i, const State& x, const Input& u, Vec<S, kNy>& r,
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

template <typename S, int N_MAX, int K_MAX>
PAMPC_FLATTEN void PampcOcp<S, N_MAX, K_MAX>::stageGaussNewton(int i, const State& x, const Input& u,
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

template <typename S, int N_MAX, int K_MAX>
void PampcOcp<S, N_MAX, K_MAX>::terminalGaussNewton(const State& x, Mat<S, kNx, kNx>& Q, Vec<S, kNx>& q) const {
  stateGaussNewton(node_[nodes_], x, terminal_w_, Q, q);
  symmetrise(Q);
}

template <typename S, int N_MAX, int K_MAX>
void PampcOcp<S, N_MAX, K_MAX>::terminalResidual(const State& x, Vec<S, kNyN>& r, Mat<S, kNyN, kNx>& dr_dx) const {
  dr_dx.setZero();
  stateRows(node_[nodes_], x, r.template head<9>(), dr_dx.template topRows<9>());
}

template <typename S, int N_MAX, int K_MAX>
bool PampcOcp<S, N_MAX, K_MAX>::isFinite() const {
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

template <typename S, int N_MAX, int K_MAX>
void PampcOcp<S, N_MAX, K_MAX>::storeReference(int node, const NodeReference<S>& ref) {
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
  n.z_ref = quat::bodyZAxisInWorld(q);
  n.free_heading = ref.free_heading;
}

template <typename S, int N_MAX, int K_MAX>
template <class R, class J>
void PampcOcp<S, N_MAX, K_MAX>::stateRows(const NodeData& n, const State& x, R&& r, J&& dr_dx) {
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
    // r = R(q) e_z - R(q_ref) e_z: only the thrust axis is tracked, the heading is free
    r.template segment<3>(kRowAtt) = quat::bodyZAxisInWorld(q) - n.z_ref;
    dr_dx.template block<3, 4>(kRowAtt, sx::kQuat) = quat::bodyZAxisInWorldJacobian(q);
  }
}

template <typename S, int N_MAX, int K_MAX>
template <class W9>
void PampcOcp<S, N_MAX, K_MAX>::stateGaussNewton(const NodeData& n, const State& x, const W9& w9,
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

template <typename S, int N_MAX, int K_MAX>
template <int R, typename JacobianRows, typename Weights, typename Residual>
void PampcOcp<S, N_MAX, K_MAX>::addPositionRows(const JacobianRows& A, const Weights& w, const Residual& res,
    Mat<S, kNx, kNx>& Q, Vec<S, kNx>& q) {
  const Mat<S, 7, R> a = A.transpose();  // [7 x R]: columns contiguous, products vectorise
  const Mat<S, 7, R> wa = a * w.asDiagonal();
  Q.template topLeftCorner<7, 7>().noalias() += a * wa.transpose();
  q.template head<7>().noalias() += wa * res;
}

template <typename S, int N_MAX, int K_MAX>
Status PampcOcp<S, N_MAX, K_MAX>::applyCamera(const PampcCamera<S>& c) {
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

template <typename S, int N_MAX, int K_MAX>
void PampcOcp<S, N_MAX, K_MAX>::perceptionUnit(Vec3<S>& pos_unit, Vec2<S>& vel_unit) const {
  pos_unit.setOnes();
  vel_unit.setOnes();
  if (weight_unit_ != PerceptionWeightUnit::kPixel) return;
  const S fx = camera_params_.fx, fy = camera_params_.fy;
  pos_unit << fx * fx, fy * fy, fx * fy;
  vel_unit << fx * fx, fy * fy;
}

template <typename S, int N_MAX, int K_MAX>
bool PampcOcp<S, N_MAX, K_MAX>::refreshNodeWeight(int i) {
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

template <typename S, int N_MAX, int K_MAX>
bool PampcOcp<S, N_MAX, K_MAX>::refreshAllWeights() {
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

template <typename S, int N_MAX, int K_MAX>
template <int M>
void PampcOcp<S, N_MAX, K_MAX>::symmetrise(Mat<S, M, M>& a) {
  for (int c = 0; c < M; ++c)
    for (int r = c + 1; r < M; ++r) {
      const S m = S(0.5) * (a(r, c) + a(c, r));
      a(r, c) = m;
      a(c, r) = m;
    }
}

}  // namespace pampc
