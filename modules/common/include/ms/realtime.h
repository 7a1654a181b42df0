// Real-time process setup (issue 15), one place for every program that uses it: ms-launch
// (launch key rt_priority), ms-scenario (the simulator's priority), ms::Module (a controller
// with rt_when: active; the memory recipe) and the tests.
#pragma once

#include <sys/types.h>

namespace ms {

/// Schedules `pid` (0: the calling thread) under SCHED_FIFO at `priority` (1..99), or under
/// SCHED_OTHER for 0; SCHED_RESET_ON_FORK either way, so processes it starts run normally.
/// False (errno set) when the kernel refused: no root, CAP_SYS_NICE or rtprio limit.
bool setRealtimePriority(pid_t pid, int priority);

/// False when the environment has MS_LAUNCH_RT=0: every real-time priority of a run is off
/// (ms-launch's rt_priority, ms-scenario's simulator priority).
bool realtimePrioritiesEnabled();

/// The malloc half of the real-time memory recipe: memory the process frees stays in its
/// heap for the next tick instead of going back to the kernel (M_TRIM_THRESHOLD 256 MiB,
/// M_MMAP_THRESHOLD 64 MiB). With glibc's defaults a program that builds and drops
/// image-sized buffers every tick (ms-vision: cv::Mat per frame) took fresh pages each time,
/// a page fault per 4 KiB: a quarter of ms-vision's CPU in a lock-step cart run.
/// MS_KEEP_FREED_MEMORY=0 leaves glibc's defaults.
void keepFreedMemory();

}  // namespace ms
