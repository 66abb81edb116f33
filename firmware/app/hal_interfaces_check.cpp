// Compiles every HAL interface and the app's log helpers under the firmware rules (no
// exceptions, no RTTI, -Werror, EIGEN_NO_MALLOC): this translation unit is what proves they
// are firmware-clean. It defines nothing the firmware uses.
#include "firmware/app/controller_parameter_store.hpp"
#include "firmware/app/flight_app.hpp"
#include "firmware/app/tick_log.hpp"
#include "hal/interfaces/clock.hpp"
#include "hal/interfaces/command_sink.hpp"
#include "hal/interfaces/estimate_source.hpp"
#include "hal/interfaces/gyro_source.hpp"
#include "hal/interfaces/log_record.hpp"
#include "hal/interfaces/log_sink.hpp"
#include "hal/interfaces/motor_output.hpp"
#include "hal/interfaces/parameter_store.hpp"
#include "hal/interfaces/poi_source.hpp"
#include "hal/interfaces/ring_log_sink.hpp"
#include "hal/interfaces/spsc_ring.hpp"

namespace pampc {
namespace hal {
template class SpscRing<LogRecord<float>, 64>;
template class SpscRing<LogRecord<double>, 64>;
template class RingLogSink<float, 64>;
template class RingLogSink<double, 64>;
}  // namespace hal
namespace app {
template class ControllerParameterStore<float>;
template class ControllerParameterStore<double>;
template PoiInImage<float> projectPoi(const Vec<float, kNx>&, const Vec3<float>&, const CameraModel<float>&);
template PoiInImage<double> projectPoi(const Vec<double, kNx>&, const Vec3<double>&, const CameraModel<double>&);
}  // namespace app
}  // namespace pampc
