// ms-launch: the motionstack process script (docs/CONTRACTS.md "Launch files",
// docs/launch-files.md).
#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <ctime>
#include <filesystem>

#include "launch_file.h"
#include "launcher.h"
#include "ms/cli.h"
#include "ms/lcm_url.h"
#include "ms/realtime.h"

int main(int argc, char** argv) {
  std::string file, log_dir;
  std::vector<std::string> only, sets;
  bool isolated = false, quiet = false;
  ms::Cli cli("ms-launch",
              "Starts the processes of a launch file (YAML) in dependency order, restarts them\n"
              "by policy, logs their output and publishes PROCMAN_STATUS at 1 Hz.\n"
              "SIGINT/SIGTERM stop everything (stop signal, grace period, then SIGKILL).");
  cli.omit({"--robot", "--params"});  // not used: not offered
  cli.positional("LAUNCH.yaml", "launch file", &file);
  cli.multi("--only", "GROUP|NAME", "start only these processes or groups (repeatable)", &only);
  cli.multi("--set", "KEY=VALUE", "override a launch-file variable (repeatable)", &sets);
  cli.flag("--isolated", "use a private LCM URL (ms::isolatedUrl) for every child", &isolated);
  cli.option("--log-dir", "DIR", "per-process logs (default /tmp/ms-launch/NAME-TIME-PID)",
             &log_dir);
  cli.flag("--quiet", "do not echo child output on the console (log files only)", &quiet);
  bool no_rt = false;
  cli.flag("--no-rt",
           "ignore rt_priority: every process with normal scheduling (also MS_LAUNCH_RT=0)",
           &no_rt);
  std::string control_cpus;
  cli.option("--control-cpus", "LIST",
             "run every process with an rt_priority on these CPUs (e.g. 0; ms-scenario passes it\n"
             "in real time: docs/launch-files.md)",
             &control_cpus);
  bool print = false;
  cli.flag("--print", "print the resolved processes (executable, arguments) and exit", &print);
  cli.parse(argc, argv);

  std::vector<int> cpus;
  std::string cpu_err;
  if (!control_cpus.empty() && !ms::parseCpuList(control_cpus, &cpus, &cpu_err)) {
    std::fprintf(stderr, "ms-launch: --control-cpus: %s\n%s", cpu_err.c_str(), cli.usage().c_str());
    return 2;
  }
  ms::launch::LoadOptions lo;
  for (const auto& s : sets) {
    const auto eq = s.find('=');
    if (eq == std::string::npos || eq == 0) {
      std::fprintf(stderr, "ms-launch: --set expects KEY=VALUE, got '%s'\n", s.c_str());
      return 2;
    }
    lo.set[s.substr(0, eq)] = s.substr(eq + 1);
  }
  lo.only = only;
  lo.bin_dir = ms::launch::selfDir();
  lo.lcm_url = ms::withRecvBuf(isolated ? ms::isolatedUrl() : cli.lcm_url);
  if (log_dir.empty()) {
    char stamp[32];
    const std::time_t t = std::time(nullptr);
    std::strftime(stamp, sizeof stamp, "%Y%m%d-%H%M%S", std::localtime(&t));
    log_dir = "/tmp/ms-launch/" + std::filesystem::path(file).stem().string() + "-" + stamp + "-" +
              std::to_string(getpid());
  }
  lo.log_dir = std::filesystem::absolute(log_dir).string();
  ms::launch::LaunchSpec spec;
  try {
    spec = ms::launch::loadLaunchFile(file, lo);
  } catch (const ms::launch::LaunchError& e) {
    std::fprintf(stderr, "ms-launch: error: %s\nms-launch: nothing started\n", e.what());
    return 2;
  }
  if (print) {
    for (const auto& p : spec.processes) {
      std::printf("%s: %s", p.name.c_str(), p.exe.c_str());
      for (const auto& a : p.args) std::printf(" %s", a.c_str());
      std::printf("\n");
    }
    return 0;
  }
  ms::launch::RunOptions ro;
  ro.lcm_url = lo.lcm_url;
  ro.log_dir = lo.log_dir;
  ro.echo = !quiet;
  ro.rt = !no_rt && ms::realtimePrioritiesEnabled();
  ro.control_cpus = cpus;
  ms::launch::Launcher launcher(spec, ro);
  return launcher.run();
}
