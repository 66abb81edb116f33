// Exact IEEE float division and square root inside Eigen expressions, on every target.
//
// Why: Eigen 3.4 approximates some float packet operations:
//  - 32-bit ARM NEON has no vector divide or square root; Eigen uses a reciprocal (square-root)
//    estimate refined by one (division) or two (sqrt) Newton steps, good to about 1e-5 relative,
//    not to the float rounding of 6e-8. The perception chain divides by the depth, and its
//    image-velocity Jacobians amplify that error ~100x near the depth floor: measured 1.2e-2
//    against 1.1e-4 with exact division on the same samples (issue #2).
//  - x86 SSE/AVX with EIGEN_FAST_MATH (Eigen's default) computes float sqrt from _mm_rsqrt_ps and
//    one Newton step: a few ulp off.
// Flight code must round the same way on the board and on the host, so:
//
// What: Eigen decides per functor whether to use packets (functor_traits<...>::PacketAccess).
// These full specialisations switch packets off for float sqrt and rsqrt on every target, and
// for float division, division-assignment and reciprocal on 32-bit ARM NEON (elsewhere the vector
// divide is IEEE exact). Those run as scalar instructions (IEEE exact); additions,
// multiplications and products keep their SIMD. tests/model/eigen_exact_float_test.cpp pins the
// result bit for bit against scalar arithmetic.
#pragma once

#include <Eigen/Core>

namespace Eigen {
namespace internal {

template <>
struct functor_traits<scalar_sqrt_op<float>> {
  enum { Cost = 5 * NumTraits<float>::MulCost, PacketAccess = 0 };
};

template <>
struct functor_traits<scalar_rsqrt_op<float>> {
  enum { Cost = 5 * NumTraits<float>::MulCost, PacketAccess = 0 };
};

}  // namespace internal
}  // namespace Eigen

#if defined(__arm__) && !defined(__aarch64__) && defined(__ARM_NEON) && \
    !defined(EIGEN_DONT_VECTORIZE)
#define PAMPC_EIGEN_EXACT_FLOAT_DIVISION 1

namespace Eigen {
namespace internal {

template <>
struct functor_traits<scalar_quotient_op<float, float>> {
  typedef float result_type;
  enum { PacketAccess = 0, Cost = scalar_div_cost<float, false>::value };
};

template <>
struct functor_traits<div_assign_op<float, float>> {
  enum { Cost = NumTraits<float>::ReadCost + NumTraits<float>::MulCost, PacketAccess = 0 };
};

template <>
struct functor_traits<scalar_inverse_op<float>> {
  enum { PacketAccess = 0, Cost = NumTraits<float>::MulCost };
};

}  // namespace internal
}  // namespace Eigen
#else
#define PAMPC_EIGEN_EXACT_FLOAT_DIVISION 0
#endif
