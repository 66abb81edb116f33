// RK4 integrator: exact sensitivities of the discrete map vs central finite differences of that
// same map, both kernels (dense and quadrotor-structured), substeps, and accuracy vs a fine-step
// reference solution.
#include "firmware/solver/rk4_integrator.hpp"

#include <gtest/gtest.h>

#include <random>

#include "tests/solver/test_ocp.hpp"

namespace pampc {
namespace {

template <typename S>
using QuadOcp = test::TestQuadOcp<S, 20, DynamicsStructure::kQuadrotor>;
template <typename S>
using DenseOcp = test::TestQuadOcp<S, 20, DynamicsStructure::kDense>;

template <typename S>
void randomPoint(std::mt19937& rng, Vec<S, kNx>& x, Vec<S, kNu>& u) {
  std::uniform_real_distribution<double> d(-1.0, 1.0);
  for (int j = 0; j < kNx; ++j) x[j] = S(2.0 * d(rng));
  Vec4<S> q(S(d(rng)), S(d(rng)), S(d(rng)), S(d(rng)));
  q.normalize();
  x.template segment<4>(sx::kQuat) = q;
  u << S(9.81 + 5.0 * d(rng)), S(3.0 * d(rng)), S(3.0 * d(rng)), S(1.5 * d(rng));
}

// max |a - b| / max(1, max |b|)
template <class M1, class M2>
double relativeError(const M1& a, const M2& b) {
  const double scale = std::max(1.0, static_cast<double>(b.cwiseAbs().maxCoeff()));
  return static_cast<double>((a - b).cwiseAbs().maxCoeff()) / scale;
}

template <class Ocp>
void checkSensitivitiesAgainstFiniteDifferences(int substeps, double fd_step, double tol) {
  using S = typename Ocp::Scalar;
  using Integrator = Rk4Integrator<Ocp>;
  Ocp ocp;
  ocp.setSubsteps(substeps);
  std::mt19937 rng(7);
  double worst = 0.0;
  for (int trial = 0; trial < 200; ++trial) {
    Vec<S, kNx> x, xn, xp, xm;
    Vec<S, kNu> u;
    randomPoint(rng, x, u);
    Mat<S, kNx, kNx> A, A_fd;
    Mat<S, kNx, kNu> B, B_fd;
    Integrator::simulateWithSensitivities(ocp, x, u, xn, A, B);
    Vec<S, kNx> xs;
    Integrator::simulate(ocp, x, u, xs);
    EXPECT_LT(relativeError(xn, xs), 10 * std::numeric_limits<S>::epsilon());
    const S h = S(fd_step);
    for (int j = 0; j < kNx; ++j) {
      Vec<S, kNx> a = x, b = x;
      a[j] += h;
      b[j] -= h;
      Integrator::simulate(ocp, a, u, xp);
      Integrator::simulate(ocp, b, u, xm);
      A_fd.col(j) = (xp - xm) / (S(2) * h);
    }
    for (int j = 0; j < kNu; ++j) {
      Vec<S, kNu> a = u, b = u;
      a[j] += h;
      b[j] -= h;
      Integrator::simulate(ocp, x, a, xp);
      Integrator::simulate(ocp, x, b, xm);
      B_fd.col(j) = (xp - xm) / (S(2) * h);
    }
    worst = std::max({worst, relativeError(A, A_fd), relativeError(B, B_fd)});
  }
  EXPECT_LT(worst, tol) << "substeps " << substeps;
}

TEST(Rk4Integrator, QuadrotorKernelSensitivitiesMatchFiniteDifferencesInDouble) {
  checkSensitivitiesAgainstFiniteDifferences<QuadOcp<double>>(1, 1e-6, 1e-6);
  checkSensitivitiesAgainstFiniteDifferences<QuadOcp<double>>(3, 1e-6, 1e-6);
}

TEST(Rk4Integrator, DenseKernelSensitivitiesMatchFiniteDifferencesInDouble) {
  checkSensitivitiesAgainstFiniteDifferences<DenseOcp<double>>(1, 1e-6, 1e-6);
  checkSensitivitiesAgainstFiniteDifferences<DenseOcp<double>>(4, 1e-6, 1e-6);
}

TEST(Rk4Integrator, SensitivitiesMatchFiniteDifferencesInFloat) {
  checkSensitivitiesAgainstFiniteDifferences<QuadOcp<float>>(1, 4e-3, 1e-3);
  checkSensitivitiesAgainstFiniteDifferences<QuadOcp<float>>(2, 4e-3, 1e-3);
  checkSensitivitiesAgainstFiniteDifferences<DenseOcp<float>>(2, 4e-3, 1e-3);
}

TEST(Rk4Integrator, QuadrotorAndDenseKernelsAgree) {
  QuadOcp<double> q_ocp;
  DenseOcp<double> d_ocp;
  std::mt19937 rng(3);
  for (int trial = 0; trial < 50; ++trial) {
    Vec<double, kNx> x, xq, xd;
    Vec<double, kNu> u;
    randomPoint(rng, x, u);
    Mat<double, kNx, kNx> Aq, Ad;
    Mat<double, kNx, kNu> Bq, Bd;
    Rk4Integrator<QuadOcp<double>>::simulateWithSensitivities(q_ocp, x, u, 0.1, 2, xq, Aq, Bq);
    Rk4Integrator<DenseOcp<double>>::simulateWithSensitivities(d_ocp, x, u, 0.1, 2, xd, Ad, Bd);
    EXPECT_LT(relativeError(xq, xd), 1e-14);
    EXPECT_LT(relativeError(Aq, Ad), 1e-13);
    EXPECT_LT(relativeError(Bq, Bd), 1e-13);
  }
}

TEST(Rk4Integrator, TestOcpDynamicsHaveTheQuadrotorSparsityPattern) {
  QuadOcp<double> ocp;
  std::mt19937 rng(5);
  for (int trial = 0; trial < 100; ++trial) {
    Vec<double, kNx> x, xdot;
    Vec<double, kNu> u;
    randomPoint(rng, x, u);
    Mat<double, kNx, kNx> fx;
    Mat<double, kNx, kNu> fu;
    ocp.dynamicsWithJacobians(x, u, xdot, fx, fu);
    EXPECT_TRUE(quadrotorPatternHolds(fx, fu));
  }
  // and the check can fail: a drag term on v breaks the pattern
  Mat<double, kNx, kNx> fx = Mat<double, kNx, kNx>::Zero();
  Mat<double, kNx, kNu> fu = Mat<double, kNx, kNu>::Zero();
  fx(sx::kVel, sx::kVel) = -0.3;
  EXPECT_FALSE(quadrotorPatternHolds(fx, fu));
}

TEST(Rk4Integrator, ErrorAgainstFineReferenceShrinksWithFourthOrder) {
  QuadOcp<double> ocp;
  std::mt19937 rng(11);
  double ratio_min = 1e9;
  for (int trial = 0; trial < 20; ++trial) {
    Vec<double, kNx> x, ref, x1, x2;
    Vec<double, kNu> u;
    randomPoint(rng, x, u);
    using I = Rk4Integrator<QuadOcp<double>>;
    I::simulate(ocp, x, u, 0.2, 2000, ref);
    I::simulate(ocp, x, u, 0.2, 1, x1);
    I::simulate(ocp, x, u, 0.2, 2, x2);
    const double e1 = (x1 - ref).norm(), e2 = (x2 - ref).norm();
    EXPECT_LT(e1, 1e-2);  // one RK4 step over 0.2 s is already close
    if (e1 > 1e-10) ratio_min = std::min(ratio_min, e1 / e2);
  }
  // halving the step divides the error by ~16 (order 4); allow for higher-order terms
  EXPECT_GT(ratio_min, 10.0);
}

TEST(Rk4Integrator, HoverIsAnEquilibriumWithKnownSensitivity) {
  QuadOcp<double> ocp;
  Vec<double, kNx> x = Vec<double, kNx>::Zero(), xn;
  x[sx::kQuat] = 1.0;
  x.segment<3>(sx::kPos) << 1, 2, 3;
  const Vec<double, kNu> u(9.81, 0, 0, 0);
  Mat<double, kNx, kNx> A;
  Mat<double, kNx, kNu> B;
  Rk4Integrator<QuadOcp<double>>::simulateWithSensitivities(ocp, x, u, 0.1, 1, xn, A, B);
  EXPECT_LT((xn - x).norm(), 1e-12);
  // thrust step dc over dt: dv_z = dt dc, dp_z = dt^2/2 dc (exact for constant acceleration)
  EXPECT_NEAR(B(sx::kVel + 2, su::kThrust), 0.1, 1e-12);
  EXPECT_NEAR(B(sx::kPos + 2, su::kThrust), 0.005, 1e-12);
  EXPECT_NEAR(A(sx::kPos, sx::kVel), 0.1, 1e-12);
}

}  // namespace
}  // namespace pampc
