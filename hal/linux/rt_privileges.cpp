#include "hal/linux/rt_privileges.hpp"

#include <errno.h>
#include <pthread.h>
#include <sched.h>
#include <sys/mman.h>

#include <cstdio>
#include <cstring>

namespace pampc {
namespace hal {
namespace rt {

void logLineToStderr(const char* line) {
  std::fprintf(stderr, "%s\n", line);
  std::fflush(stderr);
}

namespace {
void refused(LogLineFn log, const char* what, int err, const char* consequence) {
  char line[256];
  std::snprintf(line, sizeof line, "pampc-rt: %s refused (%s): %s", what, std::strerror(err),
                consequence);
  if (log != nullptr) log(line);
}
}  // namespace

RtGranted acquireRealTime(const RtRequest& request, LogLineFn log) {
  RtGranted granted;

  // Memory first: a page fault in the loop costs more than a missed priority.
  if (request.lock_memory) {
    if (mlockall(MCL_CURRENT | MCL_FUTURE) == 0) {
      granted.memory_locked = true;
    } else {
      refused(log, "mlockall(MCL_CURRENT|MCL_FUTURE)", errno,
              "running with pageable memory, page faults may delay ticks");
    }
  }

  if (request.cpu >= 0) {
    cpu_set_t set;
    CPU_ZERO(&set);
    CPU_SET(request.cpu, &set);
    const int err = pthread_setaffinity_np(pthread_self(), sizeof set, &set);
    if (err == 0) {
      granted.affinity = true;
    } else {
      char what[64];
      std::snprintf(what, sizeof what, "CPU affinity to CPU %d", request.cpu);
      refused(log, what, err, "running on any CPU, the scheduler may migrate the loop");
    }
  }

  if (request.fifo_priority > 0) {
    sched_param param{};
    param.sched_priority = request.fifo_priority;
    const int err = pthread_setschedparam(pthread_self(), SCHED_FIFO, &param);
    if (err == 0) {
      granted.fifo = true;
    } else {
      char what[64];
      std::snprintf(what, sizeof what, "SCHED_FIFO priority %d", request.fifo_priority);
      refused(log, what, err,
              "running with normal scheduling (SCHED_OTHER), deadlines may be missed under load");
    }
  }
  return granted;
}

}  // namespace rt
}  // namespace hal
}  // namespace pampc
