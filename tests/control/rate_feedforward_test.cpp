// Body-rate feed-forward from the reference (rate_feedforward.hpp, rate_feedforward = 1): the
// two forms recover the rotation between two attitudes, and the controller on a 3 m/s circle
// with its heading at the centre puts the rates the circle needs into the node references (0
// without it) and commands what it references.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <memory>
#include <vector>

#include "firmware/control/pampc_controller.hpp"
#include "firmware/control/rate_feedforward.hpp"
#include "tests/control/controller_test_support.hpp"

namespace pampc {
namespace {

TEST(RateFeedforward, BodyRatesBetweenTwoAttitudesAreTheRotationOverTheInterval) {
  const Vec4<double> q0 = quat::multiply<double>(quat::fromYaw(0.7), quat::fromRotationVector<double>(Vec3<double>(0.2, -0.1, 0.0)));
  const Vec3<double> w(0.3, -0.5, 1.5);  // rad/s, body
  const double dt = 0.1;
  const Vec4<double> q1 = quat::multiply<double>(q0, quat::fromRotationVector<double>(w * dt));
  const Vec3<double> got = bodyRatesBetween<double>(q0, q1, dt);
  EXPECT_LT((got - w).norm(), 2e-3 * w.norm());  // the small-angle form at 0.16 rad
  // the other hemisphere of q1 is the same rotation
  EXPECT_LT((bodyRatesBetween<double>(q0, Vec4<double>(-q1), dt) - w).norm(), 2e-3 * w.norm());
  // no rotation: zero up to rounding (exactly 0 without fused multiply-adds; armhf's VFPv4
  // contracts a * b - b * a into an fma and leaves ~1e-17)
  EXPECT_LT(bodyRatesBetween<double>(q0, q0, dt).norm(), 1e-14);
}

TEST(RateFeedforward, TiltRatesTurnTheThrustAxisInTheGivenBodyAxes) {
  // thrust axis tilted 25 deg, turning about the vertical at 1.5 rad/s (the 3 m/s circle)
  const double tilt = 25.0 * M_PI / 180.0, dt = 0.01;
  auto axis = [tilt](double psi) {
    return Vec3<double>(std::sin(tilt) * std::cos(psi), std::sin(tilt) * std::sin(psi), std::cos(tilt));
  };
  const Vec4<double> r0 = quat::fromThrustAxisAndYaw<double>(axis(0.0), 0.0);
  const Vec4<double> r1 = quat::fromThrustAxisAndYaw<double>(axis(1.5 * dt), 0.0);
  // a body with the same thrust axis and any heading: its rates turn z as the reference's does
  const Vec4<double> body = quat::fromThrustAxisAndYaw<double>(axis(0.0), 1.1);
  const Vec3<double> w = tiltRatesBetween<double>(r0, r1, body, dt);
  EXPECT_EQ(w[2], 0.0);
  const Mat3<double> R = quat::toRotationMatrix<double>(body);
  const Vec3<double> z_rate_body = R * Vec3<double>(w[1], -w[0], 0.0);  // R (w x e_z)
  const Vec3<double> z_rate = (axis(1.5 * dt) - axis(0.0)) / dt;
  EXPECT_LT((z_rate_body - z_rate).norm(), 0.02 * z_rate.norm());
  EXPECT_NEAR(w.norm(), std::sin(tilt) * 1.5, 0.01);
}

TEST(RateFeedforward, RatesAreClampedToTheBounds) {
  const Vec3<double> c = clampRates<double>(Vec3<double>(9.0, -9.0, 4.0), 3.0, 1.0);
  EXPECT_EQ(c, Vec3<double>(3.0, -3.0, 1.0));
}

using Controller = PampcController<double, 40>;

// A 3 m/s circle of 2 m at 1 m height, heading at the centre (not free), sampled every 50 ms.
std::vector<TrajectorySample<double>> circle(bool free_heading = false) {
  const double r = 2.0, v = 3.0, w = v / r;
  std::vector<TrajectorySample<double>> s(401);
  for (int k = 0; k < 401; ++k) {
    const double t = 0.05 * k, a = w * t;
    TrajectorySample<double>& x = s[k];
    x.t_s = 50.0 + t;
    x.position_m = Vec3<double>(r * std::cos(a), r * std::sin(a), 1.0);
    x.velocity_m_s = Vec3<double>(-v * std::sin(a), v * std::cos(a), 0.0);
    x.acceleration_m_s2 = Vec3<double>(-v * w * std::cos(a), -v * w * std::sin(a), 0.0);
    x.yaw_rad = a + M_PI;
    x.free_heading = free_heading;
  }
  return s;
}

struct CircleFlight {
  std::unique_ptr<Controller> ctrl = std::make_unique<Controller>();
  test::ModelPlant<double> plant{Vec3<double>(2.0, 0.0, 1.0), M_PI};
  double t = 50.0;

  explicit CircleFlight(bool feedforward, double r_rates = 1.0, bool free_heading = false) {
    ControllerParams<double> p;
    p.perception_enabled = false;
    p.rate_feedforward = feedforward;
    p.weights.R_pitchroll = r_rates;
    p.weights.R_yaw = r_rates;
    const char* why = nullptr;
    EXPECT_EQ(ctrl->configure(p, &why), Status::kOk) << why;
    const std::vector<TrajectorySample<double>> s = circle(free_heading);
    EXPECT_EQ(ctrl->setTrajectoryReference(s.data(), static_cast<int>(s.size())), Status::kOk);
    plant.x.segment<3>(sx::kVel) = Vec3<double>(0.0, 3.0, 0.0);  // on the circle at speed
    EXPECT_EQ(ctrl->initialise(plant.estimate(t)), Status::kOk);
  }

  // Flies 8 s; position RMSE over the last 4 s, and the mean |commanded - node 0's referenced
  // rate| over them.
  void fly(double& rmse_m, double& rate_gap_rad_s, double& referenced_yaw_rate) {
    const std::vector<TrajectorySample<double>> s = circle();
    double sum_sq = 0.0, gap = 0.0, yaw_ref = 0.0;
    int n = 0;
    PoiMeasurement<double> poi;
    for (int k = 0; k < 800; ++k) {
      poi.stamp_s = t;
      const RateCommand<double> c = ctrl->feedback(plant.estimate(t), poi, t);
      ASSERT_EQ(c.source, CommandSource::kPampc) << "tick " << k;
      const Vec<double, kNu> u_ref = ctrl->ocp().reference(0).u_ref;
      (void)ctrl->prepare(t);
      plant.step(c, 0.01);
      t += 0.01;
      if (k >= 400) {
        const double a = 1.5 * (t - 50.0);
        const Vec3<double> p_ref(2.0 * std::cos(a), 2.0 * std::sin(a), 1.0);
        sum_sq += (plant.x.segment<3>(sx::kPos) - p_ref).squaredNorm();
        gap += (c.bodyrate_rad_s - u_ref.segment<3>(su::kRate)).norm();
        yaw_ref += u_ref[su::kRate + 2];
        ++n;
      }
    }
    rmse_m = std::sqrt(sum_sq / n);
    rate_gap_rad_s = gap / n;
    referenced_yaw_rate = yaw_ref / n;
  }
};

TEST(RateFeedforward, OnACircleTheNodesReferenceTheRatesTheCircleNeedsAndTheVehicleFliesThem) {
  CircleFlight with(true), without(false);
  double rmse_with = 0, gap_with = 0, yaw_with = 0, rmse_without = 0, gap_without = 0, yaw_without = 0;
  with.fly(rmse_with, gap_with, yaw_with);
  without.fly(rmse_without, gap_without, yaw_without);
  std::printf("[ figures  ] circle 3 m/s, heading at the centre: rmse %.4f m with the rate feed-forward, "
              "%.4f m without; |command - reference rate| %.3f vs %.3f rad/s\n",
              rmse_with, rmse_without, gap_with, gap_without);
  // the heading turns at 1.5 rad/s about the vertical: about 1.5 cos(tilt) about body z
  const double tilt = std::atan2(4.5, 9.81);
  EXPECT_NEAR(yaw_with, 1.5 * std::cos(tilt), 0.1);
  EXPECT_EQ(yaw_without, 0.0);
  // what the vehicle flies is what is referenced with the feed-forward, not without it
  EXPECT_LT(gap_with, 0.1);
  EXPECT_GT(gap_without, 1.0);
  EXPECT_LE(rmse_with, rmse_without * 1.05);  // and it tracks no worse
}

// With a heavier rate cost (smoother commands) the rates a turn needs cost more: the feed-forward
// keeps them out of the cost.
TEST(RateFeedforward, WithAHeavyRateCostTheFeedForwardTracksBetter) {
  CircleFlight with(true, 30.0), without(false, 30.0);
  double rmse_with = 0, gap_with = 0, yaw_with = 0, rmse_without = 0, gap_without = 0, yaw_without = 0;
  with.fly(rmse_with, gap_with, yaw_with);
  without.fly(rmse_without, gap_without, yaw_without);
  std::printf("[ figures  ] circle 3 m/s, R_pitchroll = R_yaw = 30: rmse %.4f m with the rate feed-forward, "
              "%.4f m without\n", rmse_with, rmse_without);
  EXPECT_LT(rmse_with, 0.5 * rmse_without);
}

// A free heading: only the thrust axis's turn, in the predicted body axes (no yaw rate of the
// reference's own, which means nothing there): |w_xy| = sin(tilt) * 1.5 rad/s.
TEST(RateFeedforward, WithAFreeHeadingOnlyTheThrustAxisTurnIsReferenced) {
  CircleFlight f(true, 1.0, true);
  double rmse = 0, gap = 0, yaw = 0;
  f.fly(rmse, gap, yaw);
  const Vec<double, kNu> u = f.ctrl->ocp().reference(3).u_ref;
  const double tilt = std::atan2(4.5, 9.81);
  EXPECT_EQ(u[su::kRate + 2], 0.0);
  EXPECT_NEAR(u.segment<2>(su::kRate).norm(), std::sin(tilt) * 1.5, 0.05);
  EXPECT_LT(rmse, 0.01);
}

// A trajectory whose samples give their own rates keeps them: nothing is derived.
TEST(RateFeedforward, ATrajectoryWithItsOwnRatesKeepsThem) {
  auto ctrl = std::make_unique<Controller>();
  ControllerParams<double> p;
  p.perception_enabled = false;
  p.rate_feedforward = true;
  const char* why = nullptr;
  ASSERT_EQ(ctrl->configure(p, &why), Status::kOk) << why;
  std::vector<TrajectorySample<double>> s = circle();
  for (TrajectorySample<double>& x : s) {
    x.has_feedforward = true;
    x.thrust_m_s2 = 10.8;
    x.bodyrate_rad_s = Vec3<double>(0.1, -0.2, 0.3);
  }
  ASSERT_EQ(ctrl->setTrajectoryReference(s.data(), static_cast<int>(s.size())), Status::kOk);
  test::ModelPlant<double> plant{Vec3<double>(2.0, 0.0, 1.0), M_PI};
  ASSERT_EQ(ctrl->initialise(plant.estimate(50.0)), Status::kOk);
  (void)ctrl->prepare(50.0);
  for (int i = 0; i < ctrl->horizonNodes(); ++i) {
    EXPECT_LT((ctrl->ocp().reference(i).u_ref.segment<3>(su::kRate) - Vec3<double>(0.1, -0.2, 0.3)).norm(), 1e-12)
        << "node " << i;
  }
}

}  // namespace
}  // namespace pampc
