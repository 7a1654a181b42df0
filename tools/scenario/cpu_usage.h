// CPU time of a run's processes, by group (issue 14's benchmark: how a campaign's time splits
// between the robots' own processes, the simulator and everything else). Measured with the
// kernel's accounting, not wall clocks: /proc/PID/stat of a child that has exited but is not
// yet reaped (its own CPU, and that of the children it waited for: ms-launch's are the
// robots' module processes), then wait4's rusage (the child and all its waited-for
// descendants).
#pragma once

#include <sys/resource.h>
#include <sys/types.h>

#include <map>
#include <nlohmann/json.hpp>
#include <string>

namespace ms::tools {

struct ProcCpu {
  bool ok = false;
  double self_s = 0;      // utime + stime of the process (all its threads)
  double children_s = 0;  // cutime + cstime: its children that it waited for
};
/// /proc/PID/stat (clock ticks, so at most 1/CLK_TCK s low per field). Works on a running
/// process and on an exited one until it is reaped (waitid(..., WNOWAIT)).
ProcCpu readProcCpu(pid_t pid);

/// User + system seconds of an rusage.
double cpuSeconds(const struct rusage& ru);
/// getrusage(who) as seconds (RUSAGE_SELF, RUSAGE_CHILDREN).
double cpuSecondsOf(int who);

/// The groups of one ms-scenario run, CPU seconds.
struct RunCpu {
  double robots = 0;     // the robots' module processes (children of ms-launch)
  double simulator = 0;  // ms-sim
  double launcher = 0;   // ms-launch itself (process supervision, the modules' log lines)
  double logger = 0;     // ms-logger
  double runner = 0;     // ms-scenario while it starts, watches and stops the run
  double metrics = 0;    // ms-scenario reading the log and computing the metrics
  double report = 0;     // ms-report (plots; 0 with --no-plots)
  // ms-scenario and every descendant it waited for (getrusage SELF + CHILDREN) when the
  // groups were taken: >= the sum of the groups (what no group holds: a child that could not
  // be read, a module process reaped by no one).
  double total = 0;
  // Informational: each module's own CPU read just before the stop, by launch process
  // name (summed over robots). Not part of the groups' sums.
  std::map<std::string, double> by_process;

  double other() const { return launcher + logger + runner + metrics + report; }
  double sumOfGroups() const { return robots + simulator + other(); }
  /// {"robots_s", "simulator_s", "launcher_s", "logger_s", "runner_s", "metrics_s",
  /// "report_s", "other_s", "total_s", "robots_share", "by_process_s"}.
  nlohmann::json toJson() const;
};

}  // namespace ms::tools
