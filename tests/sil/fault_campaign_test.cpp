// Every SIL fault type on the 2 m/s circle, over a few seeds (the test command's share of the
// campaign of sim/eval/faults.py, which flies 100 seeds per type with drawn sizes): no crash,
// no estimator loss, no command non-finite or out of bounds BEFORE the output clamp, and the
// tracking error as the controller sees it (estimate against reference) back in its pre-fault
// band within a bound after the fault ends. The faults are mid-range values of faults.py's.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <string>
#include <vector>

#include "sim/scenario.hpp"
#include "sim/sil_runner.hpp"
#include "tests/sil/seeded_flights.hpp"
#include "tests/support/sanitizer.hpp"

namespace pampc {
namespace sim {
namespace {

// The sanitizer build flies one seed per type: it is there for the code paths, not the figures.
constexpr int kSeeds = PAMPC_TEST_UNDER_ASAN ? 1 : 3;
constexpr double kFaultAt_s = 9.0;

struct Case {
  const char* name;
  std::string fault;      // YAML flow map without at_s
  double duration_s;
  double recovery_bound_s;  // after the fault's end
  std::vector<std::string> extra_sets;
};

// Seconds from the fault's end until |estimate - reference| is back within 1.5 x its 95th
// percentile over the 2 s before the fault + 5 cm, for good over the 5 s after (inf if not).
double recoverySeconds(const std::vector<TickRow>& rows, double t0, double t1) {
  std::vector<double> before;
  std::vector<std::pair<double, double>> after;
  for (const TickRow& r : rows) {
    const double e = (r.est_x.head<3>() - r.ref_p_m).norm();
    if (r.t_s >= t0 - 2.0 && r.t_s < t0) before.push_back(std::isfinite(e) ? e : 1e9);
    if (r.t_s >= t1 && r.t_s <= t1 + 5.0) after.push_back({r.t_s, std::isfinite(e) ? e : 1e9});
  }
  if (before.empty() || after.empty() || after.back().first < t1 + 4.95) return INFINITY;
  std::sort(before.begin(), before.end());
  const double band = 1.5 * before[static_cast<std::size_t>(std::ceil(0.95 * before.size())) - 1] + 0.05;
  if (after.back().second > band) return INFINITY;
  double last_out = t1;
  for (const auto& te : after)
    if (te.second > band) last_out = te.first;
  return last_out - t1;
}

struct Outcome {
  Summary summary;
  double recovery_s = INFINITY;
  std::string error;
};

std::vector<Outcome> flyCases(const std::vector<Case>& cases) {
  struct Job {
    const Case* c;
    int seed;
  };
  std::vector<Job> jobs;
  for (const Case& c : cases)
    for (int seed = 1; seed <= kSeeds; ++seed) jobs.push_back({&c, seed});
  std::vector<Outcome> out(jobs.size());
  test::onTwoThreads(jobs.size(), [&](std::size_t i) {
    const Case& c = *jobs[i].c;
    std::vector<std::string> sets = {"seed=" + std::to_string(jobs[i].seed),
                                     "faults=[{at_s: " + std::to_string(kFaultAt_s) + ", " + c.fault + "}]"};
    sets.insert(sets.end(), c.extra_sets.begin(), c.extra_sets.end());
    try {
      const RunResult r = runScenario(loadScenario(test::scenarioPath("circle-2ms"), sets), {});
      out[i].summary = r.summary;
      out[i].recovery_s = recoverySeconds(r.rows, kFaultAt_s, kFaultAt_s + c.duration_s);
    } catch (const std::exception& e) {
      out[i].error = e.what();
    }
  });
  return out;
}

TEST(FaultCampaign, EveryFaultTypeIsSurvivedWithinBoundsAndRecoveredInTime) {
  const std::vector<Case> cases = {
      {"estimate_nan", "type: estimate_nan, duration_s: 0.15", 0.15, 1.0, {}},
      {"estimate_stale", "type: estimate_stale, duration_s: 0.25", 0.25, 1.0, {}},
      {"estimate_jump", "type: estimate_jump, duration_s: 0.01, magnitude_m: 0.3, direction: [0.6, 0.8, 0]",
       0.01, 2.0, {}},
      // the same jump announced by reset_counter (the observer keeps its force)
      {"vio_reset", "type: vio_reset, duration_s: 0.01, magnitude_m: 0.3, direction: [0.6, 0.8, 0]",
       0.01, 2.0, {}},
      {"features_lost", "type: features_lost, duration_s: 0.25", 0.25, 1.0, {}},
      {"poi_behind_camera", "type: poi_behind_camera, duration_s: 0.3", 0.3, 1.0, {}},
      {"compute_delay", "type: compute_delay, duration_s: 0.1, delay_ms: 20", 0.1, 1.0, {}},
      {"reference_nan", "type: reference_nan, duration_s: 0.15", 0.15, 1.0, {}},
      {"reference_jump", "type: reference_jump, duration_s: 0.8, magnitude_m: 0.3, direction: [0, 0, 1]", 0.8,
       1.5, {}},
      {"gust", "type: gust, duration_s: 0.6, magnitude_m_s: 2.5, direction: [1, 1, 0]", 0.6, 1.5, {}},
      // with the flight controller's rate integrator (PX4 has one; the SIL's rate loop is
      // proportional only by default and loses the estimator in 20 of 100 campaign runs)
      {"motor_weak", "type: motor_weak, duration_s: 1.2, motor: 2, factor: 0.75", 1.2, 1.0,
       {"vehicle.rate_ki_1_s2=[100, 100, 16]"}},
  };
  const std::vector<Outcome> out = flyCases(cases);
  std::size_t i = 0;
  for (const Case& c : cases) {
    double worst = 0;
    for (int seed = 1; seed <= kSeeds; ++seed, ++i) {
      const Outcome& o = out[i];
      ASSERT_EQ(o.error, "") << c.name;
      const Summary& s = o.summary;
      EXPECT_FALSE(s.crashed) << c.name << " seed " << seed;
      EXPECT_FALSE(s.estimator_lost) << c.name << " seed " << seed;
      EXPECT_EQ(s.commands_non_finite, 0) << c.name << " seed " << seed;     // before the clamp
      EXPECT_EQ(s.commands_out_of_bounds, 0) << c.name << " seed " << seed;  // before the clamp
      EXPECT_LE(o.recovery_s, c.recovery_bound_s) << c.name << " seed " << seed;
      worst = std::max(worst, o.recovery_s);
    }
    std::printf("[fault     ] %-18s %d seeds: worst recovery %.2f s (bound %.1f s)\n", c.name, kSeeds, worst,
                c.recovery_bound_s);
  }
}

// The control of the motor case: without the rate integrator the same weak motor is not
// recovered in time in at least one seed (so the case above measures the integrator).
TEST(FaultCampaign, AWeakMotorWithAProportionalOnlyRateLoopIsNotRecoveredInTime) {
  const std::vector<Case> cases = {
      {"motor_weak", "type: motor_weak, duration_s: 1.2, motor: 2, factor: 0.75", 1.2, 1.0, {}}};
  const std::vector<Outcome> out = flyCases(cases);
  int late = 0;
  for (const Outcome& o : out) {
    ASSERT_EQ(o.error, "");
    EXPECT_FALSE(o.summary.crashed);
    late += (o.recovery_s > 1.0 || o.summary.estimator_lost) ? 1 : 0;
  }
  EXPECT_GT(late, 0);
}

}  // namespace
}  // namespace sim
}  // namespace pampc
