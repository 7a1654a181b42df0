// ms-launch: restart/backoff, required exit, signal escalation, output capture, start
// order, PROCMAN_STATUS, and launch-file errors. Children are tiny shell scripts.
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/stat.h>
#include <unistd.h>

#include <chrono>
#include <cstdlib>
#include <fstream>
#include <sstream>
#include <thread>

#include "harness.h"
#include "launch_file.h"
#include "motionstack/ping_t.hpp"
#include "motionstack/procman_status_t.hpp"
#include "ms/lcm_url.h"
#include "ms/realtime.h"

using namespace ms::test;
using motionstack::procman_status_t;

namespace {

void writeFile(const std::string& path, const std::string& text, bool exec = false) {
  std::ofstream(path) << text;
  if (exec) chmod(path.c_str(), 0755);
}

std::vector<std::string> lines(const std::string& text) {
  std::vector<std::string> out;
  std::istringstream in(text);
  std::string l;
  while (std::getline(in, l))
    if (!l.empty()) out.push_back(l);
  return out;
}

bool pidAlive(pid_t pid) {
  return pid > 0 && (kill(pid, 0) == 0 || errno != ESRCH);
}

// Waits until a file has at least `n` non-empty lines.
bool waitLines(const std::string& path, std::size_t n, double timeout_s) {
  const auto end = std::chrono::steady_clock::now() + std::chrono::duration<double>(timeout_s);
  while (std::chrono::steady_clock::now() < end) {
    if (lines(readFile(path)).size() >= n) return true;
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  return false;
}

const motionstack::process_status_t* find(const procman_status_t& m, const std::string& name) {
  for (const auto& p : m.procs)
    if (p.name == name) return &p;
  return nullptr;
}

struct LaunchTest : ::testing::Test {
  std::string dir = tempDir("launch");
  ProcessGroup pg{ms::isolatedUrl()};
  pid_t launch(const std::string& yaml, std::vector<std::string> extra = {}) {
    writeFile(dir + "/test.yaml", yaml);
    std::vector<std::string> args = {dir + "/test.yaml", "--log-dir", dir + "/logs"};
    args.insert(args.end(), extra.begin(), extra.end());
    return pg.spawn(bin("ms-launch"), args, dir + "/ms-launch.out");
  }
};

}  // namespace

TEST_F(LaunchTest, CrashingProcessRestartsWithGrowingDelaysThenGivesUp) {
  writeFile(dir + "/crash.sh",
            "#!/bin/sh\ndate +%s.%N >> " + dir + "/starts\necho crashing\nexit 3\n", true);
  Listener ls(pg.url());
  const pid_t pid = launch("name: t\nprocesses:\n  - name: crash\n    command: " + dir +
                           "/crash.sh\n    restart: {policy: on-failure, max_retries: 3, "
                           "backoff_s: 0.3}\n");
  auto st = ls.waitFor<procman_status_t>("PROCMAN_STATUS", 15, [](const procman_status_t& m) {
    const auto* p = find(m, "crash");
    return p && p->state == "failed";
  });
  ASSERT_TRUE(st) << readFile(dir + "/ms-launch.out");
  EXPECT_EQ(find(*st, "crash")->restarts, 3);
  EXPECT_EQ(find(*st, "crash")->exit_code, 3);
  auto code = pg.wait(pid, 10);
  ASSERT_TRUE(code);
  EXPECT_EQ(*code, 1) << "a failed process makes the launch fail";
  const auto t = lines(readFile(dir + "/starts"));
  ASSERT_EQ(t.size(), 4u) << "first start + 3 restarts, then it gives up";
  std::vector<double> d;
  for (std::size_t i = 1; i < t.size(); ++i) d.push_back(std::stod(t[i]) - std::stod(t[i - 1]));
  std::printf("restart delays: %.3f %.3f %.3f s (backoff 0.3 s doubling)\n", d[0], d[1], d[2]);
  // Lower bounds are guaranteed by the launcher (0.3, 0.6, 1.2 s), whatever the load. That the
  // delays grow is checked across two doublings only (0.9 s of margin): a start delayed by the
  // scheduler made one doubling look like a shrink on a loaded machine (0.747 vs 0.662 s).
  EXPECT_GE(d[0], 0.3);
  EXPECT_GE(d[1], 0.6);
  EXPECT_GE(d[2], 1.2);
  EXPECT_LT(d[0], d[2]);
  const std::string log = readFile(dir + "/logs/crash.log");
  std::size_t crashes = 0;
  for (const auto& l : lines(log)) crashes += l == "crashing";
  EXPECT_EQ(crashes, 4u);
}

TEST_F(LaunchTest, RequiredExitStopsTheRestWithItsCode) {
  writeFile(dir + "/sleeper.sh", "#!/bin/sh\necho $$ > " + dir + "/sleeper.pid\nexec sleep 60\n",
            true);
  writeFile(dir + "/boss.sh", "#!/bin/sh\nsleep 0.5\nexit 7\n", true);
  const pid_t pid = launch(
      "name: t\nprocesses:\n"
      "  - {name: sleeper, command: " +
      dir +
      "/sleeper.sh}\n"
      "  - {name: boss, command: " +
      dir + "/boss.sh, required: true, after: [sleeper]}\n");
  ASSERT_TRUE(waitLines(dir + "/sleeper.pid", 1, 10));
  const pid_t sleeper = std::stoi(readFile(dir + "/sleeper.pid"));
  auto code = pg.wait(pid, 15);
  ASSERT_TRUE(code) << readFile(dir + "/ms-launch.out");
  EXPECT_EQ(*code, 7);
  EXPECT_FALSE(pidAlive(sleeper)) << "the other process must be stopped";
  EXPECT_NE(readFile(dir + "/ms-launch.out").find("required process boss ended"),
            std::string::npos);
}

TEST_F(LaunchTest, SigintStopsProcessIgnoringSigtermAfterGrace) {
  writeFile(
      dir + "/stubborn.sh",
      "#!/bin/sh\ntrap '' TERM\necho $$ > " + dir + "/stub.pid\nwhile true; do sleep 0.05; done\n",
      true);
  const pid_t pid = launch("name: t\nprocesses:\n  - name: stub\n    command: " + dir +
                           "/stubborn.sh\n    stop: {signal: SIGTERM, grace_s: 1.0}\n");
  ASSERT_TRUE(waitLines(dir + "/stub.pid", 1, 10));
  const pid_t stub = std::stoi(readFile(dir + "/stub.pid"));
  ASSERT_TRUE(pidAlive(stub));
  const auto t0 = std::chrono::steady_clock::now();
  kill(pid, SIGINT);
  auto code = pg.wait(pid, 1.0 + 1.0 + 3.0);  // grace + 1 s, plus slack for a loaded machine
  const double took = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  std::printf("SIGINT -> launch exit: %.3f s (grace 1.0 s)\n", took);
  ASSERT_TRUE(code) << "ms-launch did not exit";
  EXPECT_EQ(*code, 0);
  EXPECT_FALSE(pidAlive(stub)) << "SIGTERM-ignoring child must have been killed";
  const std::string out = readFile(dir + "/ms-launch.out");
  EXPECT_NE(out.find("stub did not stop within 1.0 s: SIGKILL"), std::string::npos) << out;
  EXPECT_NE(out.find("stub stopped (code 137)"), std::string::npos) << out;
}

TEST_F(LaunchTest, OutputLandsInPerProcessLogAndPrefixedOnConsole) {
  writeFile(dir + "/talker.sh",
            "#!/bin/sh\necho \"to stdout $1\"\necho 'to stderr' >&2\nprintf 'no newline'\n", true);
  writeFile(dir + "/other.sh", "#!/bin/sh\necho other line\n", true);
  const pid_t pid = launch(
      "name: t\nprocesses:\n  - {name: talker, command: " + dir +
          "/talker.sh, args: [\"${word}\"]}\n  - {name: other, command: " + dir + "/other.sh}\n",
      {"--set", "word=xyzzy"});
  auto code = pg.wait(pid, 10);
  ASSERT_TRUE(code);
  EXPECT_EQ(*code, 0);
  const std::string log = readFile(dir + "/logs/talker.log");
  EXPECT_NE(log.find("to stdout xyzzy\n"), std::string::npos) << log;
  EXPECT_NE(log.find("to stderr\n"), std::string::npos) << log;
  EXPECT_NE(log.find("no newline"), std::string::npos) << log;
  EXPECT_EQ(log.find("other line"), std::string::npos) << "each process has its own log";
  EXPECT_NE(readFile(dir + "/logs/other.log").find("other line"), std::string::npos);
  const std::string out = readFile(dir + "/ms-launch.out");
  EXPECT_NE(out.find("[talker] to stdout xyzzy"), std::string::npos) << out;
  EXPECT_NE(out.find("[talker] to stderr"), std::string::npos) << out;
  EXPECT_NE(out.find("[other] other line"), std::string::npos) << out;
}

TEST_F(LaunchTest, StartOrderAfterProcessAndAfterChannel) {
  const std::string order = dir + "/order";
  for (const char* n : {"a", "b", "c"})
    writeFile(dir + "/" + n + ".sh",
              std::string("#!/bin/sh\necho ") + n + " >> " + order + "\nexec sleep 60\n", true);
  // b is listed first but must wait for a; c waits for a channel the test publishes.
  const pid_t pid = launch(
      "name: t\nprocesses:\n"
      "  - {name: b, command: " +
      dir +
      "/b.sh, after: [a], delay_s: 0.3}\n"
      "  - {name: c, command: " +
      dir +
      "/c.sh, after_channel: test.GO}\n"
      "  - {name: a, command: " +
      dir + "/a.sh}\n");
  ASSERT_TRUE(waitLines(order, 2, 10));
  std::this_thread::sleep_for(std::chrono::milliseconds(500));
  EXPECT_EQ(lines(readFile(order)), (std::vector<std::string>{"a", "b"}))
      << "c must not start before test.GO is seen";
  // test.GO is robot "test"'s channel: placed on that robot's port, not the base port, so
  // this also checks that ms-launch watches after_channel where the channel lives.
  ms::Bus l(pg.url());
  ASSERT_NE(l.urlOf("test.GO"), l.urlOf("SIM_STATUS"));
  motionstack::ping_t go{};
  go.size = 0;
  for (int i = 0; i < 5 && lines(readFile(order)).size() < 3; ++i) {
    l.publish("test.GO", &go);
    waitLines(order, 3, 1.0);
  }
  EXPECT_EQ(lines(readFile(order)), (std::vector<std::string>{"a", "b", "c"}));
  kill(pid, SIGTERM);
  auto code = pg.wait(pid, 10);
  ASSERT_TRUE(code);
  EXPECT_EQ(*code, 0);
}

TEST_F(LaunchTest, StatusCarriesPidsStatesAndRestartCounts) {
  writeFile(dir + "/sleeper.sh", "#!/bin/sh\necho $$ > " + dir + "/sleeper.pid\nexec sleep 60\n",
            true);
  writeFile(dir + "/crash.sh", "#!/bin/sh\nexit 1\n", true);
  Listener ls(pg.url());
  const pid_t pid = launch(
      "name: status_test\nprocesses:\n"
      "  - {name: sleeper, group: g1, command: " +
      dir +
      "/sleeper.sh}\n"
      "  - {name: crash, group: g2, command: " +
      dir + "/crash.sh, restart: {policy: on-failure, max_retries: 2, backoff_s: 0.05}}\n");
  ASSERT_TRUE(waitLines(dir + "/sleeper.pid", 1, 10));
  const int sleeper = std::stoi(readFile(dir + "/sleeper.pid"));
  auto st = ls.waitFor<procman_status_t>("PROCMAN_STATUS", 10, [](const procman_status_t& m) {
    const auto* c = find(m, "crash");
    const auto* s = find(m, "sleeper");
    return c && s && c->state == "failed" && s->state == "running" && s->rss > 0;
  });
  ASSERT_TRUE(st) << readFile(dir + "/ms-launch.out");
  EXPECT_EQ(st->launch, "status_test");
  EXPECT_EQ(st->n, 2);
  EXPECT_EQ(find(*st, "sleeper")->pid, sleeper);
  EXPECT_EQ(find(*st, "sleeper")->restarts, 0);
  EXPECT_EQ(find(*st, "sleeper")->group, "g1");
  EXPECT_GT(find(*st, "sleeper")->rss, 0);
  EXPECT_EQ(find(*st, "crash")->restarts, 2);
  EXPECT_EQ(find(*st, "crash")->exit_code, 1);
  // Periodic: at about 1 Hz while running.
  auto again = ls.collect<procman_status_t>("PROCMAN_STATUS", 2.5);
  EXPECT_GE(again.size(), 2u);
  kill(pid, SIGTERM);
  ASSERT_TRUE(pg.wait(pid, 10));
  EXPECT_FALSE(pidAlive(sleeper));
}

TEST_F(LaunchTest, IsolatedUrlReachesEveryChild) {
  writeFile(dir + "/url.sh", "#!/bin/sh\necho \"$LCM_DEFAULT_URL\" > " + dir + "/url.$1\n", true);
  const pid_t pid =
      launch("name: t\nprocesses:\n  - {name: u1, command: " + dir +
                 "/url.sh, args: [1]}\n  - {name: u2, command: " + dir + "/url.sh, args: [2]}\n",
             {"--isolated"});
  auto code = pg.wait(pid, 10);
  ASSERT_TRUE(code);
  const std::string u1 = readFile(dir + "/url.1"), u2 = readFile(dir + "/url.2");
  EXPECT_EQ(u1, u2);
  EXPECT_NE(u1.find("udpm://"), std::string::npos);
  EXPECT_NE(u1.find("recv_buf_size="), std::string::npos);
  EXPECT_EQ(u1.find(pg.url()), std::string::npos) << "--isolated picks its own port";
}

TEST_F(LaunchTest, OnlySelectsGroupsAndNames) {
  for (const char* n : {"a", "b", "c"})
    writeFile(dir + "/" + n + ".sh", std::string("#!/bin/sh\ntouch ") + dir + "/ran." + n + "\n",
              true);
  const pid_t pid = launch(
      "name: t\nprocesses:\n"
      "  - {name: a, group: sensors, command: " +
          dir +
          "/a.sh}\n"
          "  - {name: b, group: control, command: " +
          dir +
          "/b.sh, after: [a]}\n"
          "  - {name: c, group: control, command: " +
          dir + "/c.sh}\n",
      {"--only", "control"});
  ASSERT_TRUE(pg.wait(pid, 10));
  EXPECT_FALSE(std::ifstream(dir + "/ran.a").good());
  EXPECT_TRUE(std::ifstream(dir + "/ran.b").good()) << "a dependency outside --only is dropped";
  EXPECT_TRUE(std::ifstream(dir + "/ran.c").good());
}

TEST_F(LaunchTest, MalformedFileOrMissingExecutableStartsNothing) {
  writeFile(dir + "/marker.sh", "#!/bin/sh\ntouch " + dir + "/started\nexec sleep 30\n", true);
  struct Case {
    std::string yaml, must_name;
  };
  const std::string first = "  - {name: marker, command: " + dir + "/marker.sh}\n";
  const std::vector<Case> cases = {
      {"name: t\nprocesses:\n" + first + "  - {name: x, command: no-such-exe-ms}\n",
       "'no-such-exe-ms' not found"},
      {"name: t\nprocesses:\n" + first + "  - {name: x, command: /bin/true, restrat: {}}\n",
       "restrat"},
      {"name: t\nprocesses:\n" + first + "  - {name: x, command: [unclosed\n", "parse error"},
      {"name: t\nprocesses:\n" + first + "  - {name: x, command: \"${nope}\"}\n", "${nope}"},
      {"name: t\nprocesses:\n" + first + "  - {name: x, command: /bin/true, after: [ghost]}\n",
       "ghost"},
      {"name: t\nprocesses:\n" + first +
           "  - {name: x, command: /bin/true, restart: {policy: sometimes}}\n",
       "sometimes"},
      {"name: t\nprocesses:\n" + first + "  - {name: marker, command: /bin/true}\n", "duplicate"},
      {"name: t\nprocesses:\n" + first + "  - {name: x, command: /bin/true, rt_priority: 100}\n",
       "rt_priority"},
      {"name: t\nprocesses:\n" + first +
           "  - {name: x, command: /bin/true, rt_priority: 5, rt_when: sometimes}\n",
       "rt_when"},
  };
  for (const auto& c : cases) {
    const pid_t pid = launch(c.yaml);
    auto code = pg.wait(pid, 10);
    ASSERT_TRUE(code);
    EXPECT_EQ(*code, 2) << c.yaml;
    const std::string out = readFile(dir + "/ms-launch.out");
    EXPECT_NE(out.find(dir + "/test.yaml"), std::string::npos) << "names the file: " << out;
    EXPECT_NE(out.find(c.must_name), std::string::npos) << out;
    EXPECT_NE(out.find("nothing started"), std::string::npos) << out;
    EXPECT_FALSE(std::ifstream(dir + "/started").good()) << "started something for " << c.yaml;
  }
  // The missing file itself.
  const pid_t pid = pg.spawn(bin("ms-launch"), {dir + "/absent.yaml"}, dir + "/absent.out");
  auto code = pg.wait(pid, 10);
  ASSERT_TRUE(code);
  EXPECT_EQ(*code, 2);
  EXPECT_NE(readFile(dir + "/absent.out").find("absent.yaml: cannot open"), std::string::npos);
}

// rt_priority (issue 15): the process runs under SCHED_FIFO at that priority (its own
// children do not inherit it); rt_when: active hands the priority to the module in
// MS_RT_PRIORITY_WHEN_ACTIVE instead; --no-rt starts everything with normal scheduling.
TEST_F(LaunchTest, RtPriorityRunsTheProcessUnderSchedFifo) {
  if (!ms::test::canUseSchedFifo())
    GTEST_SKIP() << "this process may not use SCHED_FIFO (needs root with CAP_SYS_NICE)";
  // Field 40 of /proc/PID/stat is rt_priority, 41 the policy (1 = SCHED_FIFO); the shell's
  // comm has no spaces, so plain field counting works.
  writeFile(dir + "/sched.sh",
            "#!/bin/sh\nsleep 0.3\n"
            "echo \"$1 $(cut -d' ' -f40,41 /proc/$$/stat) when=$MS_RT_PRIORITY_WHEN_ACTIVE\"\n"
            "sleep 0.5\n",
            true);
  const std::string yaml =
      "name: t\nprocesses:\n"
      "  - {name: rt, command: " +
      dir +
      "/sched.sh, args: [rt], rt_priority: 7}\n"
      "  - {name: plain, command: " +
      dir +
      "/sched.sh, args: [plain]}\n"
      "  - {name: active, command: " +
      dir + "/sched.sh, args: [active], rt_priority: 9, rt_when: active}\n";
  for (const bool no_rt : {false, true}) {
    SCOPED_TRACE(no_rt ? "--no-rt" : "default");
    const pid_t pid =
        launch(yaml, no_rt ? std::vector<std::string>{"--no-rt"} : std::vector<std::string>{});
    ASSERT_TRUE(pg.wait(pid, 15));
    const std::string out = readFile(dir + "/ms-launch.out");
    EXPECT_NE(out.find(no_rt ? "rt 0 0 when=" : "rt 7 1 when="), std::string::npos) << out;
    EXPECT_NE(out.find("plain 0 0 when="), std::string::npos) << out;
    EXPECT_NE(out.find(no_rt ? "active 0 0 when=\n" : "active 0 0 when=9"), std::string::npos)
        << out;
  }
}

// --control-cpus (issue 15): every process with an rt_priority (rt_when: active too) runs on
// those CPUs, the others where ms-launch may; --no-rt (the real-time setup off) pins nothing;
// a malformed list is a usage error.
TEST_F(LaunchTest, ControlCpusPinTheControlPathOnly) {
  const auto all = ms::allowedCpus();
  if (all.size() < 2) GTEST_SKIP() << "needs 2 CPUs to tell a pinned process from the others";
  const std::string every = ms::formatCpuList(all), control = std::to_string(all.back());
  writeFile(dir + "/cpus.sh",
            "#!/bin/sh\nsleep 0.3\n"
            "echo \"$1 cpus=$(grep Cpus_allowed_list /proc/$$/status | cut -f2)\"\nsleep 0.3\n",
            true);
  const std::string yaml =
      "name: t\nprocesses:\n  - {name: rt, command: " + dir +
      "/cpus.sh, args: [rt], rt_priority: 7}\n  - {name: plain, command: " + dir +
      "/cpus.sh, args: [plain]}\n  - {name: active, command: " + dir +
      "/cpus.sh, args: [active], rt_priority: 9, rt_when: active}\n";
  for (const bool no_rt : {false, true}) {
    SCOPED_TRACE(no_rt ? "--no-rt" : "default");
    std::vector<std::string> args = {"--control-cpus", control};
    if (no_rt) args.push_back("--no-rt");
    const pid_t pid = launch(yaml, args);
    ASSERT_TRUE(pg.wait(pid, 15));
    const std::string out = readFile(dir + "/ms-launch.out");
    const std::string pinned = no_rt ? every : control;
    EXPECT_NE(out.find("rt cpus=" + pinned + "\n"), std::string::npos) << out;
    EXPECT_NE(out.find("active cpus=" + pinned + "\n"), std::string::npos) << out;
    EXPECT_NE(out.find("plain cpus=" + every + "\n"), std::string::npos) << out;
  }
  for (const char* bad : {"x", "1-0", "0,", "-1"}) {
    const pid_t pid = launch(yaml, {"--control-cpus", bad});
    auto code = pg.wait(pid, 10);
    ASSERT_TRUE(code) << bad;
    EXPECT_EQ(*code, 2) << bad;
    EXPECT_NE(readFile(dir + "/ms-launch.out").find("--control-cpus"), std::string::npos) << bad;
  }
}

TEST(LaunchFile, SubstitutionAndResolution) {
  const std::map<std::string, std::string> v = {{"robot", "omni2"}, {"d", "/x"}};
  EXPECT_EQ(ms::launch::substitute("${robot}.STATE", v, "w"), "omni2.STATE");
  EXPECT_EQ(ms::launch::substitute("$${robot} ${d}/a", v, "w"), "${robot} /x/a");
  EXPECT_THROW(ms::launch::substitute("${missing}", v, "w"), ms::launch::LaunchError);
  EXPECT_THROW(ms::launch::substitute("${robot", v, "w"), ms::launch::LaunchError);
  const std::string sh = ms::launch::resolveCommand("sh", "/nonexistent");
  EXPECT_EQ(sh.substr(sh.size() - 3), "/sh");
  EXPECT_EQ(ms::launch::resolveCommand("ms-launch", MS_BIN_DIR),
            std::string(MS_BIN_DIR) + "/ms-launch");
  EXPECT_EQ(ms::launch::resolveCommand("definitely-not-here-ms", MS_BIN_DIR), "");
  EXPECT_EQ(ms::launch::signalFromName("SIGINT"), SIGINT);
  EXPECT_EQ(ms::launch::signalFromName("TERM"), SIGTERM);
  EXPECT_EQ(ms::launch::signalFromName("SIGFOO"), -1);

  const std::string dir = tempDir("launchfile");
  writeFile(dir + "/l.yaml",
            "name: omni\nvars: {robot: omni1, p: \"${launch_dir}/params\"}\nprocesses:\n"
            "  - {name: a, command: sh, args: [--robot, \"${robot}\", \"${p}\"]}\n");
  ms::launch::LoadOptions o;
  o.set["robot"] = "omni7";
  o.bin_dir = MS_BIN_DIR;
  const auto s = ms::launch::loadLaunchFile(dir + "/l.yaml", o);
  ASSERT_EQ(s.processes.size(), 1u);
  EXPECT_EQ(s.processes[0].args, (std::vector<std::string>{"--robot", "omni7", dir + "/params"}));
  EXPECT_EQ(s.processes[0].exe, sh);
}

TEST_F(LaunchTest, LcmLoggerRunsAsAnOrdinaryEntry) {
  // Debian's lcm-logger takes the URL from LCM_DEFAULT_URL, which ms-launch sets.
  const pid_t pid = launch(
      "name: t\nprocesses:\n  - name: logger\n    command: lcm-logger\n"
      "    args: [-f, \"${log_dir}/rec.lcm\"]\n    stop: {signal: SIGINT, grace_s: 3}\n",
      {"--lcm-url", pg.url()});
  // Debian's lcm-logger records one port, the base URL's: the world channels
  // (docs/CONTRACTS.md "Where channels live").
  ms::Bus l(pg.url());
  motionstack::ping_t m{};
  m.size = 0;
  // Publish until the logger has written something, then a known number more.
  const std::string rec = dir + "/logs/rec.lcm";
  for (int i = 0; i < 100; ++i) {
    m.seq = -1;
    l.publish("TEST_WARMUP", &m);
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
    std::ifstream f(rec, std::ios::ate | std::ios::binary);
    if (f && f.tellg() > 0) break;
  }
  for (int i = 0; i < 10; ++i) {
    m.seq = i;
    l.publish("TEST_DATA", &m);
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
  std::this_thread::sleep_for(std::chrono::milliseconds(300));
  kill(pid, SIGINT);
  auto code = pg.wait(pid, 10);
  ASSERT_TRUE(code);
  EXPECT_EQ(*code, 0);
  lcm::LogFile log(rec, "r");
  ASSERT_TRUE(log.good()) << readFile(dir + "/ms-launch.out");
  int data = 0;
  while (const lcm::LogEvent* ev = log.readNextEvent()) data += ev->channel == "TEST_DATA";
  EXPECT_EQ(data, 10);
}
