// ms-posture as a process over loopback LCM (this test plays the sim and range_fusion).
#include <gtest/gtest.h>

#include <chrono>
#include <cmath>
#include <fstream>
#include <map>

#include "harness.h"
#include "motionstack/controller_cmd_t.hpp"
#include "motionstack/node_status_t.hpp"
#include "motionstack/obstacle_list_t.hpp"
#include "motionstack/robot_state_t.hpp"
#include "motionstack/task_t.hpp"
#include "ms/lcm_url.h"

using namespace ms::test;
namespace mt = motionstack;

namespace {
constexpr int64_t T = 20000;

struct Rig {
  std::string url = ms::isolatedUrl();
  ProcessGroup g{url};
  Listener l{url};
  pid_t pid = 0;
  // LCM drops messages that arrive while no subscription exists for their channel, so
  // commands are collected from the start rather than waited for after each publish.
  std::map<int64_t, mt::controller_cmd_t> cmds;
  explicit Rig(bool with_obstacles) {
    ms::test::bigQueue(l.lcm().subscribeFunction(
        "r1.CMD_POSTURE",
        +[](const lcm::ReceiveBuffer* rb, const std::string&,
            std::map<int64_t, mt::controller_cmd_t>* m) {
          mt::controller_cmd_t c;
          try {
            if (c.decode(rb->data, 0, rb->data_size) < 0) return;
          } catch (...) {
            return;
          }
          (*m)[c.ref_utime] = c;
        },
        &cmds));
    std::vector<std::string> args = {"--robot", "r1"};
    if (!with_obstacles) {
      const std::string f = tempDir("posture") + "/posture.yaml";
      std::ofstream(f) << "obstacles_input: none\n";
      args.insert(args.end(), {"--params", f});
    }
    pid = g.spawn(bin("ms-posture"), args);
    EXPECT_TRUE(l.waitFor<mt::node_status_t>("r1.NODE_STATUS", 10).has_value()) << g.logOf(pid);
  }
  void state(int64_t u, double x, double y) {
    mt::robot_state_t s{};
    s.utime = u;
    s.robot = "r1";
    s.x = x;
    s.y = y;
    l.lcm().publish("r1.STATE", &s);
  }
  void obstacles(int64_t u, double x, double y) {
    mt::obstacle_list_t o{};
    o.utime = u;
    o.robot = "r1";
    mt::obstacle_t ob{};
    ob.id = 1;
    ob.x = x;
    ob.y = y;
    ob.r = 0.2;
    o.obstacles.push_back(ob);
    o.n = 1;
    l.lcm().publish("r1.OBSTACLES", &o);
  }
  void task(const std::string& name, double gx, double gy) {
    mt::task_t t{};
    t.robot = "r1";
    t.task = name;
    t.has_goal = true;
    t.goal_x = gx;
    t.goal_y = gy;
    l.lcm().publish("r1.TASK", &t);
  }
  std::optional<mt::controller_cmd_t> cmd(int64_t u, double timeout = 5) {
    const auto end = std::chrono::steady_clock::now() + std::chrono::duration<double>(timeout);
    while (!cmds.count(u) && std::chrono::steady_clock::now() < end) l.lcm().handleTimeout(20);
    if (!cmds.count(u)) return std::nullopt;
    return cmds[u];
  }
  void spin(int ms) {
    const auto end = std::chrono::steady_clock::now() + std::chrono::milliseconds(ms);
    while (std::chrono::steady_clock::now() < end) l.lcm().handleTimeout(10);
  }
};
}  // namespace

TEST(PostureProcess, StabilizeActiveThenRejectsNaNAndOutOfFieldGoals) {
  Rig r(false);
  r.state(T, 0, 0);
  auto c = r.cmd(T);
  ASSERT_TRUE(c) << r.g.logOf(r.pid);
  EXPECT_EQ(c->status, mt::controller_cmd_t::IDLE);
  EXPECT_EQ(c->controller, "POSTURE");
  r.task("stabilize", 1.0, 0.0);
  r.spin(50);
  r.state(2 * T, 0, 0);
  c = r.cmd(2 * T);
  ASSERT_TRUE(c);
  EXPECT_EQ(c->status, mt::controller_cmd_t::ACTIVE) << c->info;
  EXPECT_GT(c->vx, 0.0);
  EXPECT_NEAR(c->vy, 0.0, 1e-12);
  r.task("stabilize", NAN, 0.0);
  r.spin(50);
  r.state(3 * T, 0, 0);
  c = r.cmd(3 * T);
  ASSERT_TRUE(c);
  EXPECT_EQ(c->status, mt::controller_cmd_t::FAILED);
  EXPECT_NE(c->info.find("goal_x"), std::string::npos) << c->info;
  EXPECT_EQ(c->vx, 0.0);
  r.task("stabilize", 0.0, 7.0);
  r.spin(50);
  r.state(4 * T, 0, 0);
  c = r.cmd(4 * T);
  ASSERT_TRUE(c);
  EXPECT_EQ(c->status, mt::controller_cmd_t::FAILED);
  EXPECT_NE(c->info.find("outside the field"), std::string::npos) << c->info;
  // The rejections are counted in NODE_STATUS.
  auto st = r.l.waitFor<mt::node_status_t>(
      "r1.NODE_STATUS", 5, [](const mt::node_status_t& s) { return s.rejected >= 2; });
  EXPECT_TRUE(st);
  r.task("intercept", 0.0, 0.0);
  r.spin(50);
  r.state(5 * T, 0, 0);
  c = r.cmd(5 * T);
  ASSERT_TRUE(c);
  EXPECT_EQ(c->status, mt::controller_cmd_t::IDLE);
}

TEST(PostureProcess, WaitsForObstaclesOfTheSameTickAndAvoids) {
  Rig r(true);
  r.task("stabilize", 3.0, 0.0);
  r.spin(50);
  r.state(T, 0, 0);
  EXPECT_FALSE(r.cmd(T, 0.5)) << "fired without the tick's OBSTACLES";
  r.obstacles(T, 1.5, 0.05);  // straight ahead, slightly left: pass on the right
  auto c = r.cmd(T);
  ASSERT_TRUE(c) << r.g.logOf(r.pid);
  EXPECT_EQ(c->status, mt::controller_cmd_t::ACTIVE);
  EXPECT_NE(c->info.find("detour"), std::string::npos) << c->info;
  EXPECT_LT(c->vy, 0.0);
  EXPECT_GT(c->vx, 0.0);
}
