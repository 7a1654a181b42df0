// ms-rplidar against ms-rplidar-emulator over a pseudo-terminal (real time, isolated LCM
// URL): the scans, through ms-range-fusion --mode omni, give the world's obstacles (also
// with garbage bytes and torn nodes on the line); every SCAN carries the utime of the STATE
// it answers; a health error at start-up is one line and exit 1.
#include <gtest/gtest.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <fstream>

#include "harness.h"
#include "motionstack/node_status_t.hpp"
#include "motionstack/obstacle_list_t.hpp"
#include "motionstack/range_scan_t.hpp"
#include "motionstack/robot_state_t.hpp"
#include "ms/lcm_url.h"

using namespace ms::test;
namespace mt = motionstack;
using Clock = std::chrono::steady_clock;

namespace {

const char* kWorld = R"(name: rplidar_world
field: {x_min: -4, x_max: 4, y_min: -3, y_max: 3, walls: true}
obstacles:
  - {shape: cylinder, pose: [1.6, 0.4, 0.0], size: [0.25, 0.5]}
  - {shape: cylinder, pose: [-0.9, -1.4, 0.0], size: [0.3, 0.5]}
)";
constexpr double kPose[3] = {0.3, -0.2, 0.5};

struct Rig {
  std::string url = ms::isolatedUrl();
  ProcessGroup g{url};
  Listener l{url};
  std::string dir = tempDir("rplidar");
  std::string port = dir + "/ttyLIDAR";
  pid_t emu = 0, drv = 0, fusion = 0;

  void start(const std::vector<std::string>& faults, const std::string& noise = "0.005") {
    std::ofstream(dir + "/world.yaml") << kWorld;
    std::vector<std::string> a = {
        "--world",
        dir + "/world.yaml",
        "--link",
        port,
        "--pose",
        std::to_string(kPose[0]) + "," + std::to_string(kPose[1]) + "," + std::to_string(kPose[2]),
        "--noise",
        noise};
    a.insert(a.end(), faults.begin(), faults.end());
    emu = g.spawn(bin("ms-rplidar-emulator"), a, dir + "/emulator.log");
    for (int i = 0; i < 500 && access(port.c_str(), F_OK) != 0; ++i) l.lcm().handleTimeout(10);
    ASSERT_EQ(access(port.c_str(), F_OK), 0) << readFile(dir + "/emulator.log");
    drv = g.spawn(bin("ms-rplidar"),
                  {"--robot", "r1", "--port", port, "--params",
                   src("modules/drivers/rplidar/params/rplidar_omni3.yaml")},
                  dir + "/driver.log");
    fusion =
        g.spawn(bin("ms-range-fusion"), {"--robot", "r1", "--mode", "omni"}, dir + "/fusion.log");
  }
  // Publishes STATE at 20 Hz for `seconds`, returning the OBSTACLES and SCANs that came back.
  void run(double seconds, std::vector<mt::obstacle_list_t>* obs,
           std::vector<mt::range_scan_t>* scans, std::vector<int64_t>* sent) {
    l.listen("r1.OBSTACLES");
    l.listen("r1.SCAN");
    // The window starts with the driver's first SCAN (its start-up takes a variable time on
    // a loaded machine: before, it ate into the window and left fewer revolutions).
    bool scanning = false;
    std::string scan_ch = "r1.SCAN";
    lcm::Subscription* first = l.lcm().subscribeFunction(
        scan_ch, +[](const lcm::ReceiveBuffer*, const std::string&, bool* f) { *f = true; },
        &scanning);
    auto end = Clock::now() + std::chrono::seconds(20);
    int64_t u = 1000000;
    auto next = Clock::now();
    while (Clock::now() < end) {
      if (scanning && first) {
        l.lcm().unsubscribe(first);
        first = nullptr;
        end = Clock::now() +
              std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(seconds));
      }
      mt::robot_state_t s{};
      s.utime = u;
      s.robot = "r1";
      s.x = kPose[0];
      s.y = kPose[1];
      s.theta = kPose[2];
      l.lcm().publish("r1.STATE", &s);
      sent->push_back(u);
      u += 50000;
      next += std::chrono::milliseconds(50);
      while (Clock::now() < next) l.lcm().handleTimeout(5);
    }
    *obs = l.collect<mt::obstacle_list_t>("r1.OBSTACLES", 0.3);
    *scans = l.collect<mt::range_scan_t>("r1.SCAN", 0.0);
  }
  std::string logs() {
    return "--- driver\n" + readFile(dir + "/driver.log") + "--- emulator\n" +
           readFile(dir + "/emulator.log") + "--- fusion\n" + readFile(dir + "/fusion.log");
  }
};

// Judged on the median over the last (up to) 10 obstacle lists, not the last one alone: the
// emulator turns in real time, and under a loaded CI machine one revolution assembled late
// put a centre 8.5 cm off (the fusion's tracks recover within a few scans).
void expectWorldObstacles(Rig& r, const std::vector<mt::obstacle_list_t>& obs, double tol = 0.08) {
  ASSERT_FALSE(obs.empty()) << r.logs();
  const double cyl[2][3] = {{1.6, 0.4, 0.25}, {-0.9, -1.4, 0.3}};
  const std::size_t first = obs.size() > 10 ? obs.size() - 10 : 0;
  for (const auto& c : cyl) {
    std::vector<double> dist, radius;
    for (std::size_t k = first; k < obs.size(); ++k) {
      double best = 1e9, r_at = 0;
      for (const auto& o : obs[k].obstacles) {
        const double d = std::hypot(o.x - c[0], o.y - c[1]);
        if (d < best) {
          best = d;
          r_at = o.r;
        }
      }
      dist.push_back(best);
      radius.push_back(r_at);
    }
    std::sort(dist.begin(), dist.end());
    std::sort(radius.begin(), radius.end());
    EXPECT_LT(dist[dist.size() / 2], tol) << "cylinder at " << c[0] << ", " << c[1] << r.logs();
    EXPECT_NEAR(radius[radius.size() / 2], c[2], tol);
  }
}

}  // namespace

TEST(RplidarProcess, ScansThroughOmniFusionGiveTheWorldsObstacles) {
  Rig r;
  r.start({});
  // Wait until the driver is publishing (first revolution done).
  ASSERT_TRUE(r.l.waitFor<mt::node_status_t>("r1.NODE_STATUS", 10).has_value()) << r.logs();
  std::vector<mt::obstacle_list_t> obs;
  std::vector<mt::range_scan_t> scans;
  std::vector<int64_t> sent;
  r.run(2.0, &obs, &scans, &sent);
  ASSERT_GT(scans.size(), 20u) << r.logs();
  for (const auto& s : scans) {
    EXPECT_NE(std::find(sent.begin(), sent.end(), s.utime), sent.end()) << "SCAN utime = a STATE's";
    ASSERT_EQ(s.n, 180);
    EXPECT_EQ(s.origin_radius, 0.25);
  }
  // The wall straight behind the robot's heading (theta 0.5): beam 90 (angle pi).
  const auto& s = scans.back();
  const double a = kPose[2] + M_PI;
  // Ray from the robot centre to the walls of the 8 x 6 field.
  double t = 1e9;
  const double dx = std::cos(a), dy = std::sin(a);
  for (double x : {-4.0, 4.0})
    if (std::abs(dx) > 1e-9 && (x - kPose[0]) / dx > 0) t = std::min(t, (x - kPose[0]) / dx);
  for (double y : {-3.0, 3.0})
    if (std::abs(dy) > 1e-9 && (y - kPose[1]) / dy > 0) t = std::min(t, (y - kPose[1]) / dy);
  EXPECT_NEAR(s.ranges[90], t - 0.25, 0.05);
  expectWorldObstacles(r, obs);
}

TEST(RplidarProcess, GarbageAndTornNodesAreSkippedAndCounted) {
  Rig r;
  r.start({"--garbage", "0.02", "--torn", "0.01"});
  ASSERT_TRUE(r.l.waitFor<mt::node_status_t>("r1.NODE_STATUS", 10).has_value()) << r.logs();
  std::vector<mt::obstacle_list_t> obs;
  std::vector<mt::range_scan_t> scans;
  std::vector<int64_t> sent;
  r.run(2.0, &obs, &scans, &sent);
  // A torn node's angle bytes followed by the next node's first two bytes pass every check
  // the protocol has (a reading at the right angle with a random distance): a few such
  // points per second reach the fusion, hence the wider tolerance.
  expectWorldObstacles(r, obs, 0.12);
  r.g.stop(r.drv);
  const std::string log = readFile(r.dir + "/driver.log");
  const auto at = log.rfind("bad_bytes=");
  ASSERT_NE(at, std::string::npos) << log;
  EXPECT_GT(std::stol(log.substr(at + 10)), 0) << log;
}

TEST(RplidarProcess, HealthErrorIsOneLineAndExit1) {
  ms::test::ProcessGroup g(ms::isolatedUrl());
  const std::string dir = tempDir("rplidar-health"), port = dir + "/ttyLIDAR";
  g.spawn(bin("ms-rplidar-emulator"), {"--link", port, "--health-error", "32769"},
          dir + "/emu.log");
  for (int i = 0; i < 500 && access(port.c_str(), F_OK) != 0; ++i) usleep(10000);
  const pid_t p = g.spawn(bin("ms-rplidar"), {"--port", port}, dir + "/drv.log");
  const auto code = g.wait(p, 10);
  ASSERT_TRUE(code);
  EXPECT_EQ(*code, 1);
  const std::string out = readFile(dir + "/drv.log");
  EXPECT_EQ(std::count(out.begin(), out.end(), '\n'), 1) << out;
  EXPECT_NE(out.find("health error (code 0x8001)"), std::string::npos) << out;
}

// The same world and pose through the simulator (ms-sim, its first SCAN in lock-step) and
// through the emulated lidar + ms-rplidar: beam for beam the same ranges. The emulator
// samples at the beam angles (180 per revolution) without noise.
TEST(RplidarProcess, SameScanAsTheSimulatorOfTheSameWorld) {
  Rig r;
  const std::string scenario = r.dir + "/world.yaml";
  std::ofstream(scenario) << kWorld << "duration_s: 5\nseed: 1\nrobots:\n  - name: r1\n"
                          << "    model: omni3\n    pose: [" << kPose[0] << ", " << kPose[1] << ", "
                          << kPose[2] << "]\n    sensors: {scan: {n: 180, max_range: 8.0}}\n"
                          << "end: {type: duration}\n";
  r.l.listen("r1.SCAN");
  const pid_t sim = r.g.spawn(bin("ms-sim"), {scenario}, r.dir + "/sim.log");
  const auto sim_scan = r.l.waitFor<mt::range_scan_t>("r1.SCAN", 30);
  ASSERT_TRUE(sim_scan) << readFile(r.dir + "/sim.log");
  r.g.stop(sim);
  r.l.collect<mt::range_scan_t>("r1.SCAN", 0.3);  // drop the sim's repeats
  r.start({"--samples", "180"}, "0");
  ASSERT_TRUE(r.l.waitFor<mt::node_status_t>("r1.NODE_STATUS", 10).has_value()) << r.logs();
  std::vector<mt::obstacle_list_t> obs;
  std::vector<mt::range_scan_t> scans;
  std::vector<int64_t> sent;
  r.run(1.0, &obs, &scans, &sent);
  ASSERT_FALSE(scans.empty()) << r.logs();
  const auto& a = *sim_scan;
  const auto& b = scans.back();
  ASSERT_EQ(a.n, b.n);
  int both = 0, agree = 0;
  for (int k = 0; k < a.n; ++k) {
    EXPECT_NEAR(a.angles[k], b.angles[k], 1e-9) << k;
    if ((a.ranges[k] < 0) == (b.ranges[k] < 0)) ++agree;
    if (a.ranges[k] >= 0 && b.ranges[k] >= 0) {
      ++both;
      EXPECT_NEAR(a.ranges[k], b.ranges[k], 0.01) << "beam " << k;
    }
  }
  EXPECT_GE(agree, a.n - 2);
  EXPECT_GT(both, 150);
}

// An A2/A3 whose accessory board sets the motor speed (the emulator's --motor-ctrl: it
// answers GET_ACC_BOARD_FLAG and measures only while the PWM is > 0): the driver asks for
// the flag, sets the SDK's default PWM 660 and the world's obstacles come through; at exit
// it sets PWM 0 (motor stopped).
TEST(RplidarProcess, AccessoryBoardMotorGetsItsPwmAndIsStoppedAtExit) {
  Rig r;
  r.start({"--motor-ctrl"});
  std::vector<mt::obstacle_list_t> obs;
  std::vector<mt::range_scan_t> scans;
  std::vector<int64_t> sent;
  r.run(2.0, &obs, &scans, &sent);
  expectWorldObstacles(r, obs);
  EXPECT_NE(readFile(r.dir + "/emulator.log").find("motor pwm 660"), std::string::npos) << r.logs();
  EXPECT_EQ(r.g.stop(r.drv), 0) << r.logs();
  for (int i = 0; i < 100; ++i) {
    if (readFile(r.dir + "/emulator.log").find("motor pwm 0\n") != std::string::npos) break;
    usleep(10000);
  }
  EXPECT_NE(readFile(r.dir + "/emulator.log").find("motor pwm 0\n"), std::string::npos) << r.logs();
}
