// The perception residual (firmware/model/perception_residual.hpp): Jacobians of both forms
// against central differences in front of, beside and behind the camera, the property the
// bearing form exists for (its only minimum is the point on the optical axis in front), and the
// field-of-view rows (zero inside the image less its margin, growing outside).
#include "firmware/model/perception_residual.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "firmware/model/quaternion.hpp"

namespace pampc {
namespace {

const Vec4<double> kDown45(0.2705981, -0.6532815, 0.6532815, -0.2705981);

// 640 x 480, f = 260 px, principal point at the centre, 40 px margin
template <typename T = double>
ImageBounds<T> image() {
  const T tan_x = T(320.0 - 40.0) / T(260.0), tan_y = T(240.0 - 40.0) / T(260.0);
  return ImageBounds<T>::fromTangents(tan_x, tan_x, tan_y, tan_y);
}

CameraModel<double> camera() {
  CameraModel<double> cam;
  EXPECT_EQ(cam.setExtrinsics(Vec3<double>(0.05, 0.0, -0.02), kDown45), Status::kOk);
  return cam;  // normalised image coordinates, as the OCP holds it
}

constexpr int kRows = 7;  // [r_pq (5), r_vel (2)]
using Rows = Vec<double, kRows>;
using Jac = Mat<double, kRows, kNx + kNu>;

PerceptionRows<double> evaluate(const CameraModel<double>& cam, PerceptionResidualForm form,
                                const Vec<double, kNx>& x, const Vec<double, kNu>& u, const Vec3<double>& p_f,
                                const Vec3<double>& v_f) {
  PerceptionRows<double> r;
  perceptionRows(cam, form, image(), x, u, p_f, v_f, r);
  return r;
}

// Stacked rows as a function of z = (x, u).
Rows rows(const CameraModel<double>& cam, PerceptionResidualForm form, const Vec<double, kNx>& x,
          const Vec<double, kNu>& u, const Vec3<double>& p_f, const Vec3<double>& v_f) {
  const PerceptionRows<double> r = evaluate(cam, form, x, u, p_f, v_f);
  Rows y;
  y << r.r_pq, r.r_vel;
  return y;
}

Jac analytic(const CameraModel<double>& cam, PerceptionResidualForm form, const Vec<double, kNx>& x,
             const Vec<double, kNu>& u, const Vec3<double>& p_f, const Vec3<double>& v_f) {
  const PerceptionRows<double> r = evaluate(cam, form, x, u, p_f, v_f);
  Jac j = Jac::Zero();
  j.block<5, 7>(0, 0) = r.dpq;
  j.block<2, kNx>(5, 0) = r.dvel_dx;
  j.block<2, 3>(5, kNx + su::kRate) = r.dvel_dw;
  return j;
}

Jac centralDifferences(const CameraModel<double>& cam, PerceptionResidualForm form, const Vec<double, kNx>& x,
                       const Vec<double, kNu>& u, const Vec3<double>& p_f, const Vec3<double>& v_f) {
  const double h = 1e-6;
  Jac fd;
  for (int c = 0; c < kNx + kNu; ++c) {
    Vec<double, kNx> xp = x, xm = x;
    Vec<double, kNu> up = u, um = u;
    if (c < kNx) {
      xp[c] += h;
      xm[c] -= h;
    } else {
      up[c - kNx] += h;
      um[c - kNx] -= h;
    }
    fd.col(c) = (rows(cam, form, xp, up, p_f, v_f) - rows(cam, form, xm, um, p_f, v_f)) / (2 * h);
  }
  return fd;
}

// The world point that the camera sees at angle_deg from its optical axis, range_m away, turned
// mostly upwards (about an axis near the camera's x axis, slightly off it).
Vec3<double> pointAtAngle(const CameraModel<double>& cam, const Vec<double, kNx>& x, double angle_deg,
                          double range_m) {
  const double a = angle_deg * M_PI / 180.0;
  const Vec3<double> dir(0.1 * std::sin(a), -std::sin(a), std::cos(a));
  const Vec3<double> p_c = range_m * (std::fabs(a) < 1e-12 ? Vec3<double>(0, 0, 1) : Vec3<double>(dir.normalized()));
  const Mat3<double> R_WB = quat::toRotationMatrix(Vec4<double>(x.segment<4>(sx::kQuat)));
  const Mat3<double> R_BC = quat::toRotationMatrix(cam.q_B_C());
  return x.segment<3>(sx::kPos) + R_WB * (cam.p_B_C() + R_BC * p_c);
}

Vec<double, kNx> hoverState() {
  Vec<double, kNx> x = Vec<double, kNx>::Zero();
  x.segment<3>(sx::kPos) << 0.3, -0.2, 1.0;
  x.segment<4>(sx::kQuat) = Vec4<double>(quat::multiply(quat::fromYaw(0.4), Vec4<double>(0.99, 0.05, -0.08, 0.0)))
                                .normalized();
  x.segment<3>(sx::kVel) << 0.7, -0.4, 0.2;
  return x;
}

class PerceptionResidualJacobians : public ::testing::TestWithParam<PerceptionResidualForm> {};

TEST_P(PerceptionResidualJacobians, MatchCentralDifferencesAtRandomPoints) {
  const CameraModel<double> cam = camera();
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> uni(-1.0, 1.0);
  for (int trial = 0; trial < 200; ++trial) {
    Vec<double, kNx> x = hoverState();
    x.segment<3>(sx::kPos) += Vec3<double>(uni(rng), uni(rng), uni(rng));
    x.segment<4>(sx::kQuat) = Vec4<double>(uni(rng), uni(rng), uni(rng), uni(rng)).normalized();
    x.segment<3>(sx::kVel) = 3.0 * Vec3<double>(uni(rng), uni(rng), uni(rng));
    Vec<double, kNu> u;
    u << 9.81, 3.0 * uni(rng), 3.0 * uni(rng), 2.0 * uni(rng);
    const Vec3<double> p_f = 4.0 * Vec3<double>(uni(rng), uni(rng), uni(rng));
    const Vec3<double> v_f = Vec3<double>(uni(rng), uni(rng), uni(rng));
    const auto a = analytic(cam, GetParam(), x, u, p_f, v_f);
    const auto fd = centralDifferences(cam, GetParam(), x, u, p_f, v_f);
    ASSERT_LT((a - fd).cwiseAbs().maxCoeff(), 1e-6 * (1.0 + fd.cwiseAbs().maxCoeff())) << "trial " << trial;
  }
}

TEST_P(PerceptionResidualJacobians, MatchCentralDifferencesFarOffTheAxisAndBehindTheCamera) {
  const CameraModel<double> cam = camera();
  const Vec<double, kNx> x = hoverState();
  Vec<double, kNu> u;
  u << 9.81, 0.3, -0.5, 0.8;
  for (double angle : {0.0, 30.0, 89.0, 90.0, 91.0, 150.0, 179.0, 180.0}) {
    for (double range : {0.05, 0.5, 3.0}) {
      const Vec3<double> p_f = pointAtAngle(cam, x, angle, range);
      Jac a = analytic(cam, GetParam(), x, u, p_f, Vec3<double>(0.2, 0, 0));
      Jac fd = centralDifferences(cam, GetParam(), x, u, p_f, Vec3<double>(0.2, 0, 0));
      if (GetParam() == PerceptionResidualForm::kImagePlane && std::fabs(angle - 90.0) < 1.5)
        continue;  // the depth floor's kinks (C1, not C2) sit here: differences straddle them
      EXPECT_TRUE(a.allFinite());
      EXPECT_LT((a - fd).cwiseAbs().maxCoeff(), 1e-5 * (1.0 + fd.cwiseAbs().maxCoeff()))
          << "angle " << angle << " range " << range;
    }
  }
}

INSTANTIATE_TEST_SUITE_P(BothForms, PerceptionResidualJacobians,
                         ::testing::Values(PerceptionResidualForm::kBearing, PerceptionResidualForm::kImagePlane));

const Vec3<double> kAtRest = Vec3<double>::Zero();

Vec<double, kNu> hoverInput() {
  Vec<double, kNu> u;
  u << 9.81, 0, 0, 0;
  return u;
}

Vec<double, kNu> turningInput() {
  Vec<double, kNu> u;
  u << 9.81, 0.2, -0.1, 0.3;
  return u;
}

double positionCost(const CameraModel<double>& cam, PerceptionResidualForm form, const Vec<double, kNx>& x,
                    const Vec3<double>& p_f) {
  return evaluate(cam, form, x, hoverInput(), p_f, kAtRest).r_pq.head<3>().squaredNorm();
}

TEST(PerceptionResidual, BearingCostGrowsStrictlyWithTheAngleFromTheAxisUpToStraightBehind) {
  const CameraModel<double> cam = camera();
  const Vec<double, kNx> x = hoverState();
  for (double range : {0.3, 2.0, 10.0}) {
    double previous = -1.0;
    for (double angle = 0.0; angle <= 180.0; angle += 1.0) {
      const double c = positionCost(cam, PerceptionResidualForm::kBearing, x, pointAtAngle(cam, x, angle, range));
      EXPECT_GT(c, previous) << "angle " << angle << " range " << range;
      previous = c;
    }
  }
}

TEST(PerceptionResidual, BearingGradientTurnsTheCameraTowardsAPointAt179Degrees) {
  // Gauss-Newton sees J' r: it must be non-zero in the attitude for a point nearly behind.
  const CameraModel<double> cam = camera();
  const Vec<double, kNx> x = hoverState();
  const PerceptionRows<double> r =
      evaluate(cam, PerceptionResidualForm::kBearing, x, hoverInput(), pointAtAngle(cam, x, 179.0, 2.0), kAtRest);
  const Vec<double, 7> g = r.dpq.topRows<3>().transpose() * r.r_pq.head<3>();
  EXPECT_GT(g.tail<4>().norm(), 1e-2);
  EXPECT_FALSE(r.in_front);
}

TEST(PerceptionResidual, ImagePlaneFormHasAFalseMinimumStraightBehindTheBearingFormDoesNot) {
  // Documents why the bearing form is the default: the paper's image coordinates vanish for a
  // point on the axis behind the camera as they do in front.
  const CameraModel<double> cam = camera();
  const Vec<double, kNx> x = hoverState();
  const Vec3<double> behind = pointAtAngle(cam, x, 180.0, 2.0);
  const Vec3<double> ahead = pointAtAngle(cam, x, 0.0, 2.0);
  EXPECT_NEAR(positionCost(cam, PerceptionResidualForm::kImagePlane, x, behind), 0.0, 1e-12);
  EXPECT_NEAR(positionCost(cam, PerceptionResidualForm::kImagePlane, x, ahead), 0.0, 1e-12);
  EXPECT_GT(positionCost(cam, PerceptionResidualForm::kBearing, x, behind), 3.9);  // ~ (2 k)^2
  EXPECT_LT(positionCost(cam, PerceptionResidualForm::kBearing, x, ahead), 1e-4);
}

TEST(PerceptionResidual, BearingAgreesWithNormalisedImageCoordinatesNearTheAxis) {
  const CameraModel<double> cam = camera();
  const Vec<double, kNx> x = hoverState();
  const Vec<double, kNu> u = turningInput();
  const Vec3<double> p_f = pointAtAngle(cam, x, 3.0, 4.0);
  const PerceptionRows<double> b = evaluate(cam, PerceptionResidualForm::kBearing, x, u, p_f, kAtRest);
  const PerceptionRows<double> s = evaluate(cam, PerceptionResidualForm::kImagePlane, x, u, p_f, kAtRest);
  EXPECT_NEAR(b.r_pq[1], s.r_pq[1], 2e-3 * std::fabs(s.r_pq[1]) + 1e-4);
  EXPECT_NEAR(b.r_vel[0], s.r_vel[0], 0.01 * std::fabs(s.r_vel[0]) + 1e-3);
  EXPECT_NEAR(b.r_vel[1], s.r_vel[1], 0.01 * std::fabs(s.r_vel[1]) + 1e-3);
}

TEST(PerceptionResidual, FiniteForAPointAtTheCameraCentre) {
  const CameraModel<double> cam = camera();
  const Vec<double, kNx> x = hoverState();
  const Vec<double, kNu> u = turningInput();
  const Vec3<double> at_camera = pointAtAngle(cam, x, 0.0, 0.0);
  for (auto form : {PerceptionResidualForm::kBearing, PerceptionResidualForm::kImagePlane}) {
    const PerceptionRows<double> r = evaluate(cam, form, x, u, at_camera, Vec3<double>(1, 2, 3));
    EXPECT_TRUE(r.r_pq.allFinite() && r.r_vel.allFinite() && r.dpq.allFinite() && r.dvel_dx.allFinite() &&
                r.dvel_dw.allFinite());
  }
}

TEST(PerceptionResidual, FloatRowsAndJacobiansMatchDouble) {
  const CameraModel<double> cam = camera();
  CameraModel<float> camf;
  ASSERT_EQ(camf.setExtrinsics(cam.p_B_C().cast<float>(), cam.q_B_C().cast<float>()), Status::kOk);
  const Vec<double, kNx> x = hoverState();
  const Vec<double, kNu> u = turningInput();
  for (double angle : {0.0, 40.0, 120.0, 179.0}) {
    const Vec3<double> p_f = pointAtAngle(cam, x, angle, 2.0);
    const PerceptionRows<double> d = evaluate(cam, PerceptionResidualForm::kBearing, x, u, p_f, kAtRest);
    const ImageBounds<float> imf = image<float>();
    PerceptionRows<float> f;
    perceptionRows(camf, PerceptionResidualForm::kBearing, imf, Vec<float, kNx>(x.cast<float>()),
                   Vec<float, kNu>(u.cast<float>()), Vec3<float>(p_f.cast<float>()), Vec3<float>(Vec3<float>::Zero()), f);
    EXPECT_LT((f.r_pq.cast<double>() - d.r_pq).cwiseAbs().maxCoeff(), 1e-5) << angle;
    EXPECT_LT((f.dpq.cast<double>() - d.dpq).cwiseAbs().maxCoeff(), 1e-4) << angle;
    EXPECT_LT((f.dvel_dx.cast<double>() - d.dvel_dx).cwiseAbs().maxCoeff(), 1e-4) << angle;
  }
}

// A point at image pixel (u, v) (principal point 320, 240, f = 260) at depth z.
Vec3<double> pointAtPixel(const CameraModel<double>& cam, const Vec<double, kNx>& x, double u_px, double v_px,
                          double z) {
  const Vec3<double> p_c((u_px - 320.0) / 260.0 * z, (v_px - 240.0) / 260.0 * z, z);
  const Mat3<double> R_WB = quat::toRotationMatrix(Vec4<double>(x.segment<4>(sx::kQuat)));
  return x.segment<3>(sx::kPos) + R_WB * (cam.p_B_C() + quat::toRotationMatrix(cam.q_B_C()) * p_c);
}

TEST(PerceptionResidual, FieldOfViewRowsAreZeroInsideTheMarginAndGrowTowardsAndBeyondTheBorder) {
  const CameraModel<double> cam = camera();
  const Vec<double, kNx> x = hoverState();
  auto fov = [&](double u_px, double v_px) -> Vec2<double> {  // a copy: the rows are a temporary
    return evaluate(cam, PerceptionResidualForm::kBearing, x, hoverInput(), pointAtPixel(cam, x, u_px, v_px, 3.0),
                    kAtRest).r_pq.tail<2>();
  };
  for (double u : {50.0, 320.0, 590.0})
    for (double v : {50.0, 240.0, 430.0}) EXPECT_EQ(fov(u, v), Vec2<double>::Zero()) << u << " " << v;
  double previous = 0.0;
  for (double u = 650.0; u < 1200.0; u += 50.0) {  // past the right margin (600 px) and the border
    const Vec2<double> r = fov(u, 240.0);
    EXPECT_GT(r[0], previous) << u;
    EXPECT_EQ(r[1], 0.0);
    previous = r[0];
  }
  EXPECT_GT(fov(320.0, -100.0)[1], 0.0);  // above the image
  EXPECT_GT(fov(-100.0, 240.0)[0], 0.0);  // left of it
  // the sine of the angle outside the margin, 100 px right of 600 px at f = 260 px (the smoothed
  // bearing is a little shorter than 1: 0.003)
  EXPECT_NEAR(fov(700.0, 240.0)[0], std::sin(std::atan(380.0 / 260.0) - std::atan(280.0 / 260.0)), 0.003);
}

// The world point at camera-frame position p_c.
Vec3<double> pointInCamera(const CameraModel<double>& cam, const Vec<double, kNx>& x, const Vec3<double>& p_c) {
  const Mat3<double> R_WB = quat::toRotationMatrix(Vec4<double>(x.segment<4>(sx::kQuat)));
  return x.segment<3>(sx::kPos) + R_WB * (cam.p_B_C() + quat::toRotationMatrix(cam.q_B_C()) * p_c);
}

// No field-of-view row pulls the point away from the image: over bearings all round the sphere
// (behind the camera included), a small turn towards the optical axis never raises the
// field-of-view cost. The larger of the two planes (instead of their sum) would, behind the
// camera, where it also had a ridge.
TEST(PerceptionResidual, FieldOfViewCostNeverRisesTowardsTheOpticalAxis) {
  const CameraModel<double> cam = camera();
  const Vec<double, kNx> x = hoverState();
  const Vec3<double> axis(0, 0, 1);
  auto fov_cost = [&](const Vec3<double>& dir) {
    return evaluate(cam, PerceptionResidualForm::kBearing, x, hoverInput(), pointInCamera(cam, x, 3.0 * dir),
                    kAtRest).r_pq.tail<2>().squaredNorm();
  };
  std::mt19937 rng(11);
  std::normal_distribution<double> gauss(0.0, 1.0);
  int behind = 0;
  for (int trial = 0; trial < 2000; ++trial) {
    const Vec3<double> dir = Vec3<double>(gauss(rng), gauss(rng), gauss(rng)).normalized();
    if (dir.z() < -0.999) continue;  // straight behind: no unique way towards the axis
    const Vec3<double> towards = (axis - dir.z() * dir).normalized();  // tangent to the great circle
    const double step = 0.5 * M_PI / 180.0;
    const Vec3<double> next = std::cos(step) * dir + std::sin(step) * towards;
    EXPECT_LE(fov_cost(next), fov_cost(dir) + 1e-12) << dir.x() << " " << dir.y() << " " << dir.z();
    if (dir.z() < 0.0) ++behind;
  }
  EXPECT_GT(behind, 500);  // the far side of the sphere was sampled
}

// Straight behind, the point is beyond reach; inside the image and just outside it, within. A
// smaller reach (10 deg) puts a point 19 deg outside the margin beyond it.
TEST(PerceptionResidual, FieldOfViewReachSeparatesNearPointsFromFarOnes) {
  const CameraModel<double> cam = camera();
  const Vec<double, kNx> x = hoverState();
  const PerceptionRows<double> r = evaluate(cam, PerceptionResidualForm::kBearing, x, hoverInput(),
                                            pointInCamera(cam, x, Vec3<double>(0.3, 0.2, -3.0)), kAtRest);
  EXPECT_GT(r.r_pq.tail<2>().minCoeff(), 0.0);
  EXPECT_FALSE(r.fov_within_reach);
  for (double u_px : {320.0, 700.0, 900.0}) {
    const PerceptionRows<double> near = evaluate(cam, PerceptionResidualForm::kBearing, x, hoverInput(),
                                                 pointAtPixel(cam, x, u_px, 240.0, 3.0), kAtRest);
    EXPECT_TRUE(near.fov_within_reach) << u_px;
  }
  ImageBounds<double> im = image();
  im.setReach(std::sin(10.0 * M_PI / 180.0));
  PerceptionRows<double> far;
  perceptionRows(cam, PerceptionResidualForm::kBearing, im, x, hoverInput(), pointAtPixel(cam, x, 900.0, 240.0, 3.0),
                 kAtRest, far);
  EXPECT_FALSE(far.fov_within_reach);
  EXPECT_GT(far.dpq.row(3).norm(), 1e-3);  // the rows themselves are not capped
}

// Behind the camera both planes of a pair are outside: their sum depends only on how far behind
// the point is, so the row has no ridge across the image's midline for a step to overshoot
// (the larger of the two, as before, changed by about cos(alpha) per unit of b_x across it).
TEST(PerceptionResidual, FieldOfViewRowHasNoRidgeBehindTheCamera) {
  const CameraModel<double> cam = camera();
  const Vec<double, kNx> x = hoverState();
  auto row_x = [&](double bx) {
    const Vec3<double> dir = Vec3<double>(bx, 0.95, -0.3).normalized();
    return evaluate(cam, PerceptionResidualForm::kBearing, x, hoverInput(), pointInCamera(cam, x, 3.0 * dir),
                    kAtRest).r_pq[3];
  };
  ASSERT_GT(row_x(0.0), 0.0);
  ASSERT_LT(row_x(0.0), 0.7);  // below its cap (0.733): the slope is non-zero
  for (double d : {0.01, -0.01}) EXPECT_LT(std::fabs(row_x(d) - row_x(0.0)), 1e-4) << d;
}

TEST(PerceptionResidual, FieldOfViewOffLeavesTheOtherRowsAsTheyAreAndZeroesItsOwn) {
  const CameraModel<double> cam = camera();
  const Vec<double, kNx> x = hoverState();
  const Vec3<double> p_f = pointAtPixel(cam, x, 800.0, -50.0, 2.0);  // outside: the rows are active
  PerceptionRows<double> on, off;
  perceptionRows(cam, PerceptionResidualForm::kBearing, image(), x, turningInput(), p_f, kAtRest, on, true);
  perceptionRows(cam, PerceptionResidualForm::kBearing, image(), x, turningInput(), p_f, kAtRest, off, false);
  EXPECT_GT(on.r_pq.tail<2>().minCoeff(), 0.0);
  EXPECT_EQ(off.r_pq.tail<2>(), Vec2<double>::Zero());
  EXPECT_EQ(off.dpq.bottomRows<2>().cwiseAbs().maxCoeff(), 0.0);
  EXPECT_EQ(off.r_pq.head<3>(), on.r_pq.head<3>());
  // without field-of-view rows the three bearing rows are pulled back on their own (a 3-row
  // product instead of 5): equal up to the rounding of the different kernel
  EXPECT_LT((off.dpq.topRows<3>() - on.dpq.topRows<3>()).cwiseAbs().maxCoeff(),
            1e-14 * (1.0 + on.dpq.topRows<3>().cwiseAbs().maxCoeff()));
  EXPECT_LT((off.dvel_dx - on.dvel_dx).cwiseAbs().maxCoeff(), 1e-14 * (1.0 + on.dvel_dx.cwiseAbs().maxCoeff()));
  EXPECT_FALSE(off.fov_active);
  EXPECT_TRUE(on.fov_active);
}

// The band (40 px inside the 40 px margin): zero rows that keep the nearest edge's Jacobian.
TEST(PerceptionResidual, FieldOfViewBandKeepsTheNearestEdgesJacobianAtZeroCost) {
  const CameraModel<double> cam = camera();
  const Vec<double, kNx> x = hoverState();
  ImageBounds<double> banded = image();
  const double tan_x = (320.0 - 80.0) / 260.0, tan_y = (240.0 - 80.0) / 260.0;
  banded.setBand(tan_x, tan_x, tan_y, tan_y);
  auto rows = [&](const ImageBounds<double>& im, double u_px, double v_px) {
    PerceptionRows<double> r;
    perceptionRows(cam, PerceptionResidualForm::kBearing, im, x, hoverInput(), pointAtPixel(cam, x, u_px, v_px, 3.0),
                   kAtRest, r);
    return r;
  };
  // in the band above the centre (v = 60 px: between the margin at 40 and the band's edge at 80)
  const PerceptionRows<double> in_band = rows(banded, 320.0, 60.0);
  EXPECT_EQ(in_band.r_pq[4], 0.0);
  EXPECT_GT(in_band.dpq.row(4).norm(), 1e-3);
  EXPECT_EQ(in_band.dpq.row(3).norm(), 0.0);  // far from the left and right edges
  // the same point without the band: zero rows, zero Jacobian
  EXPECT_EQ(rows(image(), 320.0, 60.0).dpq.row(4).norm(), 0.0);
  // deeper inside: nothing; beyond the margin: the plain hinge, band or not
  EXPECT_EQ(rows(banded, 320.0, 240.0).dpq.bottomRows<2>().norm(), 0.0);
  const PerceptionRows<double> out = rows(banded, 320.0, 20.0), plain = rows(image(), 320.0, 20.0);
  EXPECT_GT(out.r_pq[4], 0.0);
  EXPECT_EQ(out.r_pq[4], plain.r_pq[4]);
  EXPECT_EQ(out.dpq.row(4), plain.dpq.row(4));
  // the band's Jacobian is the one the hinge has just beyond the margin (continuous across it)
  EXPECT_LT((in_band.dpq.row(4) - rows(banded, 320.0, 39.0).dpq.row(4)).norm(),
            0.1 * in_band.dpq.row(4).norm());
}

TEST(PerceptionResidual, FieldOfViewJacobiansMatchCentralDifferencesOutsideTheImage) {
  const CameraModel<double> cam = camera();
  const Vec<double, kNx> x = hoverState();
  Vec<double, kNu> u;
  u << 9.81, 0.3, -0.5, 0.8;
  for (const auto& px : {Vec2<double>(800, 240), Vec2<double>(-200, 100), Vec2<double>(300, 700),
                         Vec2<double>(900, -300)}) {
    const Vec3<double> p_f = pointAtPixel(cam, x, px[0], px[1], 2.0);
    const Jac a = analytic(cam, PerceptionResidualForm::kBearing, x, u, p_f, kAtRest);
    const Jac fd = centralDifferences(cam, PerceptionResidualForm::kBearing, x, u, p_f, kAtRest);
    EXPECT_GT((a.block<2, 7>(3, 0).norm()), 1e-3) << px[0] << "," << px[1];
    EXPECT_LT((a - fd).cwiseAbs().maxCoeff(), 1e-6 * (1.0 + fd.cwiseAbs().maxCoeff())) << px[0] << "," << px[1];
  }
}

}  // namespace
}  // namespace pampc
