// ms-scenario end to end with the stand-in simulator (ms-test-fakesim) and a one-module
// stack (ms-test-echo) through ms-launch: pass, failing expect, broken inputs, and no
// process left behind. With the real ms-sim built, a run of a real scenario is added.
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/mount.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <regex>
#include <sstream>
#include <thread>

#include "harness.h"
#include "metrics.h"
#include "ms/lcm_url.h"
#include "ms/realtime.h"

using namespace ms::test;

namespace {

bool pidAlive(pid_t pid) {
  return pid > 0 && (kill(pid, 0) == 0 || errno != ESRCH);
}

// Every pid the runner and the stack's launcher recorded.
std::vector<pid_t> recordedPids(const std::string& out) {
  std::vector<pid_t> pids;
  std::istringstream in(readFile(out + "/logs/pids.txt"));
  std::string line;
  while (std::getline(in, line)) {
    const auto sp = line.rfind(' ');
    if (sp != std::string::npos) pids.push_back(std::stoi(line.substr(sp + 1)));
  }
  for (const auto& e : std::filesystem::recursive_directory_iterator(out + "/logs")) {
    if (e.path().filename() != "ms-launch.log") continue;
    const std::string t = readFile(e.path().string());
    const std::regex re("\\(pid ([0-9]+)\\)");
    for (auto it = std::sregex_iterator(t.begin(), t.end(), re); it != std::sregex_iterator(); ++it)
      pids.push_back(std::stoi((*it)[1]));
  }
  return pids;
}

std::string scenario(const std::string& expect, double goal_x = 1.0) {
  return "name: runner_test\nduration_s: 5\nseed: 1\nrobots:\n"
         "  - name: bot1\n    model: omni3\n    pose: [0, 0, 0]\n"
         "    stack: " +
         src("tests/tools/data/echo_stack.yaml") + "\n    task: {task: stabilize, goal: [" +
         std::to_string(goal_x) +
         ", 0, 0]}\n"
         "obstacles:\n  - {shape: cylinder, pose: [0.5, 1.0, 0], size: [0.2, 0.5]}\n"
         "end: {type: at_goal, robot: bot1, tol_m: 0.02}\n"
         "metrics: {safety_radius_m: 0.3}\n"
         "expect:\n" +
         expect;
}

struct RunnerTest : ::testing::Test {
  std::string dir = tempDir("runner");
  ProcessGroup pg{ms::isolatedUrl()};
  int run(const std::string& yaml, std::vector<std::string> extra = {}, bool real_sim = false) {
    std::ofstream(dir + "/s.yaml") << yaml;
    std::vector<std::string> args = {dir + "/s.yaml", "--out", dir + "/out"};
    if (!real_sim) args.insert(args.end(), {"--sim", bin("ms-test-fakesim"), "--no-plots"});
    args.insert(args.end(), extra.begin(), extra.end());
    const pid_t pid = pg.spawn(bin("ms-scenario"), args, dir + "/runner.out");
    auto code = pg.wait(pid, 120);
    EXPECT_TRUE(code) << "ms-scenario did not finish";
    return code ? *code : -1;
  }
  std::string out() { return readFile(dir + "/runner.out"); }
};

}  // namespace

TEST_F(RunnerTest, PassingRunWritesLogAndReportAndLeavesNothing) {
  const int code =
      run(scenario("  collisions: {max: 0}\n  final_position_error_m: {max: 0.02}\n"
                   "  outcome: {equals: success}\n"));
  EXPECT_EQ(code, 0) << out();
  const std::string report = readFile(dir + "/out/report.json");
  EXPECT_NE(report.find("\"pass\": true"), std::string::npos) << report;
  EXPECT_NE(report.find("\"outcome\": \"success\""), std::string::npos) << report;
  // Issue 16: sim_exit_code is a number (was "0", a string).
  const auto rj = nlohmann::json::parse(report);
  ASSERT_TRUE(rj.at("sim_exit_code").is_number_integer()) << report;
  EXPECT_EQ(rj.at("sim_exit_code").get<int>(), 0);
  EXPECT_EQ(rj.at("mode"), "lockstep");
  // The log holds the ground truth and the module's answers.
  const auto log = ms::tools::readLog(dir + "/out/log.lcm");
  ASSERT_GT(log.sim_t.size(), 40u);
  std::printf("missed deadlines: %d (wall-clock dependent, not asserted)\n", log.missed_deadlines);
  EXPECT_GT(log.bodies.at("bot1").size(), 40u);
  EXPECT_NEAR(log.bodies.at("bot1").back().x, 1.0, 0.02);
  const auto rep = ms::tools::computeReport(log, nullptr);
  EXPECT_NEAR(*rep.metrics.at("path_length_m").num, 1.0, 0.03);
  EXPECT_NE(out().find("ms-scenario: PASSED"), std::string::npos) << out();
  const auto pids = recordedPids(dir + "/out");
  EXPECT_GE(pids.size(), 5u) << "logger, launcher, sim, echo, idle";
  for (pid_t p : pids) EXPECT_FALSE(pidAlive(p)) << "process " << p << " left behind";
}

TEST_F(RunnerTest, FailingExpectExitsNonZeroNamingTheMetric) {
  const int code = run(scenario("  collisions: {max: 0}\n  time_to_goal_s: {max: 0.1}\n"));
  EXPECT_EQ(code, 1) << out();
  EXPECT_NE(out().find("FAILED: time_to_goal_s = "), std::string::npos) << out();
  EXPECT_NE(out().find("> max 0.1"), std::string::npos) << out();
  const std::string report = readFile(dir + "/out/report.json");
  EXPECT_NE(report.find("\"pass\": false"), std::string::npos);
  for (pid_t p : recordedPids(dir + "/out")) EXPECT_FALSE(pidAlive(p)) << p;
}

TEST_F(RunnerTest, BrokenScenarioGivesClearErrorAndStartsNothing) {
  EXPECT_EQ(run("name: x\nduration_s: 5\nrobots:\n  - {name: bot1, model: omni3, pose: [0, 0], "
                "stack: nowhere/stack.yaml}\n"),
            2);
  EXPECT_NE(out().find("stack launch file 'nowhere/stack.yaml' not found"), std::string::npos)
      << out();
  EXPECT_NE(out().find("nothing started"), std::string::npos);
  EXPECT_FALSE(std::filesystem::exists(dir + "/out/log.lcm"));

  EXPECT_EQ(run("name: x\nduration_s: 5\nrobots: [{name: bot1, model: omni3, pose: [0, "
                "0]}]\nexpect: {colisions: {max: 0}}\n"),
            2);
  EXPECT_NE(out().find("s.yaml"), std::string::npos) << out();
  EXPECT_NE(out().find("unknown metric 'colisions'"), std::string::npos) << out();

  EXPECT_EQ(run("name: x\nduration_s: [5\n"), 2);
  EXPECT_NE(out().find("parse error"), std::string::npos) << out();
  EXPECT_FALSE(std::filesystem::exists(dir + "/out/log.lcm"));
}

TEST_F(RunnerTest, StackThatNeverReportsIsARunErrorWithNoLeftovers) {
  // A stack whose only module never publishes NODE_STATUS: the runner gives up after the
  // start-up timeout, names the robot, and stops everything.
  std::ofstream(dir + "/mute.yaml") << "name: mute\nvars: {robot: r}\nprocesses:\n  - {name: mute, "
                                       "command: sleep, args: [\"600\"]}\n";
  const int code =
      run("name: x\nduration_s: 5\nrobots:\n  - {name: bot1, model: omni3, pose: [0, 0], stack: " +
              dir + "/mute.yaml, task: {task: stabilize, goal: [1, 0, 0]}}\n",
          {"--startup-timeout-s", "2"});
  EXPECT_EQ(code, 3) << out();
  EXPECT_NE(out().find("bot1: 0 of 1 modules reported NODE_STATUS"), std::string::npos) << out();
  for (pid_t p : recordedPids(dir + "/out")) EXPECT_FALSE(pidAlive(p)) << p;
}

// Issue 11.3: a full disk is a run error "log incomplete: disk full" (exit 3), never a
// metric verdict on a torn log, and report.json is never left empty or torn. The old
// runner reported "timeout" with exit 1 and a 0-byte report.json.
TEST_F(RunnerTest, FullDiskIsARunErrorLogIncomplete) {
  const std::string mnt = dir + "/mnt";
  std::filesystem::create_directories(mnt);
  if (mount("tmpfs", mnt.c_str(), "tmpfs", 0, "size=24k") != 0)
    GTEST_SKIP() << "cannot mount a 24 KiB tmpfs (" << std::strerror(errno)
                 << "): full-disk run test skipped (needs root / CAP_SYS_ADMIN)";
  struct Unmount {
    std::string m;
    ~Unmount() { umount2(m.c_str(), MNT_DETACH); }
  } um{mnt};
  std::ofstream(dir + "/s.yaml") << scenario("  outcome: {equals: success}\n");
  const pid_t pid = pg.spawn(
      bin("ms-scenario"),
      {dir + "/s.yaml", "--out", mnt + "/out", "--sim", bin("ms-test-fakesim"), "--no-plots"},
      dir + "/runner.out");
  auto code = pg.wait(pid, 120);
  ASSERT_TRUE(code);
  EXPECT_EQ(*code, 3) << out();
  EXPECT_NE(out().find("log incomplete: disk full"), std::string::npos) << out();
  const std::string report = mnt + "/out/report.json";
  if (std::filesystem::exists(report)) {  // written whole, or not at all
    const std::string r = readFile(report);
    EXPECT_NE(r.find("\"pass\": false"), std::string::npos) << r;
    EXPECT_NE(r.find("log incomplete"), std::string::npos) << r;
  } else {
    EXPECT_EQ(out().find("ms-scenario: report "), std::string::npos)
        << "the runner names a report it did not write\n"
        << out();
  }
  for (const auto& e : std::filesystem::directory_iterator(mnt + "/out"))
    EXPECT_EQ(e.path().filename().string().find(".tmp"), std::string::npos) << e.path();
  for (pid_t p : recordedPids(mnt + "/out")) EXPECT_FALSE(pidAlive(p)) << p;
}

// Issue 11.3, always runs: report.json cannot be written (a directory is in the way): exit 3
// with the reason, and no "report ..." line. The old runner printed the path and exited 0.
TEST_F(RunnerTest, UnwritableReportIsARunError) {
  std::filesystem::create_directories(dir + "/out/report.json/blocker");
  const int code = run(scenario("  outcome: {equals: success}\n"));
  EXPECT_EQ(code, 3) << out();
  EXPECT_NE(out().find("cannot write " + dir + "/out/report.json"), std::string::npos) << out();
  EXPECT_EQ(out().find("ms-scenario: report "), std::string::npos) << out();
  EXPECT_EQ(out().find("PASSED"), std::string::npos) << out();
}

// Issue 11.5: a module that dies fails the run (the old runner watched only ms-launch, so
// a run with a dead, non-required module passed), unless --allow-exit names it.
TEST_F(RunnerTest, DeadModuleFailsTheRunUnlessAllowed) {
  std::ofstream(dir + "/dies.yaml")
      << "name: dies\nvars: {robot: r}\nprocesses:\n"
         "  - {name: echo, command: ms-test-echo, args: [--robot, \"${robot}\"]}\n"
         "  - {name: dier, command: sh, args: [-c, \"sleep 0.02; exit 7\"], status: false}\n";
  auto yaml = [&] {
    // A goal 30 m away (tens of seconds of sim time, ~1 s wall for the stand-in sim): the
    // death 20 ms after the start happens during the run also when a loaded machine starts
    // `sh` late (with a goal 3 m away, ~0.1 s wall, the run could end first).
    std::string y = scenario("  outcome: {equals: success}\n", 30.0);
    y = std::regex_replace(y, std::regex("duration_s: 5"), "duration_s: 120");
    return std::regex_replace(y, std::regex("stack: [^\n]*"), "stack: " + dir + "/dies.yaml");
  };
  EXPECT_EQ(run(yaml()), 3) << out();
  EXPECT_NE(out().find("module dier (bot1) died (exit code 7"), std::string::npos) << out();
  EXPECT_NE(out().find("--allow-exit dier"), std::string::npos) << out();
  for (pid_t p : recordedPids(dir + "/out")) EXPECT_FALSE(pidAlive(p)) << p;
  EXPECT_EQ(run(yaml(), {"--allow-exit", "dier"}), 0) << out();
  EXPECT_NE(out().find("module dier (bot1) ended (allowed, code 7)"), std::string::npos) << out();
}

// Issue 11.9: a stack that never answers costs one deadline per tick; --max-missed N ends
// the run after N consecutive missed ticks with exit 3 and the reason (--deadline-ms is
// passed to the sim). ms-arbiter reports NODE_STATUS but never answers the stand-in sim.
TEST_F(RunnerTest, MaxMissedEndsAHopelessRunFast) {
  std::ofstream(dir + "/mute.yaml")
      << "name: mute\nvars: {robot: r}\nprocesses:\n"
         "  - {name: arbiter, command: ms-arbiter, args: [--robot, \"${robot}\"]}\n";
  std::string y = scenario("  outcome: {equals: success}\n", 3.0);
  y = std::regex_replace(y, std::regex("stack: [^\n]*"), "stack: " + dir + "/mute.yaml");
  EXPECT_EQ(run(y, {"--deadline-ms", "100", "--max-missed", "4"}), 3) << out();
  EXPECT_NE(out().find("4 consecutive ticks with a missed deadline (--max-missed 4)"),
            std::string::npos)
      << out();
  EXPECT_NE(readFile(dir + "/out/report.json").find("missed deadline"), std::string::npos);
  for (pid_t p : recordedPids(dir + "/out")) EXPECT_FALSE(pidAlive(p)) << p;
}

#ifdef MS_HAVE_SIM
// The real simulator (lock-step) with an arbiter-only stack: the robot is told to stop, so
// it stays at its start, 2 m from the end goal.
TEST_F(RunnerTest, RealSimulatorLockStepRunWithReportAndFailingExpect) {
  auto yaml = [&](const std::string& expect) {
    return "name: runner_sim\nduration_s: 1.0\nseed: 3\nphysics_hz: 1000\n"
           "field: {x_min: -3, x_max: 3, y_min: -2, y_max: 2, walls: true}\n"
           "robots:\n  - name: dd1\n    model: diffdrive\n    pose: [-1.0, 0.0, 0.0]\n"
           "    control_period_s: 0.02\n    stack: " +
           src("tests/tools/data/arbiter_stack.yaml") +
           "\n    task: {task: stop}\n"
           "obstacles:\n  - {shape: cylinder, pose: [0.0, 1.0], size: [0.25, 0.5]}\n"
           "end: {type: at_goal, robot: dd1, tol_m: 0.05, goal: [1.0, 0.0, 0.0]}\n"
           "expect:\n" +
           expect;
  };
  EXPECT_EQ(run(yaml("  collisions: {max: 0}\n  path_length_m: {max: 0.01}\n"), {}, true), 0)
      << out();
  for (const char* f : {"trajectory.png", "velocities_dd1.png", "controller.png", "report.json"})
    EXPECT_TRUE(std::filesystem::exists(dir + "/out/" + f)) << f;
  const auto log = ms::tools::readLog(dir + "/out/log.lcm");
  EXPECT_EQ(log.sim_t.size(), 51u) << "t = 0 .. 1 s every 20 ms";
  // Missed deadlines depend on the machine's load (a wall-clock deadline): reported only.
  std::printf("missed deadlines: %d\n", log.missed_deadlines);
  for (pid_t p : recordedPids(dir + "/out")) EXPECT_FALSE(pidAlive(p)) << p;

  EXPECT_EQ(run(yaml("  collisions: {max: 0}\n  final_position_error_m: {max: 0.05}\n"), {}, true),
            1)
      << out();
  EXPECT_NE(out().find("FAILED: final_position_error_m = 2 > max 0.05"), std::string::npos)
      << out();
  for (pid_t p : recordedPids(dir + "/out")) EXPECT_FALSE(pidAlive(p)) << p;
}

// Issue 14's benchmark: report.json splits the run's CPU time by group from the kernel's
// accounting (not wall clocks): the robots' module processes (the arbiter, and `burn`, which
// spends CPU in a shell loop), the simulator, and the rest (ms-launch, logger, ms-scenario
// running and reading the log); the groups never add up to more than the total.
TEST_F(RunnerTest, ReportSplitsCpuTimeByGroup) {
  const std::string yaml =
      "name: runner_cpu\nduration_s: 3.0\nseed: 3\nphysics_hz: 1000\n"
      "field: {x_min: -3, x_max: 3, y_min: -2, y_max: 2, walls: true}\n"
      "robots:\n  - name: dd1\n    model: diffdrive\n    pose: [-1.0, 0.0, 0.0]\n"
      "    control_period_s: 0.02\n    stack: " +
      src("tests/tools/data/cpu_stack.yaml") +
      "\n    task: {task: stop}\n"
      "obstacles: []\n"
      "end: {type: duration}\n"
      "expect:\n  collisions: {max: 0}\n";
  ASSERT_EQ(run(yaml, {"--no-plots", "--trajectory", dir + "/traj.json"}, true), 0) << out();
  // --trajectory: every 5th ground-truth sample of the 151 (t = 0 .. 3 s) and the last.
  const auto tj = nlohmann::json::parse(readFile(dir + "/traj.json"));
  ASSERT_TRUE(tj["bodies"].contains("dd1")) << tj.dump();
  EXPECT_EQ(tj["bodies"]["dd1"]["x"].size(), 32u);
  EXPECT_EQ(tj["bodies"]["dd1"]["y"].size(), 32u);
  EXPECT_NEAR(tj["bodies"]["dd1"]["x"][0].get<double>(), -1.0, 0.01);
  const auto rj = nlohmann::json::parse(readFile(dir + "/out/report.json"));
  ASSERT_TRUE(rj.contains("cpu")) << rj.dump(1);
  const auto& c = rj["cpu"];
  double sum = 0;
  for (const char* g :
       {"robots_s", "simulator_s", "launcher_s", "logger_s", "runner_s", "metrics_s", "report_s"}) {
    ASSERT_TRUE(c.contains(g) && c[g].is_number()) << g << ": " << c.dump(1);
    EXPECT_GE(c[g].get<double>(), 0.0) << g;
    sum += c[g].get<double>();
  }
  const double total = c["total_s"].get<double>();
  EXPECT_LE(sum, total + 1e-6) << c.dump(1);
  EXPECT_GT(c["robots_s"].get<double>(), 0.0) << c.dump(1);
  EXPECT_GT(c["simulator_s"].get<double>(), 0.0) << c.dump(1);
  EXPECT_NEAR(c["other_s"].get<double>(),
              sum - c["robots_s"].get<double>() - c["simulator_s"].get<double>(), 1e-9);
  EXPECT_NEAR(c["robots_share"].get<double>(), c["robots_s"].get<double>() / total, 1e-9);
  EXPECT_LT(c["robots_share"].get<double>(), 1.0);
  EXPECT_EQ(c["report_s"].get<double>(), 0.0) << "--no-plots: no ms-report";
  // Each module's own CPU, read before the stop, is inside the robots' group (up to the
  // clock-tick rounding of /proc, 2 ticks per process).
  const auto& bp = c["by_process_s"];
  ASSERT_TRUE(bp.contains("arbiter") && bp.contains("burn")) << c.dump(1);
  EXPECT_GT(bp["burn"].get<double>(), 0.0) << "the shell loop's CPU time";
  EXPECT_GE(c["robots_s"].get<double>() + 0.04,
            bp["arbiter"].get<double>() + bp["burn"].get<double>())
      << c.dump(1);
  const auto& ph = rj["phases_s"];
  for (const char* p : {"logger_start", "stack_start", "sim", "drain", "stop", "metrics"}) {
    ASSERT_TRUE(ph.contains(p) && ph[p].is_number()) << p << ": " << ph.dump(1);
    EXPECT_GE(ph[p].get<double>(), 0.0) << p;
  }
  EXPECT_GT(ph["sim"].get<double>(), 0.0);
}

// Issue 16.4: two stacks answering one robot (here two arbiters on one URL) are reported by
// the arbiters' NODE_STATUS and by ms-scenario at the end of the run; one arbiter is not.
// Real time (2 s of wall time): the warning reaches NODE_STATUS within its status period,
// and a lock-step run of this stack is now over in a fraction of that (failed once so).
TEST_F(RunnerTest, SecondActuationPublisherIsReportedByTheRunner) {
  auto yaml = [&](const std::string& stack) {
    return "name: runner_twins\nduration_s: 2.0\nseed: 3\nphysics_hz: 1000\n"
           "field: {x_min: -3, x_max: 3, y_min: -2, y_max: 2, walls: true}\n"
           "robots:\n  - name: dd1\n    model: diffdrive\n    pose: [-1.0, 0.0, 0.0]\n"
           "    control_period_s: 0.02\n    stack: " +
           src(stack) +
           "\n    task: {task: stop}\n"
           "end: {type: duration}\n";
  };
  const std::vector<std::string> rt = {"--no-plots", "--realtime", "1.0"};
  EXPECT_EQ(run(yaml("tests/tools/data/arbiter_stack.yaml"), rt, true), 0) << out();
  EXPECT_EQ(out().find("another process publishes"), std::string::npos) << out();
  EXPECT_EQ(run(yaml("tests/tools/data/two_arbiters_stack.yaml"), rt, true), 0) << out();
  EXPECT_NE(out().find("(dd1) warned in"), std::string::npos) << out();
  EXPECT_NE(out().find("another process publishes dd1.ACTUATION"), std::string::npos) << out();
}
#endif

TEST_F(RunnerTest, InterruptStopsEverything) {
  std::string yaml = scenario("  collisions: {max: 0}\n", 500.0);
  yaml.replace(yaml.find("duration_s: 5"), 13, "duration_s: 500");  // a long run
  std::ofstream(dir + "/s.yaml") << yaml;
  const pid_t pid = pg.spawn(
      bin("ms-scenario"),
      {dir + "/s.yaml", "--out", dir + "/out", "--sim", bin("ms-test-fakesim"), "--no-plots"},
      dir + "/runner.out");
  // Wait until the simulator runs (its pid is recorded), then interrupt.
  const auto end = std::chrono::steady_clock::now() + std::chrono::seconds(30);
  while (readFile(dir + "/out/logs/pids.txt").find("ms-sim") == std::string::npos &&
         std::chrono::steady_clock::now() < end)
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  ASSERT_NE(readFile(dir + "/out/logs/pids.txt").find("ms-sim"), std::string::npos) << out();
  std::this_thread::sleep_for(std::chrono::milliseconds(300));
  kill(pid, SIGINT);
  auto code = pg.wait(pid, 30);
  ASSERT_TRUE(code);
  EXPECT_EQ(*code, 130) << out();
  const auto pids = recordedPids(dir + "/out");
  EXPECT_GE(pids.size(), 5u);
  for (pid_t p : pids) EXPECT_FALSE(pidAlive(p)) << "process " << p << " left behind";
}

TEST_F(RunnerTest, TwoRobotsTwoStacksPerRobotMetrics) {
  const std::string stack = src("tests/tools/data/echo_stack.yaml");
  const int code =
      run("name: two\nduration_s: 5\nrobots:\n"
          "  - {name: r1, model: omni3, pose: [0, 0, 0], stack: " +
          stack +
          ", task: {task: stabilize, goal: [1, 0, 0]}}\n"
          "  - {name: r2, model: omni3, pose: [0, 2, 0], stack: " +
          stack +
          ", task: {task: stabilize, goal: [0, 2.5, 0]}}\n"
          "end: {type: at_goal, robot: r1, tol_m: 0.02}\n"
          "expect:\n  final_position_error_m: {max: 0.02}\n");
  EXPECT_EQ(code, 0) << out();
  const auto rep = ms::tools::computeReport(ms::tools::readLog(dir + "/out/log.lcm"), nullptr);
  ASSERT_EQ(rep.robots.size(), 2u);
  for (const auto& r : rep.robots) {
    const double expect_len = r.robot == "r1" ? 1.0 : 0.5;
    EXPECT_NEAR(*r.m.at("path_length_m").num, expect_len, 0.03) << r.robot;
  }
  const std::string json = readFile(dir + "/out/report.json");
  EXPECT_NE(json.find("\"r1\": {"), std::string::npos) << json;
  EXPECT_NE(json.find("\"r2\": {"), std::string::npos) << json;
  for (pid_t p : recordedPids(dir + "/out")) EXPECT_FALSE(pidAlive(p)) << p;
}

// Issue 15: the simulator runs under SCHED_FIFO --sim-rt-priority (default 30 in lock-step,
// 10 in real time), like a robot's driver; 0 or MS_LAUNCH_RT=0 gives normal scheduling; a
// bad value is a usage error.
// A stand-in sim script reads its own policy (fields 40-41 of /proc/self/stat) after the
// runner has had time to set it, then runs the fake sim.
TEST_F(RunnerTest, SimulatorRunsAtItsRealTimePriority) {
  if (!ms::test::canUseSchedFifo())
    GTEST_SKIP() << "this process may not use SCHED_FIFO (needs root with CAP_SYS_NICE)";
  const std::string wrap = dir + "/sim.sh";
  std::ofstream(wrap) << "#!/bin/sh\nsleep 0.2\ncut -d' ' -f40,41 /proc/$$/stat > " << dir
                      << "/policy\nexec " << bin("ms-test-fakesim") << " \"$@\"\n";
  chmod(wrap.c_str(), 0755);
  const std::string yaml = scenario("  collisions: {max: 0}\n");
  for (const auto& [extra, want] : std::vector<std::pair<std::vector<std::string>, std::string>>{
           {{}, "30 1"},                   // lock-step: the stacks' top priority
           {{"--realtime", "4"}, "10 1"},  // real time: below the control path
           {{"--sim-rt-priority", "7"}, "7 1"},
           {{"--sim-rt-priority", "0"}, "0 0"}}) {
    std::filesystem::remove_all(dir + "/out");
    std::vector<std::string> args = {"--sim", wrap};
    args.insert(args.end(), extra.begin(), extra.end());
    EXPECT_EQ(run(yaml, args, true), 0) << out();
    EXPECT_EQ(readFile(dir + "/policy").substr(0, want.size()), want) << out();
  }
  std::filesystem::remove_all(dir + "/out");
  EXPECT_EQ(run(yaml, {"--sim-rt-priority", "100"}), 2) << out();
  EXPECT_NE(out().find("--sim-rt-priority"), std::string::npos) << out();
}

// --control-cpus (issue 15): in real time, when a stack sets an rt_priority, the simulator
// and that stack's rt_priority processes run on the lowest CPU, and the runner's own children
// (the logger, ms-launch and the stack's other processes) on the rest; lock-step and
// --control-cpus none pin nothing; a CPU the runner may not use is a usage error.
TEST_F(RunnerTest, RealTimeGivesTheSimulatorAndControlPathTheirOwnCpu) {
  const auto all = ms::allowedCpus();
  if (all.size() < 2) GTEST_SKIP() << "needs 2 CPUs to tell a pinned process from the others";
  const std::string every = ms::formatCpuList(all), control = std::to_string(all.front());
  const std::string rest = ms::formatCpuList(std::vector<int>(all.begin() + 1, all.end()));
  std::ofstream(dir + "/cpus.sh") << "#!/bin/sh\nsleep 0.3\ngrep Cpus_allowed_list /proc/$$/status"
                                     " | cut -f2 > \"$1\"\nexec sleep 600\n";
  chmod((dir + "/cpus.sh").c_str(), 0755);
  const std::string wrap = dir + "/sim.sh";
  std::ofstream(wrap) << "#!/bin/sh\nsleep 0.3\ngrep Cpus_allowed_list /proc/$$/status | cut -f2 > "
                      << dir << "/sim_cpus\nexec " << bin("ms-test-fakesim") << " \"$@\"\n";
  chmod(wrap.c_str(), 0755);
  std::ofstream(dir + "/rt_stack.yaml")
      << "name: rt_stack\nvars: {robot: robot1}\nprocesses:\n"
         "  - {name: echo, command: ms-test-echo, args: [--robot, \"${robot}\"]}\n"
         "  - {name: rt_helper, command: "
      << dir << "/cpus.sh, args: [" << dir
      << "/rt_cpus], rt_priority: 5, status: false}\n"
         "  - {name: plain_helper, command: "
      << dir << "/cpus.sh, args: [" << dir << "/plain_cpus], status: false}\n";
  std::string yaml = scenario("  collisions: {max: 0}\n");
  const std::string echo_stack = src("tests/tools/data/echo_stack.yaml");
  yaml.replace(yaml.find(echo_stack), echo_stack.size(), dir + "/rt_stack.yaml");
  struct Case {
    std::vector<std::string> args;
    std::string sim, rt, plain;
  };
  for (const auto& c :
       std::vector<Case>{{{"--realtime", "4"}, control, control, rest},
                         {{}, every, every, every},
                         {{"--realtime", "4", "--control-cpus", "none"}, every, every, every}}) {
    SCOPED_TRACE(c.args.empty() ? "lock-step" : c.args.back());
    std::filesystem::remove_all(dir + "/out");
    for (const char* f : {"/sim_cpus", "/rt_cpus", "/plain_cpus"}) std::filesystem::remove(dir + f);
    std::vector<std::string> args = {"--sim", wrap};
    args.insert(args.end(), c.args.begin(), c.args.end());
    ASSERT_EQ(run(yaml, args, true), 0) << out();
    EXPECT_EQ(readFile(dir + "/sim_cpus"), c.sim + "\n") << out();
    EXPECT_EQ(readFile(dir + "/rt_cpus"), c.rt + "\n") << out();
    EXPECT_EQ(readFile(dir + "/plain_cpus"), c.plain + "\n") << out();
    const std::string report = readFile(dir + "/out/report.json");
    const std::string want = "\"control_cpus\": \"" + (c.sim == every ? "" : c.sim) + "\"";
    EXPECT_NE(report.find(want), std::string::npos) << want << "\n" << report.substr(0, 400);
  }
  std::filesystem::remove_all(dir + "/out");
  EXPECT_EQ(run(yaml, {"--realtime", "4", "--control-cpus", "1000"}), 2) << out();
  EXPECT_NE(out().find("CPU 1000 is not one this process may use"), std::string::npos) << out();
  EXPECT_EQ(run(yaml, {"--control-cpus", "0-"}), 2) << out();
  EXPECT_NE(out().find("bad CPU list"), std::string::npos) << out();
}

// --sim-profile passes --profile to the simulator: its phase table is in OUT/logs/ms-sim.log.
TEST_F(RunnerTest, SimProfileLandsInTheSimulatorsLog) {
  const std::string yaml =
      "name: runner_profile\nduration_s: 0.2\nseed: 3\nphysics_hz: 1000\n"
      "field: {x_min: -3, x_max: 3, y_min: -2, y_max: 2, walls: true}\n"
      "robots:\n  - name: dd1\n    model: diffdrive\n    pose: [-1.0, 0.0, 0.0]\n"
      "    control_period_s: 0.02\n    stack: " +
      src("tests/tools/data/arbiter_stack.yaml") +
      "\n    task: {task: stop}\nend: {type: duration}\nexpect:\n  collisions: {max: 0}\n";
  ASSERT_EQ(run(yaml, {"--sim-profile", "--no-plots"}, true), 0) << out();
  const std::string sim_log = readFile(dir + "/out/logs/ms-sim.log");
  for (const char* phase : {"ms-sim profile: sense", "ms-sim profile: publish",
                            "ms-sim profile: wait", "ms-sim profile: physics step"})
    EXPECT_NE(sim_log.find(phase), std::string::npos) << phase << "\n" << sim_log;
}
