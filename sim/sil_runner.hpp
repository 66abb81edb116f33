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

// What flies: PAMPC, the same MPC without perception cost, or that MPC with its heading
// reference aimed at the point of interest each tick (the two-step alternative of paper
// Sec. VI). The two baselines are what a user without PAMPC would fly.
enum class PerceptionMode { kOn, kOff, kTwoStep };

// "on", "off", "two-step"
const char* toString(PerceptionMode m);
// false for anything else
bool parsePerceptionMode(const std::string& text, PerceptionMode& m);

struct RunOptions {
  PerceptionMode mode = PerceptionMode::kOn;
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

// The side-by-side table of --compare: one column per run, headed by its mode.
std::string compareTable(const std::vector<Summary>& runs);

}  // namespace sim
}  // namespace pampc
