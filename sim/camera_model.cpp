#include "sim/camera_model.hpp"

#include <algorithm>
#include <cmath>

namespace pampc {
namespace sim {
namespace {
// A ray that stops this short of the feature hits the feature's own surface: not an occlusion.
constexpr double kOcclusionTolerance_m = 0.02;
}  // namespace

std::vector<Feature> generateFeatures(const Scenario& s) {
  std::mt19937_64 rng(s.seed * 104729ULL + 3ULL);
  std::uniform_real_distribution<double> uni(0.0, 1.0);
  std::vector<Feature> out;
  for (int li = 0; li < static_cast<int>(s.landmarks.size()); ++li) {
    const LandmarkSpec& lm = s.landmarks[li];
    if (lm.type == LandmarkType::kBox) {
      const Eigen::Vector3d h = 0.5 * lm.size_m;
      // faces: +x, -x, +y, -y, +z (no bottom); areas for area-weighted sampling
      const double a_x = lm.size_m.y() * lm.size_m.z(), a_y = lm.size_m.x() * lm.size_m.z(),
                   a_z = lm.size_m.x() * lm.size_m.y();
      const double areas[5] = {a_x, a_x, a_y, a_y, a_z};
      const double total = 2 * a_x + 2 * a_y + a_z;
      for (int k = 0; k < lm.features; ++k) {
        double pick = uni(rng) * total;
        int face = 0;
        while (face < 4 && pick > areas[face]) pick -= areas[face++];
        const double r1 = 2 * uni(rng) - 1, r2 = 2 * uni(rng) - 1;
        Eigen::Vector3d p;
        switch (face) {
          case 0: p = {h.x(), r1 * h.y(), r2 * h.z()}; break;
          case 1: p = {-h.x(), r1 * h.y(), r2 * h.z()}; break;
          case 2: p = {r1 * h.x(), h.y(), r2 * h.z()}; break;
          case 3: p = {r1 * h.x(), -h.y(), r2 * h.z()}; break;
          default: p = {r1 * h.x(), r2 * h.y(), h.z()}; break;
        }
        out.push_back({lm.center_m + p, li});
      }
    } else {
      for (int k = 0; k < lm.features; ++k) {
        const double r = lm.radius_m * std::sqrt(uni(rng)), a = 2 * M_PI * uni(rng);
        out.push_back({lm.center_m + Eigen::Vector3d(r * std::cos(a), r * std::sin(a), 0), li});
      }
    }
  }
  return out;
}

CameraModel::CameraModel(const Scenario& s)
    : spec_(s.camera), features_(generateFeatures(s)), rng_(s.seed * 15485863ULL + 11ULL) {
  const Eigen::Vector4d q = s.camera.q_B_C;
  const Eigen::Quaterniond q_b_c = Eigen::Quaterniond(q[0], q[1], q[2], q[3]).normalized();
  const Status extrinsics = geometry_.setExtrinsics(
      spec_.p_B_C, Eigen::Vector4d(q_b_c.w(), q_b_c.x(), q_b_c.y(), q_b_c.z()));
  const Status focal = geometry_.setFocalLengths(spec_.fx, spec_.fy);
  if (extrinsics != Status::kOk || focal != Status::kOk)
    throw ScenarioError(s.source_file + ": camera: p_B_C must be finite, q_B_C a quaternion, fx and fy > 0");
}

CameraPose CameraModel::pose(const TrueState& x) const {
  const Eigen::Matrix3d r_w_b = x.q.toRotationMatrix();
  const Eigen::Matrix3d r_b_c = geometry_.R_CB().transpose();  // the rotation project() uses
  return {x.p_m + r_w_b * geometry_.p_B_C(), r_w_b * r_b_c};
}

Projection CameraModel::project(const TrueState& x, const Eigen::Vector3d& p_w) const {
  Projection pr;
  const pampc::CameraView<double> seen = geometry_.view(x.q.toRotationMatrix(), x.p_m, p_w, spec_.min_depth_m);
  pr.depth_m = seen.p_c.z();
  pr.in_front = seen.in_front;
  if (!pr.in_front) return pr;
  pr.u_px = seen.s[0] + spec_.cx;
  pr.v_px = seen.s[1] + spec_.cy;
  pr.in_image = pr.u_px >= 0 && pr.u_px < spec_.width && pr.v_px >= 0 && pr.v_px < spec_.height;
  return pr;
}

CameraFrame CameraModel::observe(const TrueState& x, const VehicleWorld& world) {
  CameraFrame f;
  const CameraPose cam = pose(x);
  Eigen::Vector3d sum = Eigen::Vector3d::Zero();
  for (int i = 0; i < static_cast<int>(features_.size()); ++i) {
    const Eigen::Vector3d& p = features_[i].p_w;
    Projection pr = project(x, p);
    // noise is drawn for every candidate so the random stream does not depend on visibility
    const double nu = spec_.pixel_noise_px * normal_(rng_), nv = spec_.pixel_noise_px * normal_(rng_);
    if (!pr.in_front) continue;
    const double dist = (p - cam.p_w_m).norm();
    if (dist > spec_.max_range_m) continue;
    pr.u_px += nu;
    pr.v_px += nv;
    if (!(pr.u_px >= 0 && pr.u_px < spec_.width && pr.v_px >= 0 && pr.v_px < spec_.height)) continue;
    if (world.firstHitDistance(cam.p_w_m, p) < dist - kOcclusionTolerance_m) continue;
    f.tracked.push_back({i, pr.u_px, pr.v_px});
    sum += p;
  }
  if (!f.tracked.empty()) {
    f.centroid_w = sum / static_cast<double>(f.tracked.size());
    f.has_centroid = true;
  }
  for (const TrackedFeature& t : f.tracked) {
    const int lm = features_[t.id].landmark;
    auto it = std::find_if(f.clusters.begin(), f.clusters.end(),
                           [lm](const FeatureCluster& c) { return c.landmark == lm; });
    if (it == f.clusters.end()) it = f.clusters.insert(f.clusters.end(), FeatureCluster{lm, {0, 0, 0}, 0});
    it->centroid_w += features_[t.id].p_w;
    ++it->features;
  }
  for (FeatureCluster& c : f.clusters) c.centroid_w /= static_cast<double>(c.features);
  std::stable_sort(f.clusters.begin(), f.clusters.end(), [](const FeatureCluster& a, const FeatureCluster& b) {
    return a.features != b.features ? a.features > b.features : a.landmark < b.landmark;
  });
  return f;
}

}  // namespace sim
}  // namespace pampc
