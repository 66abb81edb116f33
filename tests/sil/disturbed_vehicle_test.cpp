// A vehicle that is not the controller's model, over seeds: 20 % more mass than the controller
// believes and 2 m/s of wind, on the circles at 1, 2 and 3 m/s, with the settings of
// docs/offset-free.md (disturbance observer on in its thrust-scale form, field-of-view
// constraint on: the defaults, set here explicitly so the claim keeps its settings). Every seed
// completes with the boxes in view and no bad command, and the tracking stays within the bound
// of the issue (1.5x the nominal vehicle's RMSE, mean over the seeds' ratios). Each claim has its
// control that must fail it: the same flights without the observer (2 m/s), with the world-frame
// observer (3 m/s: the mass error turns with the thrust axis, a world-frame estimate follows it
// late; 4.4x), and without the field-of-view constraint (the boxes).
#include <gtest/gtest.h>

#include <cstdio>
#include <string>
#include <vector>

#include "sim/sil_runner.hpp"
#include "tests/sil/seeded_flights.hpp"

using namespace pampc::sim;
using namespace pampc::sim::test;

namespace {

constexpr int kSeeds = 20;
const std::vector<std::string> kHeavyWindy = {"disturbances.mass_error=0.2", "disturbances.wind_m_s=[2, 0, 0]"};
// observer + field of view with its band, as evaluated in docs/offset-free.md and docs/perception.md
const std::vector<std::string> kEvaluated = {"controller.disturbance_observer=1", "controller.disturbance_thrust_scale=1",
                                             "controller.Q_field_of_view=20000",
                                             "controller.fov_margin_px=20", "controller.fov_band_px=20"};

std::vector<std::string> evaluatedWith(std::vector<std::string> extra) {
  std::vector<std::string> sets = kEvaluated;
  sets.insert(sets.end(), extra.begin(), extra.end());  // later sets win
  return sets;
}

struct Pair {
  std::vector<Summary> nominal, disturbed;
};

// The circle at speed, nominal and disturbed, seed by seed, with extra controller overrides.
Pair flyCircle(const std::string& scenario, const std::vector<std::string>& controller_sets) {
  std::vector<Flight> f;
  for (int seed = 1; seed <= kSeeds; ++seed) {
    f.push_back({scenario, PerceptionMode::kOn, withSeed(controller_sets, seed)});
    std::vector<std::string> sets = controller_sets;
    sets.insert(sets.end(), kHeavyWindy.begin(), kHeavyWindy.end());
    f.push_back({scenario, PerceptionMode::kOn, withSeed(sets, seed)});
  }
  const std::vector<Summary> all = flyAll(f);
  Pair p;
  for (std::size_t i = 0; i + 1 < all.size(); i += 2) {
    p.nominal.push_back(all[i]);
    p.disturbed.push_back(all[i + 1]);
  }
  return p;
}

MeanCi rmseRatio(const Pair& p) {
  std::vector<double> ratio;
  for (std::size_t i = 0; i < p.nominal.size(); ++i)
    ratio.push_back(p.disturbed[i].position_rmse_m / p.nominal[i].position_rmse_m);
  return meanCi(ratio);
}

void expectEverySeedFlies(const Pair& p, const std::string& what) {
  for (int i = 0; i < kSeeds; ++i) {
    const Summary& d = p.disturbed[i];
    EXPECT_TRUE(d.completed) << what << " seed " << i + 1 << ": " << d.end_reason;
    EXPECT_GE(d.poi_visible_fraction, 0.99) << what << " seed " << i + 1;
    EXPECT_EQ(d.commands_non_finite, 0) << what;
    EXPECT_EQ(d.commands_out_of_bounds, 0) << what;  // before the output clamp
  }
}

TEST(SilDisturbedVehicle, CirclesAtOneTwoAndThreeMetresPerSecondTrackWithinOneAndAHalfTimesTheNominalError) {
  for (const char* sc : {"circle-1ms", "circle-2ms", "circle-3ms"}) {
    const Pair p = flyCircle(sc, evaluatedWith({}));
    expectEverySeedFlies(p, sc);
    const MeanCi r = rmseRatio(p);
    std::printf("[disturbed-vehicle] %s rmse disturbed / nominal: %.3f +- %.3f\n", sc, r.mean, r.half);
    EXPECT_LE(r.mean, 1.5) << sc;  // the bound, on the mean over the seeds
  }
}

// The control of the tracking claim: without the observer the heavier vehicle sags and drifts.
TEST(SilDisturbedVehicle, WithoutTheObserverTheTwoMetresPerSecondCircleTracksWorseThanTheBound) {
  const MeanCi r = rmseRatio(flyCircle("circle-2ms", evaluatedWith({"controller.disturbance_observer=0"})));
  EXPECT_GT(r.mean, 1.5);
}

// The control of the 3 m/s claim: with one world-frame acceleration for the mass error too, the
// heavier vehicle flies wide and high of the circle (the field-of-view constraint keeps the boxes).
TEST(SilDisturbedVehicle, WithTheWorldFrameObserverTheThreeMetresPerSecondCircleTracksWorseThanTheBound) {
  const Pair p = flyCircle("circle-3ms", evaluatedWith({"controller.disturbance_thrust_scale=0"}));
  const MeanCi r = rmseRatio(p);
  std::printf("[disturbed-vehicle] circle-3ms, world-frame observer: %.3f +- %.3f\n", r.mean, r.half);
  EXPECT_GT(r.mean, 1.5);
}

// The control of the visibility claim: without the field-of-view constraint the boxes are lost.
TEST(SilDisturbedVehicle, WithoutTheFieldOfViewConstraintTheThreeMetresPerSecondCircleLosesTheBoxes) {
  const Pair p = flyCircle("circle-3ms", evaluatedWith({"controller.Q_field_of_view=0"}));
  int held = 0;
  for (const Summary& d : p.disturbed)
    if (d.completed && d.poi_visible_fraction >= 0.99) ++held;
  EXPECT_LT(held, kSeeds / 2);
}

}  // namespace
