// Helpers of the app's per-tick log record: the point of interest projected into the image
// (for the log only; the controller's OCP projects it with the same CameraModel) and the record fill.
#pragma once

#include <cmath>
#include <cstdint>

#include "firmware/common/status.hpp"
#include "firmware/messages/controller_io.hpp"
#include "firmware/model/camera_projection.hpp"
#include "firmware/model/quaternion.hpp"
#include "firmware/common/state_layout.hpp"
#include "firmware/ocp/pampc_problem_data.hpp"
#include "hal/interfaces/log_record.hpp"

namespace pampc {
namespace app {

template <typename S>
struct PoiInImage {
  S u_px = S(0);     // right of the principal point
  S v_px = S(0);     // below the principal point
  S depth_m = S(0);  // along the optical axis; <= 0 behind the camera
  bool valid = false;
};

// The camera of the logged image position: the controller's extrinsics and focal lengths (px).
// kOk or the CameraModel setter's status (a set the controller accepted always passes).
template <typename S>
Status logCameraFrom(const PampcCamera<S>& c, CameraModel<S>& cam) {
  Status st = cam.setExtrinsics(c.p_B_C, c.q_B_C);
  if (st == Status::kOk) st = cam.setFocalLengths(c.fx, c.fy);
  if (st == Status::kOk) st = cam.setMinDepth(c.min_depth_m);
  return st;
}

// A point this close to the camera plane (m) is not logged as seen in the image.
template <typename S>
constexpr S kLogMinDepth_m = S(1e-6);

// The point of interest as the camera sees it from the estimate (CameraModel::view: DESIGN.md,
// paper Eq. 4-5). Invalid when the inputs are not finite, the attitude is no quaternion, or the
// point is at or behind the camera plane; the depth is still reported behind the camera.
template <typename S>
PoiInImage<S> projectPoi(const Vec<S, kNx>& x, const Vec3<S>& p_f_w, const CameraModel<S>& cam) {
  PoiInImage<S> out;
  if (!x.allFinite() || !p_f_w.allFinite()) return out;
  Vec4<S> q = x.template segment<4>(sx::kQuat);
  if (!quat::normalise(q)) return out;
  const CameraView<S> seen = cam.view(quat::toRotationMatrix(q), x.template segment<3>(sx::kPos),
                                      p_f_w, kLogMinDepth_m<S>);
  out.depth_m = seen.p_c[2];
  if (!seen.in_front) return out;
  out.u_px = seen.s[0];
  out.v_px = seen.s[1];
  out.valid = std::isfinite(out.u_px) && std::isfinite(out.v_px);
  return out;
}

template <typename S>
bool isFinite(const RateCommand<S>& c) {
  return std::isfinite(c.thrust_m_s2) && c.bodyrate_rad_s.allFinite();
}

// Yaw (rad) of a body->world quaternion (w, x, y, z), about world z.
template <typename S>
S yawOf(const Vec4<S>& q) {
  return std::atan2(S(2) * (q[0] * q[3] + q[1] * q[2]), S(1) - S(2) * (q[2] * q[2] + q[3] * q[3]));
}

template <typename S>
void fillEstimate(hal::LogRecord<S>& r, const StateEstimate<S>& est) {
  r.est_stamp_s = est.stamp_s;
  for (int i = 0; i < kNx; ++i) r.est_x[i] = est.x[i];
  r.est_valid = est.valid ? 1u : 0u;
}

template <typename S>
void fillCommand(hal::LogRecord<S>& r, const RateCommand<S>& cmd) {
  r.cmd_thrust_m_s2 = cmd.thrust_m_s2;
  for (int i = 0; i < 3; ++i) r.cmd_bodyrate_rad_s[i] = cmd.bodyrate_rad_s[i];
  r.cmd_source = static_cast<std::uint8_t>(cmd.source);
  r.fallback_reasons = cmd.fallback_reasons;
  r.solver_status = static_cast<std::uint8_t>(cmd.solver_status);
  r.solver_layer = static_cast<std::uint8_t>(cmd.status_layer);
}

template <typename S>
void fillPoi(hal::LogRecord<S>& r, const StateEstimate<S>& est, const PoiMeasurement<S>& poi,
             const CameraModel<S>& cam) {
  r.feature_count = poi.tracked_features;
  const PoiInImage<S> img = poi.valid ? projectPoi(est.x, poi.position_w, cam) : PoiInImage<S>{};
  r.poi_u_px = img.u_px;
  r.poi_v_px = img.v_px;
  r.poi_depth_m = img.depth_m;
  r.poi_valid = img.valid ? 1u : 0u;
}

}  // namespace app
}  // namespace pampc
