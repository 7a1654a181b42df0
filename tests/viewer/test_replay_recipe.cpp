// The README's record-and-replay recipe (tools/README.md, "Record, look, replay"), typed
// as a user would: each command below must appear verbatim in the README, and is run as
// written (on an isolated URL instead of the exported default). The replayed log drives a
// fresh stack: ACTUATION is non-zero. Without TASK in the replay (the old recipe) every
// ACTUATION is zero, which is why the recipe replays it.
#include <gtest/gtest.h>

#include <cmath>
#include <thread>

#include "motionstack/actuation_t.hpp"
#include "motionstack/node_status_t.hpp"
#include "viewer_support.h"

using namespace ms::test;

namespace {

// A small shell-word splitter for the recipe lines: '…' literal, "…" with $LCM_DEFAULT_URL
// expanded, a trailing "&" or "# comment" dropped.
std::vector<std::string> words(const std::string& line, const std::string& url) {
  std::vector<std::string> out;
  std::string cur;
  bool have = false;
  for (std::size_t i = 0; i < line.size(); ++i) {
    const char c = line[i];
    if (c == '\'') {
      const std::size_t e = line.find('\'', i + 1);
      cur += line.substr(i + 1, e - i - 1);
      i = e;
      have = true;
    } else if (c == '"') {
      const std::size_t e = line.find('"', i + 1);
      std::string q = line.substr(i + 1, e - i - 1);
      if (q == "$LCM_DEFAULT_URL") q = url;
      cur += q;
      i = e;
      have = true;
    } else if (c == ' ') {
      if (have) out.push_back(cur);
      cur.clear();
      have = false;
    } else if ((c == '#' || c == '&') && !have) {
      break;
    } else {
      cur += c;
      have = true;
    }
  }
  if (have) out.push_back(cur);
  return out;
}

// Spawns a recipe line as if typed in the source tree: build/bin/X -> the built X, other
// commands from /usr/bin, tools/…, robots/… and sim/… in the source tree, run.lcm -> `log`.
pid_t run(ProcessGroup& pg, const std::string& line, const std::string& log,
          const std::string& out) {
  auto w = words(line, pg.url());
  std::string exe = w[0];
  if (exe.rfind("build/bin/", 0) == 0)
    exe = bin(exe.substr(10));
  else
    exe = "/usr/bin/" + exe;
  std::vector<std::string> args;
  for (std::size_t i = 1; i < w.size(); ++i) {
    if (w[i] == "run.lcm")
      args.push_back(log);
    else if (w[i].rfind("tools/", 0) == 0 || w[i].rfind("sim/", 0) == 0 ||
             w[i].rfind("robots/", 0) == 0)
      args.push_back(src(w[i]));
    else
      args.push_back(w[i]);
  }
  return pg.spawn(exe, args, out);
}

// Waits until the three modules of the diffdrive stack publish NODE_STATUS.
bool stackUp(Listener& ls, double timeout_s) {
  std::set<std::string> nodes;
  const auto end = std::chrono::steady_clock::now() + std::chrono::duration<double>(timeout_s);
  while (nodes.size() < 3 && std::chrono::steady_clock::now() < end) {
    auto s = ls.waitFor<motionstack::node_status_t>("dd1.NODE_STATUS", 0.5);
    if (s) nodes.insert(s->node);
  }
  return nodes.size() == 3;
}

// Replays the log with `player_line` into a fresh stack; returns the ACTUATIONs seen.
std::vector<motionstack::actuation_t> replay(const std::string& dir, const std::string& log,
                                             const std::string& stack_line,
                                             const std::string& player_line) {
  // The recipe's `export MS_LCM_PLACEMENT=flat`: lcm-logplayer plays every channel on one
  // URL, so the fresh stack (inheriting this environment) and the listener use that URL.
  setenv("MS_LCM_PLACEMENT", "flat", 1);
  struct Unset {
    ~Unset() { unsetenv("MS_LCM_PLACEMENT"); }
  } unset;
  ProcessGroup pg(ms::isolatedUrl());
  Listener ls(pg.url());
  ls.listen("dd1.NODE_STATUS");
  std::vector<motionstack::actuation_t> acts;
  ms::test::bigQueue(ls.lcm().subscribeFunction(
      "dd1.ACTUATION",
      +[](const lcm::ReceiveBuffer* rb, const std::string&,
          std::vector<motionstack::actuation_t>* a) {
        motionstack::actuation_t m;
        if (m.decode(rb->data, 0, rb->data_size) >= 0) a->push_back(m);
      },
      &acts));
  const pid_t stack = run(pg, stack_line, log, dir + "/replay_stack.out");
  EXPECT_TRUE(stackUp(ls, 30)) << readFile(dir + "/replay_stack.out");
  const pid_t player = run(pg, player_line, log, dir + "/player.out");
  const auto end = std::chrono::steady_clock::now() + std::chrono::seconds(120);
  while (pg.alive(player) && std::chrono::steady_clock::now() < end) ls.lcm().handleTimeout(20);
  while (ls.lcm().handleTimeout(300) > 0) {
  }
  pg.stop(stack);
  return acts;
}

}  // namespace

TEST(ReplayRecipe, TheReadmeRecipeRecordsARunAndItsReplayDrivesAFreshStack) {
  const std::string readme = readFile(src("tools/README.md"));
  const std::string logger = "build/bin/ms-logger run.lcm &";
  const std::string stack =
      "build/bin/ms-launch robots/diffdrive/stack.yaml --set robot=dd1 --quiet &";
  const std::string sim = "build/bin/ms-sim sim/scenarios/diffdrive_free_left.yaml";
  const std::string player =
      R"(lcm-logplayer -l "$LCM_DEFAULT_URL" -e '^dd1\.(TASK|STATE|RANGES3)$' run.lcm)";
  const std::string flat =
      "export MS_LCM_PLACEMENT=flat           # every channel on the base URL, as lcm-logplayer "
      "plays";
  for (const auto& l : {logger, stack, sim, player, flat})
    ASSERT_NE(readme.find("\n" + l + "\n"), std::string::npos) << "not in tools/README.md: " << l;
  // The wrong advice is gone.
  EXPECT_EQ(readme.find("lcm-logger -i"), std::string::npos);

  const std::string dir = tempDir("replay_recipe");
  const std::string log = dir + "/run.lcm";
  {
    ProcessGroup pg(ms::isolatedUrl());
    Listener ls(pg.url());
    ls.listen("dd1.NODE_STATUS");
    const pid_t lg = run(pg, logger, log, dir + "/logger.out");
    const pid_t st = run(pg, stack, log, dir + "/stack.out");
    // A user types the sim's line after the stack's: wait until its three modules are up (a
    // sim started at once could see the arbiter answer before the controller subscribed to
    // the task, and the recorded robot never moved: seen once under load).
    EXPECT_TRUE(stackUp(ls, 30)) << readFile(dir + "/stack.out");
    const pid_t sm = run(pg, sim, log, dir + "/sim.out");
    auto code = pg.wait(sm, 240);
    ASSERT_TRUE(code) << "sim did not finish";
    EXPECT_EQ(*code, 0) << readFile(dir + "/sim.out");
    std::this_thread::sleep_for(std::chrono::milliseconds(300));  // the logger writes the tail
    pg.stop(st);
    pg.stop(lg);
  }
  auto acts = replay(dir, log, stack, player);
  ASSERT_GT(acts.size(), 100u) << readFile(dir + "/player.out");
  double vmax = 0;
  for (const auto& a : acts) vmax = std::max(vmax, std::fabs(a.vx));
  EXPECT_GT(vmax, 0.4) << "the replayed run should drive at v = 0.5 m/s";

  // The old recipe (sensors only): the fresh stack gets no task and never moves.
  const std::string old_player =
      R"(lcm-logplayer -l "$LCM_DEFAULT_URL" -e '^dd1\.(STATE|RANGES3)$' run.lcm)";
  acts = replay(dir, log, stack, old_player);
  ASSERT_GT(acts.size(), 100u);
  vmax = 0;
  for (const auto& a : acts) vmax = std::max(vmax, std::fabs(a.vx));
  EXPECT_EQ(vmax, 0.0) << "without TASK nothing should drive";
}
