// board_workspace_sizes: prints the static RAM of the board app's controller workspace, one line
// per part, "workspace: NAME BYTES", for the board's scalar type (PAMPC_SCALAR). Cross-built and
// run under the emulator by toolchain/board-report.sh, so the figures are the target's (32-bit
// ARM alignment and pointer size), not the host's. All of it lives in the static FlightApp
// object of pampc-board (main()::flight_app); the report checks that nm -S agrees.
#include <cstdio>
#include <type_traits>
#include <utility>

#include "firmware/app/flight_app_types.hpp"

#ifndef PAMPC_SCALAR
#define PAMPC_SCALAR float
#endif

namespace {

using S = PAMPC_SCALAR;
using App = pampc::app::FlightApp<S>;
using Controller = pampc::PampcController<S, pampc::app::kAppHorizonCapacity>;
using Ocp = Controller::Ocp;
using Solver = Controller::Solver;
using Qp = std::remove_reference_t<decltype(std::declval<Solver&>().qp())>;

void line(const char* name, std::size_t bytes) { std::printf("workspace: %s %zu\n", name, bytes); }

}  // namespace

int main() {
  std::printf("workspace: scalar %s\n", sizeof(S) == 4 ? "float" : "double");
  std::printf("workspace: horizon_capacity %d\n", pampc::app::kAppHorizonCapacity);
  line("FlightApp", sizeof(App));
  line("PampcController", sizeof(Controller));
  line("PampcOcp", sizeof(Ocp));
  line("SqpRti", sizeof(Solver));
  line("SqpRti::QpData", sizeof(Solver::QpData));
  line("SqpRti::QpSolution", sizeof(Solver::QpSolution));
  line("SqpRti::Qp", sizeof(Qp));
  line("ReferenceGenerator", sizeof(pampc::ReferenceGenerator<S>));
  line("ControllerParams", sizeof(pampc::ControllerParams<S>));
  line("BodyRateController", sizeof(pampc::BodyRateController<S>));
  return 0;
}
