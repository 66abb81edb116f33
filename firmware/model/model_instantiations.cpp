// Explicit instantiations: the model is compiled (and checked by the symbol test) in both
// scalar types even before anything else uses it.
#include "firmware/model/camera_projection.hpp"
#include "firmware/model/quadrotor_dynamics.hpp"
#include "firmware/model/quaternion.hpp"

namespace pampc {
template struct QuadrotorDynamics<float>;
template struct QuadrotorDynamics<double>;
template class CameraModel<float>;
template class CameraModel<double>;
}  // namespace pampc
