// The sparsity hint of dynamics_structure.hpp as a bare enum, for headers that must not pull in
// the model's state layout (ocp_qp.hpp: QP code and its tests use their own kNx / kNu names).
#pragma once

namespace pampc {

enum class DynamicsStructure { kDense, kQuadrotor };

}  // namespace pampc
