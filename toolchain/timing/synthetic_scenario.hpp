// Synthetic tick sequences on the PAMPC OCP, shared by pampc-timing, the solver benchmarks and
// the solver tests: a hover-to-hover jump (2 m forward, back and forth every `period_s`, so the
// body-rate bounds become active at every jump) and a circle (radius 2 m, 3 m/s, heading to the
// centre), each with the point of interest on (perception rows active) or off.
// The plant is the controller's own model integrated finely (10 RK4 substeps per tick).
// Host/test code: it uses the firmware types but is not part of the firmware.
#pragma once

#include <cmath>

#include "firmware/ocp/pampc_ocp.hpp"
#include "firmware/solver/rk4_integrator.hpp"

namespace pampc {
namespace timing {

enum class ReferenceKind { kHover, kCircle };

template <typename S, int N_MAX>
struct SyntheticScenario {
  using Ocp = PampcOcp<S, N_MAX>;
  using State = Vec<S, kNx>;
  using Input = Vec<S, kNu>;

  ReferenceKind kind = ReferenceKind::kHover;
  double period_s = 3.0;       // hover: time between jumps
  double jump_m = 2.0;         // hover: jump length along x
  double radius_m = 2.0;       // circle
  double speed_m_s = 3.0;      // circle
  double height_m = 1.0;

  // Configures the OCP; returns false if a setter refused.
  bool configure(Ocp& ocp, ReferenceKind k, bool perception, int nodes, S dt_s) const {
    if (ocp.setHorizon(nodes, dt_s) != Status::kOk) return false;
    if (ocp.setPerceptionEnabled(perception) != Status::kOk) return false;
    (void)k;
    return true;
  }

  static State hoverState(double x, double y, double z, double yaw) {
    State s = State::Zero();
    s.template segment<3>(sx::kPos) = Vec3<S>(S(x), S(y), S(z));
    s.template segment<4>(sx::kQuat) = quat::fromYaw(S(yaw));
    return s;
  }

  State initialState() const {
    if (kind == ReferenceKind::kHover) return hoverState(0, 0, height_m, 0);
    State s = referenceState(0.0);
    return s;
  }

  // Reference state at time t (s).
  State referenceState(double t_s) const {
    if (kind == ReferenceKind::kHover) {
      const bool far = std::fmod(t_s, 2.0 * period_s) >= period_s;
      return hoverState(far ? 0.0 : jump_m, 0, height_m, 0);
    }
    const double w = speed_m_s / radius_m, a = w * t_s;
    State s = hoverState(radius_m * std::cos(a), radius_m * std::sin(a), height_m,
                         a + M_PI);  // facing the centre
    s.template segment<3>(sx::kVel) = Vec3<S>(S(-speed_m_s * std::sin(a)),
                                              S(speed_m_s * std::cos(a)), S(0));
    return s;
  }

  Input referenceInput() const {
    if (kind == ReferenceKind::kHover) return Input(S(9.81), S(0), S(0), S(0));
    const double w = speed_m_s / radius_m, acc = speed_m_s * w;
    return Input(S(std::sqrt(9.81 * 9.81 + acc * acc)), S(0), S(0), S(w));
  }

  Vec3<S> pointOfInterest() const {
    if (kind == ReferenceKind::kHover) return Vec3<S>(S(jump_m + 2.0), S(0), S(0));
    return Vec3<S>(S(0), S(0), S(0));  // the box pile at the centre
  }

  // References and points of interest of every node for the tick at t_s.
  void setReferences(Ocp& ocp, double t_s) const {
    const double dt = static_cast<double>(ocp.dt());
    PoiSet<S, 1> poi;
    poi.count = 1;
    poi.position_w[0] = pointOfInterest();
    poi.velocity_w[0].setZero();
    poi.weight[0] = S(1);
    for (int i = 0; i <= ocp.horizonNodes(); ++i) {
      NodeReference<S> r;
      r.x_ref = referenceState(t_s + i * dt);
      r.u_ref = referenceInput();
      (void)ocp.setReference(i, r);
      if (i < ocp.horizonNodes()) (void)ocp.setPoi(i, poi);
    }
  }

  // The sequence's start (pampc-timing's measured ticks, the adversarial set): references at
  // t = 0, the solver initialised at the reference input from initialState() and converged (50
  // SQP iterations at most), the first QP prepared. kOk, or the status that stopped it.
  template <class Solver>
  Status startConverged(const Ocp& ocp, Solver& sqp, State& x) const {
    x = initialState();
    Status s = sqp.initialise(ocp, x, referenceInput());
    if (s == Status::kOk) s = sqp.solveToConvergence(ocp, x, 50, S(1e-4));
    if (isUsable(s)) s = sqp.prepare(ocp);
    return s;
  }

  // The plant: the model integrated with 10 RK4 substeps over one tick.
  static void simulatePlant(const Ocp& ocp, State& x, const Input& u, S tick_s) {
    State xn;
    Rk4Integrator<Ocp>::simulate(ocp, x, u, tick_s, 10, xn);
    Vec4<S> q = xn.template segment<4>(sx::kQuat);
    if (quat::normalise(q)) xn.template segment<4>(sx::kQuat) = q;
    x = xn;
  }
};

}  // namespace timing
}  // namespace pampc
