// The two cart missions end to end: ms-scenario starts ms-sim (lock-step) and the stack of
// robots/cart_pan/stack.yaml (vision, sonar fusion, visual servo, o2a, arbiter in blend mode).
// Beyond the scenario's expect: block, judged from the log: final visual error <= 1 px RMS
// (CMD_VISUAL_SERVO diagnostics), mu_o2a continuous (ARBITER_STATUS), every FEATURES tick
// with the target visible.
#include <gtest/gtest.h>

#include <lcm/lcm-cpp.hpp>
#include <set>

#include "harness.h"
#include "motionstack/arbiter_status_t.hpp"
#include "motionstack/controller_cmd_t.hpp"
#include "motionstack/image_features_t.hpp"
#include "motionstack/sim_status_t.hpp"
#include "ms/lcm_url.h"

using namespace ms::test;

namespace {

struct LogSummary {
  int vs = 0, status = 0, features = 0, visible = 0;
  double last_rms = 1e9, max_dmu = 0, max_mu_coll = 0, max_mu_occ = 0;
  std::string mode;
  std::vector<double> truth;   // cart1 x, y, theta, pan of every SIM_STATUS instant
  std::set<int64_t> instants;  // SIM_STATUS utimes seen
};

template <class T>
bool decode(const lcm::LogEvent* ev, T* m) {
  try {
    return m->decode(ev->data, 0, ev->datalen) >= 0;
  } catch (...) {
    return false;
  }
}

LogSummary summarize(const std::string& path) {
  LogSummary s;
  lcm::LogFile log(path, "r");
  EXPECT_TRUE(log.good()) << path;
  double mu_prev = -1;
  for (const lcm::LogEvent* ev = log.readNextEvent(); ev; ev = log.readNextEvent()) {
    if (ev->channel == "cart1.CMD_VISUAL_SERVO") {
      motionstack::controller_cmd_t c;
      if (!decode(ev, &c)) continue;
      ++s.vs;
      for (std::size_t i = 0; i < c.diag_names.size(); ++i)
        if (c.diag_names[i] == "rms_px") s.last_rms = c.diag_values[i];
    } else if (ev->channel == "cart1.ARBITER_STATUS") {
      motionstack::arbiter_status_t a;
      if (!decode(ev, &a)) continue;
      ++s.status;
      s.mode = a.mode;
      if (mu_prev >= 0) s.max_dmu = std::max(s.max_dmu, std::abs(a.mu_o2a - mu_prev));
      mu_prev = a.mu_o2a;
      s.max_mu_coll = std::max(s.max_mu_coll, a.mu_coll);
      s.max_mu_occ = std::max(s.max_mu_occ, a.mu_occ);
    } else if (ev->channel == "SIM_STATUS") {
      motionstack::sim_status_t st;
      if (!decode(ev, &st)) continue;
      // The sim re-publishes its first instant every 250 ms until every stack answers (how
      // often depends on the start-up time under load): each instant counts once.
      if (!s.instants.insert(st.utime).second) continue;
      for (const auto& b : st.bodies)
        if (b.name == "cart1") s.truth.insert(s.truth.end(), {b.x, b.y, b.theta, b.pan});
    } else if (ev->channel == "cart1.FEATURES") {
      motionstack::image_features_t f;
      if (!decode(ev, &f)) continue;
      ++s.features;
      s.visible += f.target_visible ? 1 : 0;
    }
  }
  return s;
}

LogSummary runScenario(const std::string& name) {
  const std::string dir = tempDir(name);
  ProcessGroup pg(ms::isolatedUrl());
  const pid_t pid =
      pg.spawn(bin("ms-scenario"),
               {src("sim/scenarios/" + name + ".yaml"), "--out", dir + "/out", "--no-plots"},
               dir + "/runner.out");
  const auto code = pg.wait(pid, 240);
  EXPECT_TRUE(code.has_value()) << "ms-scenario did not finish";
  EXPECT_EQ(code.value_or(-1), 0) << readFile(dir + "/runner.out");
  return summarize(dir + "/out/log.lcm");
}

void check(const LogSummary& s, bool expect_occlusion_risk) {
  std::printf(
      "vs %d, status %d (%s), features %d (visible %d), final rms %.3f px, max dmu %.3f, "
      "max mu_coll %.2f, max mu_occ %.2f\n",
      s.vs, s.status, s.mode.c_str(), s.features, s.visible, s.last_rms, s.max_dmu, s.max_mu_coll,
      s.max_mu_occ);
  EXPECT_GT(s.vs, 250);
  EXPECT_EQ(s.mode, "blend");
  EXPECT_EQ(s.visible, s.features);
  EXPECT_LE(s.last_rms, 1.0);
  // Continuous: no jump beyond what the ramps allow at full speed (v_max Ts / (d+ - d-)
  // = 0.6 * 0.15 / 0.3 = 0.3 per tick), plus a margin for the sonar noise.
  EXPECT_LT(s.max_dmu, 0.35) << "mu_o2a continuous";
  EXPECT_GT(s.max_mu_coll, 0.3) << "a collision risk was met";
  if (expect_occlusion_risk) {
    EXPECT_GT(s.max_mu_occ, 0.2) << "an occlusion risk was met";
  }
}

}  // namespace

TEST(CartScenarios, Task1) {
  check(runScenario("cart_task1"), true);
}
TEST(CartScenarios, Task2) {
  check(runScenario("cart_task2"), false);
}

// docs/DESIGN.md §4: two lock-step runs of the same scenario and seed give identical ground
// truth (the stack is deterministic whatever the arrival order).
TEST(CartScenarios, Task1TwoRunsGiveIdenticalGroundTruth) {
  const LogSummary a = runScenario("cart_task1");
  const LogSummary b = runScenario("cart_task1");
  ASSERT_GT(a.truth.size(), 4u * 250);
  ASSERT_EQ(a.truth.size(), b.truth.size());
  for (std::size_t i = 0; i < a.truth.size(); ++i) ASSERT_EQ(a.truth[i], b.truth[i]) << i;
}
