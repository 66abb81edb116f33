// Real-time privileges of the calling thread / process: SCHED_FIFO priority, CPU affinity,
// mlockall(MCL_CURRENT | MCL_FUTURE). Each is requested only if asked for; each refusal writes
// ONE log line that says what was refused, why (errno text) and how the loop degrades, and the
// caller carries on without it.
#pragma once

namespace pampc {
namespace hal {
namespace rt {

struct RtRequest {
  int fifo_priority = 0;     // 1..99 asks for SCHED_FIFO on the calling thread; 0: do not ask
  int cpu = -1;              // >= 0 pins the calling thread to that CPU; -1: do not ask
  bool lock_memory = false;  // mlockall(MCL_CURRENT | MCL_FUTURE) for the whole process
};

struct RtGranted {
  bool fifo = false;
  bool affinity = false;
  bool memory_locked = false;
};

// Receives one complete line (without the newline). Must not throw.
using LogLineFn = void (*)(const char* line);
void logLineToStderr(const char* line);

RtGranted acquireRealTime(const RtRequest& request, LogLineFn log = logLineToStderr);

}  // namespace rt
}  // namespace hal
}  // namespace pampc
