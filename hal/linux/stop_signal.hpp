// SIGINT / SIGTERM request a clean stop of one RealTimeLoop (the handler only sets its atomic
// flag; clock_nanosleep returns EINTR and the loop ends after the current tick).
#pragma once

#include "hal/linux/rt_loop.hpp"

namespace pampc {
namespace hal {
namespace rt {

// Installs the handlers for `loop` (one loop per process). Returns false if sigaction failed.
bool installStopSignals(RealTimeLoop* loop);
// Restores the default dispositions and forgets the loop.
void removeStopSignals();

}  // namespace rt
}  // namespace hal
}  // namespace pampc
