// The QP solver sizes compiled once in qp_instantiations.cpp. Include this header instead of
// riccati_qp.hpp to use them without re-instantiating the templates in every translation unit.
#pragma once

#include "firmware/solver/riccati_qp.hpp"

namespace pampc {
extern template class RiccatiQpSolver<float, 10, 4, 3, 20>;
extern template class RiccatiQpSolver<float, 10, 4, 3, 40>;
extern template class RiccatiQpSolver<float, 10, 4, 3, 80>;
extern template class RiccatiQpSolver<double, 10, 4, 3, 20>;
extern template class RiccatiQpSolver<double, 10, 4, 3, 40>;
extern template class RiccatiQpSolver<double, 10, 4, 3, 80>;
}  // namespace pampc
