// Camera projection, landmarks, occlusion and the VIO model, open loop.
#include <gtest/gtest.h>

#include <cmath>
#include <string>

#include "sim/camera_model.hpp"
#include "sim/mission.hpp"
#include "sim/scenario.hpp"
#include "sim/vehicle_world.hpp"
#include "sim/vio_model.hpp"

using namespace pampc::sim;

namespace {
TrueState levelAt(const Eigen::Vector3d& p, double yaw_rad = 0) {
  TrueState x;
  x.p_m = p;
  x.q = Eigen::Quaterniond(Eigen::AngleAxisd(yaw_rad, Eigen::Vector3d::UnitZ()));
  return x;
}
}  // namespace

TEST(SilCamera, DefaultExtrinsicsLookFortyFiveDegreesDownWithImageXToTheRight) {
  Scenario s = parseScenario("");
  CameraModel cam(s);
  const CameraPose pose = cam.pose(levelAt(Eigen::Vector3d::Zero()));
  const Eigen::Vector3d optical_axis = pose.r_w_c.col(2);
  EXPECT_NEAR(optical_axis.x(), std::sqrt(0.5), 1e-6);
  EXPECT_NEAR(optical_axis.y(), 0.0, 1e-6);
  EXPECT_NEAR(optical_axis.z(), -std::sqrt(0.5), 1e-6);
  EXPECT_NEAR(pose.r_w_c.col(0).y(), -1.0, 1e-6);  // image right = body right = -y
  EXPECT_LT(pose.r_w_c.col(1).z(), -0.7);          // image down points downwards-ish
}

// pose() and project() read the one copy of the extrinsics (the firmware CameraModel): a point
// on pose()'s optical axis projects onto the principal point, and pose()'s rotation is the one
// Eigen's quaternion gives bit for bit (what keeps the SIL's rays as they were).
TEST(SilCamera, PoseAndProjectionShareOneSetOfExtrinsics) {
  const std::string off_axis = "camera: { q_B_C: [0.5, -0.5, 0.5, -0.5] }";  // poi-off-axis
  for (const std::string& yaml : {std::string(""), off_axis}) {
    Scenario s = parseScenario(yaml);
    CameraModel cam(s);
    const TrueState x = levelAt(Eigen::Vector3d(1, 2, 3), 0.4);
    const CameraPose pose = cam.pose(x);
    const Eigen::Vector4d q = s.camera.q_B_C;
    const Eigen::Quaterniond q_b_c = Eigen::Quaterniond(q[0], q[1], q[2], q[3]).normalized();
    const Eigen::Matrix3d r_b_c = q_b_c.toRotationMatrix();
    EXPECT_EQ(pose.r_w_c, Eigen::Matrix3d(x.q.toRotationMatrix() * r_b_c)) << yaml;
    const Projection pr = cam.project(x, pose.p_w_m + 2.0 * pose.r_w_c.col(2));
    ASSERT_TRUE(pr.in_front) << yaml;
    EXPECT_NEAR(pr.depth_m, 2.0, 1e-12) << yaml;
    EXPECT_NEAR(pr.u_px, s.camera.cx, 1e-9) << yaml;
    EXPECT_NEAR(pr.v_px, s.camera.cy, 1e-9) << yaml;
  }
}

TEST(SilCamera, ProjectsAKnownPointWithThePinholeModel) {
  Scenario s = parseScenario("");
  CameraModel cam(s);
  const Eigen::Vector3d p0(1, 2, 3);
  const TrueState vehicle = levelAt(p0, M_PI / 2);  // facing +y
  // on the optical axis, 2 m away: the principal point
  const Eigen::Vector3d on_axis = p0 + 2.0 * Eigen::Vector3d(0, std::sqrt(0.5), -std::sqrt(0.5));
  Projection pr = cam.project(vehicle, on_axis);
  ASSERT_TRUE(pr.in_image);
  // q_B_C is given to 7 digits: 45 deg to ~1e-7 rad, 1e-4 px at fx = 260
  EXPECT_NEAR(pr.u_px, 320, 1e-3);
  EXPECT_NEAR(pr.v_px, 240, 1e-3);
  EXPECT_NEAR(pr.depth_m, 2.0, 1e-6);
  // 0.5 m to the vehicle's right (world -x when facing +y): u = cx + fx 0.5 / 2
  pr = cam.project(vehicle, on_axis + Eigen::Vector3d(0.5, 0, 0));
  EXPECT_NEAR(pr.u_px, 320 + 260 * 0.5 / 2.0, 1e-3);
  EXPECT_NEAR(pr.v_px, 240, 1e-3);
  // behind the camera
  pr = cam.project(vehicle, p0 - on_axis + p0);
  EXPECT_FALSE(pr.in_front);
  EXPECT_FALSE(pr.in_image);
}

TEST(SilCamera, BoxFeaturesLieOnTheBoxFacesAndSpotFeaturesOnTheDisc) {
  Scenario s = parseScenario(
      "landmarks:\n"
      "  - {type: box, center: [2, 0, 0.3], size_m: [0.6, 0.4, 0.6], features: 100}\n"
      "  - {type: spot, center: [0, 3, 0], radius_m: 0.3, features: 50}\n");
  const auto f = generateFeatures(s);
  ASSERT_EQ(f.size(), 150u);
  for (int i = 0; i < 100; ++i) {
    const Eigen::Vector3d d = (f[i].p_w - Eigen::Vector3d(2, 0, 0.3)).cwiseAbs();
    const bool on_face = std::abs(d.x() - 0.3) < 1e-9 || std::abs(d.y() - 0.2) < 1e-9 ||
                         std::abs(f[i].p_w.z() - 0.6) < 1e-9;
    EXPECT_TRUE(on_face);
    EXPECT_LE(d.x(), 0.3 + 1e-9);
    EXPECT_LE(d.y(), 0.2 + 1e-9);
    EXPECT_GT(f[i].p_w.z(), 0.0 - 1e-9);
  }
  for (int i = 100; i < 150; ++i) {
    EXPECT_LE((f[i].p_w - Eigen::Vector3d(0, 3, 0)).norm(), 0.3 + 1e-9);
    EXPECT_EQ(f[i].landmark, 1);
  }
}

TEST(SilCamera, AFeatureBehindAWallIsOccluded) {
  const std::string spot = "landmarks: [{type: spot, center: [2, 0, 0], radius_m: 0.05, features: 10}]\n"
                           "camera: {pixel_noise_px: 0}\n";
  Scenario open = parseScenario(spot);
  Scenario walled = parseScenario(spot + "occluders: [{type: wall, center: [1, 0, 0.5], size_m: [0.05, 2, 1]}]\n");
  const TrueState x = levelAt(Eigen::Vector3d(0, 0, 2));  // spot on the optical axis, 2.8 m away
  VehicleWorld w_open(open), w_walled(walled);
  CameraModel c_open(open), c_walled(walled);
  EXPECT_EQ(c_open.observe(x, w_open).tracked.size(), 10u);
  EXPECT_EQ(c_walled.observe(x, w_walled).tracked.size(), 0u);
}

TEST(SilCamera, TheFarSideOfABoxIsHiddenByItsNearSide) {
  Scenario s = parseScenario("landmarks: [{type: box, center: [2, 0, 0.3], size_m: [0.6, 0.6, 0.6], features: 200}]\n"
                             "camera: {pixel_noise_px: 0}\n");
  VehicleWorld w(s);
  CameraModel cam(s);
  const CameraFrame f = cam.observe(levelAt(Eigen::Vector3d(0, 0, 1.2)), w);
  ASSERT_FALSE(f.tracked.empty());
  // never the back face (x = 2.3), except within a few mm of its top edge, where the ray grazes
  // the top face for less than the 2 cm occlusion tolerance
  for (const auto& t : f.tracked) {
    const Eigen::Vector3d& p = cam.features()[t.id].p_w;
    if (p.x() > 2.3 - 1e-9) {
      EXPECT_GT(p.z(), 0.6 - 0.01);
    }
  }
  EXPECT_TRUE(f.has_centroid);
  EXPECT_LT(f.centroid_w.x(), 2.0);  // seen from the front: the centroid is on the near side
}

// The clusters (poi.clusters = 2) are the tracked features by landmark, most features first,
// each centred on its own tracked features; a hidden landmark gives no cluster.
TEST(SilCamera, ClustersAreTheTrackedFeaturesByLandmarkMostFirst) {
  const std::string spots = "landmarks: [{type: spot, center: [2, 0.3, 0], radius_m: 0.05, features: 6},\n"
                            "            {type: spot, center: [2, -0.3, 0], radius_m: 0.05, features: 9}]\n"
                            "camera: {pixel_noise_px: 0}\n";
  Scenario s = parseScenario(spots);
  VehicleWorld w(s);
  CameraModel cam(s);
  const CameraFrame f = cam.observe(levelAt(Eigen::Vector3d(0, 0, 2)), w);  // both ahead, 45 deg down
  ASSERT_EQ(f.tracked.size(), 15u);
  ASSERT_EQ(f.clusters.size(), 2u);
  EXPECT_EQ(f.clusters[0].landmark, 1);  // 9 features before 6
  EXPECT_EQ(f.clusters[0].features, 9);
  EXPECT_EQ(f.clusters[1].landmark, 0);
  EXPECT_EQ(f.clusters[1].features, 6);
  EXPECT_NEAR(f.clusters[0].centroid_w.y(), -0.3, 0.05);
  EXPECT_NEAR(f.clusters[1].centroid_w.y(), 0.3, 0.05);
  // the clusters weighted by their features are the centroid of all
  const Eigen::Vector3d mix = (9.0 * f.clusters[0].centroid_w + 6.0 * f.clusters[1].centroid_w) / 15.0;
  EXPECT_NEAR((mix - f.centroid_w).norm(), 0.0, 1e-12);
  // a wall in front of the left spot (world +y): one cluster left
  Scenario walled = parseScenario(spots + "occluders: [{type: wall, center: [1, 0.15, 1], size_m: [0.05, 0.2, 0.4]}]\n");
  VehicleWorld w2(walled);
  CameraModel cam2(walled);
  const CameraFrame g = cam2.observe(levelAt(Eigen::Vector3d(0, 0, 2)), w2);
  ASSERT_EQ(g.clusters.size(), 1u);
  EXPECT_EQ(g.clusters[0].landmark, 1);
}

TEST(SilCamera, OutOfRangeAndOutOfImageFeaturesAreNotTracked) {
  Scenario s = parseScenario("landmarks: [{type: spot, center: [2, 0, 0], radius_m: 0.05, features: 10}]\n"
                             "camera: {pixel_noise_px: 0}\n", {"camera.max_range_m=2"});
  VehicleWorld w(s);
  CameraModel cam(s);
  EXPECT_EQ(cam.observe(levelAt(Eigen::Vector3d(0, 0, 2)), w).tracked.size(), 0u);           // 2.8 m away
  EXPECT_EQ(cam.observe(levelAt(Eigen::Vector3d(0, 0, 2), M_PI), w).tracked.size(), 0u);     // behind
  EXPECT_EQ(cam.observe(levelAt(Eigen::Vector3d(1, 0, 1)), w).tracked.size(), 10u);          // 1.4 m, on axis
}

TEST(SilVio, EstimateIsTheLatencyDelayedTruthWithSmallNoise) {
  Scenario s = parseScenario("", {"vio.latency_s=0.02"});
  VioModel vio(s.vio, 3);
  for (int k = 0; k <= 100; ++k) {
    TrueState x = levelAt(Eigen::Vector3d(0.01 * k, 0, 1));
    x.t_s = 0.001 * k;
    vio.recordTruth(x);
    vio.update(x.t_s, 30, 0.001);
  }
  const VioEstimate e = vio.estimate(0.1);
  EXPECT_TRUE(e.valid);
  EXPECT_NEAR(e.stamp_s, 0.08, 1e-9);
  EXPECT_NEAR(e.p_m.x(), 0.8, 0.02);
}

TEST(SilVio, DriftGrowsFasterWithFewerFeatures) {
  Scenario s = parseScenario("");
  auto drift_after = [&](int features) {
    VioModel vio(s.vio, 7);
    for (int k = 0; k < 400; ++k) vio.update(0.001 * k, features, 0.001);  // < lost_after_s
    return vio.drift_m().norm();
  };
  const double rich = drift_after(40), few = drift_after(2), none = drift_after(0);
  EXPECT_LT(rich, few);
  EXPECT_LT(few, none);
  EXPECT_NEAR(none, s.vio.starved_drift_rate_m_s * 0.4, 0.05 * s.vio.starved_drift_rate_m_s * 0.4);
  EXPECT_LE(rich, s.vio.drift_rate_m_s * 0.4 + 1e-12);
}

TEST(SilVio, IsLostAfterNoFeaturesForLostAfterSeconds) {
  Scenario s = parseScenario("", {"vio.lost_after_s=0.5"});
  VioModel vio(s.vio, 1);
  double t = 0;
  for (; t < 1.0; t += 0.01) vio.update(t, 10, 0.01);
  EXPECT_FALSE(vio.lost());
  const double dark_from = t;
  for (; t < dark_from + 0.45; t += 0.01) vio.update(t, 0, 0.01);
  EXPECT_FALSE(vio.lost());
  for (; t < dark_from + 0.6; t += 0.01) vio.update(t, 0, 0.01);
  EXPECT_TRUE(vio.lost());
  EXPECT_NEAR(vio.lostAt_s() - dark_from, 0.5, 0.011);
}

TEST(SilVio, IsDeterministicForAGivenSeed) {
  Scenario s = parseScenario("");
  VioModel a(s.vio, 11), b(s.vio, 11), c(s.vio, 12);
  for (int k = 0; k < 300; ++k) {
    a.update(0.01 * k, 2, 0.01);
    b.update(0.01 * k, 2, 0.01);
    c.update(0.01 * k, 2, 0.01);
  }
  EXPECT_EQ(a.drift_m(), b.drift_m());
  EXPECT_NE(a.drift_m(), c.drift_m());
}

TEST(SilMission, CircleReachesItsSpeedAfterTheRampAndStaysOnTheCircle) {
  Scenario s = parseScenario("reference: {type: circle, center: [0, 0, 1], radius_m: 2, speed_m_s: 3, ramp_s: 2, heading: tangent}\n");
  Mission m(s);
  for (double t : {0.0, 1.0, 2.5, 7.3}) {
    const ReferencePoint r = m.at(t);
    EXPECT_NEAR((r.p_m - Eigen::Vector3d(0, 0, 1)).norm(), 2.0, 1e-9);
    EXPECT_NEAR(r.v_m_s.dot(r.p_m - Eigen::Vector3d(0, 0, 1)), 0.0, 1e-9);
  }
  EXPECT_NEAR(m.at(0.0).v_m_s.norm(), 0.0, 1e-12);
  EXPECT_NEAR(m.at(5.0).v_m_s.norm(), 3.0, 1e-9);
  EXPECT_NEAR(m.at(5.0).a_m_s2.norm(), 9.0 / 2.0, 1e-9);  // centripetal v^2 / r
  // tangent heading: along the velocity
  const ReferencePoint r = m.at(5.0);
  EXPECT_NEAR(std::cos(r.yaw_rad) * r.v_m_s.x() + std::sin(r.yaw_rad) * r.v_m_s.y(), 3.0, 1e-9);
  EXPECT_FALSE(r.free_heading);
}

TEST(SilMission, WaypointsAreFlownInOrderAtTheirSpeed) {
  Scenario s = parseScenario("start: {position: [0, 0, 1]}\n"
                             "reference: {type: waypoints, speed_m_s: 1, heading: free, waypoints: [[2, 0, 1], [2, 2, 1]]}\n");
  Mission m(s);
  EXPECT_NEAR((m.at(1.0).p_m - Eigen::Vector3d(1, 0, 1)).norm(), 0.0, 1e-9);
  EXPECT_NEAR((m.at(3.0).p_m - Eigen::Vector3d(2, 1, 1)).norm(), 0.0, 1e-9);
  EXPECT_NEAR((m.at(9.0).p_m - Eigen::Vector3d(2, 2, 1)).norm(), 0.0, 1e-9);
  EXPECT_NEAR(m.at(9.0).v_m_s.norm(), 0.0, 1e-12);
  EXPECT_TRUE(m.at(1.0).free_heading);
  EXPECT_NEAR(m.endOfPath_s(), 4.0, 1e-12);
}
