// Latency compensation in closed loop (issue 12): the estimate 30 ms old (vio.latency_s) and
// every command acting 20 ms after its tick (vehicle.actuation_delay_s), flown with no
// compensation (latency_mode 0, latency_compensation_s 0), the constant compensation of their
// sum (latency_compensation_s 0.05) and the compensation from the time of validity
// (latency_mode 1, actuation_delay_s 0.02); docs/latency.md has the 20-seed figures.
//
// What the flights show: on a vehicle whose translational dynamics are the controller's model
// (the scenario's vehicle without drag) the compensation from the time of validity tracks
// better than both others on every seed and flies as the same vehicle with no latency at all.
// On the scenario's own vehicle (drag) it does not: there the uncompensated latency leads the
// reference, which happens to cancel the lag the unmodelled drag causes, and the flight with no
// latency at all tracks worse too (docs/latency.md); that test pins only that the compensated
// flights stay sound (complete, point of interest in view, finite and bounded commands).
// On the scenario's vehicle with an integrating body-rate loop, as PX4's (the rates it flies are
// the rates commanded in steady state, where the SIL's proportional loop leaves 0.1 rad/s of
// error on a circle), the compensation from the time of validity tracks better than both
// others over the seeds on the 2 m/s circle, and at 3 m/s keeps the boxes in every seed where
// no compensation loses them.
#include <gtest/gtest.h>

#include <cstdio>
#include <string>
#include <vector>

#include "tests/sil/seeded_flights.hpp"

namespace pampc {
namespace sim {
namespace test {
namespace {

const std::vector<std::string> kLatency = {"vio.latency_s=0.03", "vehicle.actuation_delay_s=0.02"};
const std::vector<std::string> kNone = {};
const std::vector<std::string> kConstant = {"controller.latency_compensation_s=0.05"};
const std::vector<std::string> kTimeOfValidity = {"controller.latency_mode=1", "controller.actuation_delay_s=0.02"};
const std::vector<std::string> kIdeal = {"vio.latency_s=0", "vehicle.actuation_delay_s=0"};  // no latency at all

std::vector<std::string> join(std::vector<std::string> a, const std::vector<std::string>& b) {
  a.insert(a.end(), b.begin(), b.end());
  return a;
}

void expectSound(const Summary& s, const std::string& what) {
  EXPECT_TRUE(s.completed) << what;
  EXPECT_FALSE(s.crashed) << what;
  EXPECT_GE(s.poi_visible_fraction, 0.99) << what;
  EXPECT_EQ(s.commands_non_finite, 0) << what;
  EXPECT_EQ(s.commands_out_of_bounds, 0) << what;
}

TEST(SilLatency, FromTheTimeOfValidityTracksBestOnEverySeedWhenTheVehicleMatchesTheModel) {
  const std::vector<std::string> vehicle = {"vehicle.drag_n_s_m=[0,0,0]"};
  const int seeds[] = {1, 2, 3};
  const std::vector<std::string>* configs[] = {&kNone, &kConstant, &kTimeOfValidity, &kIdeal};
  const char* names[] = {"none", "constant", "time of validity", "no latency"};
  std::vector<Flight> flights;
  for (int seed : seeds)
    for (const auto* c : configs)
      flights.push_back({"circle-2ms", PerceptionMode::kOn, withSeed(join(join(vehicle, kLatency), *c), seed)});
  const std::vector<Summary> r = flyAll(flights);
  for (std::size_t k = 0; k < 3; ++k) {
    const Summary* s = &r[4 * k];
    for (int c = 0; c < 4; ++c) expectSound(s[c], std::string(names[c]) + ", seed " + std::to_string(seeds[k]));
    std::printf("[ figures  ] circle-2ms without drag, seed %d, RMSE m: none %.4f, constant %.4f, "
                "time of validity %.4f, no latency %.4f\n", seeds[k], s[0].position_rmse_m,
                s[1].position_rmse_m, s[2].position_rmse_m, s[3].position_rmse_m);
    // 20 seeds: -0.035 m against either, +0.003 m against no latency (docs/latency.md)
    EXPECT_LT(s[2].position_rmse_m, s[0].position_rmse_m - 0.02) << "seed " << seeds[k];
    EXPECT_LT(s[2].position_rmse_m, s[1].position_rmse_m - 0.02) << "seed " << seeds[k];
    EXPECT_LT(s[2].position_rmse_m, s[3].position_rmse_m + 0.01) << "seed " << seeds[k];
  }
}

TEST(SilLatency, FromTheTimeOfValidityFliesTheScenariosVehicleSoundly) {
  std::vector<Flight> flights;
  for (const char* sc : {"circle-3ms", "hover-to-hover"})
    for (const auto* c : {&kNone, &kTimeOfValidity})
      flights.push_back({sc, PerceptionMode::kOn, withSeed(join(kLatency, *c), 1)});
  const std::vector<Summary> r = flyAll(flights);
  for (std::size_t i = 0; i < r.size(); ++i) expectSound(r[i], flights[i].scenario + " " + std::to_string(i % 2));
  std::printf("[ figures  ] scenario's vehicle, seed 1, RMSE m (none / time of validity): circle-3ms "
              "%.4f / %.4f, hover-to-hover %.4f / %.4f\n", r[0].position_rmse_m, r[1].position_rmse_m,
              r[2].position_rmse_m, r[3].position_rmse_m);
  EXPECT_LT(r[1].position_rmse_m, 0.2);  // 0.146 +- 0.005 m over 20 seeds
  EXPECT_LT(r[3].position_rmse_m, 0.7);  // the 2 m step itself: 0.660 +- 0.012 m
  EXPECT_LT(r[3].final_position_error_m, 0.1);
}

const std::vector<std::string> kIntegratingRateLoop = {"vehicle.rate_ki_1_s2=[100,100,16]"};

// 20 seeds, paired: 2 m/s RMSE tov - none -0.0064 +- 0.0012 m, tov - constant -0.0030 +- 0.0012 m
// (docs/latency.md); the bound is the paired interval's upper end below 0.
TEST(SilLatency, WithAnIntegratingRateLoopFromTheTimeOfValidityTracksBestOverTheSeeds) {
  constexpr int kSeeds = 20;
  const std::vector<std::string>* configs[] = {&kNone, &kConstant, &kTimeOfValidity};
  std::vector<Flight> flights;
  for (int seed = 1; seed <= kSeeds; ++seed)
    for (const auto* c : configs)
      flights.push_back({"circle-2ms", PerceptionMode::kOn,
                         withSeed(join(join(kIntegratingRateLoop, kLatency), *c), seed)});
  const std::vector<Summary> r = flyAll(flights);
  std::vector<double> vs_none, vs_constant;
  for (int k = 0; k < kSeeds; ++k) {
    const Summary* s = &r[3 * k];
    for (int c = 0; c < 3; ++c) expectSound(s[c], "config " + std::to_string(c) + ", seed " + std::to_string(k + 1));
    vs_none.push_back(s[2].position_rmse_m - s[0].position_rmse_m);
    vs_constant.push_back(s[2].position_rmse_m - s[1].position_rmse_m);
  }
  const MeanCi n = meanCi(vs_none), c = meanCi(vs_constant);
  std::printf("[ figures  ] circle-2ms, integrating rate loop, %d seeds, RMSE time of validity - none "
              "%+.4f +- %.4f m, - constant %+.4f +- %.4f m\n", kSeeds, n.mean, n.half, c.mean, c.half);
  EXPECT_LT(n.mean + n.half, 0.0);
  EXPECT_LT(c.mean + c.half, 0.0);
}

// 20 seeds: none completes 13 and keeps the boxes >= 99 % in 0; the time of validity 20 and 20.
TEST(SilLatency, WithAnIntegratingRateLoopFromTheTimeOfValidityKeepsTheBoxesAtThreeMetresPerSecond) {
  const int seeds[] = {1, 2, 3, 4, 5, 6};
  std::vector<Flight> flights;
  for (int seed : seeds)
    for (const auto* c : {&kNone, &kTimeOfValidity})
      flights.push_back({"circle-3ms", PerceptionMode::kOn,
                         withSeed(join(join(kIntegratingRateLoop, kLatency), *c), seed)});
  const std::vector<Summary> r = flyAll(flights);
  int none_held = 0;
  for (std::size_t k = 0; k < r.size(); k += 2) {
    expectSound(r[k + 1], "time of validity, seed " + std::to_string(seeds[k / 2]));
    if (r[k].completed && r[k].poi_visible_fraction >= 0.99) ++none_held;
  }
  std::printf("[ figures  ] circle-3ms, integrating rate loop: boxes held >= 99 %% without compensation in "
              "%d of 6 seeds\n", none_held);
  EXPECT_LT(none_held, 3);  // the control: without compensation the boxes are lost
}

}  // namespace
}  // namespace test
}  // namespace sim
}  // namespace pampc
