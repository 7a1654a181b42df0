// Unit tests of the simulator library: scenario errors, models, sensors, contacts. No LCM.
#include <gtest/gtest.h>

#include <cmath>

#include "ms/geometry.h"
#include "ms/sim/scenario.h"
#include "ms/sim/world.h"

using namespace ms::sim;

namespace {

std::string errorOf(const std::string& text, const std::string& name = "scen.yaml") {
  try {
    parseScenario(text, name);
  } catch (const ms::ParamError& e) {
    return e.what();
  }
  return "";
}

const char* kBase = R"(name: t
duration_s: 10
physics_hz: 1000
)";

std::string with(const std::string& rest) {
  return std::string(kBase) + rest;
}

void run(World& w, int robot, const Command& c, double seconds) {
  w.setCommand(robot, c);
  w.advanceTo(w.timeUs() + static_cast<int64_t>(std::llround(seconds * 1e6)));
}

}  // namespace

// ---------------------------------------------------------------------------------------
// Scenario loader

TEST(SimScenario, TypoNamesFileLineAndKey) {
  const std::string e =
      errorOf(with("robots:\n  - name: a\n    model: diffdrive\n    pose: [0, 0]\n"
                   "    parms: {r_min: 0.3}\n"));
  EXPECT_NE(e.find("scen.yaml:8"), std::string::npos) << e;
  EXPECT_NE(e.find("parms"), std::string::npos) << e;
  const std::string top = errorOf(with("duraton_s: 3\nrobots: []\n"));
  EXPECT_NE(top.find("scen.yaml:4"), std::string::npos) << top;
  EXPECT_NE(top.find("duraton_s"), std::string::npos) << top;
  const std::string sens =
      errorOf(with("robots:\n  - name: a\n    model: diffdrive\n    pose: [0, 0]\n"
                   "    sensors: {ranges3: {d_maxx: 1}}\n"));
  EXPECT_NE(sens.find("d_maxx"), std::string::npos) << sens;
  EXPECT_NE(sens.find("scen.yaml:8"), std::string::npos) << sens;
}

TEST(SimScenario, WrongTypeNamesKey) {
  const std::string e =
      errorOf(with("robots:\n  - name: a\n    model: omni3\n    pose: [0, 0]\n"
                   "    params: {v_max: fast}\n"));
  EXPECT_NE(e.find("scen.yaml:8"), std::string::npos) << e;
  EXPECT_NE(e.find("robots[0].params.v_max"), std::string::npos) << e;
  EXPECT_NE(e.find("'fast'"), std::string::npos) << e;
  const std::string pose = errorOf(with("robots:\n  - name: a\n    model: omni3\n    pose: 3\n"));
  EXPECT_NE(pose.find("robots[0].pose"), std::string::npos) << pose;
  const std::string n = errorOf(with("robots:\n  - name: a\n    model: omni3\n    pose: [0]\n"));
  EXPECT_NE(n.find("robots[0].pose"), std::string::npos) << n;
}

TEST(SimScenario, UnknownModelShapePathAndTask) {
  const std::string m = errorOf(with("robots:\n  - name: a\n    model: tank\n    pose: [0, 0]\n"));
  EXPECT_NE(m.find("scen.yaml:6"), std::string::npos) << m;
  EXPECT_NE(m.find("unknown model 'tank'"), std::string::npos) << m;
  const std::string robot = "robots:\n  - name: a\n    model: omni3\n    pose: [0, 0]\n";
  const std::string s =
      errorOf(with(robot + "obstacles:\n  - {shape: cone, pose: [0, 0], size: [1, 1]}\n"));
  EXPECT_NE(s.find("scen.yaml:9"), std::string::npos) << s;
  EXPECT_NE(s.find("unknown shape 'cone'"), std::string::npos) << s;
  const std::string p =
      errorOf(with(robot + "obstacles:\n  - {shape: box, pose: [0, 0], size: [1, 1, 1],\n"
                           "     path: {type: circle, points: [[0, 0], [1, 1]], speed: 1}}\n"));
  EXPECT_NE(p.find("unknown path type 'circle'"), std::string::npos) << p;
  const std::string t = errorOf(with(robot + "tasks:\n  - {at: 1, robot: b, task: stop}\n"));
  EXPECT_NE(t.find("no robot named 'b'"), std::string::npos) << t;
  const std::string tn = errorOf(with(robot + "tasks:\n  - {at: 1, robot: a, task: dance}\n"));
  EXPECT_NE(tn.find("unknown task 'dance'"), std::string::npos) << tn;
  const std::string per =
      errorOf(with("robots:\n  - name: a\n    model: omni3\n    pose: [0, 0]\n"
                   "    control_period_s: 0.0205\n"));
  EXPECT_NE(per.find("control_period_s"), std::string::npos) << per;
}

TEST(SimScenario, SmokeScenariosLoad) {
  for (const char* f : {"sim_smoke_diffdrive.yaml"}) {
    const Scenario s = loadScenario(std::string(MS_SOURCE_DIR) + "/sim/scenarios/" + f);
    EXPECT_FALSE(s.robots.empty()) << f;
  }
  const Scenario s =
      loadScenario(std::string(MS_SOURCE_DIR) + "/sim/scenarios/sim_smoke_diffdrive.yaml");
  ASSERT_EQ(s.tasks.size(), 2u);
  EXPECT_EQ(s.tasks[0].task, "navigate");
  EXPECT_DOUBLE_EQ(s.tasks[1].at, 3.0);
}

// ---------------------------------------------------------------------------------------
// diffdrive

TEST(SimDiffDrive, NeverTurnsTighterThanRmin) {
  const Scenario sc =
      parseScenario(with("robots:\n  - name: a\n    model: diffdrive\n    pose: [0, 0, 0]\n"
                         "    params: {v_max: 0.4, r_min: 0.3}\n"));
  World w(sc, 1);
  EXPECT_EQ(w.setCommand(0, {0.4, 0, 10.0, 0}), World::CmdResult::Saturated);
  // Track the path: every point lies on the circle of radius r_min through the start.
  double max_dev = 0, min_r = 1e9;
  Truth prev = w.truth(0);
  for (int k = 0; k < 3000; ++k) {
    w.step();
    const Truth t = w.truth(0);
    max_dev = std::max(max_dev, std::abs(std::hypot(t.x, t.y - 0.3) - 0.3));
    const double dth = ms::wrapAngle(t.theta - prev.theta);
    const double ds = std::hypot(t.x - prev.x, t.y - prev.y);
    if (std::abs(dth) > 0) min_r = std::min(min_r, ds / std::abs(dth));
    prev = t;
  }
  EXPECT_LT(max_dev, 1e-9);
  EXPECT_GE(min_r, 0.3 - 1e-6);
  EXPECT_LE(std::abs(w.truth(0).omega), 0.4 / 0.3 + 1e-12);
  // v = 0: no turning on the spot
  w.setCommand(0, {0.0, 0, 1.0, 0});
  EXPECT_DOUBLE_EQ(w.appliedCommand(0).omega, 0.0);
  // reverse not allowed by default (v_min = 0)
  w.setCommand(0, {-0.2, 0, 0, 0});
  EXPECT_DOUBLE_EQ(w.appliedCommand(0).vx, 0.0);
}

TEST(SimDiffDrive, StraightLineAndRejection) {
  const Scenario sc =
      parseScenario(with("robots:\n  - name: a\n    model: diffdrive\n    pose: [1, 2, 0.5]\n"));
  World w(sc, 1);
  run(w, 0, {0.3, 0, 0, 0}, 2.0);
  const Truth t = w.truth(0);
  EXPECT_NEAR(t.x, 1 + 0.6 * std::cos(0.5), 1e-9);
  EXPECT_NEAR(t.y, 2 + 0.6 * std::sin(0.5), 1e-9);
  EXPECT_EQ(w.setCommand(0, {std::nan(""), 0, 0, 0}), World::CmdResult::Rejected);
  EXPECT_DOUBLE_EQ(w.appliedCommand(0).vx, 0.0);
  EXPECT_EQ(w.setCommand(0, {0.1, 0, INFINITY, 0}), World::CmdResult::Rejected);
}

// Three rays vs analytic distances: a wall ahead and a cylinder on the left ray.
TEST(SimSensors, ThreeRaysMatchWallAndCylinder) {
  const Scenario sc = parseScenario(
      with("field: {x_min: -5, x_max: 1.5, y_min: -5, y_max: 5, walls: true}\n"
           "robots:\n  - name: a\n    model: diffdrive\n    pose: [0, 0, 0]\n"
           "    sensors: {ranges3: {psi: 0.5, max_range: 3.0, origin_radius: 0.1}}\n"
           "obstacles:\n  - {shape: cylinder, pose: [1.0, 0.6], size: [0.2, 0.5]}\n"));
  World w(sc, 1);
  const auto m = w.ranges(0);
  ASSERT_EQ(m.n, 3);
  EXPECT_DOUBLE_EQ(m.angles[1], 0.5);
  EXPECT_DOUBLE_EQ(m.angles[2], -0.5);
  EXPECT_DOUBLE_EQ(m.origin_radius, 0.1);
  // centre: wall face at x = 1.5, beam starts at x = 0.1
  EXPECT_NEAR(m.ranges[0], 1.4, 1e-3);
  // right ray (-0.5 rad): hits the wall at x = 1.5
  EXPECT_NEAR(m.ranges[2], 1.5 / std::cos(0.5) - 0.1, 1e-3);
  // left ray: line from o = 0.1*(cos .5, sin .5) along u = (cos .5, sin .5) to the cylinder
  const Eigen::Vector2d u(std::cos(0.5), std::sin(0.5)), o = 0.1 * u, c(1.0, 0.6);
  const double bq = u.dot(o - c), cq = (o - c).squaredNorm() - 0.04;
  const double d = -bq - std::sqrt(bq * bq - cq);
  EXPECT_NEAR(m.ranges[1], d, 1e-3);
  // out of range: negative
  const Scenario far =
      parseScenario(with("robots:\n  - name: a\n    model: diffdrive\n    pose: [0, 0, 0]\n"
                         "    sensors: {ranges3: {max_range: 0.5}}\n"
                         "obstacles:\n  - {shape: box, pose: [1.0, 0.0], size: [0.2, 2, 0.5]}\n"));
  World w2(far, 1);
  const auto m2 = w2.ranges(0);
  for (int k = 0; k < 3; ++k) EXPECT_LT(m2.ranges[k], 0) << k;
}

// Robot colliders produce contacts with cylinders, boxes and walls.
TEST(SimContacts, DiffDriveTouchesCylinderBoxAndWall) {
  const Scenario sc = parseScenario(
      with("field: {x_min: -2, x_max: 2, y_min: -2, y_max: 2, walls: true}\n"
           "robots:\n"
           "  - {name: a, model: diffdrive, pose: [0, 0, 0], params: {v_max: 1.0}}\n"
           "  - {name: b, model: diffdrive, pose: [0, 1, 3.14159], params: {v_max: 1.0}}\n"
           "  - {name: c, model: diffdrive, pose: [0, -1, 0], params: {v_max: 1.0}}\n"
           "obstacles:\n"
           "  - {name: cyl, shape: cylinder, pose: [1.0, 0.0], size: [0.2, 0.5]}\n"
           "  - {name: box, shape: box, pose: [-1.0, 1.0, 0.4], size: [0.3, 0.6, 0.5]}\n"));
  World w(sc, 1);
  w.setCommand(0, {1.0, 0, 0, 0});
  w.setCommand(1, {1.0, 0, 0, 0});
  w.setCommand(2, {1.0, 0, 0, 0});
  w.advanceTo(2000000);
  const auto& cc = w.contactCounts();
  EXPECT_GT(cc.count("cyl|a"), 0u);
  EXPECT_GT(cc.count("box|b"), 0u);
  EXPECT_GT(cc.count("wall_east|c"), 0u);
  EXPECT_GT(cc.count("wall_east|a"), 0u);
  EXPECT_GT(cc.count("wall_west|b"), 0u);
  // and they are reported on the ground truth, robot first
  const auto gt = w.groundTruth(0, false, 0, 0);
  ASSERT_GT(gt.n_contacts, 0);
  EXPECT_EQ(gt.contacts[0].a.size(), 1u);
}
