// Closed loop on the model (no Bullet): the controller's (c, w) integrated directly with
// QuadrotorDynamics at 100 Hz. The paper's hover-to-hover experiment: a 2 m jump forward, along
// the camera's viewing direction (+x, camera 45 deg down), toward a box pile beyond the goal.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <memory>

#include "firmware/control/pampc_controller.hpp"
#include "tests/control/controller_test_support.hpp"

namespace pampc {
namespace {

struct FlightFigures {
  double mean_reprojection_px = 0;  // mean |s| over the manoeuvre (ticks with the point in front)
  double max_pitch_deg = 0;         // max |pitch|
  double max_altitude_gain_m = 0;   // max z - z_start
  double final_position_error_m = 0;
  double final_speed_m_s = 0;
  int fallback_ticks = 0;
  int behind_camera_ticks = 0;
};

// A plant that is not the MPC's model: 10 % more mass, linear drag 0.3 1/s, the rate loop's
// 20 ms lag and 20 ms of delay before a command arrives.
template <typename S>
void makeNotTheModel(test::ModelPlant<S>& plant) {
  plant.thrust_scale = S(1) / S(1.1);
  plant.drag_1_s = S(0.3);
  plant.rate_time_constant_s = S(0.02);
  plant.delay_ticks = 2;
}

template <typename S>
FlightFigures flyHoverToHover(bool perception, bool not_the_model = false) {
  auto ctrl = std::make_unique<PampcController<S, 40>>();
  ControllerParams<S> p;  // defaults: Q_perception 20, Q_perception_velocity 1, t_h 2 s, dt 0.1 s
  p.perception_enabled = perception;
  const char* why = nullptr;
  EXPECT_EQ(ctrl->configure(p, &why), Status::kOk) << why;
  const Vec3<S> start(S(0), S(0), S(1)), goal(S(2), S(0), S(1));
  const Vec3<S> boxes(S(4), S(0), S(0));
  test::ModelPlant<S> plant(start);
  if (not_the_model) makeNotTheModel(plant);
  S t = S(0);
  ctrl->setHoverReference(start, S(0), false);
  EXPECT_EQ(ctrl->initialise(plant.estimate(t)), Status::kOk);
  ctrl->setHoverReference(goal, S(0), false);  // the jump

  PoiMeasurement<S> poi;
  poi.valid = true;
  poi.position_w = boxes;
  FlightFigures f;
  int visible = 0;
  const int ticks = 500;  // 5 s
  for (int k = 0; k < ticks; ++k) {
    poi.stamp_s = t;
    const RateCommand<S> c = ctrl->feedback(plant.estimate(t), poi, t);
    EXPECT_TRUE(isUsable(ctrl->prepare(t)));
    if (c.source != CommandSource::kPampc) ++f.fallback_ticks;
    plant.step(c, S(0.01));
    t += S(0.01);
    S u = 0, v = 0;
    if (test::projectPx<S>(plant.x, p.camera, boxes, u, v)) {
      f.mean_reprojection_px += std::hypot(double(u), double(v));
      ++visible;
    } else {
      ++f.behind_camera_ticks;
    }
    f.max_pitch_deg = std::fmax(f.max_pitch_deg, std::fabs(double(test::pitchOf<S>(plant.x))) * 180.0 / M_PI);
    f.max_altitude_gain_m = std::fmax(f.max_altitude_gain_m, double(plant.x[2] - start[2]));
  }
  f.mean_reprojection_px /= (visible > 0 ? visible : 1);
  f.final_position_error_m = double((plant.x.template segment<3>(sx::kPos) - goal).norm());
  f.final_speed_m_s = double(plant.x.template segment<3>(sx::kVel).norm());
  return f;
}

template <typename S>
class HoverToHoverTest : public ::testing::Test {};
using Scalars = ::testing::Types<float, double>;
TYPED_TEST_SUITE(HoverToHoverTest, Scalars);

TYPED_TEST(HoverToHoverTest, ConvergesAndKeepsThePointOfInterestNearerTheImageCentreWithPerception) {
  const FlightFigures on = flyHoverToHover<TypeParam>(true);
  const FlightFigures off = flyHoverToHover<TypeParam>(false);
  for (const FlightFigures* f : {&on, &off}) {
    std::printf("[ figures  ] perception %-3s: mean reprojection %.1f px, max pitch %.1f deg, "
                "altitude gain %.3f m, final error %.3f m, final speed %.3f m/s, fallbacks %d, "
                "behind camera %d\n",
                f == &on ? "on" : "off", f->mean_reprojection_px, f->max_pitch_deg,
                f->max_altitude_gain_m, f->final_position_error_m, f->final_speed_m_s,
                f->fallback_ticks, f->behind_camera_ticks);
    EXPECT_LT(f->final_position_error_m, 0.1);
    EXPECT_LT(f->final_speed_m_s, 0.1);
    EXPECT_EQ(f->fallback_ticks, 0);
  }
  this->RecordProperty("mean_reprojection_px_on", std::to_string(on.mean_reprojection_px));
  this->RecordProperty("mean_reprojection_px_off", std::to_string(off.mean_reprojection_px));
  EXPECT_LT(on.mean_reprojection_px, off.mean_reprojection_px);
  // The paper (Sec. V-C): with perception the vehicle exploits height to pitch less. Both hold
  // with the default weights (Q_perception 20, Q_perception_velocity 1), not tuned for this test.
  EXPECT_LT(on.max_pitch_deg, off.max_pitch_deg);
  EXPECT_GT(on.max_altitude_gain_m, off.max_altitude_gain_m);
}

// The same on a plant that is not the model (makeNotTheModel): the observer takes up the mass
// and drag, the MPC flies through the lag and the delay; the same claims hold.
TYPED_TEST(HoverToHoverTest, OnAPlantThatIsNotTheModelItConvergesAndPerceptionStillPays) {
  const FlightFigures on = flyHoverToHover<TypeParam>(true, true);
  const FlightFigures off = flyHoverToHover<TypeParam>(false, true);
  for (const FlightFigures* f : {&on, &off}) {
    std::printf("[ figures  ] not the model, perception %-3s: mean reprojection %.1f px, max pitch %.1f deg, "
                "altitude gain %.3f m, final error %.3f m, final speed %.3f m/s, fallbacks %d\n",
                f == &on ? "on" : "off", f->mean_reprojection_px, f->max_pitch_deg,
                f->max_altitude_gain_m, f->final_position_error_m, f->final_speed_m_s, f->fallback_ticks);
    EXPECT_LT(f->final_position_error_m, 0.1);
    EXPECT_LT(f->final_speed_m_s, 0.1);
    EXPECT_EQ(f->fallback_ticks, 0);
  }
  EXPECT_LT(on.mean_reprojection_px, off.mean_reprojection_px);
  EXPECT_LT(on.max_pitch_deg, off.max_pitch_deg);
  EXPECT_GT(on.max_altitude_gain_m, off.max_altitude_gain_m);
}

}  // namespace
}  // namespace pampc
