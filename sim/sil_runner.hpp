// One closed-loop SIL run: the firmware app (firmware/app FlightAppT with the PAMPC controller
// and the body-rate loop) flies the Bullet vehicle through hal/sim, in lock-step simulated time:
// physics at physics.rate_hz, rate loop at physics.rate_loop_hz, control at
// physics.control_rate_hz. Faster than real time; deterministic for a given scenario and seed
// (except the measured compute times).
#pragma once

#include <string>
#include <vector>

#include "sim/run_log.hpp"
#include "sim/scenario.hpp"

namespace pampc {
namespace sim {

struct RunOptions {
  bool perception = true;
  bool progress = false;  // a progress line on stderr for runs longer than a couple of seconds
  std::string label;      // shown on the progress line
};

struct RunResult {
  Summary summary;
  std::vector<TickRow> rows;
};

// Throws ScenarioError when the controller refuses the scenario's parameters (with its reason).
RunResult runScenario(const Scenario& s, const RunOptions& options);

// Writes DIR/log.csv and DIR/summary.json (creating DIR).
void writeRun(const std::string& dir, const RunResult& r);

// The side-by-side table of --compare.
std::string compareTable(const Summary& on, const Summary& off);

}  // namespace sim
}  // namespace pampc
