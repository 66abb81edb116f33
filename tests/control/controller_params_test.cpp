#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <limits>
#include <string>
#include <vector>

#include "firmware/control/controller_params.hpp"
#include "firmware/control/thrust_chain.hpp"
#include "tests/support/value_range_probe.hpp"

namespace pampc {
namespace {

template <typename S>
class ControllerParamsTest : public ::testing::Test {};
using Scalars = ::testing::Types<float, double>;
TYPED_TEST_SUITE(ControllerParamsTest, Scalars);

template <typename S>
void expectRefused(const ControllerParams<S>& p, Status expected, const char* must_mention) {
  const char* why = nullptr;
  EXPECT_EQ(validate(p, &why), expected);
  ASSERT_NE(why, nullptr);
  EXPECT_NE(std::strstr(why, must_mention), nullptr) << "reason was: " << why;
}

TYPED_TEST(ControllerParamsTest, DefaultsAreValidAndGiveTwentyNodes) {
  using S = TypeParam;
  ControllerParams<S> p;
  const char* why = nullptr;
  EXPECT_EQ(validate(p, &why), Status::kOk) << why;
  EXPECT_EQ(horizonNodes(p), 20);
  EXPECT_NEAR(p.camera.q_B_C.norm(), S(1), S(1e-6));
}

TYPED_TEST(ControllerParamsTest, RefusesNanOrInfinityInEveryScalarAndVector) {
  using S = TypeParam;
  const S nan = std::numeric_limits<S>::quiet_NaN();
  const S inf = std::numeric_limits<S>::infinity();
  {
    ControllerParams<S> p;
    p.weights.Q_perception = nan;
    expectRefused(p, Status::kNonFiniteInput, "NaN");
  }
  {
    ControllerParams<S> p;
    p.bounds.max_thrust = inf;
    expectRefused(p, Status::kNonFiniteInput, "NaN");
  }
  {
    ControllerParams<S> p;
    p.hover_hold.max_tilt_rad = nan;
    expectRefused(p, Status::kNonFiniteInput, "NaN");
  }
  {
    ControllerParams<S> p;
    p.camera.q_B_C[2] = nan;
    expectRefused(p, Status::kNonFiniteInput, "q_B_C");
  }
  {
    ControllerParams<S> p;
    p.camera.p_B_C[0] = -inf;
    expectRefused(p, Status::kNonFiniteInput, "p_B_C");
  }
}

TYPED_TEST(ControllerParamsTest, RefusesThrustBoundsOutOfOrderOrNegative) {
  using S = TypeParam;
  ControllerParams<S> p;
  p.bounds.min_thrust = S(15);
  p.bounds.max_thrust = S(12);
  expectRefused(p, Status::kInvalidArgument, "min_thrust must not exceed max_thrust");
  ControllerParams<S> q;
  q.bounds.min_thrust = S(-1);
  expectRefused(q, Status::kInvalidArgument, "min_thrust must be >= 0");
  ControllerParams<S> r;
  r.bounds.max_thrust = S(9.0);  // cannot hover
  expectRefused(r, Status::kInvalidArgument, "max_thrust must exceed the hover thrust");
}

TYPED_TEST(ControllerParamsTest, RefusesNegativeWeights) {
  using S = TypeParam;
  for (const char* name : {"Q_pos_xy", "Q_pos_z", "Q_attitude", "Q_velocity", "Q_perception",
                           "Q_perception_velocity", "R_thrust", "R_pitchroll", "R_yaw"}) {
    ControllerParams<S> p;
    ASSERT_EQ(setParameter(p, name, -0.5), Status::kOk) << name;
    expectRefused(p, Status::kInvalidArgument, name);
    expectRefused(p, Status::kInvalidArgument, "1e8]");  // and its range
  }
}

TYPED_TEST(ControllerParamsTest, RefusesNonPositiveIntervalAndBadHorizons) {
  using S = TypeParam;
  {
    ControllerParams<S> p;
    p.dt_s = S(0);
    expectRefused(p, Status::kInvalidArgument, "dt_s must lie in [0.005, 1]");
  }
  {
    ControllerParams<S> p;
    p.dt_s = S(-0.1);
    expectRefused(p, Status::kInvalidArgument, "dt_s must lie in [0.005, 1]");
  }
  {
    ControllerParams<S> p;
    p.horizon_s = S(2.05);  // 20.5 nodes
    expectRefused(p, Status::kInvalidArgument, "integer number of nodes");
  }
  {
    ControllerParams<S> p;
    p.horizon_s = S(4.1);  // 41 nodes > N_MAX = 40
    expectRefused(p, Status::kInvalidArgument, "N_MAX");
  }
  {
    ControllerParams<S> p;
    p.horizon_s = S(4.0);  // exactly 40 nodes: allowed
    const char* why = nullptr;
    EXPECT_EQ(validate(p, &why), Status::kOk) << why;
    EXPECT_EQ(validate(p, 30, &why), Status::kInvalidArgument);  // smaller capacity
  }
}

TYPED_TEST(ControllerParamsTest, RefusesNonUnitCameraQuaternionAndBadFocalLength) {
  using S = TypeParam;
  {
    ControllerParams<S> p;
    p.camera.q_B_C = Vec4<S>(S(1), S(0.1), S(0), S(0));
    expectRefused(p, Status::kInvalidArgument, "unit quaternion");
  }
  {
    ControllerParams<S> p;
    p.camera.fx = S(0);
    expectRefused(p, Status::kInvalidArgument, "fx must be > 0");
  }
  {
    ControllerParams<S> p;
    p.camera.fy = S(-260);
    expectRefused(p, Status::kInvalidArgument, "fy must be > 0");
  }
  for (S reach : {S(0), S(120)}) {
    ControllerParams<S> p;
    p.camera.fov_reach_deg = reach;
    expectRefused(p, Status::kInvalidArgument, "fov_reach_deg");
  }
}

// perception_weight_unit: 0 normalised (default), 1 pixel; nothing else, and in pixels the
// weights the OCP uses (Q fx^2) must stay finite in the scalar the controller flies.
TYPED_TEST(ControllerParamsTest, PerceptionWeightUnitIsNormalisedOrPixelAndPixelWeightsStayFinite) {
  using S = TypeParam;
  ControllerParams<S> p;
  EXPECT_EQ(p.perception_weight_unit, 0);
  EXPECT_EQ(setParameter(p, "perception_weight_unit", 1.0), Status::kOk);
  double v = -1;
  ASSERT_TRUE(getParameter(p, "perception_weight_unit", &v));
  EXPECT_EQ(v, 1.0);
  EXPECT_EQ(setParameter(p, "perception_weight_unit", 0.5), Status::kInvalidArgument);
  EXPECT_EQ(setParameter(p, "perception_weight_unit", 2.0), Status::kInvalidArgument);
  EXPECT_EQ(p.perception_weight_unit, 1);  // refused values leave it alone
  const char* why = nullptr;
  EXPECT_EQ(validate(p, &why), Status::kOk) << why;
  {
    ControllerParams<S> q;
    q.perception_weight_unit = 3;
    expectRefused(q, Status::kInvalidArgument, "perception_weight_unit");
  }
  {
    ControllerParams<S> q;
    q.perception_weight_unit = 1;
    q.weights.Q_perception = S(kMaxCostWeight);  // in range, but times fx^2 it is not finite
    const S f = std::sqrt(std::numeric_limits<S>::max()) / S(10);
    q.camera.fx = q.camera.fy = f;
    q.camera.width_px = q.camera.height_px = S(3) * f;
    q.camera.cx_px = q.camera.cy_px = S(1.5) * f;
    expectRefused(q, Status::kInvalidArgument, "per pixel");
    q.perception_weight_unit = 0;  // the same weight on normalised coordinates is finite
    EXPECT_EQ(validate(q, &why), Status::kOk) << why;
  }
}

// The thrust chain: [min_thrust, max_thrust] within the motors' 4 x limit / mass, with the
// defaults' rounding (19.62 against 19.619) inside the tolerance.
TYPED_TEST(ControllerParamsTest, ThrustBoundsMustLieWithinWhatTheMotorsGive) {
  using S = TypeParam;
  const ControllerParams<S> p;
  VehicleParams<S> v;
  const char* why = nullptr;
  EXPECT_EQ(validateThrustChain(p.bounds, v, &why), Status::kOk) << why;
  EXPECT_NEAR(vehicleMaxThrust_m_s2(v), S(4 * 2.06 / 0.42), S(1e-4));
  v.mass_kg = S(0.5);  // heavier: 16.48 m/s^2 at full thrust
  EXPECT_EQ(validateThrustChain(p.bounds, v, &why), Status::kInvalidArgument);
  EXPECT_NE(std::strstr(why, "max_thrust"), nullptr) << why;
  EXPECT_NE(std::strstr(why, "mass_kg"), nullptr) << why;
  PampcBounds<S> b = p.bounds;
  b.max_thrust = S(16.4);
  EXPECT_EQ(validateThrustChain(b, v, &why), Status::kOk) << why;
  v = VehicleParams<S>();
  v.motor_min_thrust_n = S(0.3);  // idle 2.86 m/s^2 above min_thrust 2
  EXPECT_EQ(validateThrustChain(p.bounds, v, &why), Status::kInvalidArgument);
  EXPECT_NE(std::strstr(why, "min_thrust"), nullptr) << why;
  v.mass_kg = std::numeric_limits<S>::quiet_NaN();
  EXPECT_EQ(validateThrustChain(p.bounds, v, &why), Status::kNonFiniteInput);
}

// Every cost weight has an upper bound (1e8, float-safe) and a refusal names it: a huge but
// finite weight used to pass and leave the float solver unable to initialise.
TYPED_TEST(ControllerParamsTest, CostWeightsAboveTheFloatSafeRangeAreRefusedByName) {
  using S = TypeParam;
  const char* names[] = {"Q_pos_xy", "Q_pos_z", "Q_attitude", "Q_velocity", "Q_perception",
                         "Q_perception_velocity", "Q_field_of_view", "R_thrust", "R_pitchroll", "R_yaw",
                         "velocity_slack_weight"};
  for (const char* name : names) {
    ControllerParams<S> p;
    ASSERT_EQ(setParameter(p, name, kMaxCostWeight), Status::kOk) << name;
    const char* why = nullptr;
    EXPECT_EQ(validate(p, &why), Status::kOk) << name << ": " << why;  // the bound itself is in range
    ASSERT_EQ(setParameter(p, name, 1e20), Status::kOk) << name;
    expectRefused(p, Status::kInvalidArgument, name);
  }
  ControllerParams<S> p;
  p.weights.terminal_state_scale = S(2e4);
  expectRefused(p, Status::kInvalidArgument, "terminal_state_scale");
}

TYPED_TEST(ControllerParamsTest, RefusesBadTimingAndFallbackSettings) {
  using S = TypeParam;
  {
    ControllerParams<S> p;
    p.latency_compensation_s = S(-0.01);
    expectRefused(p, Status::kInvalidArgument, "latency_compensation_s");
  }
  {
    ControllerParams<S> p;
    p.estimate_stale_timeout_s = S(0);
    expectRefused(p, Status::kInvalidArgument, "estimate_stale_timeout_s");
  }
  // Upper bounds of the time parameters (a stale timeout of 1e30 s switched the check off): each
  // row sets its keys on the defaults, and the set must be refused naming the first key.
  struct Bad {
    const char* key;
    double value;
    const char* other_key;  // nullptr: none
    double other_value;
  };
  const Bad bad[] = {{"estimate_stale_timeout_s", 1e30, nullptr, 0.0},
                     {"poi_stale_timeout_s", 11.0, nullptr, 0.0},
                     {"control_period_s", 3600.0, nullptr, 0.0},
                     {"control_period_s", 1e-4, nullptr, 0.0},
                     {"dt_s", 2.0, "horizon_s", 4.0},
                     {"horizon_s", 30.0, "dt_s", 1.0}};
  for (const Bad& b : bad) {
    ControllerParams<S> p;
    ASSERT_EQ(setParameter(p, b.key, b.value), Status::kOk) << b.key;
    if (b.other_key) {
      ASSERT_EQ(setParameter(p, b.other_key, b.other_value), Status::kOk);
    }
    expectRefused(p, Status::kInvalidArgument, b.key);
  }
  {
    ControllerParams<S> p;
    p.shifted_solution_max_age_s = S(5);  // beyond the horizon: nothing left to replay
    expectRefused(p, Status::kInvalidArgument, "shifted_solution_max_age_s");
  }
  {
    ControllerParams<S> p;
    p.bounds.max_bodyrate_xy = S(0);
    expectRefused(p, Status::kInvalidArgument, "max_bodyrate");
  }
  {
    ControllerParams<S> p;
    p.hover_hold.attitude_gain_1_s = S(-1);
    expectRefused(p, Status::kInvalidArgument, "hover_hold");
  }
}

// latency_mode and actuation_delay_s: by name, their ranges, and the one relation.
TYPED_TEST(ControllerParamsTest, LatencyModeAndActuationDelayAreCheckedAndNamedWhenRefused) {
  using S = TypeParam;
  {
    ControllerParams<S> p;
    EXPECT_EQ(p.latency_mode, 0);  // constant compensation (off): the shipped behaviour
    EXPECT_EQ(p.actuation_delay_s, S(0));
    ASSERT_EQ(setParameter(p, "latency_mode", 1.0), Status::kOk);
    ASSERT_EQ(setParameter(p, "actuation_delay_s", 0.02), Status::kOk);
    double v = -1;
    ASSERT_TRUE(getParameter(p, "latency_mode", &v));
    EXPECT_EQ(v, 1.0);
    ASSERT_TRUE(getParameter(p, "actuation_delay_s", &v));
    EXPECT_NEAR(v, 0.02, 1e-7);
    const char* why = nullptr;
    EXPECT_EQ(validate(p, &why), Status::kOk) << why;
    p.actuation_delay_s = S(0.1);  // the bound itself is in range
    EXPECT_EQ(validate(p, &why), Status::kOk) << why;
  }
  {  // a switch: the setter refuses anything but 0 / 1, validate() too
    ControllerParams<S> p;
    EXPECT_EQ(setParameter(p, "latency_mode", 2.0), Status::kInvalidArgument);
    EXPECT_EQ(setParameter(p, "latency_mode", 0.5), Status::kInvalidArgument);
    EXPECT_EQ(p.latency_mode, 0);
    p.latency_mode = 2;
    expectRefused(p, Status::kInvalidArgument, "latency_mode must be 0 or 1");
    p.latency_mode = -1;
    expectRefused(p, Status::kInvalidArgument, "latency_mode");
  }
  {
    ControllerParams<S> p;
    p.actuation_delay_s = S(-0.001);
    expectRefused(p, Status::kInvalidArgument, "actuation_delay_s must lie in [0, 0.1]");
    p.actuation_delay_s = S(0.11);
    expectRefused(p, Status::kInvalidArgument, "actuation_delay_s must lie in [0, 0.1]");
    p.actuation_delay_s = std::numeric_limits<S>::quiet_NaN();
    expectRefused(p, Status::kNonFiniteInput, "NaN");
    EXPECT_EQ(setParameter(p, "actuation_delay_s", std::nan("")), Status::kNonFiniteInput);
  }
  {  // mode 1 measures the age: a constant on top would be counted twice
    ControllerParams<S> p;
    p.latency_mode = 1;
    p.latency_compensation_s = S(0.02);
    expectRefused(p, Status::kInvalidArgument, "latency_compensation_s must be 0 with latency_mode 1");
    p.latency_mode = 0;  // mode 0 flies it
    const char* why = nullptr;
    EXPECT_EQ(validate(p, &why), Status::kOk) << why;
  }
}

TYPED_TEST(ControllerParamsTest, SetsEveryDesignNameAndReadsItBack) {
  using S = TypeParam;
  ControllerParams<S> p;
  const char* names[] = {"Q_pos_xy", "Q_pos_z", "Q_attitude", "Q_velocity", "Q_perception",
                         "Q_perception_velocity", "R_thrust", "R_pitchroll", "R_yaw",
                         "max_bodyrate_xy", "max_bodyrate_z", "min_thrust", "max_thrust",
                         "max_velocity", "horizon_s", "dt_s", "latency_compensation_s",
                         "estimate_stale_timeout_s", "shifted_solution_max_age_s"};
  double value = 0.25;
  for (const char* name : names) {
    ASSERT_EQ(setParameter(p, name, value), Status::kOk) << name;
    double back = -1;
    ASSERT_TRUE(getParameter(p, name, &back)) << name;
    EXPECT_NEAR(back, value, 1e-6) << name;
    value += 0.5;
  }
  EXPECT_NEAR(p.weights.Q_perception, S(0.25 + 4 * 0.5), S(1e-6));
  EXPECT_NEAR(p.bounds.max_thrust, S(0.25 + 12 * 0.5), S(1e-6));
  EXPECT_NEAR(p.dt_s, S(0.25 + 15 * 0.5), S(1e-6));
}

TYPED_TEST(ControllerParamsTest, SetterRefusesUnknownNamesAndNanAndLeavesTheSetUnchanged) {
  using S = TypeParam;
  ControllerParams<S> p;
  EXPECT_EQ(setParameter(p, "Q_banana", 1.0), Status::kInvalidArgument);
  EXPECT_EQ(setParameter(p, "Q_perception", std::nan("")), Status::kNonFiniteInput);
  EXPECT_EQ(setParameter(p, "perception_enabled", 0.5), Status::kInvalidArgument);
  EXPECT_EQ(setParameter(p, "Q_perception", 20.0), Status::kOk);
  EXPECT_EQ(p.weights.Q_perception, S(20));
  EXPECT_TRUE(p.perception_enabled);
  EXPECT_EQ(setParameter(p, "perception_enabled", 0.0), Status::kOk);
  EXPECT_FALSE(p.perception_enabled);
}

TYPED_TEST(ControllerParamsTest, SetsCameraExtrinsicsAsVectorsAndComponents) {
  using S = TypeParam;
  ControllerParams<S> p;
  const double q30[4] = {0.3535534, -0.6123724, 0.6123724, -0.3535534};
  ASSERT_EQ(setParameterVector(p, "q_B_C", q30, 4), Status::kOk);
  EXPECT_NEAR(p.camera.q_B_C[1], S(-0.6123724), S(1e-6));
  const double pbc[3] = {0.05, 0.0, -0.02};
  ASSERT_EQ(setParameterVector(p, "p_B_C", pbc, 3), Status::kOk);
  EXPECT_NEAR(p.camera.p_B_C[2], S(-0.02), S(1e-7));
  EXPECT_EQ(setParameterVector(p, "q_B_C", pbc, 3), Status::kInvalidArgument);  // wrong length
  ASSERT_EQ(setParameter(p, "p_B_C.y", 0.01), Status::kOk);
  EXPECT_NEAR(p.camera.p_B_C[1], S(0.01), S(1e-7));
  const char* why = nullptr;
  EXPECT_EQ(validate(p, &why), Status::kOk) << why;
}

// ---- The range tables (controller_params.hpp, firmware/ocp/pampc_param_ranges.hpp) ----------

// Every range entry of the controller's parameters, in the order of the tables.
std::vector<const ValueRange*> allControllerRanges() {
  std::vector<const ValueRange*> all;
  for (const ValueRange& r : kWeightRanges) all.push_back(&r);
  for (const ValueRange& r : kBoundRanges) all.push_back(&r);
  for (const ValueRange& r : kCameraRanges) all.push_back(&r);
  for (const ValueRange& r : kOcpSettingRanges) all.push_back(&r);
  for (const ValueRange& r : kDisturbanceRanges) all.push_back(&r);
  for (const ValueRange& r : kControllerRanges) all.push_back(&r);
  return all;
}

// The tables are keyed by the parameter names (a misspelt key would refuse every set) and each
// key appears once; findControllerRange() finds each entry; the message names the key and the range.
TEST(ControllerParamRanges, EveryKeyIsAParameterNameOnceAndItsMessageNamesKeyAndRange) {
  const ControllerParams<double> p;
  const std::vector<const ValueRange*> all = allControllerRanges();
  EXPECT_GT(all.size(), 50u);
  for (const ValueRange* r : all) {
    double v = 0.0;
    EXPECT_TRUE(getParameter(p, r->key, &v)) << r->key;
    EXPECT_EQ(findControllerRange(r->key), r) << r->key << " (a second entry of the same key?)";
    EXPECT_EQ(std::string(r->message), std::string(r->key) + " " + r->must);
    EXPECT_TRUE(contains(*r, v)) << r->key << " = " << v << ": the default is outside " << r->must;
  }
  EXPECT_EQ(findControllerRange("p_B_C.x"), nullptr);  // any finite offset
  EXPECT_EQ(findControllerRange("Q_banana"), nullptr);
  EXPECT_STREQ(findControllerRange("R_yaw")->message, "R_yaw must lie in (0, 1e8]");
  EXPECT_STREQ(findControllerRange("min_thrust")->message, "min_thrust must be >= 0");
  EXPECT_STREQ(findControllerRange("integrator_substeps")->message, "integrator_substeps must be an integer in [1, 16]");
  EXPECT_EQ(findControllerRange("Q_pos_xy")->hi, kMaxCostWeight);
}

// Each entry is enforced by validate(): one step outside (in the type the value is kept in) is
// refused with the entry's message, which names the key and the range; one step inside is not
// refused for that range (a relation to another value may still refuse it, with its own reason).
// Switches and counts cannot hold an outside value: setParameter() refuses it.
TYPED_TEST(ControllerParamsTest, ValidateEnforcesEveryRangeEntryJustOutsideAndJustInside) {
  using S = TypeParam;
  for (const ValueRange* r : allControllerRanges()) {
    const test::RangeProbe<S> values = test::probe<S>(*r);
    EXPECT_FALSE(values.outside.empty()) << r->key << " has no bound";
    for (S v : values.outside) {
      ControllerParams<S> p;
      const Status set = setParameter(p, r->key, static_cast<double>(v));
      if (r->integer) {
        EXPECT_EQ(set, Status::kInvalidArgument) << r->key << " = " << v;
        continue;
      }
      ASSERT_EQ(set, Status::kOk) << r->key;
      const char* why = nullptr;
      EXPECT_EQ(validate(p, &why), Status::kInvalidArgument) << r->key << " = " << v;
      EXPECT_EQ(why, r->message) << r->key << " = " << v << ": " << (why ? why : "null");
    }
    for (S v : values.inside) {
      ControllerParams<S> p;
      ASSERT_EQ(setParameter(p, r->key, static_cast<double>(v)), Status::kOk) << r->key << " = " << v;
      const char* why = nullptr;
      (void)validate(p, &why);
      EXPECT_NE(why, r->message) << r->key << " = " << v << " is inside " << r->must;
    }
  }
}

// The integer parameters that are ints (not bools) can be given an outside value directly:
// validate() refuses it by the same entry.
TYPED_TEST(ControllerParamsTest, ValidateRefusesIntegerParametersOutsideTheirRange) {
  using S = TypeParam;
  struct Case {
    const char* key;
    int ControllerParams<S>::*field;
    int bad;
  };
  const Case cases[] = {{"perception_residual", &ControllerParams<S>::perception_residual, 2},
                        {"perception_weight_unit", &ControllerParams<S>::perception_weight_unit, -1},
                        {"integrator_substeps", &ControllerParams<S>::integrator_substeps, 17},
                        {"integrator_substeps", &ControllerParams<S>::integrator_substeps, 0},
                        {"init_max_iterations", &ControllerParams<S>::init_max_iterations, 1001}};
  for (const Case& c : cases) {
    ControllerParams<S> p;
    p.*c.field = c.bad;
    const char* why = nullptr;
    EXPECT_EQ(validate(p, &why), Status::kInvalidArgument) << c.key;
    EXPECT_EQ(why, findControllerRange(c.key)->message) << c.key;
  }
}

// Where the old copies disagreed, the strictest range is the one: a camera quaternion
// component beyond 1 is refused by validate() as the board file refused it, although the norm
// tolerance (1e-3) alone let it pass.
TYPED_TEST(ControllerParamsTest, AQuaternionComponentBeyondOneIsRefusedThoughWithinTheNormTolerance) {
  using S = TypeParam;
  ControllerParams<S> p;
  p.camera.q_B_C = Vec4<S>(S(1.0005), S(0), S(0), S(0));
  expectRefused(p, Status::kInvalidArgument, "q_B_C.w must lie in [-1, 1]");
  p.camera.q_B_C = Vec4<S>(S(0.9995), S(0), S(0), S(0));  // within both
  const char* why = nullptr;
  EXPECT_EQ(validate(p, &why), Status::kOk) << why;
}

}  // namespace
}  // namespace pampc
