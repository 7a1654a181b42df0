// Channel placement (issue 15): which port a channel lives on, and ms::Bus / ms::Node
// publishing and subscribing there over loopback multicast (an isolated port block).
#include <gtest/gtest.h>

#include <chrono>
#include <cstdlib>
#include <lcm/lcm-cpp.hpp>
#include <set>
#include <string>
#include <vector>

#include "motionstack/robot_state_t.hpp"
#include "ms/bus.h"
#include "ms/lcm_url.h"
#include "ms/node.h"

using namespace ms;

namespace {

struct Seen {
  std::vector<std::string> channels;
};
void record(const lcm::ReceiveBuffer*, const std::string& ch, Seen* s) {
  s->channels.push_back(ch);
}
template <class L>
void spin(L& l, int ms_total) {
  const auto end = std::chrono::steady_clock::now() + std::chrono::milliseconds(ms_total);
  while (std::chrono::steady_clock::now() < end) l.handleTimeout(10);
}

}  // namespace

TEST(Placement, PortsFromRobotNameAndBase) {
  unsetenv("MS_LCM_PLACEMENT");
  const std::string base = udpmUrl(kDefaultGroup, 20032);
  EXPECT_EQ(channelOffset("SIM_STATUS"), 0);
  EXPECT_EQ(channelOffset("PROCMAN_STATUS"), 0);
  const int r = channelOffset("omni1.STATE");
  EXPECT_EQ(r % 2, 1);  // robot lanes are odd, heavy lanes even
  for (const char* t : {"TASK", "ACTUATION", "CMD_POSTURE", "NODE_STATUS", "BALL_DETECTION"})
    EXPECT_EQ(channelOffset(std::string("omni1.") + t), r) << t;
  for (const char* t : {"IMAGE", "DEPTH", "SCAN"})
    EXPECT_EQ(channelOffset(std::string("omni1.") + t), r + 1) << t;
  EXPECT_EQ(r, 1 + 2 * robotSlot("omni1"));
  std::set<int> slots;
  for (int i = 0; i < 200; ++i) {
    const int s = robotSlot("robot" + std::to_string(i));
    EXPECT_GE(s, 0);
    EXPECT_LT(s, kRobotSlots);
    slots.insert(s);
  }
  EXPECT_EQ(static_cast<int>(slots.size()), kRobotSlots);  // the hash uses every slot
  EXPECT_LE(1 + 2 * kRobotSlots, kPortBlock);
  EXPECT_EQ(channelUrl(base, "SIM_STATUS"), base);
  EXPECT_EQ(channelUrl(base, "omni1.STATE"), udpmUrl(kDefaultGroup, 20032 + r));
  EXPECT_EQ(robotUrl(base, "omni1", true), udpmUrl(kDefaultGroup, 20032 + r + 1));
  EXPECT_EQ(urlAtOffset("udpm://239.255.76.67:7667?ttl=1", 3),
            "udpm://239.255.76.67:7670?ttl=1&recv_buf_size=4194304");
  EXPECT_EQ(allOffsets(base).size(), static_cast<std::size_t>(1 + 2 * kRobotSlots));
  EXPECT_EQ(channelUrl("memq://", "omni1.STATE"), "memq://");
  setenv("MS_LCM_PLACEMENT", "flat", 1);
  EXPECT_EQ(channelUrl(base, "omni1.IMAGE"), base);
  EXPECT_EQ(allOffsets(base).size(), 1u);
  unsetenv("MS_LCM_PLACEMENT");
  EXPECT_FALSE(isChannelPattern("omni1.STATE"));
  EXPECT_TRUE(isChannelPattern(".*"));
  EXPECT_TRUE(isChannelPattern("omni1\\..*"));
}

// A plain LCM subscriber on robot r1's port sees r1's control channels only; a Bus
// subscription to ".*" sees every port; exact subscriptions see their own channel.
TEST(Bus, PublishesWhereTheChannelLives) {
  unsetenv("MS_LCM_PLACEMENT");
  const std::string base = isolatedUrl();
  ASSERT_FALSE(base.empty());
  Bus pub(base), all(base), one(base);
  lcm::LCM plain(robotUrl(base, "r1"));
  ASSERT_TRUE(pub.good() && all.good() && one.good() && plain.good());
  Seen s_all, s_one, s_plain;
  all.setDefaultQueueCapacity(1000);
  ASSERT_NE(all.subscribeFunction(".*", &record, &s_all), nullptr);
  lcm::Subscription* sub = one.subscribeFunction("r1.SCAN", &record, &s_one);
  ASSERT_NE(sub, nullptr);
  plain.subscribeFunction(".*", &record, &s_plain);
  const uint8_t b[4] = {1, 2, 3, 4};
  for (int i = 0; i < 3; ++i) {
    pub.publish("SIM_STATUS", b, 4);
    pub.publish("r1.SCAN", b, 4);
    pub.publish("r1.STATE", b, 4);
    spin(all, 50);
    spin(one, 10);
    spin(plain, 10);
  }
  spin(all, 100);
  std::multiset<std::string> got(s_all.channels.begin(), s_all.channels.end());
  EXPECT_EQ(got.count("SIM_STATUS"), 3u);
  EXPECT_EQ(got.count("r1.SCAN"), 3u);
  EXPECT_EQ(got.count("r1.STATE"), 3u);
  EXPECT_EQ(s_one.channels, std::vector<std::string>(3, "r1.SCAN"));
  EXPECT_EQ(s_plain.channels, std::vector<std::string>(3, "r1.STATE"));
  EXPECT_EQ(one.unsubscribe(sub), 0);
  pub.publish("r1.SCAN", b, 4);
  spin(one, 100);
  EXPECT_EQ(s_one.channels.size(), 3u);
}

// ms::Node subscribed on two ports (STATE: robot lane, SCAN: heavy lane) handles both.
TEST(Bus, NodePollsEveryPortItNeeds) {
  unsetenv("MS_LCM_PLACEMENT");
  const std::string base = isolatedUrl();
  Node node(base, "test");
  ASSERT_TRUE(node.good());
  int states = 0, scans = 0;
  node.subscribe<motionstack::robot_state_t>(
      "r2.STATE", [&](const motionstack::robot_state_t&, const std::string&) { ++states; });
  node.subscribe<motionstack::robot_state_t>(
      "r2.SCAN", [&](const motionstack::robot_state_t&, const std::string&) { ++scans; });
  Bus pub(base);
  motionstack::robot_state_t s{};
  s.robot = "r2";
  for (int i = 0; i < 5; ++i) {
    s.utime = i + 1;
    pub.publish("r2.STATE", &s);
    pub.publish("r2.SCAN", &s);
  }
  const auto end = std::chrono::steady_clock::now() + std::chrono::seconds(2);
  while ((states < 5 || scans < 5) && std::chrono::steady_clock::now() < end) node.spinOnce(10);
  EXPECT_EQ(states, 5);
  EXPECT_EQ(scans, 5);
}
