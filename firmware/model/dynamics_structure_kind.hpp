// The sparsity hint of firmware/solver/dynamics_structure.hpp as a bare enum: a model states its
// Jacobians' pattern with it (PampcOcp::kDynamicsStructure) and the QP code reads it without
// the model's state layout (ocp_qp.hpp: QP code and its tests use their own kNx / kNu names).
#pragma once

namespace pampc {

enum class DynamicsStructure { kDense, kQuadrotor };

}  // namespace pampc
