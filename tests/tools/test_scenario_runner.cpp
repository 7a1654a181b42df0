// ms-scenario end to end with the stand-in simulator (ms-test-fakesim) and a one-module
// stack (ms-test-echo) through ms-launch: pass, failing expect, broken inputs, and no
// process left behind. With the real ms-sim built, a run of a real scenario is added.
#include <gtest/gtest.h>
#include <signal.h>
#include <unistd.h>

#include <cerrno>
#include <filesystem>
#include <fstream>
#include <regex>
#include <sstream>

#include "harness.h"
#include "metrics.h"
#include "ms/lcm_url.h"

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
  int run(const std::string& yaml, std::vector<std::string> extra = {}) {
    std::ofstream(dir + "/s.yaml") << yaml;
    std::vector<std::string> args = {dir + "/s.yaml",        "--out",     dir + "/out", "--sim",
                                     bin("ms-test-fakesim"), "--no-plots"};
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
  // The log holds the ground truth and the module's answers.
  const auto log = ms::tools::readLog(dir + "/out/log.lcm");
  ASSERT_GT(log.sim_t.size(), 40u);
  EXPECT_EQ(log.missed_deadlines, 0) << "every tick answered in lock-step";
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
  EXPECT_EQ(run("name: x\nduration_s: 5\nrobots:\n  - {name: bot1, stack: nowhere/stack.yaml}\n"),
            2);
  EXPECT_NE(out().find("stack launch file 'nowhere/stack.yaml' not found"), std::string::npos)
      << out();
  EXPECT_NE(out().find("nothing started"), std::string::npos);
  EXPECT_FALSE(std::filesystem::exists(dir + "/out/log.lcm"));

  EXPECT_EQ(run("name: x\nduration_s: 5\nrobots: [{name: bot1}]\nexpect: {colisions: {max: 0}}\n"),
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
  const int code = run("name: x\nduration_s: 5\nrobots:\n  - {name: bot1, stack: " + dir +
                           "/mute.yaml, task: {task: stabilize, goal: [1, 0, 0]}}\n",
                       {"--startup-timeout-s", "2"});
  EXPECT_EQ(code, 3) << out();
  EXPECT_NE(out().find("bot1: 0 of 1 modules reported NODE_STATUS"), std::string::npos) << out();
  for (pid_t p : recordedPids(dir + "/out")) EXPECT_FALSE(pidAlive(p)) << p;
}
