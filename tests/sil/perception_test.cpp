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

int visibleInEvery(const std::vector<Summary>& runs) {
  int n = 0;
  for (const Summary& s : runs) n += (s.completed && s.poi_visible_fraction >= 0.99) ? 1 : 0;
  return n;
}

// Circle 1 m/s, against the strongest alternative, paired per seed: the point slower in the
// image (the paper's motion-blur goal; measured over 20 seeds -0.8 px/s, 16.5 against 17.3),
// the whole 95 % interval below zero, at no worse tracking (within 5 mm; measured -0.000 +-
// 0.001 m). The reprojection is within the interval (-0.7 +- 0.3 px over 20 seeds, +-0.5 over
// these 6): geometry (a 45-deg-down camera, the boxes below the horizon), not claimed here.
TEST(PampcAgainstTwoStep, Circle1msKeepsThePointSlowerInTheImageAtEqualTracking) {
  const Paired on = flyPaired("circle-1ms", {});
  EXPECT_EQ(on.completed(on.pampc), kSeeds);
  const MeanCi spd = on.difference([](const Summary& s) { return s.mean_image_speed_px_s; });
  const MeanCi rmse = on.difference([](const Summary& s) { return s.position_rmse_m; });
  EXPECT_LT(spd.mean + spd.half, 0.0);
  EXPECT_LT(rmse.mean, 0.005);
  // the control: with the perception weights at zero the ordering must not hold
  const Paired zero = flyPaired("circle-1ms", kZeroWeights);
  const MeanCi spd0 = zero.difference([](const Summary& s) { return s.mean_image_speed_px_s; });
  EXPECT_FALSE(spd0.mean + spd0.half < 0.0 && zero.completed(zero.pampc) == kSeeds)
      << "the ordering holds without perception weights, so it does not measure them";
}

// Hover-to-hover: the 2 m step pitches the two-step baseline 47 deg and the boxes leave the
// image (95.9 % visible over 20 seeds, no seed >= 99 %); PAMPC keeps them in view in every
// seed, slower in the image, and pays for it in tracking (+0.13 m RMSE over 20 seeds: it climbs
// and pitches 20 deg instead). Its reprojection is larger (+11 px: the boxes stay near the top
// edge instead of leaving; the baseline's mean is over the ticks it still sees them).
TEST(PampcAgainstTwoStep, HoverToHoverKeepsThePointInViewInEverySeedAndSlowerInTheImage) {
  const Paired on = flyPaired("hover-to-hover", {});
  EXPECT_EQ(on.completed(on.pampc), kSeeds);
  EXPECT_EQ(visibleInEvery(on.pampc), kSeeds);
  EXPECT_EQ(visibleInEvery(on.two_step), 0);
  const MeanCi spd = on.difference([](const Summary& s) { return s.mean_image_speed_px_s; });
  const MeanCi rmse = on.difference([](const Summary& s) { return s.position_rmse_m; });
  EXPECT_LT(spd.mean + spd.half, 0.0);
  EXPECT_LT(rmse.mean, 0.2);  // the price, bounded
  // the control: without the perception weights (field of view included) it loses them too
  const Paired zero = flyPaired("hover-to-hover", kZeroWeights);
  EXPECT_EQ(visibleInEvery(zero.pampc), 0) << "in view without perception weights: the test does not measure them";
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

// At 3 m/s the pile sits at the top image edge: the two-step baseline loses it and the
// estimator in most seeds (14 of 20), PAMPC in none (and, without its weights, it loses them
// too). Tracking over a completed flight: 0.122 +- 0.013 m over 20 seeds; the baseline's RMSE
// is over the seconds it flew, so it is not compared here (docs/perception.md).
TEST(PampcAgainstTwoStep, Circle3msCompletesEverySeedWithThePointInViewWhereTwoStepDoesNot) {
  const Paired on = flyPaired("circle-3ms", {});
  EXPECT_EQ(on.completed(on.pampc), kSeeds);
  EXPECT_EQ(visibleInEvery(on.pampc), kSeeds);
  EXPECT_LT(on.completed(on.two_step), kSeeds);
  std::vector<double> rmse;
  for (const Summary& s : on.pampc) rmse.push_back(s.position_rmse_m);
  EXPECT_LT(meanCi(rmse).mean, 0.15);
  const Paired zero = flyPaired("circle-3ms", kZeroWeights);
  EXPECT_LT(zero.completed(zero.pampc), kSeeds);
}

// Two piles either side of the hover-to-hover path (two-piles.yaml): with the features as two
// points (poi.clusters = 2, a K = 2 controller, field-of-view rows for each pile) both piles
// stay tracked in every seed; flying their centroid loses one of them for a while in some
// (over 20 seeds: 20/20 seeds with both always tracked against 8/20, 100.0 % against 98.2 %
// of the ticks, at +0.017 m RMSE; docs/perception.md). Without perception weights the two
// points lose a pile in every seed.
int bothPilesAlways(const std::vector<Summary>& runs) {
  int n = 0;
  for (const Summary& s : runs) n += (s.completed && s.all_landmarks_tracked_fraction >= 0.999) ? 1 : 0;
  return n;
}

TEST(SeveralPoints, TwoPilesStayBothTrackedInEverySeedWhenFlownAsTwoPoints) {
  std::vector<Flight> f;
  std::vector<std::string> zero = {"poi.clusters=2"};
  zero.insert(zero.end(), kZeroWeights.begin(), kZeroWeights.end());
  for (int seed = 1; seed <= kSeeds; ++seed) {
    f.push_back({"two-piles", PerceptionMode::kOn, withSeed({"poi.clusters=2"}, seed)});
    f.push_back({"two-piles", PerceptionMode::kOn, withSeed({}, seed)});
    f.push_back({"two-piles", PerceptionMode::kOn, withSeed(zero, seed)});
  }
  const std::vector<Summary> r = flyAll(f);
  std::vector<Summary> two, centroid, unweighted;
  std::vector<double> rmse;
  for (int i = 0; i < kSeeds; ++i) {
    two.push_back(r[3 * i]);
    centroid.push_back(r[3 * i + 1]);
    unweighted.push_back(r[3 * i + 2]);
    rmse.push_back(r[3 * i].position_rmse_m - r[3 * i + 1].position_rmse_m);
  }
  const MeanCi d = meanCi(rmse);
  std::printf("[several   ] two-piles: both piles always tracked in %d (two points) / %d (centroid) / %d "
              "(two points, weights 0) of %d seeds; rmse two points - centroid %+.4f +- %.4f m\n",
              bothPilesAlways(two), bothPilesAlways(centroid), bothPilesAlways(unweighted), kSeeds, d.mean, d.half);
  EXPECT_EQ(bothPilesAlways(two), kSeeds);
  EXPECT_LT(bothPilesAlways(centroid), kSeeds);
  EXPECT_EQ(bothPilesAlways(unweighted), 0) << "both tracked without perception weights: the test does not measure them";
  for (const Summary& s : two) EXPECT_GE(s.poi_visible_fraction, 0.99);
  EXPECT_LT(d.mean, 0.05);  // the price in tracking, bounded
}

}  // namespace
