// Posture laws (seed 000 eqs. 2-3, discrete-time design), wheel feasible set, references,
// goal validation, and the controller closed on an ideal kinematic plant.
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "ms/geometry.h"
#include "ms/posture/controller.h"
#include "ms/posture/law.h"

using Eigen::Vector2d;
using ms::kPi;
namespace mp = ms::posture;

namespace {

// Ideal plant: the body-frame command is held for T while the body turns at omega
// (exact integration of p' = B(theta) v).
void plantStep(mp::StateIn* s, const mp::Output& o, double T) {
  const double th0 = s->theta, w = o.omega;
  Vector2d dp;
  if (std::abs(w) < 1e-12) {
    dp = ms::rot2(th0) * Vector2d(o.vx, o.vy) * T;
  } else {
    // integral of B(th0 + w t) dt over [0, T]
    Eigen::Matrix2d I;
    I << std::sin(th0 + w * T) - std::sin(th0), std::cos(th0 + w * T) - std::cos(th0),
        -(std::cos(th0 + w * T) - std::cos(th0)), std::sin(th0 + w * T) - std::sin(th0);
    dp = (I / w) * Vector2d(o.vx, o.vy);
  }
  s->vx = dp.x() / T;
  s->vy = dp.y() / T;
  s->x += dp.x();
  s->y += dp.y();
  s->theta = ms::wrapAngle(th0 + w * T);
  s->omega = w;
  s->t += T;
}

mp::TaskIn stabilize(double x, double y, double th) {
  mp::TaskIn t;
  t.task = "stabilize";
  t.has_goal = true;
  t.goal_x = x;
  t.goal_y = y;
  t.goal_theta = th;
  return t;
}

}  // namespace

TEST(PostureLaw, DiscreteGainsMatchContinuousLimit) {
  EXPECT_NEAR(mp::stabGain(2.5, 1e-6), 2.5, 1e-5);
  const auto g = mp::trackGains(4.0, 6.0, 1e-5);
  EXPECT_NEAR(g.k1, 24.0, 1e-2);  // lambda1 lambda2 (eq. 3)
  EXPECT_NEAR(g.k2, 10.0, 1e-3);  // lambda1 + lambda2
  const auto g20 = mp::trackGains(4.0, 6.0, 0.02);
  EXPECT_NEAR(g20.z1, std::exp(-0.08), 1e-15);
  EXPECT_NEAR(g20.z2, std::exp(-0.12), 1e-15);
}

TEST(PostureLaw, Eq2ConvergesExponentiallyAtChosenPole) {
  mp::Config cfg;
  mp::Controller c(cfg);
  ASSERT_EQ(c.setTask(stabilize(1.0, -0.5, 0.3)), "");
  mp::StateIn s;
  s.x = 1.012;
  s.y = -0.509;
  s.theta = 0.33;
  const double zp = std::exp(-cfg.stab_pole * cfg.T);
  const double zt = std::exp(-cfg.stab_theta_pole * cfg.T);
  double e_prev = std::hypot(s.x - 1.0, s.y + 0.5), th_prev = s.theta - 0.3;
  const double e0 = e_prev;
  for (int k = 0; k < 150; ++k) {
    const auto o = c.step(s, {});
    plantStep(&s, o, cfg.T);
    const double e = std::hypot(s.x - 1.0, s.y + 0.5), th = s.theta - 0.3;
    ASSERT_NEAR(e / e_prev, zp, 2e-4) << "tick " << k;
    ASSERT_NEAR(th / th_prev, zt, 1e-9) << "tick " << k;
    e_prev = e;
    th_prev = th;
  }
  // 3 s at pole 2.5 rad/s: error down by exp(-7.5).
  EXPECT_LT(e_prev, e0 * std::exp(-7.5) * 1.01);
}

TEST(PostureLaw, Eq3ErrorDynamicsMatchDesignedPoles) {
  mp::Config cfg;
  mp::Controller c(cfg);
  mp::TaskIn t;
  t.task = "track";
  t.has_goal = true;
  t.goal_x = 0.5;
  t.goal_y = 0.0;
  t.goal_theta = 0.0;
  t.params = {{"traj", 0}, {"radius", 1.0}, {"period", 12.0}};
  ASSERT_EQ(c.setTask(t), "");
  // Start 2 cm off the reference, moving with it (no limit active).
  const double w = 2 * kPi / 12.0;
  mp::StateIn s;
  s.x = 1.5 + 0.02;
  s.y = -0.01;
  s.vx = 0.0;
  s.vy = w;
  std::vector<Vector2d> e;
  mp::Trajectory ref;
  ref.centre = {0.5, 0.0};
  ref.radius = 1.0;
  ref.period = 12.0;
  for (int k = 0; k < 200; ++k) {
    const auto o = c.step(s, {});
    e.push_back(Vector2d(s.x, s.y) - ref.at(k * cfg.T).p);
    plantStep(&s, o, cfg.T);
  }
  const double z1 = std::exp(-cfg.track_lambda1 * cfg.T), z2 = std::exp(-cfg.track_lambda2 * cfg.T);
  // From k >= 1 (the first step starts the loop): e_{k+2} - (z1+z2) e_{k+1} + z1 z2 e_k = 0.
  for (std::size_t k = 1; k + 2 < e.size(); ++k) {
    const Vector2d res = e[k + 2] - (z1 + z2) * e[k + 1] + z1 * z2 * e[k];
    ASSERT_LT(res.norm(), 1e-9) << "tick " << k;
  }
  EXPECT_LT(e.back().norm(), 1e-4);
}

TEST(PostureLaw, OrientationTrackingIsCriticallyDamped) {
  // theta_mode 1 (face along the path) on a circle: the heading error obeys a double pole.
  mp::Config cfg;
  mp::Controller c(cfg);
  mp::TaskIn t;
  t.task = "track";
  t.params = {{"traj", 0}, {"radius", 1.0}, {"period", 12.0}, {"theta_mode", 1}};
  ASSERT_EQ(c.setTask(t), "");
  const double w = 2 * kPi / 12.0;
  mp::StateIn s;
  s.x = 1.0;
  s.vy = w;
  s.theta = kPi / 2 + 0.05;
  s.omega = w;
  std::vector<double> e;
  for (int k = 0; k < 150; ++k) {
    const auto o = c.step(s, {});
    e.push_back(ms::wrapAngle(s.theta - (kPi / 2 + w * k * cfg.T)));
    plantStep(&s, o, cfg.T);
  }
  const double z = std::exp(-cfg.track_theta_lambda * cfg.T);
  for (std::size_t k = 1; k + 2 < e.size(); ++k)
    ASSERT_NEAR(e[k + 2] - 2 * z * e[k + 1] + z * z * e[k], 0.0, 1e-9) << k;
  // Critically damped: no sign change (no overshoot) of the heading error.
  for (double x : e) EXPECT_GE(x, -1e-12);
}

TEST(PostureLaw, WheelSpeeds) {
  mp::WheelGeometry g;
  // Pure rotation: every wheel at L omega / r.
  for (double w : mp::wheelSpeeds(g, 0, 0, 2.0)) EXPECT_NEAR(w, 0.2 * 2.0 / 0.05, 1e-12);
  // Forward motion: wheels at 60, 180, 300 deg drive along (-sin d, cos d).
  const auto w = mp::wheelSpeeds(g, 1.0, 0, 0);
  EXPECT_NEAR(w[0], -std::sin(kPi / 3) / 0.05, 1e-12);
  EXPECT_NEAR(w[1], 0.0, 1e-12);
  EXPECT_NEAR(w[2], std::sin(kPi / 3) / 0.05, 1e-12);
}

TEST(PostureLaw, FeasibleSetScalingPreservesDirectionAndRespectsLimits) {
  mp::WheelGeometry g;
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> U(-1, 1);
  int scaled = 0;
  for (int i = 0; i < 2000; ++i) {
    const double vx0 = 4 * U(rng), vy0 = 4 * U(rng), w0 = 12 * U(rng);
    double vx = vx0, vy = vy0, w = w0;
    const double f = mp::scaleToWheelLimits(g, &vx, &vy, &w);
    double m0 = 0;
    for (double wi : mp::wheelSpeeds(g, vx0, vy0, w0)) m0 = std::max(m0, std::abs(wi));
    double m = 0;
    for (double wi : mp::wheelSpeeds(g, vx, vy, w)) m = std::max(m, std::abs(wi));
    EXPECT_LE(m, g.wheel_speed_max * (1 + 1e-12));
    EXPECT_NEAR(vx, f * vx0, 1e-12);
    EXPECT_NEAR(vy, f * vy0, 1e-12);
    EXPECT_NEAR(w, f * w0, 1e-12);
    if (m0 > g.wheel_speed_max) {
      ++scaled;
      EXPECT_NEAR(m, g.wheel_speed_max, 1e-9);  // on the polytope's boundary
      EXPECT_LT(f, 1.0);
    } else {
      EXPECT_EQ(f, 1.0);
    }
  }
  EXPECT_GT(scaled, 100);
}

TEST(PostureLaw, TrajectoryDerivativesConsistent) {
  std::vector<mp::Trajectory> trajs(3);
  trajs[0].type = mp::Trajectory::Type::Circle;
  trajs[1].type = mp::Trajectory::Type::Lemniscate;
  trajs[1].radius = 1.5;
  trajs[1].period = 16;
  trajs[2].type = mp::Trajectory::Type::Waypoints;
  trajs[2].waypoints = {{1.0, {0, 0}}, {3.0, {1, 1}}, {6.0, {-1, 2}}};
  const double h = 1e-5;
  for (const auto& tr : trajs) {
    ASSERT_EQ(tr.check(), "");
    for (double t = 0.3; t < 8; t += 0.37) {
      const auto a = tr.at(t - h), b = tr.at(t + h), m = tr.at(t);
      EXPECT_LT(((b.p - a.p) / (2 * h) - m.v).norm(), 1e-6);
      EXPECT_LT(((b.v - a.v) / (2 * h) - m.a).norm(), 1e-4);
    }
  }
  EXPECT_LT((trajs[2].at(3.0).p - Vector2d(1, 1)).norm(), 1e-12);
  mp::Trajectory bad;
  bad.radius = -1.0;
  EXPECT_NE(bad.check(), "");
}

TEST(PostureController, RejectsNaNAndOutOfFieldGoalsWithReason) {
  mp::Controller c;
  mp::StateIn s;
  std::string why = c.setTask(stabilize(NAN, 0, 0));
  EXPECT_NE(why.find("non-finite goal"), std::string::npos) << why;
  auto o = c.step(s, {});
  EXPECT_EQ(o.status, mp::kFailed);
  EXPECT_NE(o.info.find("non-finite"), std::string::npos) << o.info;
  EXPECT_EQ(o.vx, 0.0);
  why = c.setTask(stabilize(9.0, 0, 0));  // field is x in [-6, 6]
  EXPECT_NE(why.find("outside the field"), std::string::npos) << why;
  o = c.step(s, {});
  EXPECT_EQ(o.status, mp::kFailed);
  EXPECT_NE(o.info.find("outside the field"), std::string::npos);
  // A reference that leaves the field, a bad trajectory type.
  mp::TaskIn t;
  t.task = "track";
  t.params = {{"traj", 0}, {"radius", 5.0}};
  EXPECT_NE(c.setTask(t).find("leaves the field"), std::string::npos);
  t.params = {{"traj", 7}};
  EXPECT_NE(c.setTask(t).find("traj"), std::string::npos);
  // A good task afterwards is accepted and active.
  EXPECT_EQ(c.setTask(stabilize(1, 1, 0)), "");
  EXPECT_EQ(c.step(s, {}).status, mp::kActive);
  // Other tasks: idle with zero command.
  mp::TaskIn other;
  other.task = "intercept";
  EXPECT_EQ(c.setTask(other), "");
  o = c.step(s, {});
  EXPECT_EQ(o.status, mp::kIdle);
  EXPECT_EQ(o.vx, 0.0);
}

TEST(PostureController, CommandsRespectAccelerationAndWheelLimits) {
  mp::Config cfg;
  mp::Controller c(cfg);
  ASSERT_EQ(c.setTask(stabilize(4.0, 3.0, 2.5)), "");
  mp::StateIn s;
  s.x = -4;
  s.y = -3;
  Vector2d u_prev(0, 0);
  bool done = false;
  for (int k = 0; k < 800; ++k) {
    const auto o = c.step(s, {});
    double m = 0;
    for (double w : mp::wheelSpeeds(cfg.wheels, o.vx, o.vy, o.omega)) m = std::max(m, std::abs(w));
    ASSERT_LE(m, cfg.wheels.wheel_speed_max + 1e-9);
    plantStep(&s, o, cfg.T);
    const Vector2d u(s.vx, s.vy);
    ASSERT_LE((u - u_prev).norm(), cfg.a_max * cfg.T * 1.05 + 1e-9) << k;
    ASSERT_LE(u.norm(), cfg.v_max + 1e-6);
    u_prev = u;
    if (o.status == mp::kDone) done = true;
  }
  EXPECT_TRUE(done);
  EXPECT_LT(std::hypot(s.x - 4, s.y - 3), cfg.done_tol_m);
}

TEST(PostureController, EscapesUTrapOnIdealPlant) {
  // Fig. 8 geometry (the same as sim/scenarios/omni_u_trap.yaml): cylinders r = 0.2 m.
  mp::Config cfg;
  mp::Controller c(cfg);
  ASSERT_EQ(c.setTask(stabilize(0, 0, 0)), "");
  std::vector<mp::ObstacleIn> obs;
  int id = 0;
  for (double y : {-0.9, -0.45, 0.0, 0.45, 0.9}) obs.push_back({id++, -1.6, y, 0.2, 0, 0});
  for (double x : {-2.05, -2.5, -2.95}) {
    obs.push_back({id++, x, 0.9, 0.2, 0, 0});
    obs.push_back({id++, x, -0.9, 0.2, 0, 0});
  }
  mp::StateIn s;
  s.x = -2.5;
  double path = 0, min_clear = 1e9;
  int k = 0;
  for (; k < 1500; ++k) {
    const auto o = c.step(s, obs);
    const Vector2d p0(s.x, s.y);
    plantStep(&s, o, cfg.T);
    path += (Vector2d(s.x, s.y) - p0).norm();
    for (const auto& ob : obs)
      min_clear = std::min(min_clear, std::hypot(s.x - ob.x, s.y - ob.y) - ob.r - cfg.robot_radius);
    if (getenv("UTRAP_TRACE") && k % 10 == 0)
      std::printf("%d %.3f %.3f %s\n", k, s.x, s.y, o.info.c_str());
    if (o.status == mp::kDone) break;
  }
  EXPECT_LT(k, 1500);
  EXPECT_LT(std::hypot(s.x, s.y), cfg.done_tol_m);
  EXPECT_GT(min_clear, 0.05);
  std::printf("ideal-plant U trap: %.2f s, path %.3f m, min clearance %.3f m\n", k * cfg.T, path,
              min_clear);
}

TEST(PostureController, TimedWaypointsReachedAndDone) {
  mp::Config cfg;
  mp::Controller c(cfg);
  mp::TaskIn t;
  t.task = "track";
  t.goal_theta = 0.5;
  t.params = {{"traj", 2},    {"n_wp", 3},    {"wp0_t", 0.0}, {"wp0_x", 0.0},
              {"wp0_y", 0.0}, {"wp1_t", 2.0}, {"wp1_x", 1.0}, {"wp1_y", 0.5},
              {"wp2_t", 4.0}, {"wp2_x", 1.5}, {"wp2_y", -0.5}};
  ASSERT_EQ(c.setTask(t), "");
  mp::StateIn s;
  double worst = 0;
  bool done = false;
  for (int k = 0; k < 300; ++k) {
    const auto o = c.step(s, {});
    if (k * cfg.T > 0.5 && k * cfg.T < 4.0)
      worst = std::max(worst, (Vector2d(s.x, s.y) - c.lastRef()).norm());
    if (o.status == mp::kDone) done = true;
    plantStep(&s, o, cfg.T);
  }
  EXPECT_TRUE(done);
  EXPECT_LT(worst, 0.01);  // on the timed reference (minimum-jerk between waypoints)
  EXPECT_LT(std::hypot(s.x - 1.5, s.y + 0.5), 1e-3);
  EXPECT_NEAR(s.theta, 0.5, 1e-3);
  // Non-increasing waypoint times are refused.
  t.params["wp2_t"] = 1.0;
  EXPECT_NE(c.setTask(t).find("increase"), std::string::npos);
}

TEST(PostureController, TrackingAvoidsObstacleOnTheCircleAndRejoins) {
  mp::Config cfg;
  mp::Controller c(cfg);
  mp::TaskIn t;
  t.task = "track";
  t.params = {{"traj", 0}, {"radius", 1.0}, {"period", 10.0}};
  ASSERT_EQ(c.setTask(t), "");
  const std::vector<mp::ObstacleIn> obs = {{1, 0.0, 1.0, 0.15, 0, 0}};  // on the circle at 90 deg
  const double w = 2 * kPi / 10.0;
  mp::StateIn s;
  s.x = 1.0;
  s.vy = w;
  double min_clear = 1e9, late_err = 0;
  for (int k = 0; k < 500; ++k) {  // one lap
    const auto o = c.step(s, obs);
    plantStep(&s, o, cfg.T);
    min_clear = std::min(min_clear, std::hypot(s.x, s.y - 1.0) - 0.15 - cfg.robot_radius);
    const double tk = (k + 1) * cfg.T;
    // Far side of the circle (198-342 deg), after passing the obstacle: on the reference.
    if (tk > 5.5 && tk < 9.5)
      late_err = std::max(late_err, std::hypot(s.x - std::cos(w * tk), s.y - std::sin(w * tk)));
  }
  EXPECT_GT(min_clear, 0.05);
  EXPECT_LT(late_err, 0.01);
}

// Campaign world moving_002 (seed 1) at t = 3.22 s: a 0.46 m/s mover crosses the robot's
// way. Detouring, the speed is capped at sqrt(a_lat d_safe) = 0.86 m/s; a direction that
// is tangent to the mover at the nominal 1.8 m/s is not at 0.86 m/s (eq. 26: the relative
// velocity must be tangent), and the robot drove into the mover. On the ideal plant with
// the mover on its straight line, the robot must keep clear of it.
TEST(PostureController, DetourAtTheDrivenSpeedKeepsClearOfAMover) {
  mp::Config cfg;
  mp::Controller c(cfg);
  ASSERT_EQ(c.setTask(stabilize(5.134, -0.965, 0.109)), "");
  mp::StateIn s;
  s.x = 1.102;
  s.y = 0.888;
  s.theta = 0.107;
  s.vx = 0.832;
  s.vy = 0.052;
  const Vector2d m0(1.865, 0.119), mv(-0.074, 0.456);
  double min_clear = 1e9;
  for (int k = 0; k < 150; ++k) {
    const Vector2d m = m0 + mv * (k * cfg.T);
    std::vector<mp::ObstacleIn> obs = {{1, 0.179, -0.192, 0.2, 0, 0},
                                       {2, 0.038, 0.401, 0.2, 0, 0},
                                       {3, m.x(), m.y(), 0.25, mv.x(), mv.y()}};
    const auto o = c.step(s, obs);
    plantStep(&s, o, cfg.T);
    const Vector2d m1 = m0 + mv * ((k + 1) * cfg.T);
    min_clear = std::min(min_clear, (Vector2d(s.x, s.y) - m1).norm() - 0.25 - cfg.robot_radius);
  }
  EXPECT_GT(min_clear, 0.05);
  std::printf("mover crossing: min clearance %.3f m\n", min_clear);
}

// The field boundary as an obstacle (issue 14): a cylinder 0.55 m from the north wall
// (y = 4) lies across a way that runs north of its centre, so the cheaper tangent passes
// between it and the wall, where the robot does not fit (0.55 m < 2 * 0.25 m + margin).
// With walls the robot goes south of it and never touches the wall; without (the seed),
// the tangent point is beyond the wall.
TEST(PostureController, FieldWallIsAnObstacle) {
  for (const bool walls : {true, false}) {
    mp::Config cfg;
    cfg.walls = walls;
    mp::Controller c(cfg);
    ASSERT_EQ(c.setTask(stabilize(3.0, 3.5, 0.0)), "");
    const std::vector<mp::ObstacleIn> obs = {{1, 0.0, 3.25, 0.2, 0, 0}};
    mp::StateIn s;
    s.x = -3.0;
    s.y = 3.5;
    double max_y = -1e9, min_clear = 1e9;
    int k = 0;
    for (; k < 1000; ++k) {
      const auto o = c.step(s, obs);
      plantStep(&s, o, cfg.T);
      max_y = std::max(max_y, s.y);
      min_clear = std::min(min_clear, std::hypot(s.x - 0.0, s.y - 3.25) - 0.2 - cfg.robot_radius);
      if (o.status == mp::kDone) break;
    }
    if (walls) {
      EXPECT_LT(max_y, 4.0 - cfg.robot_radius) << "touches the north wall";
      EXPECT_GT(min_clear, 0.05);
      EXPECT_LT(k, 1000);
      EXPECT_LT(std::hypot(s.x - 3.0, s.y - 3.5), cfg.done_tol_m);
    } else {
      EXPECT_GT(max_y, 4.0 - cfg.robot_radius) << "the seed's tangent passes the wall side";
    }
    std::printf("walls %d: highest y %.3f, min clearance %.3f, %d ticks\n", walls, max_y, min_clear,
                k);
  }
}
