// The omni scenarios through real processes in lock-step: ms-sim + ms-range-fusion (omni)
// + ms-posture + ms-arbiter on an isolated LCM URL. Metrics from the sim's ground truth
// (SIM_STATUS), until ms-scenario runs them (then these stay as a direct check of the
// numbers the runner has no metric for: the tracking RMS, the path-length ratio).
#include <gtest/gtest.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <map>
#include <set>

#include "harness.h"
#include "motionstack/controller_cmd_t.hpp"
#include "motionstack/node_status_t.hpp"
#include "motionstack/obstacle_list_t.hpp"
#include "motionstack/sim_status_t.hpp"
#include "ms/lcm_url.h"
#include "ms/posture/law.h"
#include "ms/validate.h"

using namespace ms::test;
namespace mt = motionstack;
using Eigen::Vector2d;

namespace {

struct Sample {
  double t;
  Vector2d p;
  double theta;
  double min_clear;  // robot to the nearest obstacle surface (m)
};

struct SimRun {
  std::vector<Sample> s;
  int collision_ticks = 0;
  std::set<std::string> hit;
  int missed_deadlines = 0;
  bool done = false;
  int sim_exit = -1;
  std::map<int, int> cmd_status;  // status -> count
  std::string last_info;
  std::string logs;
  int static_detour_ticks = 0;  // "detour" commands not of the moving branch
  int tangent_ticks = 0;        // commands with the tangent point P in their diagnostics
  int tangent_on_other = 0;     // tangent diagnostics on a command that is not a static detour
};

struct Collect {
  SimRun* run;
  std::string robot;
};

void onStatus(const lcm::ReceiveBuffer* rb, const std::string&, Collect* c) {
  mt::sim_status_t m;
  try {
    if (m.decode(rb->data, 0, rb->data_size) < 0) return;
  } catch (...) {
    return;
  }
  SimRun& r = *c->run;
  const mt::body_state_t* me = nullptr;
  for (const auto& b : m.bodies)
    if (b.name == c->robot) me = &b;
  if (!me) return;
  double clear = 1e9;
  std::set<std::string> obstacles;
  for (const auto& b : m.bodies)
    if (b.kind == "obstacle") {
      obstacles.insert(b.name);
      clear = std::min(clear, std::hypot(b.x - me->x, b.y - me->y) - b.radius - me->radius);
    }
  bool hit = false;
  for (const auto& ct : m.contacts)
    if ((ct.a == c->robot && obstacles.count(ct.b)) ||
        (ct.b == c->robot && obstacles.count(ct.a))) {
      hit = true;
      r.hit.insert(ct.a == c->robot ? ct.b : ct.a);
    }
  r.collision_ticks += hit;
  r.missed_deadlines = m.missed_deadlines;
  r.s.push_back({m.sim_time, {me->x, me->y}, me->theta, clear});
  if (m.done) r.done = true;
}

void onCmd(const lcm::ReceiveBuffer* rb, const std::string&, Collect* c) {
  mt::controller_cmd_t m;
  try {
    if (m.decode(rb->data, 0, rb->data_size) < 0) return;
  } catch (...) {
    return;
  }
  ++c->run->cmd_status[m.status];
  const bool static_detour =
      m.info.find("detour") != std::string::npos && m.info.find("moving") == std::string::npos;
  const bool tangent = std::isfinite(ms::cmdDiag(m, "tangent_x", NAN)) &&
                       std::isfinite(ms::cmdDiag(m, "tangent_y", NAN));
  c->run->static_detour_ticks += static_detour;
  c->run->tangent_ticks += tangent;
  c->run->tangent_on_other += tangent && !static_detour;
  const std::string key = m.info.substr(0, m.info.find(' ', 12));
  if (const char* tr = getenv("OMNI_TRACE")) {
    double a = 0, b = 0;
    if (std::sscanf(tr, "%lf,%lf", &a, &b) == 2 && m.utime >= a * 1e6 && m.utime <= b * 1e6)
      std::printf("  t=%.2f %s gamma %.3f side_in %.0f\n", m.utime * 1e-6, m.info.c_str(),
                  ms::cmdDiag(m, "gamma", 0), ms::cmdDiag(m, "side_in", 9));
  }
  if (getenv("OMNI_DUMP") && key != c->run->last_info.substr(0, c->run->last_info.find(' ', 12)))
    std::printf("  t=%.2f status %d: %s\n", m.utime * 1e-6, m.status, m.info.c_str());
  c->run->last_info = m.info;
}

SimRun runScenario(const std::string& scenario, const std::string& posture_params = "",
                   double wall_timeout_s = 150) {
  SimRun run;
  const std::string url = ms::isolatedUrl();
  ProcessGroup g(url);
  Listener l(url);
  Collect col{&run, "omni1"};
  ms::test::bigQueue(l.lcm().subscribeFunction("SIM_STATUS", &onStatus, &col));
  ms::test::bigQueue(l.lcm().subscribeFunction("omni1.CMD_POSTURE", &onCmd, &col));
  if (getenv("OMNI_TRACE"))
    ms::test::bigQueue(l.lcm().subscribeFunction(
        "omni1.OBSTACLES",
        +[](const lcm::ReceiveBuffer* rb, const std::string&, void*) {
          mt::obstacle_list_t m;
          if (m.decode(rb->data, 0, rb->data_size) < 0) return;
          double a = 0, b = 0;
          std::sscanf(getenv("OMNI_TRACE"), "%lf,%lf", &a, &b);
          if (m.utime < a * 1e6 || m.utime > b * 1e6) return;
          std::printf("  obstacles t=%.2f:", m.utime * 1e-6);
          for (const auto& o : m.obstacles)
            std::printf(" [%d %.2f %.2f r%.2f v%.2f,%.2f]", o.id, o.x, o.y, o.r, o.vx, o.vy);
          std::printf("\n");
        },
        (void*)nullptr));
  std::set<std::string> nodes;
  auto* ns = ms::test::bigQueue(l.lcm().subscribeFunction(
      "omni1.NODE_STATUS",
      +[](const lcm::ReceiveBuffer* rb, const std::string&, std::set<std::string>* n) {
        mt::node_status_t m;
        if (m.decode(rb->data, 0, rb->data_size) >= 0) n->insert(m.node);
      },
      &nodes));
  std::vector<pid_t> stack = {
      g.spawn(bin("ms-range-fusion"), {"--robot", "omni1", "--mode", "omni"}),
      g.spawn(bin("ms-posture"),
              posture_params.empty()
                  ? std::vector<std::string>{"--robot", "omni1"}
                  : std::vector<std::string>{"--robot", "omni1", "--params", posture_params}),
      g.spawn(bin("ms-arbiter"), {"--robot", "omni1", "--mode", "select"})};
  const auto t0 = std::chrono::steady_clock::now();
  auto elapsed = [&] {
    return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  };
  while (nodes.size() < 3 && elapsed() < 20) l.lcm().handleTimeout(50);
  l.lcm().unsubscribe(ns);
  EXPECT_EQ(nodes.size(), 3u) << "stack did not come up";
  const std::string file =
      scenario[0] == '/' ? scenario : src("sim/scenarios/" + scenario + ".yaml");
  const pid_t sim = g.spawn(bin("ms-sim"), {file, "--lockstep"});
  while (elapsed() < wall_timeout_s) {
    l.lcm().handleTimeout(50);
    if (!g.alive(sim)) break;
  }
  while (l.lcm().handleTimeout(200) > 0) {  // drain: one message per call
  }
  if (auto rc = g.wait(sim, 1.0)) run.sim_exit = *rc;
  for (pid_t p : stack) {
    EXPECT_TRUE(g.alive(p)) << "a stack process died: " << g.logOf(p);
    run.logs += g.logOf(p).substr(0, 2000);
  }
  run.logs += g.logOf(sim).substr(0, 2000);
  return run;
}

void dump(const SimRun& r, const char* name) {
  const char* d = getenv("OMNI_DUMP");
  if (!d) return;
  FILE* f = fopen((std::string(d) + "/" + name + ".csv").c_str(), "w");
  if (!f) return;
  for (const auto& s : r.s)
    fprintf(f, "%.3f %.4f %.4f %.4f %.4f\n", s.t, s.p.x(), s.p.y(), s.theta, s.min_clear);
  fclose(f);
}

double pathLength(const SimRun& r) {
  double L = 0;
  for (std::size_t i = 1; i < r.s.size(); ++i) L += (r.s[i].p - r.s[i - 1].p).norm();
  return L;
}

double minClearance(const SimRun& r) {
  double m = 1e9;
  for (const auto& s : r.s) m = std::min(m, s.min_clear);
  return m;
}

bool haveSim() {
  return !readFile(bin("ms-sim")).empty();
}

// Steady-state RMS distance to the reference from `after_s` on.
double trackingRms(const SimRun& r, const ms::posture::Trajectory& ref, double after_s) {
  double e2 = 0;
  int n = 0;
  for (const auto& s : r.s) {
    if (s.t < after_s) continue;
    e2 += (s.p - ref.at(s.t).p).squaredNorm();
    ++n;
  }
  return n ? std::sqrt(e2 / n) : INFINITY;
}

}  // namespace

TEST(OmniScenario, UTrap) {
  if (!haveSim()) GTEST_SKIP() << "ms-sim not built";
  const SimRun r = runScenario("omni_u_trap");
  dump(r, "omni_u_trap");
  ASSERT_FALSE(r.s.empty()) << r.logs;
  EXPECT_EQ(r.sim_exit, 0) << r.logs;
  const Vector2d pf = r.s.back().p;
  const double L = pathLength(r), shortest = 5.4967;  // visibility graph at 0.45 m
  std::printf(
      "omni_u_trap: t=%.2f s, final error %.4f m, path %.3f m (ratio %.3f), min "
      "clearance %.3f m, collision ticks %d, missed %d\n",
      r.s.back().t, pf.norm(), L, L / shortest, minClearance(r), r.collision_ticks,
      r.missed_deadlines);
  EXPECT_TRUE(r.done);
  EXPECT_EQ(r.collision_ticks, 0);
  EXPECT_GT(minClearance(r), 0.0);
  EXPECT_LE(pf.norm(), 0.02);
  EXPECT_LE(L, 1.10 * shortest);
  EXPECT_EQ(r.missed_deadlines, 0);
  EXPECT_LT(r.s.back().t, 19.9) << "did not reach the goal before the end";
  // Every static detour publishes its tangent point P (eq. 24) for ms-view, and only those.
  EXPECT_GT(r.static_detour_ticks, 0);
  EXPECT_EQ(r.tangent_ticks, r.static_detour_ticks);
  EXPECT_EQ(r.tangent_on_other, 0);
}

TEST(OmniScenario, TrackCircle) {
  if (!haveSim()) GTEST_SKIP() << "ms-sim not built";
  const SimRun r = runScenario("omni_track_circle");
  dump(r, "omni_track_circle");
  ASSERT_FALSE(r.s.empty()) << r.logs;
  ms::posture::Trajectory ref;
  ref.radius = 1.0;
  ref.period = 8.0;
  const double rms = trackingRms(r, ref, 3.0);
  std::printf("omni_track_circle: steady-state RMS %.4f m, missed %d\n", rms, r.missed_deadlines);
  EXPECT_LE(rms, 0.02);
  EXPECT_EQ(r.collision_ticks, 0);
  EXPECT_EQ(r.missed_deadlines, 0);
}

TEST(OmniScenario, TrackLemniscate) {
  if (!haveSim()) GTEST_SKIP() << "ms-sim not built";
  const SimRun r = runScenario("omni_track_lemniscate");
  dump(r, "omni_track_lemniscate");
  ASSERT_FALSE(r.s.empty()) << r.logs;
  ms::posture::Trajectory ref;
  ref.type = ms::posture::Trajectory::Type::Lemniscate;
  ref.radius = 1.5;
  ref.period = 16.0;
  const double rms = trackingRms(r, ref, 3.0);
  std::printf("omni_track_lemniscate: steady-state RMS %.4f m, missed %d\n", rms,
              r.missed_deadlines);
  EXPECT_LE(rms, 0.02);
  EXPECT_EQ(r.missed_deadlines, 0);
}

TEST(OmniScenario, MovingObstacles) {
  if (!haveSim()) GTEST_SKIP() << "ms-sim not built";
  const SimRun r = runScenario("omni_moving_obstacles");
  dump(r, "omni_moving_obstacles");
  ASSERT_FALSE(r.s.empty()) << r.logs;
  const Vector2d pf = r.s.back().p;
  std::printf(
      "omni_moving_obstacles: t=%.2f s, final error %.4f m, min clearance %.3f m, "
      "collision ticks %d, path %.3f m\n",
      r.s.back().t, (pf - Vector2d(3, 0)).norm(), minClearance(r), r.collision_ticks,
      pathLength(r));
  EXPECT_EQ(r.collision_ticks, 0);
  EXPECT_GT(minClearance(r), 0.0);
  EXPECT_LE((pf - Vector2d(3, 0)).norm(), 0.02);
  EXPECT_TRUE(r.done);
}

// The moving-obstacles scenario is a real test of avoidance: without it the robot hits.
TEST(OmniScenario, MovingObstaclesCollideWithoutAvoidance) {
  if (!haveSim()) GTEST_SKIP() << "ms-sim not built";
  const std::string f = tempDir("omni_noavoid") + "/posture.yaml";
  std::ofstream(f) << "avoidance: false\n";
  const SimRun r = runScenario("omni_moving_obstacles", f);
  ASSERT_FALSE(r.s.empty()) << r.logs;
  std::printf("omni_moving_obstacles without avoidance: collision ticks %d, hit %zu bodies\n",
              r.collision_ticks, r.hit.size());
  EXPECT_GT(r.collision_ticks, 0);
}

// Same scenario file, other noise: a sanity run driven by OMNI_EXTRA_SCENARIO (manual).
TEST(OmniScenario, ExtraFromEnvironment) {
  const char* f = getenv("OMNI_EXTRA_SCENARIO");
  if (!f || !haveSim()) GTEST_SKIP() << "set OMNI_EXTRA_SCENARIO=/abs/path.yaml";
  const SimRun r = runScenario(f);
  ASSERT_FALSE(r.s.empty()) << r.logs;
  ms::posture::Trajectory circle;  // omni_track_circle's reference
  circle.radius = 1.0;
  circle.period = 8.0;
  std::printf("circle-reference RMS after 3 s: %.4f m\n", trackingRms(r, circle, 3.0));
  std::printf(
      "%s: t=%.2f s, final (%.4f, %.4f), path %.3f m, min clearance %.3f m, collision "
      "ticks %d, missed %d\n",
      f, r.s.back().t, r.s.back().p.x(), r.s.back().p.y(), pathLength(r), minClearance(r),
      r.collision_ticks, r.missed_deadlines);
}

// Lock-step through the whole stack is reproducible: the same scenario twice gives the same
// ground truth at every tick (exact-mode synchronizers, no wall clock in control code).
TEST(OmniScenario, UTrapRunsAreIdentical) {
  if (!haveSim()) GTEST_SKIP() << "ms-sim not built";
  const SimRun a = runScenario("omni_u_trap");
  const SimRun b = runScenario("omni_u_trap");
  ASSERT_FALSE(a.s.empty());
  ASSERT_EQ(a.s.size(), b.s.size());
  for (std::size_t i = 0; i < a.s.size(); ++i) {
    ASSERT_EQ(a.s[i].p.x(), b.s[i].p.x()) << "tick " << i;
    ASSERT_EQ(a.s[i].p.y(), b.s[i].p.y()) << "tick " << i;
    ASSERT_EQ(a.s[i].theta, b.s[i].theta) << "tick " << i;
  }
}

// The same files through the scenario runner (ms-scenario: launcher, logger, sim, expect).
class OmniRunner : public ::testing::TestWithParam<const char*> {};

TEST_P(OmniRunner, ExpectBlockHolds) {
  if (!haveSim() || readFile(bin("ms-scenario")).empty()) GTEST_SKIP() << "ms-scenario not built";
  ProcessGroup g(ms::isolatedUrl());
  const std::string out = tempDir(std::string("runner_") + GetParam());
  const pid_t p = g.spawn(
      bin("ms-scenario"),
      {src(std::string("sim/scenarios/") + GetParam() + ".yaml"), "--out", out, "--no-plots"});
  const auto rc = g.wait(p, 240);
  ASSERT_TRUE(rc.has_value()) << "ms-scenario did not finish";
  EXPECT_EQ(*rc, 0) << g.logOf(p);
}
INSTANTIATE_TEST_SUITE_P(Scenarios, OmniRunner,
                         ::testing::Values("omni_u_trap", "omni_track_circle",
                                           "omni_track_lemniscate", "omni_moving_obstacles"));
