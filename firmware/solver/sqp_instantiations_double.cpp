// Explicit instantiations of the SQP-RTI solver on the PAMPC OCP in double (capacities 40 and
// 80 with one point of interest, 40 with two); see sqp_instantiations_float.cpp.
#include "firmware/solver/sqp_rti_instances.hpp"

namespace pampc {
template class SqpRti<PampcOcp<double, 40>>;
template class SqpRti<PampcOcp<double, 80>>;
template class SqpRti<PampcOcp<double, 40, 2>>;
}  // namespace pampc
