#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "ms/geometry.h"
#include "ms/lcm_url.h"
#include "ms/node.h"

using namespace ms;

TEST(Geometry, WrapAngleRange) {
  EXPECT_DOUBLE_EQ(wrapAngle(0.0), 0.0);
  EXPECT_NEAR(wrapAngle(3 * kPi), kPi, 1e-12);
  EXPECT_NEAR(wrapAngle(-kPi), kPi, 1e-12);  // (-pi, pi]
  EXPECT_NEAR(wrapAngle(2 * kPi + 0.5), 0.5, 1e-12);
  EXPECT_NEAR(wrapAngle(-2 * kPi - 0.5), -0.5, 1e-12);
  for (double a = -20; a < 20; a += 0.37) {
    const double w = wrapAngle(a);
    EXPECT_GT(w, -kPi);
    EXPECT_LE(w, kPi);
    EXPECT_NEAR(std::sin(w), std::sin(a), 1e-9);
    EXPECT_NEAR(std::cos(w), std::cos(a), 1e-9);
  }
}

TEST(Geometry, RotationAndDerivative) {
  const double th = 0.7, om = 1.3, h = 1e-6;
  const Eigen::Matrix2d r = rot2(th);
  EXPECT_NEAR((r.transpose() * r - Eigen::Matrix2d::Identity()).norm(), 0, 1e-12);
  EXPECT_NEAR(r.determinant(), 1.0, 1e-12);
  const Eigen::Matrix2d fd = (rot2(th + om * h) - rot2(th - om * h)) / (2 * h);
  EXPECT_NEAR((fd - rot2Dot(th, om)).norm(), 0, 1e-6);
  EXPECT_NEAR(cross2({1, 0}, {0, 1}), 1.0, 1e-12);
  EXPECT_NEAR(pointSegmentDistance({0, 1}, {-1, 0}, {1, 0}), 1.0, 1e-12);
  EXPECT_NEAR(pointSegmentDistance({3, 0}, {-1, 0}, {1, 0}), 2.0, 1e-12);
}

TEST(LcmUrl, EveryUrlCarriesRecvBuf) {
  EXPECT_NE(udpmUrl("239.255.76.67", 7667).find("recv_buf_size=4194304"), std::string::npos);
  EXPECT_NE(isolatedUrl().find("recv_buf_size="), std::string::npos);
  EXPECT_EQ(withRecvBuf("udpm://239.255.76.67:7000?ttl=0"),
            "udpm://239.255.76.67:7000?ttl=0&recv_buf_size=4194304");
  EXPECT_EQ(withRecvBuf("udpm://239.255.76.67:7000"),
            "udpm://239.255.76.67:7000?recv_buf_size=4194304");
  EXPECT_EQ(withRecvBuf("udpm://239.255.76.67:7000?recv_buf_size=100"),
            "udpm://239.255.76.67:7000?recv_buf_size=100");
  EXPECT_EQ(withRecvBuf("memq://"), "memq://");
  setenv("LCM_DEFAULT_URL", "udpm://239.255.76.67:7111?ttl=0", 1);
  EXPECT_EQ(defaultUrl(), "udpm://239.255.76.67:7111?ttl=0&recv_buf_size=4194304");
  unsetenv("LCM_DEFAULT_URL");
  EXPECT_EQ(defaultUrl(), udpmUrl(kDefaultGroup, kDefaultPort));
  EXPECT_GE(isolatedPort(), 10000);
  EXPECT_LT(isolatedPort(), 32768);  // below the ephemeral port range
}

TEST(Validate, RejectsNonFiniteAndInconsistent) {
  std::string why;
  motionstack::robot_state_t s{};
  s.utime = 1;
  EXPECT_TRUE(validate(s, &why));
  s.theta = std::numeric_limits<double>::quiet_NaN();
  EXPECT_FALSE(validate(s, &why));
  EXPECT_NE(why.find("theta"), std::string::npos);
  s.theta = 0;
  s.vx = INFINITY;
  EXPECT_FALSE(validate(s, &why));

  motionstack::range_scan_t r{};
  r.n = 2;
  r.angles = {0, 1};
  r.ranges = {1.0};
  EXPECT_FALSE(validate(r, &why));
  r.ranges = {1.0, -1.0};
  EXPECT_TRUE(validate(r, &why));

  motionstack::image_t im{};
  im.width = 2;
  im.height = 2;
  im.stride = 6;
  im.pixel_format = motionstack::image_t::RGB8;
  im.fx = im.fy = 100;
  im.size = 12;
  im.data.assign(12, 0);
  EXPECT_TRUE(validate(im, &why)) << why;
  im.size = 11;
  im.data.resize(11);
  EXPECT_FALSE(validate(im, &why));
  im.size = 12;
  im.data.resize(12);
  im.pixel_format = 9;
  EXPECT_FALSE(validate(im, &why));

  motionstack::task_t t{};
  t.task = "stabilize";
  t.has_goal = true;
  t.goal_x = NAN;
  EXPECT_FALSE(validate(t, &why));
  t.goal_x = 0;
  EXPECT_TRUE(validate(t, &why));
  t.task = "";
  EXPECT_FALSE(validate(t, &why));

  motionstack::sim_status_t ss{};
  ss.utime = 1;
  motionstack::front_contact_t fc{};
  fc.robot = "omni1";
  fc.steps = 3;
  fc.n_steps = 20;
  ss.n_front = 1;
  ss.front = {fc};
  EXPECT_TRUE(validate(ss, &why)) << why;
  ss.n_front = 2;  // count and array disagree
  EXPECT_FALSE(validate(ss, &why));
  ss.n_front = 1;
  ss.front[0].depth = NAN;
  EXPECT_FALSE(validate(ss, &why));
  EXPECT_NE(why.find("omni1"), std::string::npos) << why;
  ss.front[0].depth = 0;
  ss.front[0].steps = 21;  // more steps in contact than in the interval
  EXPECT_FALSE(validate(ss, &why));
}

TEST(Validate, TaskParamsAndDiagnostics) {
  motionstack::task_t t{};
  t.param_names = {"lambda", "N"};
  t.param_values = {2.0, 3.0};
  t.n_params = 2;
  EXPECT_DOUBLE_EQ(taskParam(t, "N", 0), 3.0);
  EXPECT_DOUBLE_EQ(taskParam(t, "missing", -1), -1.0);
  motionstack::controller_cmd_t c{};
  setCmdDiag(&c, "mode", 1);
  setCmdDiag(&c, "mode", 2);
  setCmdDiag(&c, "theta_d", 0.5);
  EXPECT_EQ(c.n_diag, 2);
  EXPECT_DOUBLE_EQ(cmdDiag(c, "mode", 0), 2.0);
  EXPECT_DOUBLE_EQ(cmdDiag(c, "theta_d", 0), 0.5);
}

// The node helper on LCM's in-process provider: corrupt, truncated and NaN messages are
// counted and never reach the handler; valid ones do.
TEST(Node, GuardedDecodeCountsRejects) {
  Node node("memq://", "test");
  ASSERT_TRUE(node.good());
  int delivered = 0;
  node.subscribe<motionstack::robot_state_t>(
      "r.STATE", [&](const motionstack::robot_state_t&, const std::string&) { ++delivered; });

  motionstack::robot_state_t s{};
  s.utime = 5;
  s.robot = "r";
  std::vector<uint8_t> buf(s.getEncodedSize());
  s.encode(buf.data(), 0, static_cast<int>(buf.size()));

  node.lcm().publish("r.STATE", buf.data(), buf.size());      // valid
  node.lcm().publish("r.STATE", buf.data(), buf.size() / 2);  // truncated
  std::vector<uint8_t> garbage(64, 0xff);
  node.lcm().publish("r.STATE", garbage.data(), garbage.size());  // wrong fingerprint
  // Corrupt length field: right fingerprint, string length huge.
  std::vector<uint8_t> corrupt = buf;
  corrupt[8 + 8] = 0x7f;  // first byte of the robot string's length
  node.lcm().publish("r.STATE", corrupt.data(), corrupt.size());
  s.x = NAN;
  s.encode(buf.data(), 0, static_cast<int>(buf.size()));
  node.lcm().publish("r.STATE", buf.data(), buf.size());  // NaN field

  for (int i = 0; i < 5; ++i) node.spinOnce(10);
  EXPECT_EQ(delivered, 1);
  EXPECT_EQ(node.rejected("r.STATE"), 4);
  EXPECT_EQ(node.rejected(), 4);
  EXPECT_EQ(node.received(), 1);
}

TEST(Node, ChannelNames) {
  EXPECT_EQ(channel("omni1", "STATE"), "omni1.STATE");
  EXPECT_EQ(channel("", "SIM_STATUS"), "SIM_STATUS");
}
