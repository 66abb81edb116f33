// Explicit instantiations of the SQP-RTI solver on the PAMPC OCP in double (capacities 40 and
// 80, one point of interest); see sqp_instantiations_float.cpp.
#include "firmware/solver/sqp_rti_instances.hpp"

namespace pampc {
template class SqpRti<PampcOcp<double, 40>>;
template class SqpRti<PampcOcp<double, 80>>;
}  // namespace pampc
