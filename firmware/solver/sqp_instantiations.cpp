// Explicit instantiations of the SQP-RTI solver on the PAMPC OCP (capacities 40 and 80, one
// point of interest, float and double): the heavy templates are compiled once here;
// sqp_rti_instances.hpp declares them extern for every other translation unit.
#include "firmware/solver/sqp_rti_instances.hpp"

namespace pampc {
template class SqpRti<PampcOcp<float, 40>>;
template class SqpRti<PampcOcp<double, 40>>;
template class SqpRti<PampcOcp<float, 80>>;
template class SqpRti<PampcOcp<double, 80>>;
}  // namespace pampc
