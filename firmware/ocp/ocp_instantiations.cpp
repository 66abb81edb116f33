// Explicit instantiations of the PAMPC OCP: the capacities the controller, the timing tool and
// the tests use, in both scalar types (also what the firmware symbol check inspects).
#include "firmware/ocp/pampc_ocp.hpp"

namespace pampc {
template class PampcOcp<float, 40>;
template class PampcOcp<double, 40>;
template class PampcOcp<float, 80>;
template class PampcOcp<double, 80>;
template class PampcOcp<float, 40, 4>;
template class PampcOcp<double, 40, 4>;
}  // namespace pampc
