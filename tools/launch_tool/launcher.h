// The ms-launch run loop: starts the processes of a LaunchSpec in dependency order,
// restarts them by policy with exponential backoff, captures their output, publishes
// PROCMAN_STATUS and stops everything (signal, grace, SIGKILL) on request.
#pragma once

#include <sys/types.h>

#include <chrono>
#include <cstdio>
#include <memory>
#include <string>
#include <vector>

#include "launch_file.h"

namespace lcm {
class LCM;
}
namespace ms {
class Bus;
}

namespace ms::launch {

struct RunOptions {
  std::string lcm_url;  // passed to every child as LCM_DEFAULT_URL
  std::string log_dir;  // per-process logs <log_dir>/<name>.log
  bool echo = true;     // child output prefixed with its name on stdout
  double status_period_s = 1.0;
  bool rt = true;  // apply rt_priority (false: --no-rt, MS_LAUNCH_RT=0)
  // --control-cpus: the CPUs of every process with an rt_priority (rt_when: active too),
  // when rt is on; empty: no affinity is set (ms/realtime.h "control CPUs").
  std::vector<int> control_cpus;
};

class Launcher {
 public:
  Launcher(LaunchSpec spec, RunOptions opt);
  ~Launcher();
  /// Runs until every process has ended, a required process exited, or SIGINT/SIGTERM.
  /// Returns the launch's exit code: the required process's code, 0 after a requested
  /// stop or when every process exited 0, 1 when a process failed or LCM is unusable.
  int run();

 private:
  using Clock = std::chrono::steady_clock;
  enum class State { Pending, Running, Backoff, Exited, Failed, Stopped };
  struct Proc {
    ProcessSpec spec;
    State state = State::Pending;
    pid_t pid = 0;
    pid_t last_pid = 0;
    int out_fd = -1;
    std::string partial;  // incomplete output line
    int restarts = 0;
    int exit_code = 0;
    bool ever_ran = false;
    bool stop_sent = false;
    Clock::time_point kill_at{}, next_start{}, ready_since{};
    bool ready_seen = false;
    bool channel_seen = false;
    bool rt_warned = false;   // said once that rt_priority could not be applied
    bool cpu_warned = false;  // said once that --control-cpus could not be applied
    FILE* log = nullptr;
    double last_cpu_s = 0;
    Clock::time_point last_cpu_t{};
  };
  static const char* stateName(State s);
  void say(const char* fmt, ...) __attribute__((format(printf, 2, 3)));
  void applyPriority(Proc& p);
  bool depsSatisfied(Proc& p, std::string* failed_dep);
  void startProcess(Proc& p);
  void onExit(Proc& p, int wait_status);
  void beginStop(const std::string& why);
  void reap();
  void readOutput(Proc& p, bool final_drain);
  void emitLine(Proc& p, const std::string& line);
  void publishStatus();
  bool anyActive() const;

  LaunchSpec spec_;
  RunOptions opt_;
  std::vector<Proc> procs_;
  std::unique_ptr<ms::Bus> lcm_;  // placed channels (ms/bus.h)
  // The LCM instances of the ports where after_channel channels live (polled with the
  // children's output).
  std::vector<lcm::LCM*> watched_;
  FILE* launcher_log_ = nullptr;
  bool stopping_ = false;
  bool have_exit_code_ = false;
  int exit_code_ = 0;
  Clock::time_point next_status_{};
};

}  // namespace ms::launch
