#include "firmware/model/quaternion.hpp"

#include <gtest/gtest.h>

#include <cmath>

namespace pampc {
namespace {

TEST(Quaternion, RotationMatrixMatchesEigenForRandomUnitQuaternions) {
  for (int k = 0; k < 100; ++k) {
    Vec4<double> q = Vec4<double>::Random();
    ASSERT_TRUE(quat::normalise(q));
    const Eigen::Quaterniond eq(q[0], q[1], q[2], q[3]);
    EXPECT_LT((quat::toRotationMatrix(q) - eq.toRotationMatrix()).norm(), 1e-12);
  }
}

TEST(Quaternion, ProductComposesRotations) {
  Vec4<double> a = Vec4<double>::Random(), b = Vec4<double>::Random();
  ASSERT_TRUE(quat::normalise(a));
  ASSERT_TRUE(quat::normalise(b));
  const Vec3<double> v(0.3, -1.2, 2.0);
  EXPECT_LT((quat::rotate(quat::multiply(a, b), v) - quat::rotate(a, quat::rotate(b, v))).norm(), 1e-12);
  EXPECT_LT((quat::multiply(a, quat::conjugate(a)) - quat::identity<double>()).norm(), 1e-12);
}

TEST(Quaternion, HemisphereAlignmentFlipsOnlyTheFarSign) {
  const Vec4<double> ref = quat::fromYaw(0.3);
  const Vec4<double> q = quat::fromYaw(0.5);
  EXPECT_EQ(quat::alignHemisphere(Vec4<double>(-q), ref), q);
  EXPECT_EQ(quat::alignHemisphere(q, ref), q);
}

TEST(Quaternion, NormaliseRefusesZeroAndNaN) {
  Vec4<double> z = Vec4<double>::Zero();
  EXPECT_FALSE(quat::normalise(z));
  Vec4<double> n(NAN, 0, 0, 1);
  EXPECT_FALSE(quat::normalise(n));
  EXPECT_TRUE(std::isnan(n[0]));  // left unchanged, the caller decides
}

TEST(Quaternion, YawOfNinetyDegreesTurnsForwardIntoLeft) {
  const Vec3<double> left = quat::rotate(quat::fromYaw(M_PI / 2), Vec3<double>(1, 0, 0));
  EXPECT_NEAR(left[0], 0.0, 1e-12);
  EXPECT_NEAR(left[1], 1.0, 1e-12);
}

TEST(Quaternion, ThrustAxisAndYawGiveThatAxisAndThatHeading) {
  for (double yaw : {-2.5, -0.3, 0.0, 1.0, 3.0}) {
    for (const Vec3<double>& axis : {Vec3<double>(0, 0, 1), Vec3<double>(0.3, -0.2, 1.0), Vec3<double>(-1.0, 0.5, 0.8)}) {
      const Vec4<double> q = quat::fromThrustAxisAndYaw(axis, yaw);
      EXPECT_NEAR(q.norm(), 1.0, 1e-12);
      const Mat3<double> r = quat::toRotationMatrix(q);
      EXPECT_LT((r.col(2) - axis.normalized()).norm(), 1e-12) << yaw;
      // body x lies in the plane of the thrust axis and the heading (body y is normal to the
      // heading), pointing along the heading
      const Vec3<double> heading(std::cos(yaw), std::sin(yaw), 0.0);
      EXPECT_NEAR(r.col(1).dot(heading), 0.0, 1e-12) << yaw;
      EXPECT_GT(r.col(0).dot(heading), 0.0) << yaw;
    }
  }
}

TEST(Quaternion, ThrustAxisThatCannotCarryTheVehicleGivesTheLevelAttitude) {
  const Vec4<double> level = quat::fromYaw(0.7);
  for (const Vec3<double>& axis : {Vec3<double>(0, 0, 0), Vec3<double>(1, 0, 0), Vec3<double>(0, 0, -1),
                                   Vec3<double>(NAN, 0, 1)})
    EXPECT_EQ(quat::fromThrustAxisAndYaw(axis, 0.7), level);
}

TEST(Quaternion, BodyZAxisIsTheThirdColumnOfTheRotationMatrix) {
  for (int k = 0; k < 100; ++k) {
    Vec4<double> q = Vec4<double>::Random();
    ASSERT_TRUE(quat::normalise(q));
    EXPECT_EQ(quat::bodyZAxisInWorld(q), Vec3<double>(quat::toRotationMatrix(q).col(2)));
    EXPECT_LT((quat::bodyZAxisInWorld(q) - quat::rotate(q, Vec3<double>(0, 0, 1))).norm(), 1e-15);
  }
}

// d (s R(q) e_z) / dq against central differences of s bodyZAxisInWorld, at unit and non-unit q
// (the formula is a polynomial, so it holds off the unit sphere too).
template <typename S>
void checkBodyZAxisJacobian(S step, double tol) {
  for (int k = 0; k < 50; ++k) {
    const Vec4<S> q = Vec4<double>::Random().normalized().cast<S>() * S(k % 2 == 0 ? 1.0 : 1.3);
    const S s = (k % 3 == 0) ? S(1) : S(9.81 + k);  // 1: the axis itself; else a thrust
    Mat<S, 3, 4> fd;
    for (int j = 0; j < 4; ++j) {
      Vec4<S> qp = q, qm = q;
      qp[j] += step;
      qm[j] -= step;
      fd.col(j) = s * (quat::bodyZAxisInWorld(qp) - quat::bodyZAxisInWorld(qm)) / (S(2) * step);
    }
    const Mat<S, 3, 4> an = (k % 3 == 0) ? quat::bodyZAxisInWorldJacobian(q)
                                          : quat::bodyZAxisInWorldJacobian(q, s);
    ASSERT_LT(double((an - fd).norm()) / (1.0 + double(fd.norm())), tol) << "sample " << k;
  }
}

TEST(Quaternion, BodyZAxisJacobianMatchesCentralDifferencesInDouble) {
  checkBodyZAxisJacobian<double>(1e-6, 1e-8);
}

TEST(Quaternion, BodyZAxisJacobianMatchesCentralDifferencesInFloat) {
  checkBodyZAxisJacobian<float>(1e-2f, 1e-3);
}

TEST(Quaternion, BodyZAxisJacobianScaledIsTheScaleTimesTheUnscaled) {
  const Vec4<double> q = quat::fromRotationVector(Vec3<double>(0.3, -0.2, 0.5));
  EXPECT_EQ(quat::bodyZAxisInWorldJacobian(q, 1.0), quat::bodyZAxisInWorldJacobian(q));
  // scaling by a power of two is exact, so any s gives s times the unscaled entries bit for bit
  const double c = 11.37;
  const Mat<double, 3, 4> scaled_after = c * quat::bodyZAxisInWorldJacobian(q);
  EXPECT_EQ(quat::bodyZAxisInWorldJacobian(q, c), scaled_after);
}

}  // namespace
}  // namespace pampc
