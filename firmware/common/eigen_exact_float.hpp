// Exact IEEE float division and square root inside Eigen expressions on 32-bit ARM NEON.
//
// Why: ARMv7 NEON has no vector divide or square root. Eigen 3.4 replaces them there with a
// reciprocal (square-root) estimate refined by one or two Newton steps, which is good to about
// 1e-5 relative, not to the float rounding of 6e-8. The perception chain divides by the depth,
// and its image-velocity Jacobians amplify that error ~100x near the depth floor: measured 1.2e-2
// against 1.2e-4 with exact division on the same samples (issue #2).
//
// What: Eigen decides per functor whether to use packets (functor_traits<...>::PacketAccess).
// These full specialisations switch packets off for float division, division-assignment,
// reciprocal, sqrt and rsqrt only, so those run as scalar VFP instructions (IEEE exact) while
// additions, multiplications and products keep NEON. tests/model/eigen_exact_float_test.cpp
// pins the result bit for bit. On every other target this header adds nothing.
#pragma once

#include <Eigen/Core>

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
#else
#define PAMPC_EIGEN_EXACT_FLOAT_DIVISION 0
#endif
