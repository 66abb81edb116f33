#include "firmware/model/quadrotor_dynamics.hpp"

#include <gtest/gtest.h>

#include <limits>

#include "firmware/model/quaternion.hpp"

namespace pampc {
namespace {

using State = Vec<double, kNx>;
using Input = Vec<double, kNu>;

State hoverState() {
  State x = State::Zero();
  x.segment<4>(sx::kQuat) = quat::identity<double>();
  return x;
}

TEST(QuadrotorDynamics, HoverThrustEqualToGravityHoldsVelocity) {
  QuadrotorDynamics<double> f;
  State xdot;
  f.evaluate(hoverState(), Input(9.81, 0, 0, 0), xdot);
  EXPECT_LT(xdot.norm(), 1e-12);
}

TEST(QuadrotorDynamics, ZeroThrustIsFreeFall) {
  QuadrotorDynamics<double> f;
  State x = hoverState();
  x.segment<3>(sx::kVel) << 1, 2, 3;
  State xdot;
  f.evaluate(x, Input::Zero(), xdot);
  EXPECT_NEAR(xdot[sx::kVel + 2], -9.81, 1e-12);
  EXPECT_EQ(xdot.segment<3>(sx::kPos), x.segment<3>(sx::kVel));
}

TEST(QuadrotorDynamics, PureYawRateMatchesKnownRotation) {
  QuadrotorDynamics<double> f;
  const double yaw = 0.7, wz = 1.3;
  State x = hoverState();
  x.segment<4>(sx::kQuat) = quat::fromYaw(yaw);
  State xdot;
  f.evaluate(x, Input(9.81, 0, 0, wz), xdot);
  // d/dt (cos(psi/2), 0, 0, sin(psi/2)) = wz/2 (-sin, 0, 0, cos)
  EXPECT_NEAR(xdot[sx::kQuat + 0], -0.5 * wz * std::sin(yaw / 2), 1e-12);
  EXPECT_NEAR(xdot[sx::kQuat + 3], 0.5 * wz * std::cos(yaw / 2), 1e-12);
}

TEST(QuadrotorDynamics, ThrustPointsAlongRotatedBodyZ) {
  QuadrotorDynamics<double> f;
  State x = hoverState();
  const Vec4<double> q = quat::fromRotationVector(Vec3<double>(0.2, -0.4, 0.1));
  x.segment<4>(sx::kQuat) = q;
  State xdot;
  f.evaluate(x, Input(12, 0, 0, 0), xdot);
  const Vec3<double> expected = quat::rotate(q, Vec3<double>(0, 0, 12)) - Vec3<double>(0, 0, 9.81);
  EXPECT_LT((xdot.segment<3>(sx::kVel) - expected).norm(), 1e-12);
}

// A random state with a unit quaternion and a thrust near hover.
template <typename S>
void randomSample(Vec<S, kNx>& x, Vec<S, kNu>& u) {
  x = Vec<S, kNx>::Random();
  Vec4<S> q = x.template segment<4>(sx::kQuat);
  quat::normalise(q);
  x.template segment<4>(sx::kQuat) = q;
  u = Vec<S, kNu>::Random();
  u[0] += S(10);
}

// [df/dx df/du] by central differences of evaluate().
template <typename S>
Mat<S, kNx, kNx + kNu> centralDifferences(const QuadrotorDynamics<S>& f, const Vec<S, kNx>& x,
                                          const Vec<S, kNu>& u, double step) {
  Mat<S, kNx, kNx + kNu> fd;
  for (int j = 0; j < kNx + kNu; ++j) {
    Vec<S, kNx> xp = x, xm = x;
    Vec<S, kNu> up = u, um = u;
    if (j < kNx) { xp[j] += S(step); xm[j] -= S(step); }
    else { up[j - kNx] += S(step); um[j - kNx] -= S(step); }
    Vec<S, kNx> fp, fm;
    f.evaluate(xp, up, fp);
    f.evaluate(xm, um, fm);
    fd.col(j) = (fp - fm) / S(2 * step);
  }
  return fd;
}

template <typename S>
void checkJacobiansAgainstCentralDifferences(double tol, double step, S thrust_scale = S(1)) {
  QuadrotorDynamics<S> f;
  f.thrust_scale = thrust_scale;
  f.external_accel_w_m_s2 = Vec3<S>(S(0.3), S(-0.2), S(0.1));
  std::srand(7);
  for (int k = 0; k < 1000; ++k) {
    Vec<S, kNx> x;
    Vec<S, kNu> u;
    randomSample(x, u);
    Vec<S, kNx> xdot;
    Mat<S, kNx, kNx> A;
    Mat<S, kNx, kNu> B;
    f.evaluateWithJacobians(x, u, xdot, A, B);
    const Mat<S, kNx, kNx + kNu> fd = centralDifferences(f, x, u, step);
    Mat<S, kNx, kNx + kNu> an;
    an << A, B;
    const double scale = 1.0 + double(fd.norm());
    ASSERT_LT(double((an - fd).norm()) / scale, tol) << "sample " << k;
  }
}

TEST(QuadrotorDynamics, JacobiansMatchCentralDifferencesInDouble) {
  checkJacobiansAgainstCentralDifferences<double>(1e-6, 1e-6);
}

TEST(QuadrotorDynamics, JacobiansMatchCentralDifferencesInFloat) {
  checkJacobiansAgainstCentralDifferences<float>(1e-3, 1e-2);
}

// The observer's thrust scale k multiplies the thrust's terms (dv'/dc, dv'/dq).
TEST(QuadrotorDynamics, JacobiansWithAThrustScaleMatchCentralDifferences) {
  checkJacobiansAgainstCentralDifferences<double>(1e-6, 1e-6, 0.8);
  checkJacobiansAgainstCentralDifferences<float>(1e-3, 1e-2, 1.3f);
}

TEST(QuadrotorDynamics, AThrustScaleScalesTheThrustsAcceleration) {
  QuadrotorDynamics<double> f;
  Vec<double, kNx> x = Vec<double, kNx>::Zero();
  x[sx::kQuat] = 1.0;
  Vec<double, kNu> u(12.0, 0.0, 0.0, 0.0);
  Vec<double, kNx> xdot;
  f.thrust_scale = 1.0 / 1.2;  // 20 % more mass than the thrust map assumes
  f.evaluate(x, u, xdot);
  EXPECT_NEAR(xdot[sx::kVel + 2], 12.0 / 1.2 - 9.81, 1e-12);
}

// evaluate() and evaluateWithAttitudeJacobians() are one body in two instantiations: their xdot
// is equal to the bit, unless the compiler may fuse a * b + c into one rounding, differently in
// each (armhf's VFPv4, a -march with FMA): then within a few ulps.
#if defined(__FP_FAST_FMA) || defined(__FP_FAST_FMAF) || defined(__ARM_FEATURE_FMA)
constexpr bool kMayFuseMultiplyAdd = true;
#else
constexpr bool kMayFuseMultiplyAdd = false;
#endif

// The structured entry point the RK4 kernel uses: its blocks against central differences of
// evaluate(), its xdot equal to evaluate()'s, and the dense Jacobians zero outside those blocks.
template <typename S>
void checkAttitudeJacobiansAgainstCentralDifferences(double tol, double step) {
  QuadrotorDynamics<S> f;
  std::srand(11);
  for (int k = 0; k < 1000; ++k) {
    Vec<S, kNx> x;
    Vec<S, kNu> u;
    randomSample(x, u);
    Vec<S, kNx> xdot, xdot_plain;
    Mat<S, 7, 4> dqv_dq;
    Mat<S, 4, 3> dq_dw;
    Vec<S, 3> dv_dc;
    f.evaluateWithAttitudeJacobians(x, u, xdot, dqv_dq, dq_dw, dv_dc);
    f.evaluate(x, u, xdot_plain);
    if (!kMayFuseMultiplyAdd) {
      ASSERT_TRUE((xdot.array() == xdot_plain.array()).all()) << "sample " << k;
    } else {
      const S eps = std::numeric_limits<S>::epsilon();
      ASSERT_LE((xdot - xdot_plain).cwiseAbs().maxCoeff(), S(8) * eps * (S(1) + xdot.cwiseAbs().maxCoeff()))
          << "sample " << k;
    }
    const Mat<S, kNx, kNx + kNu> fd = centralDifferences(f, x, u, step);
    const Mat<S, 7, 4> fd_q = fd.template block<7, 4>(sx::kQuat, sx::kQuat);
    const Mat<S, kNx, kNu> fd_u = fd.template rightCols<kNu>();
    const double scale = 1.0 + double(fd_q.norm()) + double(fd_u.norm());
    ASSERT_LT(double((dqv_dq - fd_q).norm()) / scale, tol) << "sample " << k;
    ASSERT_LT(double((dq_dw - fd_u.template block<4, 3>(sx::kQuat, su::kRate)).norm()) / scale, tol);
    ASSERT_LT(double((dv_dc - fd_u.template block<3, 1>(sx::kVel, su::kThrust)).norm()) / scale, tol);
  }
}

TEST(QuadrotorDynamics, AttitudeJacobianBlocksMatchCentralDifferencesInDouble) {
  checkAttitudeJacobiansAgainstCentralDifferences<double>(1e-6, 1e-6);
}

TEST(QuadrotorDynamics, AttitudeJacobianBlocksMatchCentralDifferencesInFloat) {
  checkAttitudeJacobiansAgainstCentralDifferences<float>(1e-3, 1e-2);
}

}  // namespace
}  // namespace pampc
