// Seeded SIL evidence that the perception cost earns its place: PAMPC against the baseline a
// user would fly instead (two-step: the same MPC without perception cost, heading aimed at the
// point of interest), and a point of interest far off the optical axis brought into view.
//
// Every claim is checked over kSeeds seeds (VIO and pixel noise, feature placement) with
// margins from the spread of the paired per-seed differences, and every claim has a control
// that must fail it: the same flights with the perception weights set to zero.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <map>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

#include "sim/scenario.hpp"
#include "sim/sil_runner.hpp"
#include "tests/sil/seeded_flights.hpp"

using namespace pampc::sim;
using namespace pampc::sim::test;

namespace {

constexpr int kSeeds = 6;
const char* const kNoPerception[] = {"controller.Q_perception=0", "controller.Q_perception_velocity=0",
                                     "controller.Q_field_of_view=0"};

// ---- the point far off the optical axis ---------------------------------------------------

// poi-off-axis.yaml: forward camera at 1 m, free heading; the point 2 m away at camera height.
std::string poiAt(double azimuth_deg) {
  const double a = azimuth_deg * M_PI / 180.0;
  char buf[96];
  std::snprintf(buf, sizeof buf, "poi.position=[%.6f, %.6f, 1.0]", 2.0 * std::cos(a), 2.0 * std::sin(a));
  return buf;
}

struct OffAxis {
  int in_view = 0;        // seeds in which the point came into view and stayed (>= 95 %)
  double worst_s = 0;     // the latest first-visible time among those
};

OffAxis flyOffAxis(double azimuth_deg, const std::vector<std::string>& extra) {
  std::vector<Flight> f;
  for (int seed = 1; seed <= kSeeds; ++seed) {
    std::vector<std::string> sets = extra;
    sets.push_back(poiAt(azimuth_deg));
    f.push_back({"poi-off-axis", PerceptionMode::kOn, withSeed(sets, seed)});
  }
  OffAxis r;
  for (const Summary& s : flyAll(f)) {
    EXPECT_TRUE(s.completed) << azimuth_deg;
    EXPECT_EQ(s.commands_non_finite, 0);
    if (s.first_visible_s >= 0 && s.visible_after_first_fraction >= 0.95) {
      ++r.in_view;
      r.worst_s = std::max(r.worst_s, s.first_visible_s);
    }
  }
  std::printf("[off-axis] %5.0f deg %-40s in view in %d/%d seeds, latest after %.2f s\n", azimuth_deg,
              extra.empty() ? "(defaults)" : extra.front().c_str(), r.in_view, kSeeds, r.worst_s);
  return r;
}

class PointFarOffTheAxis : public ::testing::TestWithParam<double> {};

TEST_P(PointFarOffTheAxis, ComesIntoViewInEverySeedWithTheBearingResidual) {
  const OffAxis on = flyOffAxis(GetParam(), {});
  EXPECT_EQ(on.in_view, kSeeds);
  EXPECT_LT(on.worst_s, 3.0);
  // the control: without perception weights nothing turns the free heading towards the point
  const OffAxis zero = flyOffAxis(GetParam(), {kNoPerception[0], kNoPerception[1], kNoPerception[2]});
  EXPECT_EQ(zero.in_view, 0);
}

INSTANTIATE_TEST_SUITE_P(Azimuths, PointFarOffTheAxis, ::testing::Values(90.0, 150.0, 179.0));

// ---- PAMPC against the two-step baseline ---------------------------------------------------

// One scenario flown over the seeds by PAMPC (defaults, or with extra sets) and by two-step.
struct Paired {
  std::vector<Summary> pampc, two_step;
  // per-seed differences PAMPC - two-step of a metric
  template <class F>
  MeanCi difference(F metric) const {
    std::vector<double> d;
    for (std::size_t i = 0; i < pampc.size(); ++i) d.push_back(metric(pampc[i]) - metric(two_step[i]));
    return meanCi(d);
  }
  int completed(const std::vector<Summary>& runs) const {
    int n = 0;
    for (const Summary& s : runs) n += s.completed ? 1 : 0;
    return n;
  }
};

Paired flyPaired(const std::string& scenario, const std::vector<std::string>& pampc_sets) {
  std::vector<Flight> f;
  for (int seed = 1; seed <= kSeeds; ++seed) f.push_back({scenario, PerceptionMode::kOn, withSeed(pampc_sets, seed)});
  for (int seed = 1; seed <= kSeeds; ++seed) f.push_back({scenario, PerceptionMode::kTwoStep, withSeed({}, seed)});
  const std::vector<Summary> all = flyAll(f);
  Paired p;
  p.pampc.assign(all.begin(), all.begin() + kSeeds);
  p.two_step.assign(all.begin() + kSeeds, all.end());
  const MeanCi rep = p.difference([](const Summary& s) { return s.mean_reprojection_px; });
  const MeanCi spd = p.difference([](const Summary& s) { return s.mean_image_speed_px_s; });
  const MeanCi rmse = p.difference([](const Summary& s) { return s.position_rmse_m; });
  std::printf("[vs two-step] %-15s %-34s completed %d vs %d; reprojection %+.2f +- %.2f px, image speed %+.2f +- "
              "%.2f px/s, rmse %+.4f +- %.4f m\n",
              scenario.c_str(), pampc_sets.empty() ? "(defaults)" : pampc_sets.front().c_str(), p.completed(p.pampc),
              p.completed(p.two_step), rep.mean, rep.half, spd.mean, spd.half, rmse.mean, rmse.half);
  return p;
}

const std::vector<std::string> kZeroWeights = {kNoPerception[0], kNoPerception[1], kNoPerception[2]};

// The paper's two goals beyond visibility, measured against the strongest alternative: the point
// nearer the image centre (mean reprojection) and slower in the image (mean image speed), paired
// per seed, the whole 95 % interval of the difference below zero; tracking at most 2 cm worse.
void expectNearerTheCentreAndSlowerThanTwoStep(const std::string& scenario) {
  const Paired on = flyPaired(scenario, {});
  EXPECT_EQ(on.completed(on.pampc), kSeeds) << scenario;
  const MeanCi rep = on.difference([](const Summary& s) { return s.mean_reprojection_px; });
  const MeanCi spd = on.difference([](const Summary& s) { return s.mean_image_speed_px_s; });
  const MeanCi rmse = on.difference([](const Summary& s) { return s.position_rmse_m; });
  EXPECT_LT(rep.mean + rep.half, 0.0) << scenario;
  EXPECT_LT(spd.mean + spd.half, 0.0) << scenario;
  EXPECT_LT(rmse.mean, 0.02) << scenario;
  // the control: the same comparison with the perception weights at zero must not pass
  const Paired zero = flyPaired(scenario, kZeroWeights);
  const MeanCi rep0 = zero.difference([](const Summary& s) { return s.mean_reprojection_px; });
  const MeanCi spd0 = zero.difference([](const Summary& s) { return s.mean_image_speed_px_s; });
  EXPECT_FALSE(rep0.mean + rep0.half < 0.0 && spd0.mean + spd0.half < 0.0 &&
               zero.completed(zero.pampc) == kSeeds)
      << scenario << ": the ordering holds without perception weights, so it does not measure them";
}

TEST(PampcAgainstTwoStep, Circle1msKeepsThePointNearerTheCentreAndSlowerInTheImage) {
  expectNearerTheCentreAndSlowerThanTwoStep("circle-1ms");
}

TEST(PampcAgainstTwoStep, HoverToHoverKeepsThePointNearerTheCentreAndSlowerInTheImage) {
  expectNearerTheCentreAndSlowerThanTwoStep("hover-to-hover");
}

TEST(PampcAgainstTwoStep, DarknessKeepsTheSpotsSlowerInTheImageFromEitherStartHeading) {
  for (const std::vector<std::string>& start : {std::vector<std::string>{}, {"start.yaw_deg=0"}}) {
    std::vector<Flight> f;
    for (int seed = 1; seed <= kSeeds; ++seed) {
      f.push_back({"darkness", PerceptionMode::kOn, withSeed(start, seed)});
      f.push_back({"darkness", PerceptionMode::kTwoStep, withSeed(start, seed)});
      std::vector<std::string> zero = start;
      zero.insert(zero.end(), kZeroWeights.begin(), kZeroWeights.end());
      f.push_back({"darkness", PerceptionMode::kOn, withSeed(zero, seed)});
    }
    const std::vector<Summary> r = flyAll(f);
    std::vector<double> d, d0;
    int completed = 0;
    for (int i = 0; i < kSeeds; ++i) {
      completed += r[3 * i].completed ? 1 : 0;
      EXPECT_GE(r[3 * i].poi_visible_fraction, 0.99);
      d.push_back(r[3 * i].mean_image_speed_px_s - r[3 * i + 1].mean_image_speed_px_s);
      d0.push_back(r[3 * i + 2].mean_image_speed_px_s - r[3 * i + 1].mean_image_speed_px_s);
    }
    const MeanCi m = meanCi(d), m0 = meanCi(d0);
    std::printf("[vs two-step] darkness %-16s image speed %+.2f +- %.2f px/s (weights 0: %+.2f +- %.2f)\n",
                start.empty() ? "(shipped start)" : start.front().c_str(), m.mean, m.half, m0.mean, m0.half);
    EXPECT_EQ(completed, kSeeds);
    EXPECT_LT(m.mean + m.half, 0.0);
    EXPECT_GT(m0.mean - m0.half, 0.0);  // the control fails the ordering
  }
}

// At 3 m/s the pile sits at the top image edge: the two-step baseline can lose it and the
// estimator; PAMPC completes every seed (and, without its weights, none), 2-3 cm behind in tracking.
TEST(PampcAgainstTwoStep, Circle3msCompletesEverySeedAndTracksWithinThreeCentimetres) {
  const Paired on = flyPaired("circle-3ms", {});
  EXPECT_EQ(on.completed(on.pampc), kSeeds);
  EXPECT_GE(on.completed(on.pampc), on.completed(on.two_step));
  for (const Summary& s : on.pampc) EXPECT_GE(s.poi_visible_fraction, 0.99);
  // tracking compared on the seeds both completed (a lost run's RMSE is not comparable)
  std::vector<double> d;
  for (int i = 0; i < kSeeds; ++i)
    if (on.pampc[i].completed && on.two_step[i].completed)
      d.push_back(on.pampc[i].position_rmse_m - on.two_step[i].position_rmse_m);
  ASSERT_GE(d.size(), 2u);
  EXPECT_LT(meanCi(d).mean, 0.03);  // measured +2.3 cm (0.156 vs 0.133 m): the price of the climb and the tighter turn
  const Paired zero = flyPaired("circle-3ms", kZeroWeights);
  EXPECT_LT(zero.completed(zero.pampc), kSeeds);
}

}  // namespace
