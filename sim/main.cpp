// pampc-sil: fly one scenario (or both perception modes with --compare) and write the run.
//   pampc-sil --scenario FILE.yaml [--set key=value ...] [--perception on|off|two-step] [--compare] --out DIR
#include <cstdio>
#include <cstring>
#include <exception>
#include <string>
#include <vector>

#include "sim/scenario.hpp"
#include "sim/sil_runner.hpp"

namespace {

const char* kUsage =
    "usage: pampc-sil --scenario FILE.yaml [--set key=value ...] [--perception on|off|two-step]\n"
    "                 [--compare]\n"
    "                 [--quiet] --out DIR\n"
    "  --scenario FILE   scenario YAML (sim/scenarios/*.yaml; keys and defaults: sim/scenarios/README.md)\n"
    "  --set key=value   override any scenario key by dotted path, e.g. reference.speed_m_s=3,\n"
    "                    controller.Q_perception=0, landmarks.0.features=80 (repeatable)\n"
    "  --perception X    on (PAMPC, default), off (the same MPC without perception cost), or\n"
    "                    two-step (off + heading reference aimed at the point of interest each\n"
    "                    tick: the alternative of paper Sec. VI, the baseline a user would fly)\n"
    "  --compare         fly all three into DIR/on, DIR/off, DIR/two-step; print one table\n"
    "  --out DIR         where log.csv and summary.json go\n"
    "  --quiet           no progress line\n";

int usageError(const std::string& msg) {
  std::fprintf(stderr, "pampc-sil: %s\n%s", msg.c_str(), kUsage);
  return 2;
}

void warnInit(const pampc::sim::Summary& s) {
  if (!s.controller_initialised)
    std::fprintf(stderr, "pampc-sil: warning: the controller never initialised (%s, %d attempts)\n",
                 s.controller_init_status.c_str(), s.controller_init_failures);
}

void printSummary(const pampc::sim::Summary& s, const std::string& dir) {
  warnInit(s);
  std::printf("%s (perception %s): %s after %.2f s; poi visible %.1f%%, mean reprojection %.1f px, "
              "position rmse %.3f m, rti mean %.0f us; real-time factor %.1f\n  wrote %s/log.csv, %s/summary.json\n",
              s.scenario.c_str(), s.mode.c_str(), s.end_reason.c_str(), s.sim_time_s,
              100 * s.poi_visible_fraction, s.mean_reprojection_px, s.position_rmse_m, s.rti_time_us.mean,
              s.real_time_factor, dir.c_str(), dir.c_str());
}

}  // namespace

int main(int argc, char** argv) {
  std::string scenario_file, out_dir, perception = "on";
  std::vector<std::string> sets;
  bool compare = false, quiet = false;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    auto value = [&](const char* flag) -> const char* {
      if (i + 1 >= argc) return nullptr;
      (void)flag;
      return argv[++i];
    };
    if (a == "--scenario") {
      const char* v = value("--scenario");
      if (!v) return usageError("--scenario needs a file");
      scenario_file = v;
    } else if (a == "--set") {
      const char* v = value("--set");
      if (!v) return usageError("--set needs key=value");
      sets.push_back(v);
    } else if (a.rfind("--set=", 0) == 0) {
      sets.push_back(a.substr(6));
    } else if (a == "--perception") {
      const char* v = value("--perception");
      pampc::sim::PerceptionMode m;
      if (!v || !pampc::sim::parsePerceptionMode(v, m))
        return usageError("--perception takes on, off or two-step");
      perception = v;
    } else if (a == "--compare") {
      compare = true;
    } else if (a == "--out") {
      const char* v = value("--out");
      if (!v) return usageError("--out needs a directory");
      out_dir = v;
    } else if (a == "--quiet") {
      quiet = true;
    } else if (a == "-h" || a == "--help") {
      std::printf("%s", kUsage);
      return 0;
    } else {
      return usageError("unknown argument '" + a + "'");
    }
  }
  if (scenario_file.empty()) return usageError("--scenario is required");
  if (out_dir.empty()) return usageError("--out is required");

  try {
    const pampc::sim::Scenario sc = pampc::sim::loadScenario(scenario_file, sets);
    pampc::sim::RunOptions opt;
    opt.progress = !quiet;
    if (!compare) {
      (void)pampc::sim::parsePerceptionMode(perception, opt.mode);
      opt.label = sc.name + " [" + perception + "]";
      const auto r = pampc::sim::runScenario(sc, opt);
      pampc::sim::writeRun(out_dir, r);
      printSummary(r.summary, out_dir);
      return 0;
    }
    std::vector<pampc::sim::Summary> runs;
    for (pampc::sim::PerceptionMode m : {pampc::sim::PerceptionMode::kOn, pampc::sim::PerceptionMode::kOff,
                                         pampc::sim::PerceptionMode::kTwoStep}) {
      opt.mode = m;
      const std::string name = pampc::sim::toString(m);
      opt.label = sc.name + " [" + name + "]";
      const auto r = pampc::sim::runScenario(sc, opt);
      pampc::sim::writeRun(out_dir + "/" + name, r);
      warnInit(r.summary);
      runs.push_back(r.summary);
    }
    std::printf("%s", pampc::sim::compareTable(runs).c_str());
    std::printf("wrote %s/{on,off,two-step}/{log.csv,summary.json}\n", out_dir.c_str());
    return 0;
  } catch (const pampc::sim::ScenarioError& e) {
    std::fprintf(stderr, "pampc-sil: %s\n", e.what());
    return 2;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "pampc-sil: error: %s\n", e.what());
    return 1;
  }
}
