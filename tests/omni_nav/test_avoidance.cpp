// Seed 000 Section V (eqs. 22-26) on hand-computed geometry.
#include <gtest/gtest.h>

#include <cmath>

#include "ms/avoidance/avoidance.h"
#include "ms/geometry.h"

using Eigen::Vector2d;
using ms::kPi;
namespace av = ms::avoid;

namespace {

av::Obstacle ob(double x, double y, double d_safe, int id, double vx = 0, double vy = 0) {
  av::Obstacle o;
  o.c = {x, y};
  o.v = {vx, vy};
  o.d_safe = d_safe;
  o.id = id;
  return o;
}

double ang(const Vector2d& v) {
  return std::atan2(v.y(), v.x());
}

// Safe for every obstacle (static check) when moving along dir.
bool safeFor(const Vector2d& p, const Vector2d& dir, const Vector2d& goal,
             const std::vector<av::Obstacle>& obs) {
  av::Config cfg;
  for (const auto& o : obs)
    if (av::checkObstacle(p, dir, (goal - p).norm(), o, cfg).unsafe) return false;
  return true;
}

}  // namespace

TEST(Avoidance, Eq22MinimumDistance) {
  EXPECT_NEAR(av::dMin(2.0, kPi / 6), 1.0, 1e-12);
  EXPECT_NEAR(av::dMin(2.0, -kPi / 6), 1.0, 1e-12);
  EXPECT_NEAR(av::dMin(3.0, 0.0), 0.0, 1e-12);
}

TEST(Avoidance, Eq23Beta) {
  EXPECT_NEAR(av::betaAngle(1.0, 2.0), kPi / 6, 1e-12);
  EXPECT_NEAR(av::betaAngle(2.0, 2.0), kPi / 2, 1e-12);
  EXPECT_NEAR(av::betaAngle(3.0, 2.0), kPi / 2, 1e-12);  // inside the circle
}

TEST(Avoidance, Eq24DetourAngles) {
  const double alpha = 0.2, beta = kPi / 6;
  const auto g = av::detourAngles(alpha, beta);
  EXPECT_NEAR(g[0], kPi / 6 - 0.2, 1e-12);
  EXPECT_NEAR(g[1], -kPi / 6 - 0.2, 1e-12);
  EXPECT_GT(g[0], 0);
  EXPECT_LT(g[1], 0);
  for (double gi : g) EXPECT_NEAR(std::abs(alpha + gi), beta, 1e-12);
}

TEST(Avoidance, Eq25EndpointCost) {
  const double c1 = 0.7, c2 = 0.3;
  EXPECT_NEAR(av::endpointCost(3.0, 3.0, 4.0, 0.5, c1), c1 * 0.75 + c2 * 0.5 / kPi, 1e-12);
  EXPECT_NEAR(av::endpointCost(4.0, 3.0, 4.0, -1.0, c1), c1 * 1.0 + c2 * 1.0 / kPi, 1e-12);
  // Values in [0, 1].
  EXPECT_LE(av::endpointCost(4.0, 3.0, 4.0, kPi, c1), 1.0 + 1e-12);
}

TEST(Avoidance, Eq26HeadingForRelativeVelocity) {
  // Obstacle moving up at 0.5 m/s, robot at 1 m/s, wanted relative direction xi = 0:
  // s = 0.5, alpha = pi/6 (the other branch 5pi/6 gives a relative velocity along -x).
  double h[2];
  const int n = av::headingsForRelative(0.0, Vector2d(0, 0.5), 1.0, h);
  ASSERT_EQ(n, 1);
  EXPECT_NEAR(h[0], kPi / 6, 1e-12);
  const Vector2d rel = Vector2d(std::cos(h[0]), std::sin(h[0])) - Vector2d(0, 0.5);
  EXPECT_NEAR(rel.y(), 0.0, 1e-12);
  EXPECT_GT(rel.x(), 0.0);
  // The seed's closed form for cos(xi) > 0: asin((-tan(xi) v_ox + v_oy)/(V sqrt(1+tan^2))) + xi.
  const double xi = 0.4;
  const Vector2d vo(0.3, -0.2);
  const double V = 1.2;
  const double seed = std::asin((-std::tan(xi) * vo.x() + vo.y()) /
                                (V * std::sqrt(1 + std::tan(xi) * std::tan(xi)))) +
                      xi;
  ASSERT_GE(av::headingsForRelative(xi, vo, V, h), 1);
  EXPECT_NEAR(h[0], seed, 1e-12);
  // Too fast an obstacle across xi: no heading at this speed.
  EXPECT_EQ(av::headingsForRelative(0.0, Vector2d(0, 2.0), 1.0, h), 0);
}

TEST(Avoidance, SafetyConditionRelevanceBeforeGoal) {
  av::Config cfg;
  const auto o = ob(2.0, 0.1, 0.5, 1);
  // Blocks a goal behind it...
  EXPECT_TRUE(av::checkObstacle({0, 0}, {1, 0}, 4.0, o, cfg).unsafe);
  // ...not a goal before it.
  EXPECT_FALSE(av::checkObstacle({0, 0}, {1, 0}, 1.0, o, cfg).unsafe);
  // Passing at d_min > d_safe is safe.
  EXPECT_FALSE(av::checkObstacle({0, 0}, {1, 0}, 4.0, ob(2.0, 0.6, 0.5, 2), cfg).unsafe);
  // Behind the robot: safe.
  EXPECT_FALSE(av::checkObstacle({0, 0}, {1, 0}, 4.0, ob(-2.0, 0.0, 0.5, 3), cfg).unsafe);
}

TEST(Avoidance, SingleObstacleTakesSmallerDetour) {
  const Vector2d p(0, 0), goal(4, 0);
  std::vector<av::Obstacle> obs = {ob(2.0, 0.1, 0.5, 7)};
  const auto r = av::plan(p, {1.0, 0.0}, goal, obs, av::Config{});
  ASSERT_EQ(r.status, av::Status::Detour);
  // By hand: phi_obs = atan2(0.1, 2), beta = asin(0.5 / |(2, 0.1)|), alpha = -phi_obs.
  const double phi_o = std::atan2(0.1, 2.0);
  const double beta = std::asin(0.5 / std::hypot(2.0, 0.1));
  EXPECT_NEAR(r.gamma, -beta + phi_o, 1e-9);  // gamma- = -beta - alpha
  EXPECT_EQ(r.first_id, 7);
  EXPECT_EQ(r.tangent_id, 7);
  // Tangent: d_min equals d_safe exactly.
  EXPECT_NEAR(av::dMin(std::hypot(2.0, 0.1), ang(r.dir) - phi_o), 0.5, 1e-9);
  // Endpoint is the tangent point: |P - c| = d_safe.
  EXPECT_NEAR((r.endpoint - obs[0].c).norm(), 0.5, 1e-9);
}

// Three obstacles merged in configuration space (spacing < 2 d_safe). The first one, just
// below the path, alone would be passed on the upper side; the cluster grows upwards so
// the procedure must compare the grown upper endpoint with the lower one and pick the
// cheaper by eq. 25.
static void clusterCase(double mirror) {
  const Vector2d p(0, 0), goal(5, 0);
  const double ds = 0.45;
  std::vector<av::Obstacle> obs = {ob(2.0, mirror * -0.1, ds, 1), ob(2.25, mirror * 0.62, ds, 2),
                                   ob(2.5, mirror * 1.35, ds, 3)};
  av::Config cfg;
  const auto r = av::plan(p, {1.0, 0.0}, goal, obs, cfg);
  ASSERT_EQ(r.status, av::Status::Detour);
  EXPECT_EQ(r.first_id, 1);
  // Hand computation of the two sides.
  auto tangentDir = [&](const av::Obstacle& o, double sgn) {
    return ang(o.c - p) + sgn * std::asin(o.d_safe / (o.c - p).norm());
  };
  auto endpoint = [&](const av::Obstacle& o, double phi) {
    const Vector2d u(std::cos(phi), std::sin(phi));
    return Vector2d(p + (o.c - p).dot(u) * u);
  };
  // Toward the cluster (sign +mirror): tangent to obstacle 3; away: tangent to obstacle 1.
  const double g_toward = tangentDir(obs[2], mirror);
  const double g_away = tangentDir(obs[0], -mirror);
  ASSERT_TRUE(safeFor(p, {std::cos(g_toward), std::sin(g_toward)}, goal, obs));
  ASSERT_TRUE(safeFor(p, {std::cos(g_away), std::sin(g_away)}, goal, obs));
  // The single-obstacle choice would have been "toward" (smaller |gamma| for obstacle 1).
  ASSERT_LT(std::abs(tangentDir(obs[0], mirror)), std::abs(g_away));
  const double L_t = (endpoint(obs[2], g_toward) - goal).norm();
  const double L_a = (endpoint(obs[0], g_away) - goal).norm();
  const double C_t = av::endpointCost(L_t, L_t, L_a, g_toward, cfg.c1);
  const double C_a = av::endpointCost(L_a, L_t, L_a, g_away, cfg.c1);
  const double expect = C_t < C_a ? g_toward : g_away;
  EXPECT_NEAR(r.gamma, expect, 1e-9) << "C_toward=" << C_t << " C_away=" << C_a;
  EXPECT_NEAR(r.gamma, g_away, 1e-9);  // here the far tangent of the cluster costs more
  EXPECT_TRUE(safeFor(p, r.dir, goal, obs));
}

TEST(Avoidance, ClusterOfThreePicksCheaperSide) {
  clusterCase(1.0);
}
TEST(Avoidance, ClusterOfThreePicksCheaperSideMirrored) {
  clusterCase(-1.0);
}

TEST(Avoidance, ClusterGrowsToFarTangentWhenCheaper) {
  // Cluster extends far to one side but the other side is blocked much further: the first
  // obstacle is well above the path, and a long wall of obstacles goes downwards.
  const Vector2d p(0, 0), goal(5, 0);
  const double ds = 0.45;
  std::vector<av::Obstacle> obs = {ob(2.0, 0.25, ds, 1), ob(2.0, 1.0, ds, 2)};
  for (int i = 0; i < 6; ++i) obs.push_back(ob(2.0, -0.5 - 0.75 * i, ds, 10 + i));
  const auto r = av::plan(p, {1.0, 0.0}, goal, obs, av::Config{});
  ASSERT_EQ(r.status, av::Status::Detour);
  EXPECT_GT(r.gamma, 0.0);
  EXPECT_EQ(r.tangent_id, 2);
  EXPECT_GE(r.cluster_size, 2);
  EXPECT_NEAR(ang(r.dir), std::atan2(1.0, 2.0) + std::asin(ds / std::hypot(2.0, 1.0)), 1e-9);
  EXPECT_TRUE(safeFor(p, r.dir, goal, obs));
}

TEST(Avoidance, RobotInsideClosedRingIsUnreachable) {
  std::vector<av::Obstacle> obs;
  for (int i = 0; i < 12; ++i)
    obs.push_back(ob(1.5 * std::cos(2 * kPi * i / 12), 1.5 * std::sin(2 * kPi * i / 12), 0.5, i));
  const auto r = av::plan({0, 0}, {1, 0}, {4, 0}, obs, av::Config{});
  EXPECT_EQ(r.status, av::Status::Unreachable);
  EXPECT_GT(std::abs(r.gamma), kPi);
  EXPECT_NE(r.reason.find("gamma"), std::string::npos) << r.reason;
}

TEST(Avoidance, EnclosedGoalIsUnreachable) {
  std::vector<av::Obstacle> obs;
  for (int i = 0; i < 12; ++i)
    obs.push_back(ob(1.5 * std::cos(2 * kPi * i / 12), 1.5 * std::sin(2 * kPi * i / 12), 0.5, i));
  const auto r = av::plan({3.5, 0.3}, {-1, 0}, {0, 0}, obs, av::Config{});
  EXPECT_EQ(r.status, av::Status::Unreachable);
  EXPECT_NE(r.reason.find("enclosed"), std::string::npos) << r.reason;
  // The same ring with a gap (one obstacle removed): reachable.
  obs.erase(obs.begin() + 6);
  std::string why;
  EXPECT_FALSE(av::goalEnclosed({3.5, 0.3}, {0, 0}, obs, &why)) << why;
  // Goal inside a safety circle.
  std::vector<av::Obstacle> one = {ob(1.0, 0.0, 0.5, 42)};
  const auto r2 = av::plan({-2, 0}, {1, 0}, {1.2, 0}, one, av::Config{});
  EXPECT_EQ(r2.status, av::Status::Unreachable);
}

TEST(Avoidance, UShapeFromInsideEscapesBackwards) {
  // The Fig. 8 situation: robot inside a U whose closed side faces the goal.
  std::vector<av::Obstacle> obs;
  int id = 0;
  const double ds = 0.5;
  for (double y = -0.8; y <= 0.81; y += 0.4) obs.push_back(ob(-1.8, y, ds, id++));
  for (double x = -2.2; x >= -3.41; x -= 0.4) {
    obs.push_back(ob(x, 0.8, ds, id++));
    obs.push_back(ob(x, -0.8, ds, id++));
  }
  const auto r = av::plan({-2.5, 0.0}, {1, 0}, {0, 0}, obs, av::Config{});
  ASSERT_EQ(r.status, av::Status::Detour) << r.reason;
  EXPECT_GT(std::abs(r.gamma), kPi / 2);
  EXPECT_LE(std::abs(r.gamma), kPi);
  EXPECT_GE(r.cluster_size, 3);
  EXPECT_TRUE(safeFor({-2.5, 0.0}, r.dir, {0, 0}, obs));
}

TEST(Avoidance, MovingObstacleLeastDeviation) {
  // Robot heading +x at 1 m/s; an obstacle coming up from (2, -2) at 1 m/s would meet it
  // at (2, 0) at t = 2 s.
  const Vector2d p(0, 0), goal(6, 0);
  std::vector<av::Obstacle> obs = {ob(2.0, -2.0, 0.6, 5, 0.0, 1.0)};
  av::Config cfg;
  ASSERT_TRUE(av::checkObstacle(p, {1, 0}, 6.0, obs[0], cfg).unsafe);
  const auto r = av::plan(p, {1.0, 0.0}, goal, obs, cfg);
  ASSERT_EQ(r.status, av::Status::Detour);
  EXPECT_TRUE(r.moving);
  EXPECT_FALSE(av::checkObstacle(p, r.dir, 6.0, obs[0], cfg).unsafe);
  // No heading with a smaller deviation is safe (brute force, 0.05 deg steps).
  const double dev = std::abs(r.gamma);
  for (int i = 0; i < 7200; ++i) {
    const double h = -kPi + 2 * kPi * i / 7200;
    if (std::abs(h) >= dev - 1e-6) continue;
    EXPECT_TRUE(av::checkObstacle(p, {std::cos(h), std::sin(h)}, 6.0, obs[0], cfg).unsafe)
        << "heading " << h << " is safe with less deviation than " << dev;
  }
  // The relative velocity is tangent to the safety circle: |alpha| = beta.
  const auto c = av::checkObstacle(p, r.dir, 6.0, obs[0], cfg);
  EXPECT_NEAR(std::abs(c.alpha), c.beta, 1e-4);
}

TEST(Avoidance, ClearPathUnchanged) {
  std::vector<av::Obstacle> obs = {ob(2.0, 2.0, 0.5, 1)};
  const auto r = av::plan({0, 0}, {0.6, 0.0}, {4, 0}, obs, av::Config{});
  EXPECT_EQ(r.status, av::Status::Clear);
  EXPECT_NEAR(r.dir.x(), 1.0, 1e-12);
  EXPECT_NEAR(r.gamma, 0.0, 1e-12);
}

namespace {

// Closed loop on a point robot with an acceleration limit and a command delay of one
// period, against constant-velocity movers: least clearance (distance - d_safe).
double closedLoopClearance(Vector2d p, Vector2d v, const Vector2d& goal,
                           std::vector<av::Obstacle> obs, const av::Config& cfg, double v_cruise,
                           double seconds, bool dynamics) {
  const double T = 0.02, a_max = 2.4;
  av::Memory mem;
  Vector2d cmd_prev = v;
  double least = 1e9;
  for (int k = 0; k < static_cast<int>(seconds / T); ++k) {
    Vector2d v_des = goal - p;
    if (v_des.norm() > v_cruise) v_des *= v_cruise / v_des.norm();
    av::Dynamics dyn;
    dyn.v_now = v;
    dyn.a_max = a_max;
    dyn.v_max = 1.8;
    const av::Result r = dynamics ? av::plan(p, v_des, goal, obs, cfg, &mem, dyn)
                                  : av::plan(p, v_des, goal, obs, cfg, &mem);
    Vector2d cmd = r.status == av::Status::Clear ? v_des
                   : r.speed >= 0                ? Vector2d(r.speed * r.dir)
                                                 : Vector2d(v_des.norm() * r.dir);
    Vector2d dv = cmd - cmd_prev;  // acceleration limit
    if (dv.norm() > a_max * T) dv *= a_max * T / dv.norm();
    v = cmd_prev;  // the command of the last period is what moves the robot now
    cmd_prev += dv;
    p += v * T;
    for (auto& o : obs) {
      o.c += o.v * T;
      least = std::min(least, (o.c - p).norm() - o.d_safe);
    }
  }
  return least;
}

}  // namespace

// A mover faster than the robot (2.4 m/s vs 1.8) comes at it head-on: with the dynamics
// (speeds too, the acceleration limit and the delay on the predicted path) the robot keeps
// out of its safety circle in closed loop (the seed's constant-speed law just grazes it
// here: 0.000 m on this ideal plant).
TEST(Avoidance, DynamicsEscapeAFasterCrossingMover) {
  av::Config cfg;
  cfg.moving_speed_min = 0.2;
  const Vector2d p(0, 0), v(1.5, 0), goal(6, 0);
  // Head-on, slightly off the robot's line, closing at 3.9 m/s.
  std::vector<av::Obstacle> obs = {ob(5.0, 0.15, 0.62, 1, -2.4, 0.0)};
  const double with = closedLoopClearance(p, v, goal, obs, cfg, 1.8, 4.0, true);
  const double without = closedLoopClearance(p, v, goal, obs, cfg, 1.8, 4.0, false);
  EXPECT_GT(with, -0.01) << "without dynamics: " << without;
  std::printf("faster head-on mover: least clearance %.3f m with dynamics, %.3f m without\n", with,
              without);
}

// A robot standing at its goal, a mover driving straight at it: it must step aside (the
// seed's law has no speed to keep: v_des = 0).
TEST(Avoidance, DynamicsStepAsideAtTheGoal) {
  av::Config cfg;
  cfg.moving_speed_min = 0.2;
  const Vector2d p(0, 0), goal(0, 0);
  std::vector<av::Obstacle> obs = {ob(4.0, 0.1, 0.62, 1, -1.5, 0.0)};
  const double with = closedLoopClearance(p, Vector2d::Zero(), goal, obs, cfg, 1.8, 4.0, true);
  EXPECT_GT(with, -0.01);
}

// The mirror of a receding mover (Config::reversal_s): close behind a mover in its lane
// is not clear, since it may come back; with reversal_s = 0 it is.
TEST(Avoidance, RecedingMoverMayComeBack) {
  av::Config cfg;
  cfg.moving_speed_min = 0.2;
  av::Dynamics dyn;
  dyn.v_now = {0.5, 0};
  const Vector2d p(0, 0), goal(0, 3);
  std::vector<av::Obstacle> obs = {ob(0.75, 0, 0.62, 1, 1.5, 0.0)};  // going away along +x
  cfg.reversal_s = 0.0;
  EXPECT_GE(av::dynCheck(p, Vector2d(0.5, 0), goal, obs, cfg, dyn).clearance, 0.0);
  cfg.reversal_s = 0.5;
  EXPECT_LT(av::dynCheck(p, Vector2d(0.5, 0), goal, obs, cfg, dyn).clearance, 0.0);
  const av::Result r = av::plan(p, Vector2d(0, 1.0), goal, obs, cfg, nullptr, dyn);
  EXPECT_TRUE(r.moving);
  EXPECT_GE(r.speed, 0.0);
}

// Without movers the dynamics overload is the seed's plan().
TEST(Avoidance, DynamicsWithoutMoversIsThePlainPlan) {
  av::Config cfg;
  std::vector<av::Obstacle> obs = {ob(2, 0.1, 0.6, 1), ob(2.5, -0.8, 0.6, 2)};
  av::Dynamics dyn;
  dyn.v_now = {1, 0};
  const av::Result a = av::plan({0, 0}, {1.5, 0}, {5, 0}, obs, cfg, nullptr, dyn);
  const av::Result b = av::plan({0, 0}, {1.5, 0}, {5, 0}, obs, cfg, nullptr);
  EXPECT_EQ(a.status, b.status);
  EXPECT_NEAR(a.gamma, b.gamma, 1e-12);
  EXPECT_LT(a.speed, 0.0);
}
