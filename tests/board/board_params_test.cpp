// The board's parameter file reader (hal/linux/board_params.hpp): a good file lands in the
// controller's parameter store, the vehicle parameters and the board settings; every kind of
// bad line is reported with file, line and reason; a bad file changes nothing.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <fstream>
#include <string>
#include <vector>

#include "hal/linux/board_params.hpp"
#include "tests/support/value_range_probe.hpp"

namespace {

using pampc::board::BoardSettings;
using pampc::board::parseSettings;
using pampc::board::readSettingsFile;

// The one message of a one-error parse (empty + test failure if there is not exactly one).
template <typename S = double>
std::string onlyError(const std::string& text, BoardSettings<S>* settings = nullptr) {
  BoardSettings<S> local;
  BoardSettings<S>& s = settings ? *settings : local;
  std::vector<std::string> errors;
  EXPECT_FALSE(parseSettings(text, "board.conf", s, errors));
  EXPECT_EQ(errors.size(), 1u) << (errors.empty() ? "" : errors[0]);
  return errors.empty() ? "" : errors[0];
}

TEST(BoardParams, AGoodFileSetsControllerVehicleLinkAndHoverValues) {
  const std::string text =
      "# a comment line\n"
      "\n"
      "Q_pos_xy = 150          # trailing comment\n"
      "  max_thrust=18.5\n"
      "dt_s = 0.05\n"
      "horizon_s = 1.5\n"
      "perception_enabled = 0\n"
      "q_B_C = 0.3535534, -0.6123724, 0.6123724, -0.3535534\n"
      "p_B_C.z = -0.02\n"
      "mass_kg = 0.55\n"
      "motor_max_thrust_n = 2.6\n"  // 4 x 2.6 / 0.55 = 18.9 m/s^2 >= max_thrust
      "inertia_kg_m2 = 0.002, 0.0021, 0.004\n"
      "hover_thrust_normalised = 0.42\n"
      "hover_position_ned_m = 1, -2, -1.5\n"
      "hover_heading_deg = 90\n"
      "operator_modes = 0\n"
      "takeoff_height_m = 2.5\n"
      "gcs_system = 42\n"
      "ground_loss_answer = 1\n";
  BoardSettings<double> s;
  std::vector<std::string> errors;
  int keys = 0;
  ASSERT_TRUE(parseSettings(text, "board.conf", s, errors, &keys)) << (errors.empty() ? "" : errors[0]);
  EXPECT_TRUE(errors.empty());
  EXPECT_EQ(keys, 17);
  EXPECT_FALSE(s.operator_modes);
  EXPECT_EQ(s.operator_config.takeoff_height_m, 2.5);
  EXPECT_EQ(s.gcs_system, 42);
  EXPECT_EQ(s.operator_config.ground_loss_answer, pampc::app::GroundLossAnswer::kLand);
  // through the parameter store's own getter: the names a user writes are the store's names
  double v = 0.0;
  ASSERT_EQ(s.controller.get("Q_pos_xy", &v), pampc::Status::kOk);
  EXPECT_EQ(v, 150.0);
  const pampc::ControllerParams<double>& p = s.controller.staged();
  EXPECT_EQ(p.bounds.max_thrust, 18.5);
  EXPECT_EQ(p.dt_s, 0.05);
  EXPECT_EQ(p.horizon_s, 1.5);
  EXPECT_FALSE(p.perception_enabled);
  EXPECT_EQ(p.camera.q_B_C[0], 0.3535534);
  EXPECT_EQ(p.camera.q_B_C[3], -0.3535534);
  EXPECT_EQ(p.camera.p_B_C[2], -0.02);
  EXPECT_EQ(s.vehicle.mass_kg, 0.55);
  EXPECT_EQ(s.vehicle.inertia_kg_m2[1], 0.0021);
  EXPECT_EQ(s.hover_thrust_normalised, 0.42);
  ASSERT_TRUE(s.hasHoverReference());
  EXPECT_EQ(s.hover_position_ned_m[1], -2.0);
  EXPECT_EQ(s.hover_position_ned_m[2], -1.5);
  EXPECT_EQ(s.hover_heading_deg, 90.0);
  EXPECT_GT(s.controller.generation(), 0u);
}

TEST(BoardParams, KeysNotInTheFileKeepTheirDefaults) {
  BoardSettings<float> s;
  std::vector<std::string> errors;
  ASSERT_TRUE(parseSettings("Q_pos_z = 300\n", "f", s, errors));
  const pampc::ControllerParams<float> defaults;
  EXPECT_EQ(s.controller.staged().weights.Q_pos_xy, defaults.weights.Q_pos_xy);
  EXPECT_EQ(s.controller.staged().weights.Q_pos_z, 300.0f);
  EXPECT_EQ(s.vehicle.mass_kg, pampc::VehicleParams<float>().mass_kg);
  EXPECT_FALSE(s.hasHoverReference());
}

TEST(BoardParams, TheDeployedExampleFileIsAccepted) {
  BoardSettings<float> s;
  std::vector<std::string> errors;
  int keys = 0;
  EXPECT_TRUE(readSettingsFile(PAMPC_EXAMPLE_PARAMS, s, errors, &keys))
      << (errors.empty() ? "" : errors[0]);
  EXPECT_GT(keys, 20);
}

TEST(BoardParams, ALineWithoutEqualsSignNamesFileLineAndText) {
  const std::string e = onlyError("Q_pos_xy = 1\n\nQ_pos_z 500\n");
  EXPECT_EQ(e, "board.conf:3: expected 'KEY = VALUE', got 'Q_pos_z 500'");
}

TEST(BoardParams, AnEmptyKeyOrValueIsRefused) {
  EXPECT_EQ(onlyError("= 3\n"), "board.conf:1: no key before '='");
  EXPECT_EQ(onlyError("Q_pos_z =   # nothing\n"), "board.conf:1: 'Q_pos_z': no value after '='");
  EXPECT_EQ(onlyError("q B C = 1\n"), "board.conf:1: 'q B C' is not a key (letters, digits, '_' and '.')");
}

TEST(BoardParams, AnUnknownKeyIsRefusedByName) {
  EXPECT_EQ(onlyError("Q_pos = 3\n"), "board.conf:1: unknown key 'Q_pos'");
  // a YAML-style section header of the old example is not a key either
  EXPECT_EQ(onlyError("controller:\n"), "board.conf:1: expected 'KEY = VALUE', got 'controller:'");
}

TEST(BoardParams, ADuplicateKeyNamesTheFirstLine) {
  EXPECT_EQ(onlyError("Q_pos_z = 1\nR_yaw = 2\nQ_pos_z = 3\n"),
            "board.conf:3: duplicate key 'Q_pos_z' (Q_pos_z already set on line 1)");
  // the same slot by another name (index form, component of a vector) is a duplicate too
  EXPECT_EQ(onlyError("p_B_C = 0, 0, 0.1\np_B_C.2 = 0.2\n"),
            "board.conf:2: duplicate key 'p_B_C.2' (p_B_C.z already set on line 1)");
}

TEST(BoardParams, ANonNumberOrNonFiniteValueIsRefused) {
  EXPECT_EQ(onlyError("Q_pos_z = 5O0\n"), "board.conf:1: 'Q_pos_z': '5O0' is not a number");
  EXPECT_EQ(onlyError("Q_pos_z = nan\n"), "board.conf:1: 'Q_pos_z': 'nan' is not a finite number");
  EXPECT_EQ(onlyError("Q_pos_z = 1e999\n"), "board.conf:1: 'Q_pos_z': '1e999' is not a finite number");
  EXPECT_EQ(onlyError("p_B_C = 0, , 0\n"), "board.conf:1: 'p_B_C': empty element in '0, , 0'");
}

TEST(BoardParams, AWrongNumberOfVectorValuesIsRefused) {
  EXPECT_EQ(onlyError("q_B_C = 1, 0, 0\n"), "board.conf:1: 'q_B_C' wants 4 comma-separated values, got 3");
  EXPECT_EQ(onlyError("mass_kg = 1, 2\n"), "board.conf:1: 'mass_kg' wants 1 value, got 2");
}

TEST(BoardParams, AnOutOfRangeValueIsRefusedWithItsRange) {
  EXPECT_EQ(onlyError("Q_pos_xy = -1\n"),
            "board.conf:1: 'Q_pos_xy' = -1 is out of range: must lie in [0, 1e8]");
  EXPECT_EQ(onlyError("R_thrust = 0\n"),
            "board.conf:1: 'R_thrust' = 0 is out of range: must lie in (0, 1e8]");
  // the float-safe weight range (firmware/ocp/pampc_param_ranges.hpp kMaxCostWeight)
  EXPECT_EQ(onlyError("Q_perception = 2e8\n"),
            "board.conf:1: 'Q_perception' = 200000000 is out of range: must lie in [0, 1e8]");
  EXPECT_EQ(onlyError("mass_kg = 0\n"), "board.conf:1: 'mass_kg' = 0 is out of range: must be > 0");
  EXPECT_EQ(onlyError("hover_thrust_normalised = 1.2\n"),
            "board.conf:1: 'hover_thrust_normalised' = 1.2 is out of range: must lie in (0, 1]");
  EXPECT_EQ(onlyError("perception_enabled = 2\n"),
            "board.conf:1: 'perception_enabled' = 2 is out of range: must be 0 or 1");
  EXPECT_EQ(onlyError("integrator_substeps = 2.5\n"),
            "board.conf:1: 'integrator_substeps' = 2.5 is out of range: must be an integer in [1, 16]");
  EXPECT_EQ(onlyError("inertia_kg_m2 = 0.001, -0.001, 0.002\n"),
            "board.conf:1: 'inertia_kg_m2.y' = -0.001 is out of range: must be > 0");
}

TEST(BoardParams, EveryBadLineIsReportedNotOnlyTheFirst) {
  BoardSettings<double> s;
  std::vector<std::string> errors;
  EXPECT_FALSE(parseSettings("Q_pos = 1\nQ_pos_z = 1\nR_yaw = x\nQ_pos_z = 2\nmass_kg = -3\n", "f", s, errors));
  ASSERT_EQ(errors.size(), 4u);
  EXPECT_EQ(errors[0].rfind("f:1: ", 0), 0u);
  EXPECT_EQ(errors[1].rfind("f:3: ", 0), 0u);
  EXPECT_EQ(errors[2].rfind("f:4: ", 0), 0u);
  EXPECT_EQ(errors[3].rfind("f:5: ", 0), 0u);
}

TEST(BoardParams, AnInconsistentCompleteSetIsRefusedWithTheControllersReason) {
  // each line is fine on its own; together min_thrust > max_thrust
  const std::string e = onlyError("min_thrust = 9\nmax_thrust = 8\n");
  EXPECT_EQ(e.rfind("board.conf: the complete parameter set is refused: controller parameters: ", 0), 0u) << e;
  EXPECT_NE(e.find("min_thrust"), std::string::npos) << e;
  // 3 s at 0.05 s is 60 nodes, more than the board's 40
  EXPECT_NE(onlyError("horizon_s = 3\ndt_s = 0.05\n").find("N_MAX"), std::string::npos);
  EXPECT_NE(onlyError("hover_position_ned_m.d = -1\n").find("hover reference incomplete"), std::string::npos);
  EXPECT_NE(onlyError("motor_min_thrust_n = 3\n").find("vehicle parameters"), std::string::npos);
  // a fixed setpoint with the operator modes on (the default)
  EXPECT_NE(onlyError("hover_position_ned_m = 1, 2, -1\n").find("is flown only with operator_modes = 0"),
            std::string::npos);
}

// The thrust chain: the MPC's thrust range within the motors' (4 x motor limit / mass), and
// within PX4's hover map (full thrust = gravity / hover_thrust_normalised), which must agree
// with the motors within a factor 2. Each refusal names the keys.
TEST(BoardParams, AThrustChainThatDisagreesIsRefusedNamingTheKeys) {
  // a heavier vehicle with the default max_thrust 19.62: the motors give 4 x 2.06 / 0.5 = 16.5
  std::string e = onlyError("mass_kg = 0.5\n");
  EXPECT_NE(e.find("max_thrust"), std::string::npos) << e;
  EXPECT_NE(e.find("motor_max_thrust_n / mass_kg"), std::string::npos) << e;
  EXPECT_NE(e.find("16.48"), std::string::npos) << e;
  // ... and accepted with a max_thrust the motors can give
  BoardSettings<double> ok;
  std::vector<std::string> errors;
  EXPECT_TRUE(parseSettings("mass_kg = 0.5\nmax_thrust = 16\nhover_thrust_normalised = 0.6\n", "board.conf", ok, errors))
      << (errors.empty() ? "" : errors[0]);
  // idle thrust of the motors above min_thrust
  e = onlyError("motor_min_thrust_n = 0.3\n");  // 4 x 0.3 / 0.42 = 2.86 > 2.0
  EXPECT_NE(e.find("min_thrust"), std::string::npos) << e;
  // PX4 hovering at 60 %: its full thrust is 9.81 / 0.6 = 16.35 < 19.62
  e = onlyError("hover_thrust_normalised = 0.6\n");
  EXPECT_NE(e.find("maps above PX4's full thrust"), std::string::npos) << e;
  EXPECT_NE(e.find("hover_thrust_normalised"), std::string::npos) << e;
  // PX4 hovering at 20 %: full thrust 49 m/s^2 against the motors' 19.6: another vehicle's file
  e = onlyError("hover_thrust_normalised = 0.2\n");
  EXPECT_NE(e.find("disagrees with the vehicle"), std::string::npos) << e;
  EXPECT_NE(e.find("MPC_THR_HOVER"), std::string::npos) << e;
  // the float board checks the same
  EXPECT_NE(onlyError<float>("mass_kg = 0.5\n").find("max_thrust"), std::string::npos);
}

TEST(BoardParams, ARefusedFileChangesNothing) {
  BoardSettings<double> s;
  std::vector<std::string> errors;
  ASSERT_TRUE(parseSettings("Q_pos_xy = 111\n", "first", s, errors));
  const std::uint32_t generation = s.controller.generation();
  // good lines before and after a bad one: none of them may be applied
  EXPECT_FALSE(parseSettings("Q_pos_xy = 222\nmass_kg = 0.9\nR_yaw = oops\nhover_thrust_normalised = 0.3\n",
                             "second", s, errors));
  EXPECT_EQ(s.controller.staged().weights.Q_pos_xy, 111.0);
  EXPECT_EQ(s.vehicle.mass_kg, pampc::VehicleParams<double>().mass_kg);
  EXPECT_EQ(s.hover_thrust_normalised, 0.5);
  EXPECT_EQ(s.controller.generation(), generation);
}

TEST(BoardParams, AMissingFileIsAnErrorNamingIt) {
  BoardSettings<double> s;
  std::vector<std::string> errors;
  EXPECT_FALSE(readSettingsFile("/nonexistent/pampc.conf", s, errors));
  ASSERT_EQ(errors.size(), 1u);
  EXPECT_EQ(errors[0].rfind("/nonexistent/pampc.conf: cannot open the parameter file", 0), 0u) << errors[0];
}

// Every range entry of the firmware's tables (controller, OCP, disturbance observer, vehicle) is
// enforced by the file's line check with the firmware's own words: one step outside is refused
// naming the file line, the key and the range (as validate() refuses it); one step inside is
// accepted on its line (the complete set may still refuse a relation).
TEST(BoardParams, EveryFirmwareRangeEntryIsEnforcedOnItsLineJustOutsideAndJustInside) {
  std::vector<const pampc::ValueRange*> all;
  for (const pampc::ValueRange& r : pampc::kWeightRanges) all.push_back(&r);
  for (const pampc::ValueRange& r : pampc::kBoundRanges) all.push_back(&r);
  for (const pampc::ValueRange& r : pampc::kCameraRanges) all.push_back(&r);
  for (const pampc::ValueRange& r : pampc::kOcpSettingRanges) all.push_back(&r);
  for (const pampc::ValueRange& r : pampc::kDisturbanceRanges) all.push_back(&r);
  for (const pampc::ValueRange& r : pampc::kControllerRanges) all.push_back(&r);
  for (const pampc::ValueRange& r : pampc::kVehicleRanges) all.push_back(&r);
  char text[64];
  for (const pampc::ValueRange* r : all) {
    const pampc::test::RangeProbe<double> values = pampc::test::probe<double>(*r);
    for (double v : values.outside) {
      std::snprintf(text, sizeof text, "%.17g", v);
      const std::string e = onlyError(std::string(r->key) + " = " + text + "\n");
      EXPECT_EQ(e.rfind("board.conf:1: '" + std::string(r->key) + "' = ", 0), 0u) << e;
      EXPECT_NE(e.find(std::string("is out of range: ") + r->must), std::string::npos) << e;
    }
    for (double v : values.inside) {
      std::snprintf(text, sizeof text, "%.17g", v);
      BoardSettings<double> s;
      std::string reason;
      EXPECT_TRUE(pampc::board::applySetting(s, r->key, text, reason)) << r->key << " = " << text << ": " << reason;
    }
  }
}

// The board file refuses what validate() refuses and no more on each line: the vehicle's
// parameters and the board's own keys (PX4 link, hover reference) are the only ranges it adds.
TEST(BoardParams, TheBoardOnlyKeysKeepTheirRanges) {
  EXPECT_EQ(onlyError("hover_heading_deg = 360.5\n"),
            "board.conf:1: 'hover_heading_deg' = 360.5 is out of range: must lie in [-360, 360]");
  EXPECT_EQ(onlyError("hover_thrust_normalised = 0\n"),
            "board.conf:1: 'hover_thrust_normalised' = 0 is out of range: must lie in (0, 1]");
  BoardSettings<double> s;
  std::string reason;
  EXPECT_TRUE(pampc::board::applySetting(s, "hover_thrust_normalised", "1", reason)) << reason;
  EXPECT_TRUE(pampc::board::applySetting(s, "hover_heading_deg", "-360", reason)) << reason;
  EXPECT_TRUE(pampc::board::applySetting(s, "p_B_C", "-5, 0, 5", reason)) << reason;  // no range
}

// The stamp keys (issue 12): what a received stamp means, and its limits.
TEST(BoardParams, TheStampKeysSetTheLinksStampSourcesAndLimitsWithinTheirRanges) {
  BoardSettings<double> s;
  EXPECT_EQ(s.stamp_source, 1) << "the sender's time through TIMESYNC by default";
  EXPECT_EQ(s.poi_stamp_source, 0);
  std::vector<std::string> errors;
  ASSERT_TRUE(parseSettings("stamp_source = 0\npoi_stamp_source = 2\nstamp_max_age_s = 0.25\n"
                            "stamp_future_tolerance_s = 0.002\ntimesync_max_rtt_s = 0.02\n",
                            "board.conf", s, errors))
      << (errors.empty() ? "" : errors[0]);
  EXPECT_EQ(s.stamp_source, 0);
  EXPECT_EQ(s.poi_stamp_source, 2);
  EXPECT_EQ(s.stamp_max_age_s, 0.25);
  EXPECT_EQ(s.stamp_future_tolerance_s, 0.002);
  EXPECT_EQ(s.timesync_max_rtt_s, 0.02);
  EXPECT_EQ(onlyError("stamp_source = 2\n"),
            "board.conf:1: 'stamp_source' = 2 is out of range: must be an integer in [0, 1]");
  EXPECT_NE(onlyError("poi_stamp_source = 3\n"), "");
  EXPECT_NE(onlyError("stamp_max_age_s = 0\n"), "");
  EXPECT_NE(onlyError("stamp_future_tolerance_s = 1.5\n"), "");
  EXPECT_NE(onlyError("timesync_max_rtt_s = -0.01\n"), "");
}

// The operator's frame is PX4's (issue 13): the hover setpoint is local NED with the heading
// clockwise from north, converted at this edge as px4_adapter converts ODOMETRY; the ENU keys of
// before are refused with the conversion, never read as NED.
TEST(BoardParams, TheHoverSetpointIsPx4sNedAndTheEnuKeysOfBeforeAreRefused) {
  // 1 m up, 2 m north, 3 m east, facing north
  const double ned[3] = {2.0, 3.0, -1.0};
  double enu[3] = {0.0, 0.0, 0.0};
  double yaw_enu_rad = 0.0;
  pampc::board::hoverSetpointEnu(ned, 0.0, enu, &yaw_enu_rad);
  EXPECT_EQ(enu[0], 3.0);  // east
  EXPECT_EQ(enu[1], 2.0);  // north
  EXPECT_EQ(enu[2], 1.0);  // up
  EXPECT_NEAR(yaw_enu_rad, M_PI / 2, 1e-12);  // facing north is ENU yaw 90 deg
  pampc::board::hoverSetpointEnu(ned, 90.0, enu, &yaw_enu_rad);
  EXPECT_NEAR(yaw_enu_rad, 0.0, 1e-12);  // facing east
  pampc::board::hoverSetpointEnu(ned, -90.0, enu, &yaw_enu_rad);
  EXPECT_NEAR(std::remainder(yaw_enu_rad, 2 * M_PI), M_PI, 1e-12);  // facing west
  for (const char* line : {"hover_position_m = 0, 0, 1\n", "hover_position_m.z = 1\n",
                           "hover_yaw_deg = 0\n"}) {
    const std::string e = onlyError(line);
    EXPECT_NE(e.find("no longer read"), std::string::npos) << e;
    EXPECT_NE(e.find("hover_position_ned_m"), std::string::npos) << e;
  }
}

}  // namespace
