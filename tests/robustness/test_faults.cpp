// Issue 11 process faults on a real lock-step run (ms-scenario, ms-sim, a small omni stack):
// a killed controller fails the run unless allowed, an allowed one restarted by ms-launch
// gets the task again and the run succeeds, a stopped (SIGSTOP) arbiter ends the run fast.
#include <gtest/gtest.h>
#include <signal.h>
#include <unistd.h>

#include <cctype>
#include <filesystem>
#include <fstream>
#include <map>
#include <random>
#include <regex>
#include <sstream>

#include "harness.h"
#include "motionstack/actuation_t.hpp"
#include "motionstack/arbiter_status_t.hpp"
#include "motionstack/controller_cmd_t.hpp"
#include "motionstack/node_status_t.hpp"
#include "motionstack/procman_status_t.hpp"
#include "motionstack/robot_state_t.hpp"
#include "motionstack/sim_status_t.hpp"
#include "motionstack/task_t.hpp"
#include "ms/lcm_url.h"

using namespace ms::test;

namespace {

const char* kStack =
    "name: faults\nvars: {robot: omni1}\nprocesses:\n"
    "  - {name: range_fusion, command: ms-range-fusion, args: [--robot, \"${robot}\", --mode, "
    "omni]}\n"
    "  - {name: posture, command: ms-posture, args: [--robot, \"${robot}\"],\n"
    "     restart: {policy: on-failure, max_retries: 2, backoff_s: 0.2}}\n"
    "  - {name: arbiter, command: ms-arbiter, args: [--robot, \"${robot}\"]}\n";

std::string scenarioYaml(const std::string& stack) {
  return "name: faults\nduration_s: 20\nseed: 3\nphysics_hz: 500\n"
         "field: {x_min: -4, x_max: 4, y_min: -3, y_max: 3, walls: true}\n"
         "robots:\n  - name: omni1\n    model: omni3\n    pose: [-3.0, 0.0, 0.0]\n"
         "    control_period_s: 0.02\n    sensors: {scan: {n: 90, max_range: 6.0}}\n"
         "    stack: " +
         stack +
         "\n    task: {task: stabilize, goal: [3.0, 0.0, 0.0]}\n"
         "end: {type: at_goal, robot: omni1, tol_m: 0.05, settle_s: 0.2}\n"
         "expect:\n  outcome: {equals: success}\n";
}

struct FaultRun {
  std::string dir;
  ProcessGroup pg{ms::isolatedUrl()};  // only for spawning ms-scenario (it makes its own URL)
  pid_t runner = 0;
  std::string url;

  explicit FaultRun(const std::string& tag) : dir(tempDir(tag)) {
    std::ofstream(dir + "/stack.yaml") << kStack;
    std::ofstream(dir + "/s.yaml") << scenarioYaml(dir + "/stack.yaml");
  }
  void start(const std::vector<std::string>& extra) {
    std::vector<std::string> args = {dir + "/s.yaml", "--out", dir + "/out", "--no-plots"};
    args.insert(args.end(), extra.begin(), extra.end());
    runner = pg.spawn(bin("ms-scenario"), args, dir + "/runner.out");
    const std::regex re("on (udpm://[^ ]+), output");
    for (int i = 0; i < 200 && url.empty(); ++i) {
      std::smatch m;
      const std::string o = readFile(dir + "/runner.out");
      if (std::regex_search(o, m, re)) url = m[1];
      usleep(50000);
    }
  }
  std::string out() { return readFile(dir + "/runner.out"); }
  // The pid of the runner's descendant process `exe` (e.g. ms-posture), returned once the
  // sim has run for at least sim_t_s. The pid comes from /proc (ppid chains), not from
  // PROCMAN_STATUS: at 5 Hz that can come after a whole lock-step run (tens of milliseconds
  // of wall time), and the caller must act at once.
  pid_t pidOnceRunning(const std::string& exe, double sim_t_s) {
    if (url.empty()) return -1;
    Listener l(url);
    l.listen("SIM_STATUS");
    pid_t pid = -1;
    for (int i = 0; i < 3000 && pid < 0; ++i) {
      pid = descendant(runner, exe);
      if (pid < 0) usleep(2000);
    }
    if (pid < 0) return -1;
    auto st = l.waitFor<motionstack::sim_status_t>(
        "SIM_STATUS", 60,
        [&](const motionstack::sim_status_t& s) { return s.sim_time >= sim_t_s; });
    return st ? pid : -1;
  }
  static pid_t descendant(pid_t root, const std::string& exe) {
    std::map<pid_t, pid_t> parent;
    std::map<pid_t, std::string> comm;
    for (const auto& e : std::filesystem::directory_iterator("/proc")) {
      const std::string n = e.path().filename();
      if (n.empty() || !std::isdigit(static_cast<unsigned char>(n[0]))) continue;
      std::ifstream f(e.path() / "stat");
      std::string line;
      if (!std::getline(f, line)) continue;
      const auto l = line.find('('), r = line.rfind(')');
      if (l == std::string::npos || r == std::string::npos) continue;
      std::istringstream rest(line.substr(r + 2));
      char state;
      pid_t ppid;
      if (!(rest >> state >> ppid)) continue;
      const pid_t pid = std::stoi(n);
      parent[pid] = ppid;
      comm[pid] = line.substr(l + 1, r - l - 1);
    }
    for (const auto& [pid, c] : comm) {
      if (c != exe.substr(0, 15) || parent.count(pid) == 0) continue;
      for (pid_t p = parent[pid]; p > 1; p = parent.count(p) ? parent[p] : 0)
        if (p == root) return pid;
    }
    return -1;
  }
  int finish(double timeout_s = 150) {
    auto c = pg.wait(runner, timeout_s);
    return c.value_or(-1);
  }
};

}  // namespace

TEST(Faults, KilledControllerFailsTheRunNamingIt) {
  FaultRun r("faults_kill");
  r.start({});
  const pid_t posture = r.pidOnceRunning("ms-posture", 0.3);
  ASSERT_GT(posture, 0) << r.out();
  ASSERT_EQ(kill(posture, SIGKILL), 0);
  EXPECT_EQ(r.finish(), 3) << r.out();
  EXPECT_NE(r.out().find("module posture (omni1) died (exit code 137"), std::string::npos)
      << r.out();
}

TEST(Faults, RestartedControllerGetsTheTaskAgainAndTheRunSucceeds) {
  FaultRun r("faults_restart");
  r.start({"--allow-exit", "posture"});
  const pid_t posture = r.pidOnceRunning("ms-posture", 0.3);
  ASSERT_GT(posture, 0) << r.out();
  ASSERT_EQ(kill(posture, SIGKILL), 0);
  EXPECT_EQ(r.finish(), 0) << r.out();
  EXPECT_NE(r.out().find("module posture (omni1) restarted (allowed"), std::string::npos)
      << r.out();
  EXPECT_NE(r.out().find("TASK of omni1 re-published for the restarted ms-posture"),
            std::string::npos)
      << r.out();
  EXPECT_NE(r.out().find("outcome success"), std::string::npos) << r.out();
}

TEST(Faults, StoppedArbiterEndsTheRunFast) {
  FaultRun r("faults_stop");
  r.start({"--deadline-ms", "200", "--max-missed", "3"});
  const pid_t arb = r.pidOnceRunning("ms-arbiter", 0.3);
  ASSERT_GT(arb, 0) << r.out();
  ASSERT_EQ(kill(arb, SIGSTOP), 0);
  const int code = r.finish(60);
  kill(arb, SIGCONT);  // in case it is still there (it is not: the runner stops the stack)
  EXPECT_EQ(code, 3) << r.out();
  EXPECT_NE(r.out().find("3 consecutive ticks with a missed deadline"), std::string::npos)
      << r.out();
}

// A flood on the arbiter's inputs: commands for random ticks, STATEs from the future and
// the past, unknown tasks. It stays alive, keeps its task, counts the clock anomalies and
// still answers the real ticks at once afterwards.
TEST(Faults, FloodedArbiterKeepsItsTaskAndAnswers) {
  const std::string url = ms::isolatedUrl();
  ProcessGroup g(url);
  Listener l(url);
  l.listen("r1.ACTUATION");
  l.listen("r1.ARBITER_STATUS");
  const pid_t arb = g.spawn(bin("ms-arbiter"), {"--robot", "r1"});
  ASSERT_TRUE(l.waitFor<motionstack::node_status_t>("r1.NODE_STATUS", 10)) << g.logOf(arb);
  auto pub = [&](auto m, const std::string& ch) { l.lcm().publish(ch, &m); };
  motionstack::task_t task{};
  task.robot = "r1";
  task.task = "stabilize";
  task.has_goal = true;
  pub(task, "r1.TASK");
  auto tick = [&](int64_t u) {
    motionstack::controller_cmd_t c{};
    c.utime = c.ref_utime = u;
    c.robot = "r1";
    c.controller = "POSTURE";
    c.status = motionstack::controller_cmd_t::ACTIVE;
    c.vx = 0.5;
    pub(c, "r1.CMD_POSTURE");
    motionstack::robot_state_t s{};
    s.utime = u;
    s.robot = "r1";
    pub(s, "r1.STATE");
    return l.waitFor<motionstack::actuation_t>(
        "r1.ACTUATION", 5, [u](const motionstack::actuation_t& a) { return a.ref_utime == u; });
  };
  constexpr int64_t T = 20000;
  int64_t u = T;
  for (; u <= 3 * T; u += T) ASSERT_TRUE(tick(u));
  std::mt19937_64 rng(7);
  const int n = 3000;
  for (int i = 0; i < n; ++i) {
    motionstack::controller_cmd_t c{};
    c.ref_utime = c.utime = static_cast<int64_t>(rng() >> 2);
    c.robot = "r1";
    c.controller = "POSTURE";
    c.status = motionstack::controller_cmd_t::ACTIVE;
    c.vx = 9.0;
    pub(c, "r1.CMD_POSTURE");
    motionstack::robot_state_t s{};
    s.robot = "r1";
    s.utime = i % 2 ? static_cast<int64_t>(rng() >> 2) + (int64_t{1} << 40) : 1;  // future/past
    pub(s, "r1.STATE");
    motionstack::task_t t = task;
    t.task = "dance";
    if (i % 10 == 0) pub(t, "r1.TASK");
    if (i % 200 == 0) usleep(2000);  // keep the kernel buffer from dropping everything
  }
  // The real clock goes on: answered with the real controller's command.
  for (int k = 0; k < 5; ++k, u += T) {
    auto a = tick(u);
    ASSERT_TRUE(a) << "tick " << u << " not answered after the flood\n" << g.logOf(arb);
    EXPECT_DOUBLE_EQ(a->vx, 0.5);
  }
  auto st = l.waitFor<motionstack::arbiter_status_t>(
      "r1.ARBITER_STATUS", 5,
      [&](const motionstack::arbiter_status_t& m) { return m.utime == u - T; });
  ASSERT_TRUE(st);
  EXPECT_EQ(st->task, "stabilize");
  EXPECT_GT(st->clock_anomalies, 0);
  EXPECT_LE(st->clock_anomalies, n);
  std::printf("flood: %d bad STATEs sent, %d counted as clock anomalies (UDP may drop some)\n", n,
              st->clock_anomalies);
  EXPECT_TRUE(g.alive(arb));
}
