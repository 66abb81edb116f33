// rk4Step against closed forms: the classic RK4 weights make one step exact to fourth order.
#include "firmware/model/rk4_step.hpp"

#include <gtest/gtest.h>

namespace pampc {
namespace {

// y' = -y: one step is the degree-4 Taylor polynomial of exp(-h), exactly (a linear ODE).
TEST(Rk4Step, LinearDecayIsTheFourthOrderTaylorPolynomial) {
  for (const double h : {0.01, 0.1, 0.5}) {
    Vec<double, 1> y;
    y << 2.0;
    rk4Step([](double, const Vec<double, 1>& z, Vec<double, 1>& zdot) { zdot = -z; }, h, y);
    const double taylor = 1 - h + h * h / 2 - h * h * h / 6 + h * h * h * h / 24;
    EXPECT_NEAR(y[0], 2.0 * taylor, 1e-15);
  }
}

// y' = g(t): RK4 is Simpson's rule, exact for cubics; the stages see the times 0, h/2, h/2, h.
TEST(Rk4Step, TimeVaryingRightHandSideIsIntegratedBySimpsonsRule) {
  const auto g = [](double t) { return 1 + 2 * t + 3 * t * t + 4 * t * t * t; };
  for (const double h : {0.1, 0.5, 2.0}) {
    Vec<double, 2> y(1.0, 0.0);  // second component: y' = t^4, where Simpson is not exact
    rk4Step([&](double t, const Vec<double, 2>&, Vec<double, 2>& ydot) {
      ydot << g(t), t * t * t * t;
    }, h, y);
    EXPECT_NEAR(y[0], 1.0 + h + h * h + h * h * h + h * h * h * h, 1e-12);
    // Simpson's error for t^4 over [0, h]: h^5 / 120 above the exact h^5 / 5
    EXPECT_NEAR(y[1], h * h * h * h * h / 5 + h * h * h * h * h / 120, 1e-12);
  }
}

TEST(Rk4Step, FloatStepMatchesDoubleToFloatRounding) {
  Vec<float, 1> yf;
  yf << 1.0f;
  rk4Step([](float, const Vec<float, 1>& z, Vec<float, 1>& zdot) { zdot = -2.0f * z; }, 0.05f, yf);
  const double h = 0.1;  // -2y over 0.05 is -y over 0.1
  EXPECT_NEAR(yf[0], 1 - h + h * h / 2 - h * h * h / 6 + h * h * h * h / 24, 1e-6);
}

}  // namespace
}  // namespace pampc
