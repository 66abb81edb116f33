#include "hal/linux/stop_signal.hpp"

#include <signal.h>

#include <atomic>

namespace pampc {
namespace hal {
namespace rt {

namespace {
std::atomic<RealTimeLoop*> g_loop{nullptr};

extern "C" void onStopSignal(int) {
  RealTimeLoop* loop = g_loop.load(std::memory_order_relaxed);
  if (loop != nullptr) loop->requestStop();
}
}  // namespace

bool installStopSignals(RealTimeLoop* loop) {
  g_loop.store(loop, std::memory_order_relaxed);
  struct sigaction sa {};
  sa.sa_handler = onStopSignal;
  sigemptyset(&sa.sa_mask);
  sa.sa_flags = 0;  // no SA_RESTART: the sleep returns EINTR at once
  return sigaction(SIGINT, &sa, nullptr) == 0 && sigaction(SIGTERM, &sa, nullptr) == 0;
}

void removeStopSignals() {
  struct sigaction sa {};
  sa.sa_handler = SIG_DFL;
  sigemptyset(&sa.sa_mask);
  (void)sigaction(SIGINT, &sa, nullptr);
  (void)sigaction(SIGTERM, &sa, nullptr);
  g_loop.store(nullptr, std::memory_order_relaxed);
}

}  // namespace rt
}  // namespace hal
}  // namespace pampc
