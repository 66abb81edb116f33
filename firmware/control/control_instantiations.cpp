// Explicit instantiations of the control components (both scalar types, N_MAX = 40; the
// controller also with two points), so they are compiled with the firmware rules once and the
// tests / app link them.
#include "firmware/control/body_rate_controller.hpp"
#include "firmware/control/mixer.hpp"
#include "firmware/control/pampc_controller.hpp"
#include "firmware/control/reference_generator.hpp"

namespace pampc {
template class QuadXMixer<float>;
template class QuadXMixer<double>;
template class BodyRateController<float>;
template class BodyRateController<double>;
template class ReferenceGenerator<float>;
template class ReferenceGenerator<double>;
template class PampcController<float, 40>;
template class PampcController<double, 40>;
template class PampcController<float, 40, 2>;  // the SIL's two-point controller
template class PampcController<double, 40, 2>;
}  // namespace pampc
