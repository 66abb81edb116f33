// Closed-loop SIL flights: the firmware app flies every scenario with perception on and off.
// Each scenario is flown ONCE per test binary (two worker threads) and the results are shared by
// the assertions. The assertions are the paper's claims; none is tuned to the run's outcome.
#include <gtest/gtest.h>

#include <cstdio>
#include <map>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

#include "sim/scenario.hpp"
#include "sim/sil_runner.hpp"

using namespace pampc::sim;

namespace {

struct Job {
  std::string key, file;
  std::vector<std::string> sets;
  bool perception;
};

std::string scenarioPath(const std::string& name) {
  return std::string(PAMPC_SOURCE_DIR) + "/sim/scenarios/" + name + ".yaml";
}

std::vector<Job> jobs() {
  std::vector<Job> j;
  for (const char* name : {"circle-1ms", "circle-2ms", "circle-3ms", "hover-to-hover", "darkness"}) {
    j.push_back({std::string(name) + "/on", scenarioPath(name), {}, true});
    j.push_back({std::string(name) + "/off", scenarioPath(name), {}, false});
  }
  // the vehicle is not the controller's model: 20 % heavier than it believes, 2 m/s of wind
  j.push_back({"circle-2ms-heavy-windy/on", scenarioPath("circle-2ms"),
               {"disturbances.mass_error=0.2", "disturbances.wind_m_s=[2, 0, 0]"}, true});
  j.push_back({"circle-2ms-faults/on", scenarioPath("circle-2ms-faults"), {}, true});
  return j;
}

class Flights : public ::testing::Environment {
 public:
  void SetUp() override {
    const std::vector<Job> all = jobs();
    std::mutex m;
    std::size_t next = 0;
    auto worker = [&] {
      for (;;) {
        Job job;
        {
          std::lock_guard<std::mutex> lock(m);
          if (next >= all.size()) return;
          job = all[next++];
        }
        RunOptions opt;
        opt.mode = job.perception ? PerceptionMode::kOn : PerceptionMode::kOff;
        Summary s;
        std::string error;
        try {
          s = runScenario(loadScenario(job.file, job.sets), opt).summary;
        } catch (const std::exception& e) {
          error = e.what();
        }
        std::lock_guard<std::mutex> lock(m);
        if (!error.empty()) errors()[job.key] = error;
        results()[job.key] = s;
      }
    };
    std::thread a(worker), b(worker);
    a.join();
    b.join();
    // The figures, for the report (README / issue note).
    for (const auto& [key, s] : results()) {
      std::printf("[flight] %-28s completed=%d crashed=%d lost=%d t=%.2f visible=%.3f reproj=%.1f speed=%.1f "
                  "feat=%.1f rmse=%.3f final=%.3f pitch=%.1f tilt=%.1f climb=%.3f solver_fail=%d fallback=%d "
                  "nonfinite=%d oob=%d rti_mean=%.0f rti_p99=%.0f rtf=%.1f\n",
                  key.c_str(), s.completed, s.crashed, s.estimator_lost, s.sim_time_s, s.poi_visible_fraction,
                  s.mean_reprojection_px, s.mean_image_speed_px_s, s.mean_tracked_features, s.position_rmse_m,
                  s.final_position_error_m, s.max_pitch_deg, s.max_tilt_deg, s.max_altitude_gain_m,
                  s.solver_failures, s.fallback_ticks, s.commands_non_finite, s.commands_out_of_bounds,
                  s.rti_time_us.mean, s.rti_time_us.p99, s.real_time_factor);
    }
  }
  static std::map<std::string, Summary>& results() {
    static std::map<std::string, Summary> r;
    return r;
  }
  static std::map<std::string, std::string>& errors() {
    static std::map<std::string, std::string> e;
    return e;
  }
};

const Summary& run(const std::string& key) {
  const auto e = Flights::errors().find(key);
  EXPECT_TRUE(e == Flights::errors().end()) << key << ": " << (e == Flights::errors().end() ? "" : e->second);
  return Flights::results().at(key);
}

void expectCompletedCleanly(const std::string& key) {
  const Summary& s = run(key);
  EXPECT_FALSE(s.crashed) << key;
  EXPECT_FALSE(s.estimator_lost) << key;
  EXPECT_TRUE(s.completed) << key;
  EXPECT_NEAR(s.sim_time_s, s.duration_s, 1e-6) << key;
  EXPECT_EQ(s.commands_non_finite, 0) << key;
  EXPECT_EQ(s.commands_out_of_bounds, 0) << key;
}

}  // namespace

TEST(SilFlight, Circle1msCompletesWithPerception) { expectCompletedCleanly("circle-1ms/on"); }
TEST(SilFlight, Circle2msCompletesWithPerception) { expectCompletedCleanly("circle-2ms/on"); }
TEST(SilFlight, Circle3msCompletesWithPerception) { expectCompletedCleanly("circle-3ms/on"); }
TEST(SilFlight, HoverToHoverCompletesWithPerception) { expectCompletedCleanly("hover-to-hover/on"); }
TEST(SilFlight, DarknessCompletesWithPerception) { expectCompletedCleanly("darkness/on"); }

TEST(SilFlight, NoModeEverSendsANonFiniteOrOutOfBoundsCommand) {
  for (const auto& [key, s] : Flights::results()) {
    EXPECT_EQ(s.commands_non_finite, 0) << key;
    EXPECT_EQ(s.commands_out_of_bounds, 0) << key;
    EXPECT_FALSE(s.crashed && s.perception) << key;
  }
}

// Against perception off (no heading rule), which loses the boxes: only visibility and
// completion compare (the off run's other figures cover its first seconds). The comparison
// with the baseline a user would fly, over seeds, is tests/sil/perception_test.cpp.
TEST(SilFlight, Circle3msKeepsThePointOfInterestInViewBetterWithPerception) {
  const Summary& on = run("circle-3ms/on");
  const Summary& off = run("circle-3ms/off");
  EXPECT_GE(on.poi_visible_fraction, 0.95);
  EXPECT_GT(on.poi_visible_fraction, off.poi_visible_fraction);
  EXPECT_TRUE(on.completed);
  EXPECT_FALSE(off.completed);
}

// With the field-of-view constraint the boxes stay in the image (near its top edge, so the
// mean reprojection is larger than the plain MPC's, whose mean is over the ticks it sees them).
TEST(SilFlight, HoverToHoverKeepsTheBoxesInViewWithPerception) {
  const Summary& on = run("hover-to-hover/on");
  const Summary& off = run("hover-to-hover/off");
  EXPECT_GE(on.poi_visible_fraction, 0.99);
  EXPECT_LT(off.poi_visible_fraction, 0.99);
}

// The paper: PAMPC climbs and pitches less than the plain MPC to keep the boxes in view.
TEST(SilFlight, HoverToHoverPitchesLessAndClimbsMoreWithPerception) {
  const Summary& on = run("hover-to-hover/on");
  const Summary& off = run("hover-to-hover/off");
  EXPECT_LT(on.max_pitch_deg, off.max_pitch_deg);
  EXPECT_GT(on.max_altitude_gain_m, off.max_altitude_gain_m);
}

TEST(SilFlight, DarknessKeepsMoreFeaturesTrackedWithPerception) {
  const Summary& on = run("darkness/on");
  const Summary& off = run("darkness/off");
  EXPECT_TRUE(on.completed);
  EXPECT_GT(on.mean_tracked_features, off.mean_tracked_features);
}

TEST(SilFlight, TrackingHoldsWithTwentyPercentMoreMassAndTwoMetresPerSecondOfWind) {
  const Summary& s = run("circle-2ms-heavy-windy/on");
  EXPECT_TRUE(s.completed);
  EXPECT_LT(s.position_rmse_m, 0.5);
  EXPECT_GE(s.poi_visible_fraction, 0.9);
}

// The 3 m/s circle with the same disturbance, over 20 seeds: tests/sil/offset_free_test.cpp.

TEST(SilFlight, EveryInjectedFaultIsHandledWithoutCrashOrBadCommand) {
  const Summary& s = run("circle-2ms-faults/on");
  EXPECT_FALSE(s.crashed);
  EXPECT_FALSE(s.estimator_lost);
  EXPECT_EQ(s.commands_non_finite, 0);
  EXPECT_EQ(s.commands_out_of_bounds, 0);
  EXPECT_GT(s.fallback_ticks, 0);  // the faults were seen and handled by falling back
}

int main(int argc, char** argv) {
  ::testing::InitGoogleTest(&argc, argv);
  // gtest_discover_tests lists the tests without flying anything
  bool listing = false;
  for (int i = 1; i < argc; ++i)
    if (std::string(argv[i]).rfind("--gtest_list_tests", 0) == 0) listing = true;
  if (!listing) ::testing::AddGlobalTestEnvironment(new Flights);
  return RUN_ALL_TESTS();
}
