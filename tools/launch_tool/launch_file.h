// Launch files of ms-launch (docs/CONTRACTS.md "Launch files"): parsing, ${var}
// substitution, validation and command resolution. Pure: no processes are started here.
#pragma once

#include <map>
#include <stdexcept>
#include <string>
#include <vector>

namespace ms::launch {

class LaunchError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

enum class RestartPolicy { Never, OnFailure, Always };

struct ProcessSpec {
  std::string name;
  std::string command;  // as written (after substitution)
  std::string exe;      // resolved absolute path
  std::vector<std::string> args;
  std::map<std::string, std::string> env;
  std::string cwd;
  std::string group;
  std::vector<std::string> after;  // names that must be running first
  std::string after_channel;       // start once this channel has been seen on LCM
  double delay_s = 0.0;            // extra delay once the start condition holds
  RestartPolicy restart = RestartPolicy::Never;
  int max_retries = 3;
  double backoff_s = 0.5;       // first restart delay; doubles each retry
  double max_backoff_s = 30.0;  // cap of the doubling
  bool required = false;
  int stop_signal = 15;  // SIGTERM
  double grace_s = 3.0;
  bool status = true;           // publishes <robot>.NODE_STATUS (used by ms-scenario to wait)
  int rt_priority = 0;          // > 0: run under SCHED_FIFO at this priority (1..99); 0: normal
  bool rt_when_active = false;  // rt_when: active: a controller takes it only while active
  int line = 0;                 // line in the launch file (messages)
};

struct LaunchSpec {
  std::string name;
  std::string file;
  std::map<std::string, std::string> vars;  // after --set overrides and built-ins
  std::vector<ProcessSpec> processes;
};

struct LoadOptions {
  std::map<std::string, std::string> set;  // --set KEY=VALUE
  std::string bin_dir;                     // where bare command names resolve first
  std::vector<std::string> only;           // --only GROUP|NAME (empty = all)
  std::string lcm_url;                     // exposed as ${lcm_url}
  std::string log_dir;                     // exposed as ${log_dir}
  bool resolve = true;                     // check that executables exist
};

/// Replaces ${name} by vars[name] ($$ is a literal $). Throws LaunchError naming `where`
/// and the variable when it is undefined or the syntax is broken.
std::string substitute(const std::string& text, const std::map<std::string, std::string>& vars,
                       const std::string& where);

/// Resolves a command: a path with '/' as is (relative to the current directory), a bare
/// name in bin_dir first, then in $PATH. Returns "" when not found or not executable.
std::string resolveCommand(const std::string& command, const std::string& bin_dir);

/// Signal number from "SIGTERM" / "TERM" / "15"; -1 when unknown.
int signalFromName(const std::string& s);

/// Loads, substitutes, validates and resolves a launch file. Everything that is wrong
/// throws LaunchError with "FILE:LINE: ..." naming the process and the problem.
LaunchSpec loadLaunchFile(const std::string& file, const LoadOptions& opt);

/// Directory of the running executable (/proc/self/exe).
std::string selfDir();
/// The motionstack data directory (robots/, launch/, scenarios/, driver params): PREFIX/
/// share/motionstack when the running executable is an installed one (PREFIX/bin/ms-*),
/// else the source tree it was built from. Launch files see it as ${share_dir} and
/// ${source_dir} (the same value), so a stack file works from the tree and from a prefix.
std::string dataDir();

}  // namespace ms::launch
