// Runtime proof that the firmware's hot functions are heap-free: the global allocation counter
// of tests/support (operator new in every form, and malloc/calloc/realloc on glibc) must see
// zero allocations over many calls, and must see the allocation of a std::vector (otherwise a
// zero would prove nothing).
#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <vector>

#include "firmware/model/quadrotor_dynamics.hpp"
#include "firmware/model/quaternion.hpp"
#include "tests/support/allocation_counter.hpp"

namespace pampc {
namespace {

constexpr int kCalls = 10000;

// Keeps the optimiser from deleting a value or an allocation it could prove unused.
template <typename T>
void escape(T* p) {
  asm volatile("" : : "r"(p) : "memory");
}

TEST(AllocationCounter, CountsTheAllocationOfAVectorPushBack) {
  test::AllocationScope scope;
  std::vector<int> v;
  v.push_back(42);
  escape(v.data());
  const std::size_t allocations = scope.allocations();
  EXPECT_GE(allocations, 1u);
}

TEST(AllocationCounter, CountsMallocWhereTheCLibraryAllowsIt) {
  if (!test::countsMalloc()) GTEST_SKIP() << "malloc is not wrapped in this build (sanitizer)";
  test::AllocationScope scope;
  void* p = std::malloc(64);
  escape(p);
  std::free(p);
  EXPECT_EQ(scope.allocations(), 1u);
}

// A state with a unit but non-trivial attitude and motion, varied per call.
template <typename S>
Vec<S, kNx> sampleState(int i) {
  Vec<S, kNx> x;
  const S t = S(i) * S(1e-3);
  x << std::sin(t), std::cos(t), S(1) + t, S(0), S(0), S(0), S(0), S(0.5), -S(0.2), t;
  Vec4<S> q(S(0.9), S(0.1) * std::sin(t), S(0.2), S(0.3) * std::cos(t));
  x.template segment<4>(sx::kQuat) = q.normalized();
  return x;
}

// Test binaries inherit -fno-rtti from pampc_firmware, so GoogleTest cannot name the types of
// a TYPED_TEST (all would be "<type>" and collide in ctest): one TEST per scalar instead.
template <typename S>
void expectDynamicsWithJacobiansAllocateNothing() {
  const QuadrotorDynamics<S> f;
  typename QuadrotorDynamics<S>::State xdot;
  typename QuadrotorDynamics<S>::StateJac dfdx;
  typename QuadrotorDynamics<S>::InputJac dfdu;
  const Vec<S, kNu> u(S(9.81), S(0.1), -S(0.2), S(0.3));
  S checksum = S(0);

  test::AllocationScope scope;
  for (int i = 0; i < kCalls; ++i) {
    f.evaluateWithJacobians(sampleState<S>(i), u, xdot, dfdx, dfdu);
    checksum += xdot.sum() + dfdx.sum() + dfdu.sum();
  }
  const std::size_t allocations = scope.allocations();

  EXPECT_EQ(allocations, 0u);
  EXPECT_TRUE(std::isfinite(checksum));
}

template <typename S>
void expectQuaternionOperationsAllocateNothing() {
  Vec4<S> acc = quat::identity<S>();
  Vec3<S> v(S(1), S(0), S(0));
  S checksum = S(0);

  test::AllocationScope scope;
  for (int i = 0; i < kCalls; ++i) {
    const Vec4<S> step = quat::fromRotationVector<S>(Vec3<S>(S(1e-3), S(2e-3), S(-1e-3)));
    acc = quat::multiply(acc, step);
    const bool ok = quat::normalise(acc);
    const Vec4<S> aligned = quat::alignHemisphere(quat::conjugate(acc), quat::fromYaw<S>(S(i) * S(1e-3)));
    v = quat::rotate(aligned, v);
    checksum += quat::toRotationMatrix(acc).trace() + v.norm() + (ok ? S(0) : S(1));
  }
  const std::size_t allocations = scope.allocations();

  EXPECT_EQ(allocations, 0u);
  EXPECT_TRUE(std::isfinite(checksum));
}

TEST(HotPathAllocations, DynamicsWithJacobiansAllocateNothingOverTenThousandCallsInFloat) {
  expectDynamicsWithJacobiansAllocateNothing<float>();
}
TEST(HotPathAllocations, DynamicsWithJacobiansAllocateNothingOverTenThousandCallsInDouble) {
  expectDynamicsWithJacobiansAllocateNothing<double>();
}
TEST(HotPathAllocations, QuaternionOperationsAllocateNothingOverTenThousandCallsInFloat) {
  expectQuaternionOperationsAllocateNothing<float>();
}
TEST(HotPathAllocations, QuaternionOperationsAllocateNothingOverTenThousandCallsInDouble) {
  expectQuaternionOperationsAllocateNothing<double>();
}

}  // namespace
}  // namespace pampc
