// ms-arbiter as a process over loopback LCM: this test plays the sim (STATE ticks) and a
// controller (CMD_POSTURE), then "kills" the controller.
#include <gtest/gtest.h>

#include <cmath>

#include "harness.h"
#include "motionstack/actuation_t.hpp"
#include "motionstack/arbiter_status_t.hpp"
#include "motionstack/controller_cmd_t.hpp"
#include "motionstack/node_status_t.hpp"
#include "motionstack/robot_state_t.hpp"
#include "motionstack/task_t.hpp"
#include "ms/lcm_url.h"

using namespace ms::test;

namespace {
struct Rig {
  std::string url = ms::isolatedUrl();
  ProcessGroup g{url};
  Listener l{url};
  pid_t arb = 0;
  Rig() {
    l.listen("r1.ACTUATION");  // replies may come before waitFor() is called
    l.listen("r1.ARBITER_STATUS");
    arb = g.spawn(bin("ms-arbiter"), {"--robot", "r1"});
    EXPECT_TRUE(l.waitFor<motionstack::node_status_t>("r1.NODE_STATUS", 10).has_value())
        << g.logOf(arb);
  }
  void state(int64_t u) {
    motionstack::robot_state_t s{};
    s.utime = u;
    s.robot = "r1";
    l.lcm().publish("r1.STATE", &s);
  }
  void command(int64_t u, double vx) {
    motionstack::controller_cmd_t c{};
    c.utime = c.ref_utime = u;
    c.robot = "r1";
    c.controller = "POSTURE";
    c.status = motionstack::controller_cmd_t::ACTIVE;
    c.vx = vx;
    l.lcm().publish("r1.CMD_POSTURE", &c);
  }
  void task(const std::string& name, double gx = 0) {
    motionstack::task_t t{};
    t.utime = 0;
    t.robot = "r1";
    t.task = name;
    t.has_goal = true;
    t.goal_x = gx;
    l.lcm().publish("r1.TASK", &t);
  }
  std::optional<motionstack::actuation_t> actuation(int64_t u) {
    return l.waitFor<motionstack::actuation_t>(
        "r1.ACTUATION", 5, [u](const motionstack::actuation_t& a) { return a.ref_utime == u; });
  }
};
constexpr int64_t T = 20000;
}  // namespace

TEST(ArbiterProcess, ControllerKilledMidRunStopsRobotWithinThreePeriods) {
  Rig r;
  r.task("stabilize");
  int64_t u = T;
  for (; u <= 5 * T; u += T) {
    r.command(u, 1.0);  // controller answers first (it saw STATE too in a real stack)
    r.state(u);
    auto a = r.actuation(u);
    ASSERT_TRUE(a.has_value()) << "tick " << u;
    EXPECT_DOUBLE_EQ(a->vx, 1.0);
  }
  // The controller dies. The sim keeps ticking (it times out each unanswered tick).
  int answered_zero_at = -1;
  for (int k = 0; k < 8; ++k, u += T) {
    r.state(u);
    auto a = r.l.waitFor<motionstack::actuation_t>(
        "r1.ACTUATION", 0.5, [u](const motionstack::actuation_t& m) { return m.ref_utime == u; });
    if (a && a->vx == 0.0 && answered_zero_at < 0) answered_zero_at = k;
  }
  // Three silent ticks, then the ramp (1 -> 2/3 -> 1/3 -> 0): zero at the 6th silent tick at
  // the latest; the sim itself applies zero on every missed deadline before that.
  ASSERT_GE(answered_zero_at, 0) << r.g.logOf(r.arb);
  EXPECT_LE(answered_zero_at, 6);
  // The arbiter says why it stopped the robot.
  auto st = r.l.waitFor<motionstack::arbiter_status_t>(
      "r1.ARBITER_STATUS", 2, [](const motionstack::arbiter_status_t& m) { return m.watchdog; });
  ASSERT_TRUE(st.has_value()) << "no ARBITER_STATUS with watchdog=true";
  EXPECT_NE(st->reason.find("watchdog"), std::string::npos) << st->reason;
  EXPECT_EQ(st->active, "POSTURE");
  EXPECT_TRUE(r.g.alive(r.arb));
}

TEST(ArbiterProcess, NanGoalTaskRejectedWithReason) {
  Rig r;
  r.task("stabilize", std::nan(""));
  // The next status names the rejection.
  motionstack::arbiter_status_t last{};
  bool found = false;
  for (int64_t u = T; u <= 20 * T && !found; u += T) {
    r.state(u);
    auto s = r.l.waitFor<motionstack::arbiter_status_t>(
        "r1.ARBITER_STATUS", 2,
        [u](const motionstack::arbiter_status_t& m) { return m.utime == u; });
    ASSERT_TRUE(s.has_value());
    last = *s;
    found = s->reason.find("rejected task") != std::string::npos;
  }
  EXPECT_TRUE(found) << last.reason;
  EXPECT_EQ(last.task, "stop");  // the bad task never became active
  EXPECT_GE(last.rejected, 1);
  EXPECT_TRUE(r.g.alive(r.arb));
}
