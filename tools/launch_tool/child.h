// Child processes for the motionstack tools: each in its own process group, killed by the
// kernel if its parent dies (PR_SET_PDEATHSIG), with exec failures reported to the parent.
#pragma once

#include <sys/types.h>

#include <map>
#include <string>
#include <vector>

namespace ms::launch {

struct SpawnOptions {
  std::string exe;  // absolute path
  std::vector<std::string> args;
  std::map<std::string, std::string> env;  // added to (or replacing in) this environment
  std::string cwd;                         // "" = inherit
  std::string output_file;      // stdout+stderr to this file (appended); "" = see pipe_output
  bool pipe_output = false;     // stdout+stderr to a pipe whose read end is returned
  bool inherit_output = false;  // keep this process's stdout/stderr
};

/// Starts a child. Returns its pid (> 0), or -1 with *err set (exec failure included: the
/// error comes back through a close-on-exec pipe). *out_fd gets the pipe's read end.
pid_t spawnChild(const SpawnOptions& o, int* out_fd, std::string* err);

/// Sends `sig` to the child's process group (and to the child itself).
void signalGroup(pid_t pid, int sig);

/// Exit code convention of the tools: the exit status, or 128 + signal number.
int exitCodeOf(int wait_status);

struct ProcStats {
  bool ok = false;
  double cpu_s = 0;  // user + system CPU seconds so far
  long rss = 0;      // bytes
};
/// From /proc/PID/stat and /proc/PID/statm.
ProcStats readProcStats(pid_t pid);

}  // namespace ms::launch
