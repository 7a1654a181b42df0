// Real-time process setup (issue 15), one place for every program that uses it: ms-launch
// (launch key rt_priority), ms-scenario (the simulator's priority), ms::Module (a controller
// with rt_when: active; the memory recipe) and the tests.
#pragma once

#include <sys/types.h>

#include <string>
#include <vector>

namespace ms {

/// Schedules `pid` (0: the calling thread) under SCHED_FIFO at `priority` (1..99), or under
/// SCHED_OTHER for 0; SCHED_RESET_ON_FORK either way, so processes it starts run normally.
/// False (errno set) when the kernel refused: no root, CAP_SYS_NICE or rtprio limit.
bool setRealtimePriority(pid_t pid, int priority);

/// False when the environment has MS_LAUNCH_RT=0: every real-time priority of a run is off
/// (ms-launch's rt_priority, ms-scenario's simulator priority).
bool realtimePrioritiesEnabled();

/// The control CPUs (issue 15, tools/bench/README.md "Control CPU and the LCM floor"): in real time
/// the simulator (or a robot's drivers) and the processes of the control path share CPUs of their
/// own and the tools run on the others, so a tick's chain never waits for a wake-up across
/// CPUs. On this project's 2-vCPU machine such a wake-up took up to 3 ms when the other vCPU
/// was halted.
///
/// Parses a CPU list ("0", "0,2", "1-3"; ascending, no duplicates in the result). False and
/// *err on a malformed one.
bool parseCpuList(const std::string& text, std::vector<int>* cpus, std::string* err);
/// "0", "0,2", "1-3": the inverse of parseCpuList.
std::string formatCpuList(const std::vector<int>& cpus);
/// The CPUs the calling process may run on (sched_getaffinity), ascending.
std::vector<int> allowedCpus();
/// Restricts `pid` (0: the calling process) to `cpus`. False (errno set) when refused, e.g. a
/// CPU that is not online or not in the caller's cpuset.
bool setCpuAffinity(pid_t pid, const std::vector<int>& cpus);

/// The malloc half of the real-time memory recipe: memory the process frees stays in its
/// heap for the next tick instead of going back to the kernel (M_TRIM_THRESHOLD 256 MiB,
/// M_MMAP_THRESHOLD 64 MiB). With glibc's defaults a program that builds and drops
/// image-sized buffers every tick (ms-vision: cv::Mat per frame) took fresh pages each time,
/// a page fault per 4 KiB: a quarter of ms-vision's CPU in a lock-step cart run.
/// MS_KEEP_FREED_MEMORY=0 leaves glibc's defaults.
void keepFreedMemory();

}  // namespace ms
