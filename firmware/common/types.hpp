// Fixed-size linear-algebra aliases used across the firmware.
// Every size is a compile-time constant: nothing here can allocate.
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "firmware/common/eigen_exact_float.hpp"

namespace pampc {

template <typename S, int Rows>
using Vec = Eigen::Matrix<S, Rows, 1>;

// Row vectors must be RowMajor in Eigen; every other shape is ColMajor.
template <typename S, int Rows, int Cols>
using Mat = Eigen::Matrix<S, Rows, Cols,
                          (Rows == 1 && Cols != 1) ? Eigen::RowMajor : Eigen::ColMajor>;

template <typename S>
using Vec2 = Vec<S, 2>;
template <typename S>
using Vec3 = Vec<S, 3>;
template <typename S>
using Vec4 = Vec<S, 4>;
template <typename S>
using Mat3 = Mat<S, 3, 3>;

}  // namespace pampc
