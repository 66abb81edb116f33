// The SqpRti<PampcOcp> sizes compiled once in sqp_instantiations_{float,double}.cpp. Include this header
// (instead of sqp_rti.hpp + pampc_ocp.hpp) to use them without re-instantiating.
#pragma once

#include "firmware/ocp/pampc_ocp.hpp"
#include "firmware/solver/sqp_rti.hpp"

namespace pampc {
template <typename S, int N_MAX>
using PampcSqp = SqpRti<PampcOcp<S, N_MAX>>;

extern template class SqpRti<PampcOcp<float, 40>>;
extern template class SqpRti<PampcOcp<double, 40>>;
extern template class SqpRti<PampcOcp<float, 80>>;
extern template class SqpRti<PampcOcp<double, 80>>;
extern template class SqpRti<PampcOcp<float, 40, 2>>;  // two points (the SIL's clusters)
extern template class SqpRti<PampcOcp<double, 40, 2>>;
}  // namespace pampc
