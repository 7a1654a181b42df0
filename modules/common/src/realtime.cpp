#include "ms/realtime.h"

#include <malloc.h>
#include <sched.h>

#include "ms/cli.h"

namespace ms {

bool setRealtimePriority(pid_t pid, int priority) {
  sched_param sp{};
  sp.sched_priority = priority > 0 ? priority : 0;
  return sched_setscheduler(pid, (priority > 0 ? SCHED_FIFO : SCHED_OTHER) | SCHED_RESET_ON_FORK,
                            &sp) == 0;
}

bool realtimePrioritiesEnabled() {
  return envSwitchOn("MS_LAUNCH_RT");
}

void keepFreedMemory() {
  if (!envSwitchOn("MS_KEEP_FREED_MEMORY")) return;
  mallopt(M_TRIM_THRESHOLD, 256 << 20);
  mallopt(M_MMAP_THRESHOLD, 64 << 20);
}

}  // namespace ms
