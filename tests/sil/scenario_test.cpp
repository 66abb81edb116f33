// Scenario loading: defaults, --set overrides, strict keys, and the shipped scenario files.
#include <gtest/gtest.h>

#include <filesystem>

#include "sim/scenario.hpp"

using namespace pampc::sim;

TEST(SilScenario, AnEmptyFileGivesTheDocumentedDefaults) {
  const Scenario s = parseScenario("");
  EXPECT_EQ(s.duration_s, 20.0);
  EXPECT_EQ(s.seed, 1u);
  EXPECT_EQ(s.start.position_m, Eigen::Vector3d(0, 0, 1));
  EXPECT_EQ(s.reference.type, ReferenceType::kHover);
  EXPECT_EQ(s.poi.type, PoiType::kFeatureCentroid);
  EXPECT_EQ(s.camera.width, 640);
  EXPECT_EQ(s.camera.fx, 260.0);
  EXPECT_NEAR(s.camera.q_B_C[0], 0.2705981, 1e-7);
  EXPECT_NEAR(s.camera.q_B_C[1], -0.6532815, 1e-7);
  EXPECT_EQ(s.vehicle.mass_kg, 0.42);
  EXPECT_EQ(s.vehicle.thrust_to_weight, 2.0);
  EXPECT_EQ(s.vio.min_features, 5);
  EXPECT_EQ(s.vio.lost_after_s, 0.5);
  EXPECT_TRUE(s.controller.empty());  // the firmware's own defaults apply
  EXPECT_EQ(s.physics.rate_hz, 1000.0);
}

TEST(SilScenario, SetOverridesAnyKeyByDottedPath) {
  const std::string yaml =
      "reference: {type: circle, speed_m_s: 1}\n"
      "landmarks: [{type: box, features: 60}]\n";
  const Scenario s = parseScenario(yaml, {"reference.speed_m_s=3", "controller.Q_perception=0",
                                          "landmarks.0.features=80", "camera.p_B_C=[0.05, 0, 0.01]",
                                          "vehicle.mass_error=0.2", "reference.yaw_deg=null",
                                          "controller.hover_hold.max_tilt_rad=0.3"});
  EXPECT_EQ(s.reference.speed_m_s, 3.0);
  EXPECT_EQ(s.controller.at("Q_perception"), 0.0);
  EXPECT_EQ(s.controller.at("hover_hold.max_tilt_rad"), 0.3);
  EXPECT_EQ(s.landmarks.at(0).features, 80);
  EXPECT_EQ(s.camera.p_B_C, Eigen::Vector3d(0.05, 0, 0.01));
  EXPECT_NEAR(s.trueMassKg(), 0.42 * 1.2, 1e-12);
  EXPECT_FALSE(s.reference.yaw_deg.has_value());
}

TEST(SilScenario, LaterOverridesWin) {
  const Scenario s = parseScenario("", {"duration_s=5", "duration_s=7"});
  EXPECT_EQ(s.duration_s, 7.0);
}

TEST(SilScenario, UnknownKeysAreRefusedWithTheirPath) {
  auto message = [](const std::string& yaml, std::vector<std::string> sets = {}) {
    try {
      (void)parseScenario(yaml, sets);
    } catch (const ScenarioError& e) {
      return std::string(e.what());
    }
    return std::string("accepted");
  };
  EXPECT_NE(message("camera: {fxx: 3}\n").find("unknown key 'camera.fxx'"), std::string::npos);
  EXPECT_NE(message("", {"reference.sped=3"}).find("unknown key 'reference.sped'"), std::string::npos);
  EXPECT_NE(message("", {"controller.Q_perceptoin=1"}).find("controller.Q_perceptoin"), std::string::npos);
  EXPECT_NE(message("durtion_s: 3\n").find("durtion_s"), std::string::npos);
  EXPECT_NE(message("landmarks: [{type: box, colour: red}]\n").find("landmarks.0.colour"), std::string::npos);
}

TEST(SilScenario, BadValuesAreRefused) {
  EXPECT_THROW(parseScenario("", {"reference.speed_m_s=fast"}), ScenarioError);
  EXPECT_THROW(parseScenario("", {"reference.type=spiral"}), ScenarioError);
  EXPECT_THROW(parseScenario("", {"duration_s=-1"}), ScenarioError);
  EXPECT_THROW(parseScenario("", {"camera.q_B_C=[1, 1, 0, 0]"}), ScenarioError);
  EXPECT_THROW(parseScenario("", {"camera.p_B_C=[1, 2]"}), ScenarioError);
  EXPECT_THROW(parseScenario("", {"noequals"}), ScenarioError);
  EXPECT_THROW(parseScenario("", {"poi.clusters=3"}), ScenarioError);  // the SIL flies K = 1 or 2
  EXPECT_THROW(parseScenario("", {"poi.clusters=0"}), ScenarioError);
  EXPECT_THROW(parseScenario("", {"landmarks.3.features=1"}), ScenarioError);
  EXPECT_THROW(parseScenario("faults: [{type: meteor, at_s: 1}]\n"), ScenarioError);
  EXPECT_THROW(parseScenario("reference: {type: waypoints}\n"), ScenarioError);
  EXPECT_THROW(parseScenario("controller: {Q_perception: abc}\n"), ScenarioError);
  EXPECT_THROW(parseScenario("key: [unclosed\n"), ScenarioError);
  EXPECT_THROW(loadScenario("/nonexistent/scenario.yaml"), ScenarioError);
}

TEST(SilScenario, FaultsAreParsedWithTheirParameters) {
  const Scenario s = parseScenario(
      "faults:\n"
      "  - {type: estimate_nan, at_s: 5.0, duration_s: 0.05}\n"
      "  - {type: motor_weak, at_s: 2, motor: 3, factor: 0.8}\n"
      "  - {type: gust, at_s: 1, magnitude_m_s: 4, direction: [0, 2, 0]}\n");
  ASSERT_EQ(s.faults.size(), 3u);
  EXPECT_EQ(s.faults[0].type, FaultType::kEstimateNan);
  EXPECT_TRUE(s.faults[0].activeAt(5.02));
  EXPECT_FALSE(s.faults[0].activeAt(5.06));
  EXPECT_EQ(s.faults[1].motor, 3);
  EXPECT_EQ(s.faults[2].direction, Eigen::Vector3d(0, 1, 0));
}

TEST(SilScenario, EveryShippedScenarioLoads) {
  const std::filesystem::path dir = std::filesystem::path(PAMPC_SOURCE_DIR) / "sim" / "scenarios";
  int n = 0;
  for (const auto& e : std::filesystem::directory_iterator(dir)) {
    if (e.path().extension() != ".yaml") continue;
    SCOPED_TRACE(e.path().string());
    EXPECT_NO_THROW(loadScenario(e.path().string()));
    ++n;
  }
  EXPECT_GE(n, 5);
}
