// One classic Runge-Kutta 4 step, the one RK4 of the code base: the shooting integrator's map
// (solver/rk4_integrator.hpp), the controller's latency prediction and the tests' plants all
// step with it. The sensitivity kernels of the integrator differentiate these same stages.
//   k1 = f(t, y),  k2 = f(t + h/2, y + h/2 k1),  k3 = f(t + h/2, y + h/2 k2),  k4 = f(t + h, y + h k3)
//   y += h/6 (k1 + 2 (k2 + k3) + k4)
// f(t_s, y, ydot) writes the derivative at y; t_s is the time from the start of the step (s),
// for a caller whose input varies within the step (most hold it and ignore t_s).
#pragma once

#include "firmware/common/types.hpp"

namespace pampc {

template <typename S, int N, class Derivative>
void rk4Step(const Derivative& f, S h_s, Vec<S, N>& y) {
  Vec<S, N> k1, k2, k3, k4, yt;
  const S h_2 = h_s / S(2);
  f(S(0), y, k1);
  yt = y + h_2 * k1;
  f(h_2, yt, k2);
  yt = y + h_2 * k2;
  f(h_2, yt, k3);
  yt = y + h_s * k3;
  f(h_s, yt, k4);
  y += (h_s / S(6)) * (k1 + S(2) * (k2 + k3) + k4);
}

}  // namespace pampc
