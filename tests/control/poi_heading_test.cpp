// The two-step heading (firmware/control/poi_heading.hpp): the reference heading that aims the
// camera's optical axis (horizontally) at the point of interest, tilt kept.
#include "firmware/control/poi_heading.hpp"

#include <gtest/gtest.h>

#include <cmath>

namespace pampc {
namespace {

const Vec4<double> kDown45(0.2705981, -0.6532815, 0.6532815, -0.2705981);

NodeReference<double> tiltedReference(const Vec3<double>& p, double yaw) {
  NodeReference<double> r;
  r.x_ref.segment<3>(sx::kPos) = p;
  r.x_ref.segment<4>(sx::kQuat) = quat::fromThrustAxisAndYaw(Vec3<double>(0.4, -0.3, 1.0), yaw);
  r.free_heading = true;
  return r;
}

// The horizontal direction of the camera's optical axis for a body attitude q.
double opticalAxisAzimuth(const Vec4<double>& q, const Vec4<double>& q_B_C) {
  const Vec3<double> axis_w = quat::rotate(q, quat::rotate(q_B_C, Vec3<double>(0, 0, 1)));
  return std::atan2(axis_w[1], axis_w[0]);
}

TEST(PoiHeading, ForwardLookingCameraHasNoYawOffsetAndASideCameraHasNinetyDegrees) {
  double off = 1.0;
  ASSERT_TRUE(cameraYawOffset(kDown45, off));
  EXPECT_NEAR(off, 0.0, 1e-6);
  // camera looking out of the body's left side (optical axis along body +y)
  const Vec4<double> left = quat::multiply(quat::fromYaw(M_PI / 2), Vec4<double>(0.5, -0.5, 0.5, -0.5));
  ASSERT_NEAR(quat::rotate(left, Vec3<double>(0, 0, 1))[1], 1.0, 1e-9);
  ASSERT_TRUE(cameraYawOffset(left, off));
  EXPECT_NEAR(off, M_PI / 2, 1e-6);
}

TEST(PoiHeading, DownLookingCameraCannotBeAimedByHeading) {
  double off = 0.0;
  const Vec4<double> down(0.0, 1.0, 0.0, 0.0);  // camera z = body -z
  EXPECT_FALSE(cameraYawOffset(down, off));
}

TEST(PoiHeading, AimsTheOpticalAxisAtThePointAndKeepsTheTilt) {
  const Vec4<double> q_B_C = kDown45;
  double off = 0.0;
  ASSERT_TRUE(cameraYawOffset(q_B_C, off));
  for (const Vec3<double>& poi : {Vec3<double>(3, 1, 0), Vec3<double>(-2, -2, 0.5), Vec3<double>(0, 4, 2)}) {
    NodeReference<double> r = tiltedReference(Vec3<double>(0.5, 0.2, 1.0), 2.0);
    const Vec3<double> thrust_before = quat::toRotationMatrix(Vec4<double>(r.x_ref.segment<4>(sx::kQuat))).col(2);
    ASSERT_TRUE(aimHeadingAt(r, poi, q_B_C, off));
    EXPECT_FALSE(r.free_heading);
    const Vec4<double> q = r.x_ref.segment<4>(sx::kQuat);
    EXPECT_LT((quat::toRotationMatrix(q).col(2) - thrust_before).norm(), 1e-9);
    const Vec3<double> d = poi - Vec3<double>(0.5, 0.2, 1.0);
    const double err = std::remainder(opticalAxisAzimuth(q, q_B_C) - std::atan2(d[1], d[0]), 2 * M_PI);
    EXPECT_LT(std::fabs(err), 2e-3) << poi[0] << "," << poi[1];
  }
  // level reference: exact
  NodeReference<double> level;
  level.x_ref.segment<4>(sx::kQuat) = quat::identity<double>();
  ASSERT_TRUE(aimHeadingAt(level, Vec3<double>(-1, 1, 0), q_B_C, off));
  EXPECT_NEAR(opticalAxisAzimuth(Vec4<double>(level.x_ref.segment<4>(sx::kQuat)), q_B_C), 3 * M_PI / 4, 1e-6);
}

TEST(PoiHeading, PointAboveThePositionLeavesTheReferenceAlone) {
  NodeReference<double> r = tiltedReference(Vec3<double>(1, 1, 1), 0.3);
  const NodeReference<double> before = r;
  EXPECT_FALSE(aimHeadingAt(r, Vec3<double>(1.05, 0.95, 0.0), kDown45, 0.0));
  EXPECT_EQ(r.x_ref, before.x_ref);
  EXPECT_TRUE(r.free_heading);
  EXPECT_FALSE(aimHeadingAt(r, Vec3<double>(NAN, 0, 0), kDown45, 0.0));
  EXPECT_EQ(r.x_ref, before.x_ref);
}

}  // namespace
}  // namespace pampc
