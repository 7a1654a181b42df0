// ms-campaign FAMILY --n N --seed S --out DIR: generates N seeded worlds of a family, writes
// each as a scenario file (DIR/worlds/NAME.yaml), runs them through ms-scenario (lock-step,
// up to --jobs at a time), and writes DIR/summary.json, DIR/summary.md, DIR/summary.png.
#include <fcntl.h>
#include <signal.h>
#include <sys/resource.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cmath>
#include <csignal>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <lcm/lcm-cpp.hpp>
#include <map>
#include <thread>

#include "campaign.h"
#include "cpu_usage.h"
#include "generators.h"
#include "launch_file.h"
#include "log_data.h"
#include "motionstack/controller_cmd_t.hpp"
#include "ms/cli.h"

namespace fs = std::filesystem;
using namespace ms::campaign;

namespace {

volatile std::sig_atomic_t g_stop = 0;
void onSignal(int) {
  g_stop = 1;
}

pid_t spawn(const std::string& exe, const std::vector<std::string>& args,
            const std::string& log_file) {
  const pid_t pid = fork();
  if (pid != 0) return pid;
  setpgid(0, 0);
  const int fd = open(log_file.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
  if (fd >= 0) {
    dup2(fd, 1);
    dup2(fd, 2);
    close(fd);
  }
  std::vector<char*> argv;
  argv.push_back(const_cast<char*>(exe.c_str()));
  for (const auto& a : args) argv.push_back(const_cast<char*>(a.c_str()));
  argv.push_back(nullptr);
  execv(exe.c_str(), argv.data());
  std::perror("ms-campaign: exec");
  _exit(127);
}

// Ground-truth path of the robot and the ball (every 5th tick), and for the cart the last
// visual error the visual servo reported.
void readRun(RunResult& r, const std::string& log, const std::string& robot) {
  try {
    const ms::tools::LogData d = ms::tools::readLog(log);
    auto take = [](const std::vector<ms::tools::BodySample>& v, std::vector<PathPoint>& out) {
      for (std::size_t i = 0; i < v.size(); i += 5) out.push_back({v[i].x, v[i].y});
      if (!v.empty()) out.push_back({v.back().x, v.back().y});
    };
    if (auto it = d.bodies.find(robot); it != d.bodies.end()) take(it->second, r.path);
    for (const auto& b : d.bodiesOfKind("ball")) take(d.bodies.at(b), r.ball);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "ms-campaign: %s: %s\n", log.c_str(), e.what());
  }
  if (r.world.family != "cart") return;
  lcm::LogFile f(log, "r");
  if (!f.good()) return;
  const std::string ch = robot + ".CMD_VISUAL_SERVO";
  for (const lcm::LogEvent* ev = f.readNextEvent(); ev; ev = f.readNextEvent()) {
    if (ev->channel != ch) continue;
    motionstack::controller_cmd_t c;
    try {
      if (c.decode(ev->data, 0, ev->datalen) < 0) continue;
    } catch (...) {
      continue;
    }
    for (std::size_t i = 0; i < c.diag_names.size() && i < c.diag_values.size(); ++i)
      if (c.diag_names[i] == "rms_px" && std::isfinite(c.diag_values[i]))
        r.final_rms_px = c.diag_values[i];
  }
}

std::string robotOf(const World& w) {
  return w.family == "diffdrive" ? "dd1" : w.family == "cart" ? "cart1" : "omni1";
}

}  // namespace

int main(int argc, char** argv) {
  std::string family, out_dir, rules_s = "project", sensing_s = "ideal",
                               scenario_cmd = "ms-scenario";
  int n = 50, seed = 1, jobs = 0, only = -1;
  bool keep_logs = false, generate_only = false;
  ms::Cli cli(
      "ms-campaign",
      "Generates N seeded worlds of FAMILY (intercept, u_trap, moving, diffdrive, cart, dribble),\n"
      "writes each as a scenario file in OUT/worlds/, runs them through ms-scenario\n"
      "(lock-step) and writes OUT/summary.json, summary.md and summary.png.\n"
      "Exit 0 when every world was generated and run (whatever the pass rate), 1 when\n"
      "a world could not be generated or run, 2 bad usage, 130 interrupted.");
  cli.omit({"--lcm-url", "--robot", "--params"});  // not used: not offered
  cli.positional("FAMILY", "world family", &family);
  cli.option("--n", "N", "number of worlds (50)", &n);
  cli.option("--seed", "S", "campaign seed (1)", &seed);
  cli.option("--out", "DIR", "output directory (required)", &out_dir);
  cli.option("--jobs", "J", "worlds run at a time (default: the number of cores)", &jobs);
  cli.option("--rules", "R", "project (default) | paper: the seed papers' rules", &rules_s);
  cli.option("--sensing", "P",
             "ideal (default: 360 beams, 3 mm) | optical (60 beams, 3 cm, 5 % dropouts)",
             &sensing_s);
  cli.option("--only", "I", "run only world I (reproduce one run)", &only);
  cli.flag("--keep-logs", "keep every run's log.lcm (default: failed runs', up to 2 GB)",
           &keep_logs);
  cli.flag("--generate-only", "write the scenario files, run nothing", &generate_only);
  cli.option("--scenario-exe", "EXE", "scenario runner (default ms-scenario)", &scenario_cmd);
  cli.parse(argc, argv);
  auto usage = [&](const std::string& m) {
    std::fprintf(stderr, "ms-campaign: %s\n%s", m.c_str(), cli.usage().c_str());
    return 2;
  };
  if (out_dir.empty()) return usage("--out DIR is required");
  if (n < 1 || n > 10000) return usage("--n must be 1..10000");
  if (seed < 0) return usage("--seed must be >= 0");
  if (rules_s != "project" && rules_s != "paper") return usage("--rules must be project or paper");
  if (sensing_s != "ideal" && sensing_s != "optical")
    return usage("--sensing must be ideal or optical");
  if (std::find(families().begin(), families().end(), family) == families().end())
    return usage("unknown family '" + family + "'");
  if (only >= n) return usage("--only must be < --n");
  if (jobs <= 0) jobs = std::max(1u, std::thread::hardware_concurrency());
  const Rules rules = rules_s == "paper" ? Rules::Paper : Rules::Project;
  const Sensing sensing = sensing_s == "optical" ? Sensing::Optical : Sensing::Ideal;
  if (sensing == Sensing::Optical && family != "intercept" && family != "u_trap" &&
      family != "moving" && family != "dribble")
    return usage("--sensing optical is an omni3 scan profile (intercept, u_trap, moving, dribble)");

  const std::string bin_dir = ms::launch::selfDir();
  const std::string scen_exe = ms::launch::resolveCommand(scenario_cmd, bin_dir);
  if (scen_exe.empty() && !generate_only) {
    std::fprintf(stderr, "ms-campaign: error: '%s' not found\n", scenario_cmd.c_str());
    return 2;
  }
  std::error_code ec;
  fs::create_directories(out_dir + "/worlds", ec);
  fs::create_directories(out_dir + "/runs", ec);
  if (ec) {
    std::fprintf(stderr, "ms-campaign: error: cannot create %s: %s\n", out_dir.c_str(),
                 ec.message().c_str());
    return 1;
  }
  const std::string out_abs = fs::absolute(out_dir).lexically_normal().string();

  // --- generate -----------------------------------------------------------------------
  std::vector<RunResult> runs;
  std::vector<std::string> skipped;
  for (int i = 0; i < n; ++i) {
    if (only >= 0 && i != only) continue;
    GenResult g = generate(family, static_cast<uint32_t>(seed), i, rules, sensing);
    if (!g.world) {
      std::fprintf(stderr, "ms-campaign: world %d: %s\n", i, g.error.c_str());
      skipped.push_back("world " + std::to_string(i) + ": " + g.error);
      continue;
    }
    RunResult r;
    r.world = *g.world;
    if (rules == Rules::Paper) r.world.name += "_paper";
    if (sensing == Sensing::Optical) r.world.name += "_optical";
    r.scenario_file = out_abs + "/worlds/" + r.world.name + ".yaml";
    r.out_dir = out_abs + "/runs/" + r.world.name;
    std::ofstream(r.scenario_file) << toYaml(r.world, MS_SOURCE_DIR);
    r.command = scen_exe + " " + r.scenario_file + " --out " + r.out_dir;
    runs.push_back(std::move(r));
  }
  std::printf("ms-campaign: %s: %zu worlds in %s/worlds (%zu not generated)\n", family.c_str(),
              runs.size(), out_abs.c_str(), skipped.size());
  if (generate_only) return skipped.empty() ? 0 : 1;

  // --- run ------------------------------------------------------------------------------
  struct sigaction sa {};
  sa.sa_handler = onSignal;  // no SA_RESTART: waitpid returns EINTR
  sigaction(SIGINT, &sa, nullptr);
  sigaction(SIGTERM, &sa, nullptr);
  const auto t0 = std::chrono::steady_clock::now();
  std::map<pid_t, std::size_t> running;
  std::map<pid_t, std::chrono::steady_clock::time_point> started;
  constexpr std::uintmax_t kMaxKeptLogBytes = 2ull << 30;
  std::uintmax_t kept_log_bytes = 0;
  std::size_t next = 0, done = 0;
  bool interrupted = false;
  while (done < runs.size()) {
    while (!g_stop && running.size() < static_cast<std::size_t>(jobs) && next < runs.size()) {
      RunResult& r = runs[next];
      fs::create_directories(r.out_dir, ec);
      const pid_t pid = spawn(scen_exe,
                              {r.scenario_file, "--out", r.out_dir, "--no-plots", "--trajectory",
                               r.out_dir + "/trajectory.json"},
                              r.out_dir + ".log");
      if (pid < 0) {
        r.exit_code = -1;
        ++done;
      } else {
        running[pid] = next;
        started[pid] = std::chrono::steady_clock::now();
      }
      ++next;
    }
    if (running.empty()) break;
    int status = 0;
    struct rusage ru {};
    const pid_t pid = wait4(-1, &status, 0, &ru);
    if (pid < 0) {
      if (errno == EINTR) {
        if (g_stop && !interrupted) {
          interrupted = true;
          for (const auto& [p, i] : running) kill(-p, SIGINT);
        }
        continue;
      }
      break;
    }
    const auto it = running.find(pid);
    if (it == running.end()) continue;
    RunResult& r = runs[it->second];
    running.erase(it);
    ++done;
    const auto t_reaped = std::chrono::steady_clock::now();
    const double cpu0 = ms::tools::cpuSecondsOf(RUSAGE_SELF);
    r.wall_s = std::chrono::duration<double>(t_reaped - started[pid]).count();
    r.tree_cpu_s = ms::tools::cpuSeconds(ru);
    r.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
    std::ifstream rep(r.out_dir + "/report.json");
    if (rep) {
      try {
        r.report = nlohmann::json::parse(rep);
      } catch (const std::exception& e) {
        std::fprintf(stderr, "ms-campaign: %s/report.json: %s\n", r.out_dir.c_str(), e.what());
      }
    }
    const std::string log = r.out_dir + "/log.lcm";
    if (!readTrajectoryFile(r, r.out_dir + "/trajectory.json", robotOf(r.world)) && fs::exists(log))
      readRun(r, log, robotOf(r.world));
    judge(r);
    r.post_cpu_s = ms::tools::cpuSecondsOf(RUSAGE_SELF) - cpu0;
    r.post_wall_s =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - t_reaped).count();
    // Logs: every one with --keep-logs; else the failed runs' while they total <= 2 GB (a
    // cart log with its images is ~380 MB: 50 failed cart runs filled the disk once).
    if (!keep_logs && fs::exists(log)) {
      const auto size = fs::file_size(log, ec);
      if (r.pass || ec || kept_log_bytes + size > kMaxKeptLogBytes)
        fs::remove(log, ec);
      else
        kept_log_bytes += size;
    }
    std::printf("ms-campaign: [%zu/%zu] %s %s%s%s\n", done, runs.size(), r.world.name.c_str(),
                r.pass ? "pass" : "FAIL", r.pass ? "" : ": ", r.reason.c_str());
    std::fflush(stdout);
  }
  if (interrupted || g_stop) {
    std::fprintf(stderr, "ms-campaign: interrupted\n");
    return 130;
  }
  const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();

  // --- summary --------------------------------------------------------------------------
  nlohmann::json s = summarize(family, static_cast<uint32_t>(seed), rules_s, sensing_s, runs,
                               skipped, wall, ms::tools::cpuSecondsOf(RUSAGE_SELF));
  s["jobs"] = jobs;
  std::ofstream(out_abs + "/summary.json") << s.dump(2) << "\n";
  std::ofstream(out_abs + "/summary.md") << markdown(s);
  if (!plotSummary(out_abs + "/summary.png", s, runs))
    std::fprintf(stderr, "ms-campaign: could not write %s/summary.png\n", out_abs.c_str());
  std::printf("ms-campaign: %s: pass %d / %zu (%.1f %%), %.1f worlds/min -> %s/summary.md\n",
              family.c_str(), s["n_pass"].get<int>(), runs.size(),
              100 * s["pass_rate"].get<double>(), s["worlds_per_minute"].get<double>(),
              out_abs.c_str());
  {
    const auto& t = s["throughput"];
    const auto& c = t["cpu_s_per_world"];
    std::printf(
        "ms-campaign: per world %.2f s wall, %.2f CPU s (robots %.2f, simulator %.2f, other "
        "%.2f): %.0f %% of the CPU outside the robots' processes\n",
        t["wall_s_per_world"].get<double>(), c["total"].get<double>(), c["robots"].get<double>(),
        c["simulator"].get<double>(),
        c["total"].get<double>() - c["robots"].get<double>() - c["simulator"].get<double>(),
        100 * t["cpu_share_outside_robots"].get<double>());
  }
  bool run_error = false;
  for (const auto& r : runs) run_error = run_error || !r.report.is_object();
  return skipped.empty() && !run_error ? 0 : 1;
}
