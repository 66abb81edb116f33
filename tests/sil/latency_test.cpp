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

}  // namespace
}  // namespace test
}  // namespace sim
}  // namespace pampc
