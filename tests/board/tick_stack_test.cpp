// Worst-case stack of one control tick of the board app (FlightApp<S> = PampcController +
// BodyRateController on the HAL), measured by stack painting (stack_paint.hpp). The ticks run on
// a thread whose stack is a painted buffer; the deepest touched byte below the thread's entry is
// the tick's stack use. Three phases, each measured on its own: the initialising tick (solve to
// convergence), steady hover-to-hover ticks (RTI feedback + prepare with perception on), and
// fallback + recovery ticks (NaN estimate, stale estimate -> hover hold, re-initialisation).
//
// Runs natively and cross-built under qemu-arm / qemu-aarch64: the armhf figure is the board's.
// Every measurement prints one line "board-stack: ..." that toolchain/board-report.sh collects.
// The budget (kTickStackBudgetBytes) is the documented limit of docs/board.md
// ("tick stack"): the loop thread's stack is the process main stack (8 MiB default, locked by
// mlockall), so 64 KiB leaves two orders of magnitude of margin while still catching a large
// array put on the stack by mistake.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <limits>
#include <memory>

#include "firmware/app/flight_app_types.hpp"
#include "firmware/model/quadrotor_dynamics.hpp"
#include "tests/app/fake_hal.hpp"
#include "tests/board/stack_paint.hpp"

namespace {

using namespace pampc;
using namespace pampc::test;

constexpr std::size_t kTickStackBudgetBytes = 64 * 1024;
constexpr std::size_t kPaintedStackBytes = 512 * 1024;  // far above the budget: overflow is visible

PaintedStack<kPaintedStackBytes> g_stack;  // static storage: 512 KiB off the main stack

// Ideal-rate plant (paper Eq. 3, small explicit Euler steps): the commands are followed exactly.
template <typename S>
struct Plant {
  Vec<S, kNx> x = Vec<S, kNx>::Zero();
  QuadrotorDynamics<S> f;
  Plant() {
    x[sx::kQuat] = S(1);
    x[sx::kPos + 2] = S(1);
  }
  void step(const RateCommand<S>& cmd, S dt_s) {
    Vec<S, kNu> u;
    u << cmd.thrust_m_s2, cmd.bodyrate_rad_s;
    const int n = 10;
    for (int i = 0; i < n; ++i) {
      Vec<S, kNx> xdot;
      f.evaluate(x, u, xdot);
      x += (dt_s / S(n)) * xdot;
      x.template segment<4>(sx::kQuat).normalize();
    }
  }
};

template <typename S>
struct Rig {
  FakeClock clock;
  FakeEstimates<S> est;
  FakePois<S> poi;
  FakeCommands<S> cmd;
  FakeLog<S> log;
  app::FlightApp<S> app;
  Plant<S> plant;
  int tick = 0;

  Rig() : app(app::FlightAppHal<S>{&clock, &est, &poi, &cmd, nullptr, nullptr, &log}) {
    const char* why = nullptr;
    EXPECT_EQ(app.configure(ControllerParams<S>(), &why), Status::kOk) << (why ? why : "");
    EXPECT_EQ(app.rateLoop().configure(VehicleParams<S>()), Status::kOk);
    // hover-to-hover: 1 m forward, 0.5 m up from the start, point of interest ahead on the ground
    EXPECT_EQ(app.setHoverReference(Vec3<S>(S(1), S(0), S(1.5)), S(0), false), Status::kOk);
    poi.next.valid = true;
    poi.next.position_w = Vec3<S>(S(4), S(0), S(0));
    poi.next.tracked_features = 30;
  }

  // One 10 ms period. fault: 0 none, 1 NaN position, 2 stale (estimate stamp frozen).
  void period(int fault = 0) {
    const S t = S(0.01) * static_cast<S>(tick);
    if (fault != 2) est.next.stamp_s = t;
    est.next.x = plant.x;
    est.next.valid = true;
    if (fault == 1) est.next.x[sx::kPos] = std::numeric_limits<S>::quiet_NaN();
    poi.next.stamp_s = t;
    app.controlTick(t);
    plant.step(cmd.last, S(0.01));
    ++tick;
  }
};

template <typename S>
const char* scalarName() {
  return sizeof(S) == 4 ? "float" : "double";
}

void print(const char* scalar, const char* phase, int ticks, const StackUse& u) {
  std::printf("board-stack: scalar=%s phase=%s ticks=%d high_water_bytes=%zu "
              "thread_total_bytes=%zu budget_bytes=%zu\n",
              scalar, phase, ticks, u.from_entry_bytes, u.total_bytes, kTickStackBudgetBytes);
  std::fflush(stdout);
}

// ---- the measurement itself can see stack use ----------------------------------------------

constexpr std::size_t kKnownBytes = 16 * 1024;

__attribute__((noinline)) void useKnownStack(void* sink) {
  volatile unsigned char block[kKnownBytes];
  for (std::size_t i = 0; i < kKnownBytes; i += 64) block[i] = static_cast<unsigned char>(i);
  block[kKnownBytes - 1] = 1;
  *static_cast<unsigned*>(sink) = block[0] + block[kKnownBytes - 1];
}

TEST(BoardTickStack, PaintingMeasuresAKnown16KiBStackArray) {
  unsigned sink = 0;
  const StackUse u = g_stack.run(&useKnownStack, &sink);
  ASSERT_TRUE(u.ok);
  EXPECT_FALSE(u.overflowed);
  EXPECT_GE(u.from_entry_bytes, kKnownBytes);
  EXPECT_LT(u.from_entry_bytes, kKnownBytes + 1024) << "frame overhead should be small";
  EXPECT_GE(u.total_bytes, u.from_entry_bytes);
}

// ---- the app's tick, per scalar type ----------------------------------------------------------

void expectWithinBudget(const char* scalar, const char* phase, int ticks, const StackUse& u) {
  print(scalar, phase, ticks, u);
  ASSERT_TRUE(u.ok) << "the painted thread did not run";
  EXPECT_FALSE(u.overflowed) << "the tick used the whole " << kPaintedStackBytes << " B stack";
  EXPECT_LT(u.from_entry_bytes, kTickStackBudgetBytes)
      << phase << ": tick stack high-water mark above the budget";
  // The solver's work is on this stack: a figure this small would mean nothing was measured.
  EXPECT_GT(u.from_entry_bytes, std::size_t(512));
}

// Runs `ticks` periods with `fault` on the painted stack.
template <typename S>
StackUse measure(Rig<S>& rig, int ticks, int fault) {
  struct Job {
    Rig<S>* rig;
    int ticks;
    int fault;
  } job{&rig, ticks, fault};
  return g_stack.run(
      [](void* p) {
        Job* j = static_cast<Job*>(p);
        for (int i = 0; i < j->ticks; ++i) j->rig->period(j->fault);
      },
      &job);
}

template <typename S>
void initialisingTick() {
  auto rig = std::make_unique<Rig<S>>();
  const StackUse u = measure(*rig, 1, 0);
  EXPECT_TRUE(rig->app.controllerInitialised());
  expectWithinBudget(scalarName<S>(), "init", 1, u);
}

template <typename S>
void steadyTicks() {
  auto rig = std::make_unique<Rig<S>>();
  rig->period(0);  // initialise on the main stack
  ASSERT_TRUE(rig->app.controllerInitialised());
  const int ticks = 300;
  const StackUse u = measure(*rig, ticks, 0);
  EXPECT_GE(rig->app.controller().counters().pampc_ticks, std::uint32_t(ticks))
      << "the ticks must be solver ticks";
  // and they flew: the vehicle climbed towards the reference (1, 0, 1.5) from (0, 0, 1)
  EXPECT_GT(rig->plant.x[sx::kPos + 2], S(1.1));
  expectWithinBudget(scalarName<S>(), "steady", ticks, u);
}

template <typename S>
void fallbackTicks() {
  auto rig = std::make_unique<Rig<S>>();
  for (int i = 0; i < 20; ++i) rig->period(0);
  ASSERT_TRUE(rig->app.controllerInitialised());
  struct Job {
    Rig<S>* rig;
  } job{rig.get()};
  const StackUse u = g_stack.run(
      [](void* p) {
        Rig<S>* r = static_cast<Job*>(p)->rig;
        for (int i = 0; i < 5; ++i) r->period(1);   // NaN estimate
        for (int i = 0; i < 40; ++i) r->period(2);  // stale 0.4 s: shifted solution, hover hold
        for (int i = 0; i < 20; ++i) r->period(0);  // recovery: re-initialisation, solver ticks
      },
      &job);
  const auto& c = rig->app.controller().counters();
  EXPECT_GT(c.estimate_non_finite, 0u);
  EXPECT_GT(c.estimate_stale, 0u);
  EXPECT_GT(c.hover_hold_ticks, 0u);
  expectWithinBudget(scalarName<S>(), "fallback", 65, u);
}

TEST(BoardTickStack, InitialisingTickStaysBelowBudgetInFloat) { initialisingTick<float>(); }
TEST(BoardTickStack, InitialisingTickStaysBelowBudgetInDouble) { initialisingTick<double>(); }
TEST(BoardTickStack, SteadyHoverToHoverTicksStayBelowBudgetInFloat) { steadyTicks<float>(); }
TEST(BoardTickStack, SteadyHoverToHoverTicksStayBelowBudgetInDouble) { steadyTicks<double>(); }
TEST(BoardTickStack, FallbackAndRecoveryTicksStayBelowBudgetInFloat) { fallbackTicks<float>(); }
TEST(BoardTickStack, FallbackAndRecoveryTicksStayBelowBudgetInDouble) { fallbackTicks<double>(); }

}  // namespace
