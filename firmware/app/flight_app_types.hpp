// FlightApp<S>: the app with the real controllers (the control helper's PampcController and
// BodyRateController). Tests of the app's own logic use FlightAppT with doubles instead.
#pragma once

#include "firmware/app/flight_app.hpp"
#include "firmware/control/body_rate_controller.hpp"
#include "firmware/control/pampc_controller.hpp"

namespace pampc {
namespace app {

constexpr int kAppHorizonCapacity = 40;  // N_MAX of the board's controller

template <typename S>
using FlightApp = FlightAppT<S, PampcController<S, kAppHorizonCapacity>, BodyRateController<S>>;

}  // namespace app
}  // namespace pampc
