// ms-range-fusion --mode omni as a process: OBSTACLES for every tick (n = 0 when nothing),
// stamped with the tick, only once SCAN and STATE of that tick are both in.
#include <gtest/gtest.h>

#include <chrono>
#include <cmath>
#include <map>

#include "harness.h"
#include "motionstack/node_status_t.hpp"
#include "motionstack/obstacle_list_t.hpp"
#include "motionstack/range_scan_t.hpp"
#include "motionstack/robot_state_t.hpp"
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
  std::map<int64_t, mt::obstacle_list_t> out;  // collected from the start (LCM drops
                                               // messages nobody is subscribed to)
  Rig() {
    ms::test::bigQueue(l.lcm().subscribeFunction(
        "r1.OBSTACLES",
        +[](const lcm::ReceiveBuffer* rb, const std::string&,
            std::map<int64_t, mt::obstacle_list_t>* m) {
          mt::obstacle_list_t o;
          if (o.decode(rb->data, 0, rb->data_size) >= 0) (*m)[o.utime] = o;
        },
        &out));
    pid = g.spawn(bin("ms-range-fusion"), {"--robot", "r1", "--mode", "omni"});
    EXPECT_TRUE(l.waitFor<mt::node_status_t>("r1.NODE_STATUS", 10).has_value()) << g.logOf(pid);
  }
  // A 360-beam scan from (0, 0, 0) of a cylinder at (cx, 0), radius r (or nothing).
  void scan(int64_t u, double cx, double r) {
    mt::range_scan_t s{};
    s.utime = u;
    s.robot = "r1";
    s.max_range = 8;
    s.origin_radius = 0.25;
    for (int i = 0; i < 360; ++i) {
      const double a = std::remainder(2 * M_PI * i / 360, 2 * M_PI);
      double range = -1;
      if (r > 0) {
        const double ox = 0.25 * std::cos(a) - cx, oy = 0.25 * std::sin(a);
        const double b = ox * std::cos(a) + oy * std::sin(a);
        const double disc = b * b - (ox * ox + oy * oy - r * r);
        if (disc >= 0 && -b - std::sqrt(disc) >= 0) range = -b - std::sqrt(disc);
      }
      s.angles.push_back(a);
      s.ranges.push_back(range);
    }
    s.n = 360;
    l.lcm().publish("r1.SCAN", &s);
  }
  void state(int64_t u) {
    mt::robot_state_t s{};
    s.utime = u;
    s.robot = "r1";
    l.lcm().publish("r1.STATE", &s);
  }
  bool wait(int64_t u, double timeout = 5) {
    const auto end = std::chrono::steady_clock::now() + std::chrono::duration<double>(timeout);
    while (!out.count(u) && std::chrono::steady_clock::now() < end) l.lcm().handleTimeout(20);
    return out.count(u) > 0;
  }
};
}  // namespace

TEST(OmniFusionProcess, PublishesEveryTickAndTracksACylinder) {
  Rig r;
  r.scan(T, 0, 0);
  EXPECT_FALSE(r.wait(T, 0.5)) << "published without the tick's STATE";
  r.state(T);
  ASSERT_TRUE(r.wait(T)) << r.g.logOf(r.pid);
  EXPECT_EQ(r.out[T].n, 0);
  for (int k = 2; k <= 6; ++k) {
    r.state(k * T);  // arrival order does not matter
    r.scan(k * T, 2.0, 0.2);
    ASSERT_TRUE(r.wait(k * T)) << k;
  }
  const auto& o = r.out[6 * T];
  ASSERT_EQ(o.n, 1);
  EXPECT_NEAR(o.obstacles[0].x, 2.0, 0.01);
  EXPECT_NEAR(o.obstacles[0].y, 0.0, 0.01);
  EXPECT_NEAR(o.obstacles[0].r, 0.2, 0.01);
  EXPECT_EQ(o.obstacles[0].vx, 0.0);
}
