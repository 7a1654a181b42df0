// ms-replay: a deterministic module replayed on its own log reproduces its outputs byte
// for byte; a changed module is caught. Plain lcm-logplayer replays the same log.
#include <gtest/gtest.h>

#include <chrono>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <set>
#include <thread>

#include "harness.h"
#include "motionstack/controller_cmd_t.hpp"
#include "motionstack/node_status_t.hpp"
#include "motionstack/robot_state_t.hpp"
#include "motionstack/task_t.hpp"
#include "ms/lcm_url.h"

using namespace ms::test;

namespace {

// Records a lock-step run of ms-test-lowpass: TASK, then `n` STATE ticks, each answered.
std::string recordRun(const std::string& dir, int n) {
  ProcessGroup pg(ms::isolatedUrl());
  Listener ls(pg.url());
  const std::string log = dir + "/log.lcm";
  const pid_t logger = pg.spawn(bin("ms-logger"), {"--force", log}, dir + "/logger.out");
  // The logger listens on every placed port once it records a world-port message (it
  // subscribes that port last): warm up until it does.
  for (int i = 0;
       i < 500 && (!std::filesystem::exists(log) || std::filesystem::file_size(log) == 0); ++i) {
    motionstack::task_t probe{};
    ls.lcm().publish("WARMUP", &probe);
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  const pid_t mod = pg.spawn(bin("ms-test-lowpass"), {"--robot", "bot"}, dir + "/mod.out");
  EXPECT_TRUE(ls.waitFor<motionstack::node_status_t>("bot.NODE_STATUS", 10)) << "module not up";
  motionstack::task_t task{};
  task.robot = "bot";
  task.task = "stabilize";
  ls.lcm().publish("bot.TASK", &task);
  // A standing subscription: the answer may arrive before a per-call one would exist.
  std::set<int64_t> answered;
  ms::test::bigQueue(ls.lcm().subscribeFunction(
      "bot.CMD_LOWPASS",
      +[](const lcm::ReceiveBuffer* rb, const std::string&, std::set<int64_t>* a) {
        motionstack::controller_cmd_t c;
        if (c.decode(rb->data, 0, rb->data_size) >= 0) a->insert(c.ref_utime);
      },
      &answered));
  for (int k = 0; k < n; ++k) {
    motionstack::robot_state_t s{};
    s.utime = 20000LL * k;
    s.robot = "bot";
    s.x = std::sin(0.1 * k);
    s.y = 0.01 * k;
    s.theta = 0.05 * k;
    ls.lcm().publish("bot.STATE", &s);
    const auto end = std::chrono::steady_clock::now() + std::chrono::seconds(5);
    while (!answered.count(s.utime) && std::chrono::steady_clock::now() < end)
      ls.lcm().handleTimeout(10);
    EXPECT_TRUE(answered.count(s.utime)) << "tick " << k;
  }
  // Let the logger write the last answers before it is stopped.
  std::this_thread::sleep_for(std::chrono::milliseconds(300));
  pg.stop(mod);
  pg.stop(logger);
  return log;
}

}  // namespace

TEST(Replay, DeterministicModuleReproducesItsOutputsExactly) {
  const std::string dir = tempDir("replay");
  const std::string log = recordRun(dir, 60);
  ProcessGroup pg(ms::isolatedUrl());
  const pid_t ok =
      pg.spawn(bin("ms-replay"), {log, "--modules", "ms-test-lowpass"}, dir + "/ok.out");
  auto code = pg.wait(ok, 120);
  ASSERT_TRUE(code);
  const std::string out = readFile(dir + "/ok.out");
  EXPECT_EQ(*code, 0) << out;
  EXPECT_NE(out.find("bot.CMD_LOWPASS"), std::string::npos) << out;
  EXPECT_NE(out.find("60 of 60 identical"), std::string::npos) << out;
  EXPECT_NE(out.find("MATCH"), std::string::npos) << out;

  // The same module with another gain is a different module: caught and located.
  const pid_t bad = pg.spawn(bin("ms-replay"), {log, "--modules", "ms-test-lowpass --gain 0.5"},
                             dir + "/bad.out");
  code = pg.wait(bad, 120);
  ASSERT_TRUE(code);
  const std::string bout = readFile(dir + "/bad.out");
  EXPECT_EQ(*code, 1) << bout;
  EXPECT_NE(bout.find("MISMATCH"), std::string::npos) << bout;
  EXPECT_NE(bout.find("first difference at utime 20000"), std::string::npos)
      << "tick 0 has x = 0 for both gains; tick 1 differs: " << bout;
}

TEST(Replay, UsageErrors) {
  const std::string dir = tempDir("replay_usage");
  ProcessGroup pg(ms::isolatedUrl());
  auto run = [&](std::vector<std::string> args) {
    const pid_t p = pg.spawn(bin("ms-replay"), args, dir + "/u.out");
    auto c = pg.wait(p, 30);
    return c ? *c : -1;
  };
  EXPECT_EQ(run({dir + "/none.lcm", "--modules", "ms-test-lowpass"}), 2);
  EXPECT_NE(readFile(dir + "/u.out").find("cannot open"), std::string::npos);
  const std::string log = recordRun(dir, 3);
  EXPECT_EQ(run({log, "--modules", "no-such-module-ms"}), 2);
  EXPECT_NE(readFile(dir + "/u.out").find("'no-such-module-ms' not found"), std::string::npos);
  EXPECT_EQ(run({log, "--modules", "sleep 100"}), 2);
  EXPECT_NE(readFile(dir + "/u.out").find("--outputs"), std::string::npos);
}

TEST(Replay, PlainLcmLogplayerRepublishesTheLog) {
  const std::string dir = tempDir("logplayer");
  const std::string log = recordRun(dir, 20);
  // lcm-logplayer publishes every channel on the one URL it is given: listeners see the
  // robot channels there only without channel placement (the README's recipe).
  setenv("MS_LCM_PLACEMENT", "flat", 1);
  ProcessGroup pg(ms::isolatedUrl());
  Listener ls(pg.url());
  int states = 0, cmds = 0;
  ms::test::bigQueue(ls.lcm().subscribeFunction(
      "bot.STATE", +[](const lcm::ReceiveBuffer*, const std::string&, int* n) { ++*n; }, &states));
  ms::test::bigQueue(ls.lcm().subscribeFunction(
      "bot.CMD_LOWPASS", +[](const lcm::ReceiveBuffer*, const std::string&, int* n) { ++*n; },
      &cmds));
  const pid_t p =
      pg.spawn("/usr/bin/lcm-logplayer", {"-l", pg.url(), "-s", "4", log}, dir + "/lp.out");
  const auto end = std::chrono::steady_clock::now() + std::chrono::seconds(20);
  while (pg.alive(p) && std::chrono::steady_clock::now() < end) ls.lcm().handleTimeout(20);
  while (ls.lcm().handleTimeout(200) > 0) {  // drain: one message per call
  }
  EXPECT_EQ(states, 20);
  EXPECT_EQ(cmds, 20);
}

#ifdef MS_HAVE_SIM
// A real module on a real lock-step log: ms-scenario runs ms-sim with an arbiter-only
// stack, then the arbiter replayed alone reproduces ACTUATION and ARBITER_STATUS exactly.
TEST(Replay, ArbiterReproducesItsOutputsOnASimulatorLog) {
  const std::string dir = tempDir("replay_sim");
  std::ofstream(dir + "/s.yaml")
      << "name: replay_sim\nduration_s: 0.6\nseed: 5\n"
         "robots:\n  - name: dd1\n    model: diffdrive\n    pose: [0, 0, 0]\n"
         "    control_period_s: 0.02\n    stack: "
      << src("tests/tools/data/arbiter_stack.yaml")
      << "\n    task: {task: stop}\nend: {type: duration}\n";
  ProcessGroup pg(ms::isolatedUrl());
  const pid_t run = pg.spawn(
      bin("ms-scenario"), {dir + "/s.yaml", "--out", dir + "/out", "--no-plots"}, dir + "/run.out");
  auto code = pg.wait(run, 120);
  ASSERT_TRUE(code);
  ASSERT_EQ(*code, 0) << readFile(dir + "/run.out");
  const pid_t rp = pg.spawn(bin("ms-replay"), {dir + "/out/log.lcm", "--modules", "ms-arbiter"},
                            dir + "/replay.out");
  code = pg.wait(rp, 120);
  ASSERT_TRUE(code);
  const std::string out = readFile(dir + "/replay.out");
  EXPECT_EQ(*code, 0) << out;
  EXPECT_NE(out.find("dd1.ACTUATION                31 of 31 identical"), std::string::npos) << out;
  EXPECT_NE(out.find("dd1.ARBITER_STATUS           31 of 31 identical"), std::string::npos) << out;
}
#endif

// Issue 11.10: a reordered log with duplicated events used to wait its timeout on every
// tick and leave /tmp/ms-replay-XXXXXX behind. Now: replayed in utime order, duplicates
// once, a match, and the temporary directory is gone.
TEST(Replay, ReorderedAndDuplicatedLogStillMatchesAndCleansUp) {
  const std::string dir = tempDir("replay_reorder");
  const std::string log = recordRun(dir, 30);
  std::vector<std::pair<std::string, std::vector<uint8_t>>> evs;
  {
    lcm::LogFile in(log, "r");
    ASSERT_TRUE(in.good());
    while (const lcm::LogEvent* ev = in.readNextEvent()) {
      const auto* p = static_cast<const uint8_t*>(ev->data);
      evs.push_back({ev->channel, std::vector<uint8_t>(p, p + ev->datalen)});
    }
  }
  // Swap neighbours pairwise (STATE k+1 before the answer of k, ...) and duplicate every
  // 4th event.
  for (std::size_t i = 0; i + 1 < evs.size(); i += 2) std::swap(evs[i], evs[i + 1]);
  const std::string bad = dir + "/shuffled.lcm";
  {
    lcm::LogFile out(bad, "w");
    int64_t n = 0;
    for (std::size_t i = 0; i < evs.size(); ++i)
      for (int rep = 0; rep < (i % 4 == 0 ? 2 : 1); ++rep) {
        lcm::LogEvent ev;
        ev.eventnum = n++;
        ev.timestamp = n;
        ev.channel = evs[i].first;
        ev.datalen = static_cast<int32_t>(evs[i].second.size());
        ev.data = evs[i].second.data();
        out.writeEvent(&ev);
      }
  }
  ProcessGroup pg(ms::isolatedUrl());
  const pid_t p =
      pg.spawn(bin("ms-replay"), {bad, "--modules", "ms-test-lowpass"}, dir + "/reorder.out");
  auto code = pg.wait(p, 60);
  ASSERT_TRUE(code);
  const std::string out = readFile(dir + "/reorder.out");
  EXPECT_EQ(*code, 0) << out;
  EXPECT_NE(out.find("30 of 30 identical"), std::string::npos) << out;
  EXPECT_NE(out.find("duplicated log events replayed once"), std::string::npos) << out;
  EXPECT_EQ(out.find("timed out"), std::string::npos) << out;
  const auto at = out.find("module logs in ");
  ASSERT_NE(at, std::string::npos) << out;
  const std::string tmp = out.substr(at + 15, out.find(' ', at + 15) - at - 15);
  EXPECT_EQ(tmp.rfind("/tmp/ms-replay-", 0), 0u) << tmp;
  EXPECT_FALSE(std::filesystem::exists(tmp)) << tmp << " left behind";
}
