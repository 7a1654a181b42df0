// Fields of /proc/PID/stat (proc(5)), for the tools that account for their children's CPU.
#pragma once

#include <sys/types.h>

#include <vector>

namespace ms {

/// Fields `first`..`last` of /proc/PID/stat, numbered as in proc(5) (14 utime, 15 stime,
/// 16 cutime, 17 cstime; first >= 3: field 2, the command, is skipped whatever it holds).
/// Empty when the process is gone or the line is shorter.
std::vector<long long> procStatFields(pid_t pid, int first, int last);

}  // namespace ms
