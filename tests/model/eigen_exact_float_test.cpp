// Eigen float division and square root must round exactly like scalar IEEE arithmetic on every
// target, including 32-bit ARM NEON (division, sqrt) and x86 with EIGEN_FAST_MATH (sqrt), where
// Eigen's own packets approximate them (see
// firmware/common/eigen_exact_float.hpp). Each check compares an Eigen expression bit for bit
// with a plain scalar loop over the same operands.
#include "firmware/common/types.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <random>

namespace {

using pampc::Mat;
using pampc::Vec;

// Operands spread over many binades, as the controller's are (depths, gains, pixel scales).
template <int R, int C>
Mat<float, R, C> randomOperand(std::mt19937& rng) {
  std::uniform_real_distribution<float> mantissa(1.0f, 2.0f);
  std::uniform_int_distribution<int> exponent(-12, 12);
  std::uniform_int_distribution<int> sign(0, 1);
  Mat<float, R, C> m;
  for (int i = 0; i < m.size(); ++i) {
    m.data()[i] = std::ldexp(mantissa(rng), exponent(rng)) * (sign(rng) ? 1.0f : -1.0f);
  }
  return m;
}

bool sameBits(float a, float b) { return std::memcmp(&a, &b, sizeof(float)) == 0; }

template <int R, int C>
int mismatches(const Mat<float, R, C>& eigen, const Mat<float, R, C>& scalar) {
  int n = 0;
  for (int i = 0; i < eigen.size(); ++i) n += !sameBits(eigen.data()[i], scalar.data()[i]);
  return n;
}

template <int R, int C>
void expectExactDivisionAndSqrt(std::mt19937& rng) {
  for (int trial = 0; trial < 200; ++trial) {
    const Mat<float, R, C> a = randomOperand<R, C>(rng);
    const Mat<float, R, C> b = randomOperand<R, C>(rng);
    const float s = randomOperand<1, 1>(rng)(0, 0);
    Mat<float, R, C> quotient, by_scalar, inverse, root, div_assigned = a;
    for (int i = 0; i < a.size(); ++i) {
      quotient.data()[i] = a.data()[i] / b.data()[i];
      by_scalar.data()[i] = a.data()[i] / s;
      inverse.data()[i] = 1.0f / b.data()[i];
      root.data()[i] = std::sqrt(std::fabs(a.data()[i]));
    }
    div_assigned /= s;
    ASSERT_EQ((mismatches<R, C>)(a.cwiseQuotient(b), quotient), 0) << "cwiseQuotient, trial " << trial;
    ASSERT_EQ((mismatches<R, C>)(a / s, by_scalar), 0) << "matrix / scalar, trial " << trial;
    ASSERT_EQ((mismatches<R, C>)(div_assigned, by_scalar), 0) << "/= scalar, trial " << trial;
    ASSERT_EQ((mismatches<R, C>)(b.cwiseInverse(), inverse), 0) << "cwiseInverse, trial " << trial;
    ASSERT_EQ((mismatches<R, C>)(a.cwiseAbs().cwiseSqrt(), root), 0) << "cwiseSqrt, trial " << trial;
  }
}

TEST(EigenExactFloat, VectorAndMatrixDivisionRoundLikeScalarIeeeDivision) {
  std::mt19937 rng(21);
  expectExactDivisionAndSqrt<2, 1>(rng);
  expectExactDivisionAndSqrt<3, 1>(rng);
  expectExactDivisionAndSqrt<4, 1>(rng);
  expectExactDivisionAndSqrt<10, 1>(rng);
  expectExactDivisionAndSqrt<4, 4>(rng);
  expectExactDivisionAndSqrt<10, 14>(rng);
}

TEST(EigenExactFloat, NormalizedDividesByTheNormExactly) {
  std::mt19937 rng(22);
  for (int trial = 0; trial < 500; ++trial) {
    const Vec<float, 4> q = randomOperand<4, 1>(rng);
    const float n = q.norm();
    const Vec<float, 4> nq = q.normalized();
    for (int i = 0; i < 4; ++i) ASSERT_TRUE(sameBits(nq[i], q[i] / n)) << "trial " << trial;
  }
}

}  // namespace
