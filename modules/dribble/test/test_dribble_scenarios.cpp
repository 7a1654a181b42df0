// The dribbling scenarios through the real processes: ms-scenario starts ms-sim (lock-step)
// and the omni stack (robots/omni3/stack.yaml: ms-dribble chosen by ms-arbiter for the
// dribble task) on an isolated LCM URL; the report's metrics come from ground truth.
#include <gtest/gtest.h>
#include <yaml-cpp/yaml.h>

#include <cmath>
#include <filesystem>
#include <lcm/lcm-cpp.hpp>
#include <vector>

#include "harness.h"
#include "motionstack/sim_status_t.hpp"
#include "ms/lcm_url.h"

using namespace ms::test;

namespace {

struct ScenarioRun {
  int exit_code = -1;
  YAML::Node metrics;
  std::string dir, log;
  ScenarioRun() = default;
  ScenarioRun(const ScenarioRun&) = delete;
  ScenarioRun(ScenarioRun&& o) noexcept
      : exit_code(o.exit_code), metrics(o.metrics), dir(std::move(o.dir)), log(std::move(o.log)) {
    o.dir.clear();
  }
  // The run's log and report are tens of MB: nothing is left behind in the temp dir.
  ~ScenarioRun() {
    std::error_code ec;
    if (!dir.empty() && dir != "/tmp") std::filesystem::remove_all(dir, ec);
  }
};

ScenarioRun runScenario(const std::string& name, const std::string& tag) {
  ScenarioRun r;  // NRVO or the move above
  r.dir = tempDir("dribble_" + name + tag);
  ProcessGroup g(ms::isolatedUrl());
  const pid_t p = g.spawn(bin("ms-scenario"),
                          {src("sim/scenarios/" + name + ".yaml"), "--out", r.dir, "--no-plots"});
  const auto code = g.wait(p, 300);
  r.log = g.logOf(p);
  if (!code) return r;
  r.exit_code = *code;
  try {
    r.metrics = YAML::LoadFile(r.dir + "/report.json")["metrics"];
  } catch (const std::exception& e) {
    ADD_FAILURE() << name << ": report.json: " << e.what() << "\n" << r.log;
  }
  return r;
}

double metric(const ScenarioRun& r, const std::string& key) {
  if (!r.metrics || !r.metrics[key] || r.metrics[key].IsNull()) return NAN;
  return r.metrics[key].as<double>();
}

// Every body's ground-truth pose and velocity per SIM_STATUS, in log order.
std::vector<double> groundTruth(const std::string& log_path) {
  std::vector<double> out;
  lcm::LogFile log(log_path, "r");
  if (!log.good()) return out;
  while (const lcm::LogEvent* ev = log.readNextEvent()) {
    if (ev->channel != "SIM_STATUS") continue;
    motionstack::sim_status_t s;
    if (s.decode(ev->data, 0, ev->datalen) < 0) continue;
    out.push_back(static_cast<double>(s.utime));
    for (const auto& b : s.bodies) out.insert(out.end(), {b.x, b.y, b.theta, b.vx, b.vy});
  }
  return out;
}

void expectDribbled(const ScenarioRun& r, const std::string& name) {
  EXPECT_EQ(r.exit_code, 0) << name << "\n" << r.log;
  EXPECT_EQ(metric(r, "collisions"), 0) << name;
  EXPECT_EQ(metric(r, "ball_lost"), 0) << name;
  EXPECT_GE(metric(r, "possession_fraction"), 0.95) << name;
  EXPECT_LE(metric(r, "ball_final_error_m"), 0.05) << name;
  EXPECT_EQ(metric(r, "missed_deadlines"), 0) << name;
}

}  // namespace

// Fig. 10 on the omni3 front face. (It was disabled at possession 0.63: the report measured
// possession against R_f = sphere + ball = 0.36 m instead of the face's 0.37 m, so a ball
// 1-1.4 cm off the face — pushed in pulses, within the 2 cm tolerance of the face — counted
// as lost in 37 % of the ticks; the ball never left |y| <= 5 mm of the face's centre.)
TEST(DribbleScenario, Fig10RoundTheFormationAndBitIdenticalTwice) {
  const ScenarioRun a = runScenario("omni_dribble", "_a");
  expectDribbled(a, "omni_dribble");
  EXPECT_EQ(metric(a, "narrow_gap_crossings"), 0);
  const ScenarioRun b = runScenario("omni_dribble", "_b");
  EXPECT_EQ(b.exit_code, 0) << b.log;
  const auto ga = groundTruth(a.dir + "/log.lcm"), gb = groundTruth(b.dir + "/log.lcm");
  ASSERT_GT(ga.size(), 1000u);
  ASSERT_EQ(ga.size(), gb.size());
  for (std::size_t i = 0; i < ga.size(); ++i)
    ASSERT_EQ(ga[i], gb[i]) << "lock-step runs differ at value " << i;
}

TEST(DribbleScenario, TurnRoundTheMovingBall) {
  expectDribbled(runScenario("omni_dribble_turn", ""), "omni_dribble_turn");
}

// Interception (issue 12 item 2: ends at rest with the ball held at the front face), then
// ms-dribble takes the ball from there at 9 s.
TEST(DribbleScenario, InterceptThenDribble) {
  const ScenarioRun r = runScenario("omni_intercept_then_dribble", "");
  expectDribbled(r, "omni_intercept_then_dribble");
  EXPECT_GT(metric(r, "intercept_time_s"), 0.0);
  EXPECT_GT(metric(r, "front_capture_time_s"), 0.0);
  EXPECT_LT(metric(r, "front_capture_time_s"), 9.0);  // held before the dribble task
  EXPECT_GT(metric(r, "intercept_total_s"), 0.0);     // braked to a stop (eq. 8)
}

TEST(DribbleScenario, NothingHoldsTheBallATurnAwayLosesIt) {
  const ScenarioRun r = runScenario("omni_dribble_lose", "");
  EXPECT_EQ(r.exit_code, 0) << r.log;
  EXPECT_GE(metric(r, "ball_lost"), 1);
  EXPECT_LT(metric(r, "possession_fraction"), 0.9);
}
