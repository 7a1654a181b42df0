// omni_team_10 (issue 15.3) through ms-scenario: ten omni3 robots, each its own stack
// (robots/omni3/stack_team.yaml), in one lock-step run, five crossing the field each way
// through the five oncoming ones. Every robot must reach its goal, nobody may touch a robot
// or a wall, and the sim must get every robot's ACTUATION at every instant (no missed
// deadline). The run's channels are placed per robot (docs/CONTRACTS.md): the logger
// records the ten robots' ports and the world port (ms-scenario passes --robots).
#include <gtest/gtest.h>

#include <fstream>
#include <nlohmann/json.hpp>

#include "harness.h"
#include "ms/lcm_url.h"

using namespace ms::test;

TEST(OmniTeam, TenRobotsCrossWithoutCollisionAndAllReachTheirGoals) {
  const std::string dir = tempDir("omni_team_10");
  ProcessGroup pg(ms::isolatedUrl());
  const pid_t pid = pg.spawn(
      bin("ms-scenario"),
      {src("sim/scenarios/omni_team_10.yaml"), "--out", dir + "/out", "--no-plots"},
      dir + "/runner.out");
  const auto code = pg.wait(pid, 900);
  ASSERT_TRUE(code.has_value()) << "did not finish: see " << dir << "/runner.out";
  EXPECT_EQ(*code, 0) << readFile(dir + "/runner.out");
  std::ifstream f(dir + "/out/report.json");
  ASSERT_TRUE(f) << readFile(dir + "/runner.out");
  const auto r = nlohmann::json::parse(f);
  EXPECT_EQ(r["metrics"]["collisions"].get<double>(), 0);
  EXPECT_EQ(r["metrics"]["missed_deadlines"].get<double>(), 0);
  ASSERT_EQ(r["robots"].size(), 10u) << r.dump(2);
  for (const auto& [name, m] : r["robots"].items()) {
    EXPECT_EQ(m["collisions"].get<double>(), 0) << name;
    ASSERT_TRUE(m["final_position_error_m"].is_number()) << name;
    EXPECT_LE(m["final_position_error_m"].get<double>(), 0.05) << name;
  }
}
