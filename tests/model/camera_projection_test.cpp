#include "firmware/model/camera_projection.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <random>

#include "firmware/model/quadrotor_dynamics.hpp"
#include "firmware/model/quaternion.hpp"
#include "firmware/model/rk4_step.hpp"

namespace pampc {
namespace {

const Vec4<double> kDown45(0.2705981, -0.6532815, 0.6532815, -0.2705981);

template <typename S>
Vec<S, kNx> levelState() {
  Vec<S, kNx> x = Vec<S, kNx>::Zero();
  x.template segment<4>(sx::kQuat) = quat::identity<S>();
  return x;
}

template <typename S>
CameraModel<S> downCamera45() {
  CameraModel<S> cam;
  EXPECT_EQ(cam.setExtrinsics(Vec3<S>::Zero(), kDown45.cast<S>()), Status::kOk);
  EXPECT_EQ(cam.setFocalLengths(S(260), S(250)), Status::kOk);
  return cam;
}

// Random sample of everything the perception chain depends on (double, then cast).
struct Sample {
  Vec<double, kNx> x;
  Vec<double, kNu> u;
  Vec3<double> p_f, v_f, p_B_C;
  Vec4<double> q_B_C;
};

Sample randomSample(std::mt19937& rng) {
  std::uniform_real_distribution<double> uni(-1.0, 1.0);
  auto vec3 = [&](double scale) { return Vec3<double>(scale * uni(rng), scale * uni(rng), scale * uni(rng)); };
  auto unitQuat = [&]() {
    Vec4<double> q(uni(rng), uni(rng), uni(rng), uni(rng));
    while (q.norm() < 0.1) q = Vec4<double>(uni(rng), uni(rng), uni(rng), uni(rng));
    return Vec4<double>(q.normalized());
  };
  Sample s;
  s.x.segment<3>(sx::kPos) = vec3(2.0);
  s.x.segment<4>(sx::kQuat) = unitQuat();
  s.x.segment<3>(sx::kVel) = vec3(3.0);
  s.u << 9.81 + 5.0 * uni(rng), vec3(3.0);
  s.p_f = vec3(4.0);
  s.v_f = vec3(1.0);
  s.p_B_C = vec3(0.1);
  s.q_B_C = unitQuat();
  return s;
}

// Stacked outputs [p_c, p_c_dot, s, s_dot] (10) as a function of (x, u), for finite differences.
template <typename S>
Vec<S, 10> stacked(const CameraModel<S>& cam, const Vec<S, kNx>& x, const Vec<S, kNu>& u,
                   const Vec3<S>& p_f, const Vec3<S>& v_f) {
  CameraProjection<S> out;
  cam.project(x, u, p_f, v_f, out);
  Vec<S, 10> y;
  y << out.p_c, out.p_c_dot, out.s, out.s_dot;
  return y;
}

// The same 10 rows from the code the OCP runs: the image rows from projectImageWithJacobians,
// the camera-point rows from pullBack with identity row blocks (G = Gv = I, Hv = 0), as the
// perception residuals call it.
template <typename S>
Mat<S, 10, kNx + kNu> analyticJacobian(const CameraModel<S>& cam, const Vec<S, kNx>& x,
                                       const Vec<S, kNu>& u, const Vec3<S>& p_f,
                                       const Vec3<S>& v_f) {
  CameraKinematics<S> t;
  CameraProjection<S> out;
  cam.kinematics(x, u, p_f, v_f, t, out);
  const Mat3<S> eye = Mat3<S>::Identity();
  Mat<S, 3, 7> dpc_dpq;
  Mat<S, 3, kNx> dpcdot_dx;
  Mat<S, 3, 3> dpcdot_dw;
  cam.template pullBack<3, 3>(t, x, u, eye, eye, Mat3<S>::Zero(), dpc_dpq, dpcdot_dx, dpcdot_dw);
  ImageJacobians<S> image;
  cam.projectImageWithJacobians(x, u, p_f, v_f, out, image);
  Mat<S, 10, kNx + kNu> a = Mat<S, 10, kNx + kNu>::Zero();  // p_c, s: no v, no u; s_dot: no thrust
  a.template block<3, 7>(0, 0) = dpc_dpq;
  a.template block<3, kNx>(3, 0) = dpcdot_dx;
  a.template block<3, 3>(3, kNx + su::kRate) = dpcdot_dw;
  a.template block<2, 7>(6, 0) = image.ds_dpq;
  a.template block<2, kNx>(8, 0) = image.dsdot_dx;
  a.template block<2, 3>(8, kNx + su::kRate) = image.dsdot_dw;
  return a;
}

// Central differences of the double-precision chain (step 1e-6).
Mat<double, 10, kNx + kNu> centralDifferences(const CameraModel<double>& cam,
                                              const Vec<double, kNx>& x,
                                              const Vec<double, kNu>& u, const Vec3<double>& p_f,
                                              const Vec3<double>& v_f) {
  const double h = 1e-6;
  Mat<double, 10, kNx + kNu> fd;
  for (int j = 0; j < kNx + kNu; ++j) {
    Vec<double, kNx> xp = x, xm = x;
    Vec<double, kNu> up = u, um = u;
    if (j < kNx) { xp[j] += h; xm[j] -= h; }
    else { up[j - kNx] += h; um[j - kNx] -= h; }
    fd.col(j) = (stacked(cam, xp, up, p_f, v_f) - stacked(cam, xm, um, p_f, v_f)) / (2 * h);
  }
  return fd;
}

template <typename S>
CameraModel<S> cameraOf(const Sample& s, double fx, double fy) {
  CameraModel<S> cam;
  EXPECT_EQ(cam.setExtrinsics(s.p_B_C.cast<S>(), s.q_B_C.cast<S>()), Status::kOk);
  EXPECT_EQ(cam.setFocalLengths(S(fx), S(fy)), Status::kOk);
  return cam;
}

// Samples whose depth lies within 1e-4 m of a kink of z_eff (0 or 2a) are skipped: the second
// derivative of z_eff jumps there, so a difference quotient across it is not a derivative.
bool nearKink(const CameraModel<double>& cam, const Sample& s) {
  CameraProjection<double> out;
  cam.project(s.x, s.u, s.p_f, s.v_f, out);
  const double z = out.p_c[2], a = cam.minDepth();
  return std::abs(z) < 1e-4 || std::abs(z - 2 * a) < 1e-4;
}

TEST(CameraProjection, JacobiansMatchCentralDifferencesInDouble) {
  std::mt19937 rng(11);
  int checked = 0, behind = 0, in_band = 0;
  for (int k = 0; k < 2000; ++k) {
    const Sample s = randomSample(rng);
    const CameraModel<double> cam = cameraOf<double>(s, 1.0, 1.0);
    if (nearKink(cam, s)) continue;
    const auto an = analyticJacobian(cam, s.x, s.u, s.p_f, s.v_f);
    const auto fd = centralDifferences(cam, s.x, s.u, s.p_f, s.v_f);
    for (int r = 0; r < 10; ++r) {
      const double err = (an.row(r) - fd.row(r)).norm() / (1.0 + fd.row(r).norm());
      ASSERT_LT(err, 1e-6) << "sample " << k << " row " << r;
    }
    CameraProjection<double> out;
    cam.project(s.x, s.u, s.p_f, s.v_f, out);
    behind += out.p_c[2] < 0;
    in_band += out.p_c[2] >= 0 && out.p_c[2] < 2 * cam.minDepth();
    ++checked;
  }
  EXPECT_GE(checked, 1000);
  EXPECT_GT(behind, 100);  // the behind-the-camera branch was exercised
  EXPECT_GT(in_band, 5);   // and the quadratic floor band
}

TEST(CameraProjection, JacobiansWithPixelFocalLengthsMatchCentralDifferences) {
  std::mt19937 rng(12);
  int checked = 0;
  for (int k = 0; k < 1000; ++k) {
    const Sample s = randomSample(rng);
    const CameraModel<double> cam = cameraOf<double>(s, 260.0, 240.0);
    if (nearKink(cam, s)) continue;
    const auto an = analyticJacobian(cam, s.x, s.u, s.p_f, s.v_f);
    const auto fd = centralDifferences(cam, s.x, s.u, s.p_f, s.v_f);
    for (int r = 0; r < 10; ++r) {
      const double err = (an.row(r) - fd.row(r)).norm() / (1.0 + fd.row(r).norm());
      ASSERT_LT(err, 1e-6) << "sample " << k << " row " << r;
    }
    ++checked;
  }
  EXPECT_GE(checked, 990);
}

// Float Jacobians against central differences of the same chain evaluated in double: the float
// rounding of the analytic formulas is what is checked, not the (poor) float difference quotient.
// Float tolerance: the 1e-3 on every target. On 32-bit ARM this holds only because
// Eigen's approximate NEON division is switched off (firmware/common/eigen_exact_float.hpp);
// with it, the image-velocity rows near the depth floor reached 1.2e-2.
constexpr double kFloatJacobianTolerance = 1e-3;

TEST(CameraProjection, FloatJacobiansMatchCentralDifferences) {
  std::mt19937 rng(13);
  int checked = 0;
  for (int k = 0; k < 1500; ++k) {
    Sample s = randomSample(rng);
    // evaluate both at the float-representable point
    s.x = s.x.cast<float>().cast<double>();
    s.u = s.u.cast<float>().cast<double>();
    s.p_f = s.p_f.cast<float>().cast<double>();
    s.v_f = s.v_f.cast<float>().cast<double>();
    s.p_B_C = s.p_B_C.cast<float>().cast<double>();
    s.q_B_C = s.q_B_C.cast<float>().cast<double>();
    const CameraModel<double> cam_d = cameraOf<double>(s, 1.0, 1.0);
    if (nearKink(cam_d, s)) continue;
    const CameraModel<float> cam_f = cameraOf<float>(s, 1.0, 1.0);
    const auto an = analyticJacobian(cam_f, s.x.cast<float>().eval(), s.u.cast<float>().eval(),
                                     s.p_f.cast<float>().eval(), s.v_f.cast<float>().eval());
    const auto fd = centralDifferences(cam_d, s.x, s.u, s.p_f, s.v_f);
    for (int r = 0; r < 10; ++r) {
      const double err =
          (an.row(r).cast<double>() - fd.row(r)).norm() / (1.0 + fd.row(r).norm());
      ASSERT_LT(err, kFloatJacobianTolerance) << "sample " << k << " row " << r;
    }
    ++checked;
  }
  EXPECT_GE(checked, 1000);
}

// Integrates the dynamics with RK4 under a smooth, time-varying input and compares s_dot with the
// central difference of s along the trajectory, for a static and a moving point.
struct Trajectory {
  QuadrotorDynamics<double> f;
  Vec<double, kNu> input(double t) const {
    return Vec<double, kNu>(10.5 + 2.0 * std::sin(3.0 * t), 1.2 * std::sin(2.0 * t),
                            -0.8 * std::cos(1.5 * t), 0.6 + 0.5 * std::sin(t));
  }
  Vec<double, kNx> step(const Vec<double, kNx>& x, double t, double dt) const {
    Vec<double, kNx> y = x;
    rk4Step([&](double s, const Vec<double, kNx>& z, Vec<double, kNx>& zdot) { f.evaluate(z, input(t + s), zdot); },
            dt, y);
    return y;
  }
};

void checkImageVelocityAlongTrajectory(const CameraModel<double>& cam, Vec<double, kNx> x,
                                       const Vec3<double>& p_f0, const Vec3<double>& v_f,
                                       double duration_s, int* behind_ticks,
                                       int* band_ticks) {
  const Trajectory traj;
  const double dt = 1e-4;
  const int steps = int(duration_s / dt);
  auto projectAt = [&](const Vec<double, kNx>& xk, double t) {
    CameraProjection<double> out;
    cam.project(xk, traj.input(t), p_f0 + t * v_f, v_f, out);
    return out;
  };
  CameraProjection<double> prev = projectAt(x, 0.0);
  x = traj.step(x, 0.0, dt);
  CameraProjection<double> cur = projectAt(x, dt);
  for (int k = 1; k + 1 < steps; ++k) {
    const double t = k * dt;
    const Vec<double, kNx> x_next = traj.step(x, t, dt);
    const CameraProjection<double> next = projectAt(x_next, t + dt);
    // The second derivative of z_eff jumps at depth 0 and 2a: a central difference straddling
    // a kink is only first-order accurate there, so those (few) steps are not compared.
    const double a = cam.minDepth();
    const double z_lo = std::min(prev.p_c[2], next.p_c[2]), z_hi = std::max(prev.p_c[2], next.p_c[2]);
    const bool straddles = (z_lo <= 0.0 && z_hi >= 0.0) || (z_lo <= 2 * a && z_hi >= 2 * a);
    *behind_ticks += cur.p_c[2] < 0;
    *band_ticks += cur.p_c[2] >= 0 && cur.p_c[2] < 2 * a;
    if (straddles) {
      prev = cur;
      cur = next;
      x = x_next;
      continue;
    }
    const Vec2<double> fd = (next.s - prev.s) / (2 * dt);
    ASSERT_LT((fd - cur.s_dot).norm() / (1.0 + cur.s_dot.norm()), 1e-5) << "t = " << t;
    const Vec3<double> fd_pc = (next.p_c - prev.p_c) / (2 * dt);
    ASSERT_LT((fd_pc - cur.p_c_dot).norm() / (1.0 + cur.p_c_dot.norm()), 1e-6) << "t = " << t;
    prev = cur;
    cur = next;
    x = x_next;
  }
}

TEST(CameraProjection, ImageVelocityIsTheTimeDerivativeOfTheProjectionForAStaticPoint) {
  CameraModel<double> cam;
  ASSERT_EQ(cam.setExtrinsics(Vec3<double>(0.05, -0.02, 0.03), kDown45), Status::kOk);
  ASSERT_EQ(cam.setFocalLengths(260.0, 250.0), Status::kOk);
  Vec<double, kNx> x = levelState<double>();
  x.segment<3>(sx::kVel) << 1.0, 0.3, 0.2;
  int behind = 0, band = 0;
  checkImageVelocityAlongTrajectory(cam, x, Vec3<double>(2.0, 0.5, -1.5), Vec3<double>::Zero(),
                                    1.5, &behind, &band);
}

TEST(CameraProjection, ImageVelocityIsTheTimeDerivativeOfTheProjectionForAMovingPoint) {
  CameraModel<double> cam;
  ASSERT_EQ(cam.setExtrinsics(Vec3<double>(0.1, 0.0, -0.02), kDown45), Status::kOk);
  Vec<double, kNx> x = levelState<double>();
  x.segment<3>(sx::kVel) << 0.5, -0.4, 0.1;
  int behind = 0, band = 0;
  checkImageVelocityAlongTrajectory(cam, x, Vec3<double>(3.0, -1.0, -2.0),
                                    Vec3<double>(-0.7, 0.9, 0.3), 1.5, &behind, &band);
}

// A forward-looking camera flies past a point: its depth goes from 1 m through the floor band to
// behind the camera, and s_dot stays the derivative of s all the way.
TEST(CameraProjection, ImageVelocityStaysConsistentThroughTheDepthFloorAndBehindTheCamera) {
  CameraModel<double> cam;
  // camera z = body x, camera x = -body y, camera y = -body z
  Mat3<double> R_BC;
  R_BC << 0, 0, 1, -1, 0, 0, 0, -1, 0;
  const Eigen::Quaterniond qe(R_BC);
  ASSERT_EQ(cam.setExtrinsics(Vec3<double>::Zero(), Vec4<double>(qe.w(), qe.x(), qe.y(), qe.z())),
            Status::kOk);
  Vec<double, kNx> x = levelState<double>();
  x.segment<3>(sx::kVel) << 5.0, 0.0, 0.0;
  int behind = 0, band = 0;
  checkImageVelocityAlongTrajectory(cam, x, Vec3<double>(1.0, 0.3, 0.2), Vec3<double>::Zero(),
                                    0.6, &behind, &band);
  EXPECT_GT(behind, 100);
  EXPECT_GT(band, 100);
}

TEST(CameraProjection, PointAheadAndBelowAt45DegreesProjectsToTheImageCentre) {
  const CameraModel<double> cam = downCamera45<double>();
  CameraProjection<double> out;
  cam.project(levelState<double>(), Vec<double, kNu>(9.81, 0, 0, 0), Vec3<double>(2.0, 0.0, -2.0),
              Vec3<double>::Zero(), out);
  EXPECT_TRUE(out.in_front);
  EXPECT_NEAR(out.s[0], 0.0, 1e-4);
  EXPECT_NEAR(out.s[1], 0.0, 1e-4);
  EXPECT_NEAR(out.p_c[2], 2.0 * std::sqrt(2.0), 1e-5);
}

TEST(CameraProjection, PointToTheLeftProjectsLeftAndPointAboveProjectsUp) {
  const CameraModel<double> cam = downCamera45<double>();
  const Vec<double, kNu> u(9.81, 0, 0, 0);
  CameraProjection<double> left, above;
  cam.project(levelState<double>(), u, Vec3<double>(2.0, 0.5, -2.0), Vec3<double>::Zero(), left);
  cam.project(levelState<double>(), u, Vec3<double>(2.0, 0.0, -1.5), Vec3<double>::Zero(), above);
  EXPECT_LT(left.s[0], -10.0);  // image x to the right: left of the vehicle is u < 0
  EXPECT_NEAR(left.s[1], 0.0, 1e-3);
  EXPECT_LT(above.s[1], -10.0);  // image y down: above the optical axis is v < 0
  EXPECT_NEAR(above.s[0], 0.0, 1e-3);
}

TEST(CameraProjection, PinholeIsExactInFrontBeyondTwiceTheMinimumDepth) {
  std::mt19937 rng(5);
  int checked = 0;
  for (int k = 0; k < 500; ++k) {
    const Sample s = randomSample(rng);
    const CameraModel<double> cam = cameraOf<double>(s, 260.0, 250.0);
    CameraProjection<double> out;
    cam.project(s.x, s.u, s.p_f, s.v_f, out);
    if (out.p_c[2] < 2 * cam.minDepth()) continue;
    EXPECT_TRUE(out.in_front);
    EXPECT_DOUBLE_EQ(out.s[0], 260.0 * out.p_c[0] / out.p_c[2]);
    EXPECT_DOUBLE_EQ(out.s[1], 250.0 * out.p_c[1] / out.p_c[2]);
    // paper Eq. 6 (quotient rule) holds exactly here
    const double z2 = out.p_c[2] * out.p_c[2];
    EXPECT_NEAR(out.s_dot[0],
                260.0 * (out.p_c_dot[0] * out.p_c[2] - out.p_c[0] * out.p_c_dot[2]) / z2,
                1e-9 * (1.0 + std::abs(out.s_dot[0])));
    ++checked;
  }
  EXPECT_GT(checked, 100);
}

// view() (the log's and the SIL camera's exact pinhole) and project() (the OCP's floored form)
// are one formula: the same camera point everywhere, the same image position where the floor is
// inactive, and nothing in the image at or behind the caller's minimum depth.
TEST(CameraProjection, ViewIsTheSameProjectionWithoutTheDepthFloor) {
  std::mt19937 rng(11);
  int in_front = 0, behind = 0;
  for (int k = 0; k < 500; ++k) {
    const Sample s = randomSample(rng);
    const CameraModel<double> cam = cameraOf<double>(s, 260.0, 250.0);
    CameraProjection<double> out;
    cam.project(s.x, s.u, s.p_f, s.v_f, out);
    const Mat3<double> R_WB = quat::toRotationMatrix(Vec4<double>(s.x.segment<4>(sx::kQuat)));
    const double min_depth = 0.3;
    const CameraView<double> seen = cam.view(R_WB, s.x.segment<3>(sx::kPos), s.p_f, min_depth);
    EXPECT_LT((seen.p_c - out.p_c).norm(), 1e-12 * (1.0 + out.p_c.norm()));
    EXPECT_EQ(seen.in_front, seen.p_c[2] > min_depth);
    if (!seen.in_front) {
      EXPECT_EQ(seen.s, Vec2<double>::Zero());
      ++behind;
      continue;
    }
    EXPECT_NEAR(seen.s[0], 260.0 * seen.p_c[0] / seen.p_c[2], 1e-9 * (1.0 + std::abs(seen.s[0])));
    EXPECT_NEAR(seen.s[1], 250.0 * seen.p_c[1] / seen.p_c[2], 1e-9 * (1.0 + std::abs(seen.s[1])));
    if (out.p_c[2] >= 2 * cam.minDepth()) {
      EXPECT_LT((seen.s - out.s).norm(), 1e-9 * (1.0 + out.s.norm()));
    }
    ++in_front;
  }
  EXPECT_GT(in_front, 100);
  EXPECT_GT(behind, 100);
}

// Sweeps a point along the optical axis direction from in front, through zero depth, to behind.
TEST(CameraProjection, DepthFloorKeepsTheProjectionFiniteContinuousAndSignStable) {
  const CameraModel<double> cam = downCamera45<double>();
  const double a = cam.minDepth();
  const Vec<double, kNu> u(9.81, 0.3, -0.2, 0.4);
  Vec<double, kNx> x = levelState<double>();
  x.segment<3>(sx::kVel) << 0.5, 0.2, -0.1;
  // camera axes in world for a level vehicle
  const Mat3<double> R_WC = quat::toRotationMatrix(cam.q_B_C());
  const Vec3<double> lateral = 0.3 * R_WC.col(0) + 0.2 * R_WC.col(1);  // p_cx = 0.3, p_cy = 0.2
  CameraProjection<double> prev;
  bool first = true;
  const double dz = 1e-4;
  for (double z = 1.0; z > -1.0; z -= dz) {
    CameraProjection<double> out;
    cam.project(x, u, lateral + z * R_WC.col(2), Vec3<double>::Zero(), out);
    ASSERT_NEAR(out.p_c[2], z, 1e-9);
    ASSERT_TRUE(out.s.allFinite() && out.s_dot.allFinite()) << "z = " << z;
    ASSERT_GE(out.depth_eff_m, a);
    EXPECT_EQ(out.in_front, z > 0);
    // bounded: |s| <= |p_c,xy| / a
    ASSERT_LE(std::abs(out.s[0]), 260.0 * 0.3 / a + 1e-9);
    // never flips sign: s keeps the sign of (p_cx, p_cy)
    ASSERT_GT(out.s[0], 0.0);
    ASSERT_GT(out.s[1], 0.0);
    if (!first) {
      // continuity: the step of s is bounded by the largest slope times the step
      ASSERT_LT((out.s - prev.s).norm(), 260.0 * 0.4 / (a * a) * dz * 1.01) << "z = " << z;
      ASSERT_LT((out.s_dot - prev.s_dot).norm(), 1.0 + 1e3 * dz * 260.0) << "z = " << z;
    }
    prev = out;
    first = false;
  }
  // behind the camera the projection is the floor value fx p_cx / a, not a mirrored point
  CameraProjection<double> behind;
  cam.project(x, u, lateral - 0.5 * R_WC.col(2), Vec3<double>::Zero(), behind);
  EXPECT_FALSE(behind.in_front);
  EXPECT_NEAR(behind.s[0], 260.0 * 0.3 / a, 1e-6);
}

TEST(CameraProjection, DepthFloorIsC1AtBothKinks) {
  const double a = 0.1;
  for (double z0 : {0.0, 2 * a}) {
    const DepthFloor<double> lo = depthFloor(z0 - 1e-9, a);
    const DepthFloor<double> hi = depthFloor(z0 + 1e-9, a);
    EXPECT_NEAR(lo.value, hi.value, 1e-8);
    EXPECT_NEAR(lo.d1, hi.d1, 1e-7);
  }
  EXPECT_DOUBLE_EQ(depthFloor(-3.0, a).value, a);
  EXPECT_DOUBLE_EQ(depthFloor(0.0, a).value, a);
  EXPECT_DOUBLE_EQ(depthFloor(0.5, a).value, 0.5);
}

TEST(CameraProjection, RefusesBadParameters) {
  CameraModel<float> cam;
  EXPECT_EQ(cam.setExtrinsics(Vec3<float>::Zero(), Vec4<float>(1, 1, 0, 0)), Status::kInvalidArgument);
  EXPECT_EQ(cam.setExtrinsics(Vec3<float>(NAN, 0, 0), Vec4<float>(1, 0, 0, 0)), Status::kNonFiniteInput);
  EXPECT_EQ(cam.setFocalLengths(0.0f, 1.0f), Status::kInvalidArgument);
  EXPECT_EQ(cam.setMinDepth(-0.1f), Status::kInvalidArgument);
  EXPECT_EQ(cam.setMinDepth(INFINITY), Status::kNonFiniteInput);
  EXPECT_FLOAT_EQ(cam.minDepth(), 0.1f);
}

}  // namespace
}  // namespace pampc
