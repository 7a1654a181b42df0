// Transport integration tests: real processes over an isolated loopback LCM URL.
#include <gtest/gtest.h>

#include <cmath>

#include "harness.h"
#include "motionstack/node_status_t.hpp"
#include "motionstack/robot_state_t.hpp"
#include "ms/lcm_url.h"

using namespace ms::test;

// Two processes, 2000 small messages at 1 kHz: none lost.
TEST(Transport, PingPongLosslessAt1kHz) {
  ProcessGroup g(ms::isolatedUrl());
  const pid_t pong = g.spawn(bin("ms-lcm-ping"), {"pong"});
  const pid_t ping = g.spawn(bin("ms-lcm-ping"), {"ping", "--sizes", "100", "--count", "2000",
                                                  "--rate", "1000", "--require-lossless"});
  const auto code = g.wait(ping, 60);
  ASSERT_TRUE(code.has_value()) << "ping did not finish";
  EXPECT_EQ(*code, 0) << g.logOf(ping);
  EXPECT_NE(g.logOf(ping).find(" 2000     2000 "), std::string::npos) << g.logOf(ping);
  EXPECT_TRUE(g.alive(pong));
}

// A chain of relays (tools/bench section 3's LCM floor): ping -> PING -> relay -> R1 -> relay
// -> R2 -> pong, every message through, in order; a relay without a distinct --out exits 2.
TEST(Transport, RelayChainPassesEveryPing) {
  ProcessGroup g(ms::isolatedUrl());
  g.spawn(bin("ms-lcm-ping"), {"relay", "--in", "PING", "--out", "R1"});
  g.spawn(bin("ms-lcm-ping"), {"relay", "--in", "R1", "--out", "R2"});
  const pid_t pong = g.spawn(bin("ms-lcm-ping"), {"pong", "--in", "R2"});
  const pid_t ping = g.spawn(bin("ms-lcm-ping"), {"ping", "--sizes", "100", "--count", "200",
                                                  "--rate", "200", "--require-lossless"});
  const auto code = g.wait(ping, 60);
  ASSERT_TRUE(code.has_value()) << "ping did not finish";
  EXPECT_EQ(*code, 0) << g.logOf(ping) << g.logOf(pong);
  EXPECT_NE(g.logOf(ping).find(" 200      200 "), std::string::npos) << g.logOf(ping);
  for (const std::vector<std::string>& bad :
       {std::vector<std::string>{"relay"}, {"relay", "--in", "A", "--out", "A"}}) {
    const pid_t p = g.spawn(bin("ms-lcm-ping"), bad);
    const auto c = g.wait(p, 10);
    ASSERT_TRUE(c.has_value());
    EXPECT_EQ(*c, 2) << g.logOf(p);
    EXPECT_NE(g.logOf(p).find("relay needs --out"), std::string::npos) << g.logOf(p);
  }
}

// 1 MB messages at 10 Hz between two processes: none lost (needs recv_buf_size).
TEST(Transport, MegabyteMessagesAt10HzLossless) {
  ProcessGroup g(ms::isolatedUrl());
  g.spawn(bin("ms-lcm-ping"), {"pong"});
  const pid_t ping = g.spawn(bin("ms-lcm-ping"), {"ping", "--sizes", "1000000", "--count", "30",
                                                  "--rate", "10", "--require-lossless"});
  const auto code = g.wait(ping, 60);
  ASSERT_TRUE(code.has_value());
  EXPECT_EQ(*code, 0) << g.logOf(ping);
}

// A process fed corrupt, truncated and NaN-filled messages keeps running, counts them,
// and still serves valid input.
TEST(Transport, BadInputIsCountedNotFatal) {
  const std::string url = ms::isolatedUrl();
  ProcessGroup g(url);
  const pid_t echo = g.spawn(bin("ms-test-echo"), {"--robot", "r1"});
  Listener l(url);
  l.listen("r1.STATE_ECHO");  // the echo may come before waitFor() is called

  motionstack::robot_state_t s{};
  s.utime = 1;
  s.robot = "r1";
  // Wait until the echo is up (its status arrives at least once per second).
  ASSERT_TRUE(l.waitFor<motionstack::node_status_t>("r1.NODE_STATUS", 10).has_value())
      << g.logOf(echo);

  std::vector<uint8_t> buf(s.getEncodedSize());
  s.encode(buf.data(), 0, static_cast<int>(buf.size()));
  std::vector<uint8_t> garbage(100, 0xab);
  l.lcm().publish("r1.STATE", garbage.data(), garbage.size());
  l.lcm().publish("r1.STATE", buf.data(), buf.size() - 7);
  std::vector<uint8_t> corrupt = buf;
  corrupt[16] = 0x7f;  // string length field
  l.lcm().publish("r1.STATE", corrupt.data(), corrupt.size());
  motionstack::robot_state_t bad = s;
  bad.omega = std::nan("");
  l.lcm().publish("r1.STATE", &bad);
  bad.omega = 0;
  bad.x = INFINITY;
  l.lcm().publish("r1.STATE", &bad);

  auto st = l.waitFor<motionstack::node_status_t>(
      "r1.NODE_STATUS", 10, [](const motionstack::node_status_t& m) { return m.rejected >= 5; });
  ASSERT_TRUE(st.has_value()) << g.logOf(echo);
  EXPECT_EQ(st->rejected, 5);
  EXPECT_EQ(st->received, 0);
  EXPECT_TRUE(g.alive(echo));

  s.x = 3.25;
  l.lcm().publish("r1.STATE", &s);
  auto e = l.waitFor<motionstack::robot_state_t>("r1.STATE_ECHO", 10);
  ASSERT_TRUE(e.has_value());
  EXPECT_DOUBLE_EQ(e->x, 3.25);
  EXPECT_TRUE(g.alive(echo));
  EXPECT_NE(g.logOf(echo).find("rejected message on r1.STATE"), std::string::npos);
}

TEST(Transport, WrongFlagExits2WithUsage) {
  ProcessGroup g(ms::isolatedUrl());
  const pid_t p = g.spawn(bin("ms-lcm-ping"), {"ping", "--frobnicate"});
  const auto code = g.wait(p, 10);
  ASSERT_TRUE(code.has_value());
  EXPECT_EQ(*code, 2);
  EXPECT_NE(g.logOf(p).find("usage:"), std::string::npos);
}
