// Explicit instantiations of the structured QP solver for the sizes the firmware uses
// (PAMPC: NX = 10, NU = 4, 3 soft velocity bounds; horizon capacities 20, 40, 80), so the heavy
// templates are compiled once here. riccati_qp_instances.hpp declares them extern.
#include "firmware/solver/riccati_qp_impl.hpp"
#include "firmware/solver/riccati_qp_instances.hpp"

namespace pampc {
template class RiccatiQpSolver<float, 10, 4, 3, 20>;
template class RiccatiQpSolver<float, 10, 4, 3, 40>;
template class RiccatiQpSolver<float, 10, 4, 3, 80>;
template class RiccatiQpSolver<double, 10, 4, 3, 20>;
template class RiccatiQpSolver<double, 10, 4, 3, 40>;
template class RiccatiQpSolver<double, 10, 4, 3, 80>;
}  // namespace pampc
