// Pinhole camera on the vehicle and the synthetic landmarks it tracks. Frames as DESIGN.md:
// camera z along the optical axis, x to the image's right, y to the image's bottom; extrinsics
// p_B_C (m, body frame) and q_B_C (w, x, y, z, camera -> body).
// A feature is tracked when it is in front of the camera, inside the image (after pixel noise),
// within range, and not occluded (a Bullet ray test against the static world, vehicle excluded).
#pragma once

#include <random>
#include <vector>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "firmware/model/camera_projection.hpp"
#include "sim/scenario.hpp"
#include "sim/vehicle_world.hpp"

namespace pampc {
namespace sim {

struct Feature {
  Eigen::Vector3d p_w;
  int landmark = 0;  // index into Scenario::landmarks
};

// Features on the faces of each box (not the bottom: it rests on the ground) and on each spot's
// disc, drawn with the scenario's seed (area-weighted uniform on boxes, uniform on discs).
std::vector<Feature> generateFeatures(const Scenario& s);

struct CameraPose {
  Eigen::Vector3d p_w_m;      // camera centre in world
  Eigen::Matrix3d r_w_c;      // camera -> world
};

struct Projection {
  double u_px = 0, v_px = 0;  // pixel coordinates (origin top-left, with cx, cy)
  double depth_m = 0;         // along the optical axis
  bool in_front = false;
  bool in_image = false;
};

struct TrackedFeature {
  int id;
  double u_px, v_px;
};

// The tracked features of one landmark (a pile, a light spot): what a blob or cluster step of
// the front end would hand on as one point.
struct FeatureCluster {
  int landmark = 0;
  Eigen::Vector3d centroid_w = Eigen::Vector3d::Zero();  // of its tracked features' true positions
  int features = 0;
};

struct CameraFrame {
  std::vector<TrackedFeature> tracked;
  std::vector<FeatureCluster> clusters;  // by landmark, most features first (ties: lower index)
  Eigen::Vector3d centroid_w = Eigen::Vector3d::Zero();  // of the tracked features' true positions
  bool has_centroid = false;
};

class CameraModel {
 public:
  explicit CameraModel(const Scenario& s);

  CameraPose pose(const TrueState& x) const;
  // Where the camera on a vehicle in state x sees p_w: the firmware's pinhole
  // (pampc::CameraModel::view), shifted to the image's top-left origin.
  Projection project(const TrueState& x, const Eigen::Vector3d& p_w) const;
  // Tracks the features seen from the vehicle state x; occlusion through world's ray test.
  CameraFrame observe(const TrueState& x, const VehicleWorld& world);

  const std::vector<Feature>& features() const { return features_; }
  const CameraSpec& spec() const { return spec_; }

 private:
  CameraSpec spec_;
  // The extrinsics and focal lengths of spec_, the one copy both pose() and project() use.
  pampc::CameraModel<double> geometry_;
  std::vector<Feature> features_;
  std::mt19937_64 rng_;
  std::normal_distribution<double> normal_{0.0, 1.0};
};

}  // namespace sim
}  // namespace pampc
