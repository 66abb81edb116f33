// Explicit instantiations of the SQP-RTI solver on the PAMPC OCP in float (capacities 40 and
// 80 with one point of interest, 40 with two): the heavy templates are compiled once here; sqp_rti_instances.hpp
// declares them extern for every other translation unit. One file per scalar, so that a -j2
// build compiles the two at once.
#include "firmware/solver/sqp_rti_instances.hpp"

namespace pampc {
template class SqpRti<PampcOcp<float, 40>>;
template class SqpRti<PampcOcp<float, 80>>;
template class SqpRti<PampcOcp<float, 40, 2>>;
}  // namespace pampc
