// Random numbers for the OCP suites: uniform in [-1, 1], scaled 3-vectors, unit quaternions.
// Shared so the residual and Gauss-Newton tests draw their problems the same way.
#pragma once

#include <random>

#include "firmware/common/types.hpp"

namespace pampc {
namespace ocp_test {

struct Rng {
  std::mt19937 gen;
  std::uniform_real_distribution<double> uni{-1.0, 1.0};
  explicit Rng(unsigned seed) : gen(seed) {}
  double operator()() { return uni(gen); }
  Vec3<double> vec3(double s) { return Vec3<double>(s * (*this)(), s * (*this)(), s * (*this)()); }
  Vec4<double> unitQuat() {
    Vec4<double> q;
    do { q = Vec4<double>((*this)(), (*this)(), (*this)(), (*this)()); } while (q.norm() < 0.1);
    return q.normalized();
  }
};

}  // namespace ocp_test
}  // namespace pampc
