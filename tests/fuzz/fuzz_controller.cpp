// Fuzz target: the board's controller (PampcController<float>, the board's scalar and size)
// fed arbitrary ticks: estimates, points of interest and tick times that are nominal, a little
// off, or any bit pattern (NaN, Inf, huge, negative time steps), and now and then a parameter
// change by name to any value.
// Contract, on every tick: no crash, no sanitizer report, and the command is finite and within
// the configured thrust and body-rate bounds; a refused parameter change leaves the set in
// force unchanged.
// The controller is static and keeps its state from one input to the next (it is hundreds of
// kB and initialising it costs a solve to convergence); an input is a short run of ticks.
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstring>

#include "firmware/control/pampc_controller.hpp"
#include "tests/fuzz/fuzz_check.hpp"

namespace {

using S = float;
using Controller = pampc::PampcController<S, pampc::kDefaultHorizonCapacity>;

Controller& controller() {
  static Controller c;
  return c;
}

class Bytes {
 public:
  Bytes(const std::uint8_t* data, std::size_t size) : data_(data), size_(size) {}
  bool empty() const { return at_ >= size_; }
  std::uint8_t byte() { return at_ < size_ ? data_[at_++] : 0; }
  S raw() {
    std::uint32_t bits = 0;
    for (int i = 0; i < 4; ++i) bits = (bits << 8) | byte();
    S v;
    std::memcpy(&v, &bits, sizeof v);
    return v;
  }
  // nominal, nominal + up to +-scale, or any bit pattern, as the next byte says
  S value(S nominal, S scale) {
    const std::uint8_t mode = byte();
    if (mode < 160) return nominal;
    if (mode < 250) return nominal + scale * (S(byte()) - S(127.5)) / S(127.5);
    return raw();
  }

 private:
  const std::uint8_t* data_;
  std::size_t size_;
  std::size_t at_ = 0;
};

// Keys whose extreme values once broke something, or could (weights, bounds, times).
const char* const kKeys[] = {"Q_pos_xy",        "Q_perception",   "Q_field_of_view",
                             "R_thrust",        "R_pitchroll",    "min_thrust",
                             "max_thrust",      "max_bodyrate_xy", "max_bodyrate_z",
                             "fx",              "fov_margin_px",  "dt_s",
                             "horizon_s",       "latency_compensation_s",
                             "estimate_stale_timeout_s", "disturbance_max_m_s2",
                             "terminal_state_scale",     "velocity_slack_weight",
                             "latency_mode",             "actuation_delay_s"};

S g_t_s = S(0);  // controller time, carried across inputs like the controller's state

pampc::StateEstimate<S> hoverEstimate(S t_s) {
  pampc::StateEstimate<S> e;
  e.stamp_s = t_s;
  e.x.setZero();
  e.x[2] = S(1);
  e.x[3] = S(1);  // quaternion w
  e.valid = true;
  return e;
}

void checkCommand(const pampc::RateCommand<S>& c, const pampc::ControllerParams<S>& p) {
  PAMPC_FUZZ_CHECK(std::isfinite(c.thrust_m_s2) && c.bodyrate_rad_s.allFinite() &&
                       c.angular_accel_rad_s2.allFinite(),
                   "command finite");
  const pampc::PampcBounds<S>& b = p.bounds;
  PAMPC_FUZZ_CHECK(c.thrust_m_s2 >= b.min_thrust && c.thrust_m_s2 <= b.max_thrust,
                   "thrust within its bounds");
  PAMPC_FUZZ_CHECK(std::fabs(c.bodyrate_rad_s[0]) <= b.max_bodyrate_xy &&
                       std::fabs(c.bodyrate_rad_s[1]) <= b.max_bodyrate_xy &&
                       std::fabs(c.bodyrate_rad_s[2]) <= b.max_bodyrate_z,
                   "body rates within their bounds");
}

void changeParameter(Controller& ctrl, Bytes& in) {
  const char* key = kKeys[in.byte() % (sizeof kKeys / sizeof kKeys[0])];
  double before = 0.0;
  (void)pampc::getParameter(ctrl.params(), key, &before);
  pampc::ControllerParams<S> p = ctrl.params();
  const double value = static_cast<double>(in.value(static_cast<S>(before), static_cast<S>(before)));
  if (pampc::setParameter(p, key, value) != pampc::Status::kOk) return;
  const char* why = nullptr;
  if (ctrl.configure(p, &why) != pampc::Status::kOk) {
    double after = 0.0;
    (void)pampc::getParameter(ctrl.params(), key, &after);
    PAMPC_FUZZ_CHECK(after == before, "a refused change leaves the set in force");
    PAMPC_FUZZ_CHECK(why != nullptr, "a refusal says why");
  }
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  Controller& ctrl = controller();
  Bytes in(data, size);
  if (!ctrl.isInitialised()) {
    const char* why = nullptr;
    if (ctrl.configure(pampc::ControllerParams<S>{}, &why) != pampc::Status::kOk) std::abort();
    ctrl.setHoverReference(pampc::Vec3<S>(0, 0, 1), 0, false);
    (void)ctrl.initialise(hoverEstimate(g_t_s));
  }
  for (int tick = 0; tick < 4 && !in.empty(); ++tick) {
    const std::uint8_t op = in.byte();
    if (op >= 240) {
      changeParameter(ctrl, in);
      continue;
    }
    if (op >= 230) ctrl.reportDeadlineOverrun();
    const S dt = in.value(S(0.01), S(0.05));
    g_t_s += dt;
    if (!std::isfinite(g_t_s) || std::fabs(g_t_s) > S(1e4)) g_t_s = S(0);
    const S t_now = in.value(g_t_s, S(0.5));

    pampc::StateEstimate<S> est = hoverEstimate(g_t_s);
    est.stamp_s = in.value(g_t_s, S(0.3));
    for (int i = 0; i < pampc::kNx; ++i) est.x[i] = in.value(est.x[i], i < 3 ? S(2) : S(0.5));
    est.valid = (in.byte() & 0x0F) != 0;

    pampc::PoiMeasurement<S> poi;
    poi.valid = (in.byte() & 0x07) != 0;
    poi.stamp_s = in.value(g_t_s, S(0.3));
    const S nominal_poi[3] = {S(1.5), S(0), S(0)};
    for (int i = 0; i < 3; ++i) poi.position_w[i] = in.value(nominal_poi[i], S(3));
    for (int i = 0; i < 3; ++i) poi.velocity_w[i] = in.value(S(0), S(2));

    const pampc::RateCommand<S> c = ctrl.feedback(est, poi, t_now);
    checkCommand(c, ctrl.params());
    (void)ctrl.prepare(t_now);
  }
  return 0;
}
