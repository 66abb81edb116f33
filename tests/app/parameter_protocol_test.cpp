// The MAVLink parameter protocol on the app's side (issue 13): the id table, and FlightApp with
// the real controller answering list / read / set between ticks, a set validated on the complete
// set and applied whole or refused with the reason, and a set that changes the flight.
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <memory>
#include <set>
#include <string>

#include "firmware/app/flight_app_types.hpp"
#include "firmware/app/parameter_ids.hpp"
#include "firmware/model/quadrotor_dynamics.hpp"
#include "tests/app/fake_hal.hpp"
#include "tests/support/allocation_counter.hpp"

namespace {

using namespace pampc;
using namespace pampc::app;
using namespace pampc::test;

TEST(ParamIds, EveryIdIsUniqueFitsMavlinkAndNamesAParameterTheControllerReads) {
  std::set<std::string> ids, names;
  const ControllerParams<double> p;
  for (const ParamId& e : kParamIds) {
    EXPECT_TRUE(ids.insert(e.mav_id).second) << e.mav_id;
    EXPECT_TRUE(names.insert(e.name).second) << e.name;
    EXPECT_LE(std::strlen(e.mav_id), 16u);
    double v = 0;
    EXPECT_TRUE(getParameter(p, e.name, &v)) << e.name;
    // the file's name where it fits
    if (std::strlen(e.name) <= 16) {
      EXPECT_STREQ(e.mav_id, e.name);
    }
  }
}

template <std::size_t N>
void expectListed(const ValueRange (&table)[N]) {
  for (const ValueRange& r : table) {
    bool found = false;
    for (const ParamId& e : kParamIds) found = found || std::strcmp(e.name, r.key) == 0;
    EXPECT_TRUE(found) << r.key << " has a range but no MAVLink id (firmware/app/parameter_ids.hpp)";
  }
}

TEST(ParamIds, EveryParameterWithARangeHasAnId) {
  expectListed(kWeightRanges);
  expectListed(kBoundRanges);
  expectListed(kCameraRanges);
  expectListed(kOcpSettingRanges);
  expectListed(kDisturbanceRanges);
  expectListed(kControllerRanges);
}

// FlightApp<double> hovering the model plant, with a scripted parameter link.
struct ParamRig {
  FakeClock clock;
  FakeEstimates<double> est;
  FakePois<double> poi;
  FakeCommands<double> cmd;
  FakeLog<double> log;
  FakeParamLink<double> link;
  app::FlightApp<double> app;
  Vec<double, kNx> x = Vec<double, kNx>::Zero();
  QuadrotorDynamics<double> f;
  int tick = 0;
  double max_xy_rate = 0;

  ParamRig() : app(app::FlightAppHal<double>{&clock, &est, &poi, &cmd, nullptr, nullptr, &log, nullptr, &link}) {
    const char* why = nullptr;
    EXPECT_EQ(app.configure(ControllerParams<double>(), &why), Status::kOk);
    EXPECT_EQ(app.setHoverReference(Vec3<double>(0, 0, 1), 0.0, false), Status::kOk);
    x[sx::kQuat] = 1;
    x[sx::kPos + 2] = 1;
    cmd.external_rate_loop = true;
  }
  void period() {
    const double t = 0.01 * tick++;
    est.next.stamp_s = t;
    est.next.x = x;
    est.next.valid = true;
    app.controlTick(t);
    const RateCommand<double>& c = cmd.last;
    max_xy_rate = std::fmax(max_xy_rate, std::hypot(c.bodyrate_rad_s[0], c.bodyrate_rad_s[1]));
    Vec<double, kNu> u;
    u << c.thrust_m_s2, c.bodyrate_rad_s;
    for (int i = 0; i < 20; ++i) {
      Vec<double, kNx> xdot;
      f.evaluate(x, u, xdot);
      x += 0.0005 * xdot;
      x.segment<4>(sx::kQuat).normalize();
    }
  }
  const FakeParamLink<double>::Value& lastValue() const { return link.value_[link.values - 1]; }
};

TEST(ParameterProtocol, AListSendsEveryParameterOnceWithItsIndexAndTheCount) {
  auto rig = std::make_unique<ParamRig>();
  rig->link.push(hal::ParamRequestKind::kList, "");
  const int ticks = (kParamCount + 7) / 8;
  for (int i = 0; i < ticks + 2; ++i) rig->period();
  ASSERT_EQ(rig->link.values, kParamCount);
  for (int i = 0; i < kParamCount; ++i) {
    const auto& v = rig->link.value_[i];
    EXPECT_EQ(v.index, i);
    EXPECT_EQ(v.count, kParamCount);
    EXPECT_STREQ(v.id, kParamIds[i].mav_id);
    double expected = 0;
    ASSERT_TRUE(getParameter(ControllerParams<double>(), kParamIds[i].name, &expected));
    EXPECT_EQ(v.value, expected) << v.id;
  }
}

TEST(ParameterProtocol, ASetInFlightIsAppliedWholeAndEchoed) {
  auto rig = std::make_unique<ParamRig>();
  for (int i = 0; i < 50; ++i) rig->period();
  rig->link.push(hal::ParamRequestKind::kSet, "Q_perc_vel", 3.5);
  {
    AllocationScope scope;  // a set in flight (configure() on the complete set) allocates nothing
    rig->period();
    EXPECT_EQ(scope.allocations(), 0u);
  }
  ASSERT_EQ(rig->link.values, 1);
  EXPECT_STREQ(rig->lastValue().id, "Q_perc_vel");
  EXPECT_EQ(rig->lastValue().value, 3.5);
  EXPECT_EQ(rig->link.refusals, 0);
  EXPECT_EQ(rig->app.counters().param_sets, 1u);
  rig->link.push(hal::ParamRequestKind::kRead, "Q_perc_vel");
  rig->link.push(hal::ParamRequestKind::kRead, "", 0.0, 0);  // by index: Q_pos_xy
  rig->period();
  ASSERT_EQ(rig->link.values, 3);
  EXPECT_EQ(rig->link.value_[1].value, 3.5);
  EXPECT_STREQ(rig->link.value_[2].id, "Q_pos_xy");
  EXPECT_EQ(rig->link.value_[2].value, ControllerParams<double>().weights.Q_pos_xy);
}

TEST(ParameterProtocol, ABadSetIsRefusedWithTheReasonAndTheValueInForceIsEchoed) {
  auto rig = std::make_unique<ParamRig>();
  for (int i = 0; i < 20; ++i) rig->period();
  const double max_thrust = ControllerParams<double>().bounds.max_thrust;
  rig->link.push(hal::ParamRequestKind::kSet, "max_thrust", 1.0);  // below min_thrust
  rig->link.push(hal::ParamRequestKind::kSet, "horizon_s", 1.0);   // shapes the solver
  rig->link.push(hal::ParamRequestKind::kSet, "no_such_param", 1.0);
  rig->link.push(hal::ParamRequestKind::kSet, "perception_on", 7.0);  // a switch
  rig->period();
  ASSERT_EQ(rig->link.refusals, 4);
  EXPECT_STREQ(rig->link.refusal_[0].id, "max_thrust");
  EXPECT_NE(std::string(rig->link.refusal_[0].reason).find("min_thrust"), std::string::npos)
      << rig->link.refusal_[0].reason;
  EXPECT_STREQ(rig->link.refusal_[1].reason, "shapes the solver (horizon, grid, model): set it in the parameter file");
  EXPECT_STREQ(rig->link.refusal_[2].reason, "unknown parameter");
  EXPECT_STREQ(rig->link.refusal_[3].reason, "not a value of this switch or count");
  // the refused sets echo the value in force (the unknown id has none)
  ASSERT_EQ(rig->link.values, 3);
  EXPECT_EQ(rig->link.value_[0].value, max_thrust);
  EXPECT_EQ(rig->link.value_[1].value, ControllerParams<double>().horizon_s);
  EXPECT_EQ(rig->link.value_[2].value, 1.0);
  EXPECT_EQ(rig->app.counters().param_sets, 0u);
  EXPECT_EQ(rig->app.counters().param_refusals, 4u);
  // and the flight did not notice: still PAMPC, still at the hover point
  for (int i = 0; i < 100; ++i) rig->period();
  EXPECT_EQ(rig->cmd.last.source, CommandSource::kPampc);
  EXPECT_LT((rig->x.segment<3>(sx::kPos) - Vec3<double>(0, 0, 1)).norm(), 0.02);
}

TEST(ParameterProtocol, ASetOverTheLinkChangesTheFlight) {
  // two identical flights to a hover point 1 m away; in one, max_bodyrate_xy is lowered to
  // 0.3 rad/s over the link before the move: its commanded rates stay under it, the other's not
  double max_rate[2] = {0, 0};
  for (int lowered = 0; lowered < 2; ++lowered) {
    auto rig = std::make_unique<ParamRig>();
    for (int i = 0; i < 20; ++i) rig->period();
    if (lowered) rig->link.push(hal::ParamRequestKind::kSet, "max_bodyrate_xy", 0.3);
    rig->period();
    rig->max_xy_rate = 0;
    ASSERT_EQ(rig->app.setHoverReference(Vec3<double>(1, 0, 1), 0.0, false), Status::kOk);
    for (int i = 0; i < 300; ++i) rig->period();
    max_rate[lowered] = rig->max_xy_rate;
    EXPECT_LT((rig->x.segment<3>(sx::kPos) - Vec3<double>(1, 0, 1)).norm(), 0.1) << "lowered " << lowered;
    EXPECT_EQ(rig->app.counters().param_sets, static_cast<std::uint32_t>(lowered));
  }
  EXPECT_GT(max_rate[0], 0.5);
  EXPECT_LE(max_rate[1], 0.3 * std::sqrt(2.0) + 1e-6);  // each axis within 0.3
  std::printf("[ info ] max commanded roll/pitch rate: %.3f rad/s, with max_bodyrate_xy = 0.3 over the link %.3f\n",
              max_rate[0], max_rate[1]);
}

}  // namespace
