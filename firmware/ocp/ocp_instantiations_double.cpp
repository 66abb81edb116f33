// Explicit instantiations of the PAMPC OCP in double: the capacities the solver and the controller
// use (40 and 80 with one point of interest, 40 with two). pampc_ocp.hpp declares them extern, so
// no other translation unit compiles them again. One file per scalar, so that a -j2 build
// compiles the two at once.
#include "firmware/ocp/pampc_ocp_impl.hpp"

namespace pampc {
template class PampcOcp<double, 40>;
template class PampcOcp<double, 80>;
template class PampcOcp<double, 40, 2>;
}  // namespace pampc
