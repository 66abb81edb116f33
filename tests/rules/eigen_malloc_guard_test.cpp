// Eigen's own malloc guard around the hot code. The firmware library is compiled with
// EIGEN_NO_MALLOC, but that guard is an eigen_assert: it is compiled out under NDEBUG, i.e. in
// every Release build. This test TU therefore compiles the model headers itself WITHOUT
// EIGEN_NO_MALLOC, WITH EIGEN_RUNTIME_NO_MALLOC, and with an eigen_assert that records failures
// instead of compiling out, then forbids Eigen heap use around the hot calls.
#include <atomic>

namespace pampc_test {
std::atomic<int> g_eigen_assert_failures{0};
}  // namespace pampc_test
// Must precede every Eigen header (Eigen only defines eigen_assert when it is undefined).
#define eigen_assert(x)                                                  \
  do {                                                                   \
    if (!static_cast<bool>(x)) pampc_test::g_eigen_assert_failures++;    \
  } while (false)

#include <gtest/gtest.h>

#include <Eigen/Core>
#include <cmath>

#include "firmware/model/quadrotor_dynamics.hpp"
#include "firmware/model/quaternion.hpp"

#if !defined(EIGEN_RUNTIME_NO_MALLOC) || defined(EIGEN_NO_MALLOC)
#error "build this test with EIGEN_RUNTIME_NO_MALLOC and without EIGEN_NO_MALLOC"
#endif

namespace pampc {
namespace {

// Forbids Eigen heap allocation for its lifetime and counts the guard's failures.
class EigenMallocForbidden {
 public:
  EigenMallocForbidden() : start_(pampc_test::g_eigen_assert_failures.load()) {
    Eigen::internal::set_is_malloc_allowed(false);
  }
  ~EigenMallocForbidden() { Eigen::internal::set_is_malloc_allowed(true); }
  int failures() const { return pampc_test::g_eigen_assert_failures.load() - start_; }

 private:
  int start_;
};

TEST(EigenMallocGuard, CatchesADynamicMatrixWhileMallocIsForbidden) {
  int failures = 0;
  double sum = 0.0;
  {
    EigenMallocForbidden guard;
    Eigen::MatrixXd m = Eigen::MatrixXd::Ones(6, 6);  // heap: must be caught
    sum = m.sum();
    failures = guard.failures();
  }
  EXPECT_GE(failures, 1);
  EXPECT_DOUBLE_EQ(sum, 36.0);
}

template <typename S>
void expectModelHotFunctionsNeverAskEigenForHeap() {
  const QuadrotorDynamics<S> f;
  typename QuadrotorDynamics<S>::State x = QuadrotorDynamics<S>::State::Zero();
  typename QuadrotorDynamics<S>::State xdot;
  typename QuadrotorDynamics<S>::StateJac dfdx;
  typename QuadrotorDynamics<S>::InputJac dfdu;
  const Vec<S, kNu> u(S(9.81), S(0.1), -S(0.2), S(0.3));
  S checksum = S(0);
  int failures = 0;
  {
    EigenMallocForbidden guard;
    for (int i = 0; i < 10000; ++i) {
      x.template segment<4>(sx::kQuat) =
          quat::fromRotationVector<S>(Vec3<S>(S(i) * S(1e-4), S(0.2), -S(0.1)));
      x.template segment<3>(sx::kVel) = quat::rotate(x.template segment<4>(sx::kQuat).eval(),
                                                     Vec3<S>(S(1), S(0), S(0)));
      f.evaluateWithJacobians(x, u, xdot, dfdx, dfdu);
      checksum += xdot.sum() + dfdx.sum() + dfdu.sum();
    }
    failures = guard.failures();
  }
  EXPECT_EQ(failures, 0);
  EXPECT_TRUE(std::isfinite(checksum));
}

TEST(EigenMallocGuard, ModelHotFunctionsNeverAskEigenForHeapInFloat) {
  expectModelHotFunctionsNeverAskEigenForHeap<float>();
}
TEST(EigenMallocGuard, ModelHotFunctionsNeverAskEigenForHeapInDouble) {
  expectModelHotFunctionsNeverAskEigenForHeap<double>();
}

}  // namespace
}  // namespace pampc
