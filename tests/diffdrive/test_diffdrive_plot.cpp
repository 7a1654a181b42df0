// ms-diffdrive-plot on a log written here (lcm::LogFile): three PNGs of the stated sizes;
// a log without the controller's messages or a missing log is an error.
#include <gtest/gtest.h>

#include <cmath>
#include <lcm/lcm-cpp.hpp>
#include <opencv2/imgcodecs.hpp>

#include "harness.h"
#include "motionstack/controller_cmd_t.hpp"
#include "motionstack/robot_state_t.hpp"
#include "ms/lcm_url.h"
#include "ms/validate.h"

using namespace ms::test;

namespace {
void put(lcm::LogFile& log, int64_t t, const std::string& ch, const void* buf, int len) {
  lcm::LogEvent e{};
  e.timestamp = t;
  e.channel = ch;
  e.datalen = len;
  e.data = const_cast<void*>(buf);
  ASSERT_EQ(log.writeEvent(&e), 0);
}
template <class T>
void put(lcm::LogFile& log, int64_t t, const std::string& ch, const T& m) {
  std::vector<uint8_t> b(m.getEncodedSize());
  m.encode(b.data(), 0, static_cast<int>(b.size()));
  put(log, t, ch, b.data(), static_cast<int>(b.size()));
}
}  // namespace

TEST(DiffdrivePlot, WritesThreeFiguresFromALog) {
  const std::string dir = tempDir("ddplot");
  {
    lcm::LogFile log(dir + "/log.lcm", "w");
    ASSERT_TRUE(log.good());
    // A straight run at the goal (3, 0) from the origin, final mode from x = 2.5.
    for (int k = 0; k < 200; ++k) {
      const int64_t u = 20000LL * k;
      const double x = 0.015 * k, rho = 3.0 - x;
      motionstack::robot_state_t s{};
      s.utime = u;
      s.robot = "dd1";
      s.x = x;
      s.theta = 0.1 * std::exp(-0.05 * k);
      put(log, u, "dd1.STATE", s);
      motionstack::controller_cmd_t c{};
      c.utime = c.ref_utime = u;
      c.robot = "dd1";
      c.controller = "ADAPTIVE_NAV";
      c.status = motionstack::controller_cmd_t::ACTIVE;
      ms::setCmdDiag(&c, "mode", rho > 0.5 ? (k > 50 && k < 70 ? 1 : 0) : 2);
      ms::setCmdDiag(&c, "theta", s.theta);
      ms::setCmdDiag(&c, "theta_d", k > 50 && k < 70 ? 0.8 : 0.0);
      ms::setCmdDiag(&c, "theta_t", 0.0);
      ms::setCmdDiag(&c, "dE_dt", -0.01 * s.theta);
      ms::setCmdDiag(&c, "rho", rho);
      ms::setCmdDiag(&c, "r_min", 0.5);
      ms::setCmdDiag(&c, "v", 0.5);
      put(log, u + 1, "dd1.CMD_ADAPTIVE_NAV", c);
    }
  }
  ProcessGroup g(ms::isolatedUrl());
  const pid_t p = g.spawn(bin("ms-diffdrive-plot"), {dir + "/log.lcm", "--out", dir + "/png"});
  const auto code = g.wait(p, 60);
  ASSERT_TRUE(code.has_value());
  EXPECT_EQ(*code, 0) << g.logOf(p);
  const cv::Mat a = cv::imread(dir + "/png/theta_dd1.png");
  const cv::Mat b = cv::imread(dir + "/png/dEdt_dd1.png");
  const cv::Mat c = cv::imread(dir + "/png/path_dd1.png");
  EXPECT_EQ(a.cols, 1200);
  EXPECT_EQ(a.rows, 700);
  EXPECT_EQ(b.cols, 1200);
  EXPECT_EQ(b.rows, 480);
  EXPECT_EQ(c.cols, 1000);
  EXPECT_EQ(c.rows, 1000);
  // The path figure is not blank: the blue navigation line and the green final line exist.
  int blue = 0, green = 0;
  for (int y = 0; y < c.rows; ++y)
    for (int x = 0; x < c.cols; ++x) {
      const auto px = c.at<cv::Vec3b>(y, x);
      if (px[0] == 180 && px[1] == 90 && px[2] == 20) ++blue;
      if (px[0] == 60 && px[1] == 150 && px[2] == 40) ++green;
    }
  EXPECT_GT(blue, 100);
  EXPECT_GT(green, 50);
}

TEST(DiffdrivePlot, BadInputIsAnError) {
  const std::string dir = tempDir("ddplot_bad");
  ProcessGroup g(ms::isolatedUrl());
  pid_t p = g.spawn(bin("ms-diffdrive-plot"), {dir + "/missing.lcm", "--out", dir});
  auto code = g.wait(p, 30);
  ASSERT_TRUE(code.has_value());
  EXPECT_EQ(*code, 2);
  {
    lcm::LogFile log(dir + "/empty.lcm", "w");
    motionstack::robot_state_t s{};
    s.robot = "dd1";
    put(log, 0, "dd1.STATE", s);
  }
  p = g.spawn(bin("ms-diffdrive-plot"), {dir + "/empty.lcm", "--out", dir});
  code = g.wait(p, 30);
  ASSERT_TRUE(code.has_value());
  EXPECT_EQ(*code, 1);
  EXPECT_NE(g.logOf(p).find("no active"), std::string::npos) << g.logOf(p);
}
