// Closed-loop interception in the kinematic world (kinematic_world.h): the Fig. 9 setting
// (robot at rest >= 3 m from the ball, ball line >= 1 m from the robot, v = (0.7, 0.7),
// a = (-0.025, -0.025), bounce off a wall 2.0 s into the run, limits 2.0 m/s, 2.5 m/s^2),
// noisy detections through the real ball filter.
#include <gtest/gtest.h>

#include <cstdio>
#include <cstdlib>

#include "kinematic_world.h"

using namespace ms;

namespace {
test::WorldSpec fig9World(unsigned seed = 1) {
  test::WorldSpec w;
  w.seed = seed;
  w.robot_p = {2.5, -3.0};
  w.posts.push_back({{-1.24, -0.61}, 0.3});  // the post of sim/scenarios/omni_intercept.yaml
  return w;
}
}  // namespace

// The world itself satisfies the "no easier than" constraints.
TEST(InterceptClosedLoop, WorldIsNoEasierThanSpecified) {
  const auto w = fig9World();
  EXPECT_GE((w.ball_p - w.robot_p).norm(), 3.0);
  const Eigen::Vector2d u = w.ball_v.normalized();
  EXPECT_GE(std::abs(ms::cross2(u, w.robot_p - w.ball_p)), 1.0);
  intercept::ControllerParams cp;
  cp.pure_tracking = true;
  const auto r = test::runKinematicIntercept(w, cp);
  EXPECT_GE(r.t_bounce, 1.0);
  EXPECT_LE(r.t_bounce, 4.0);
}

// Combined PT + IPNG + braking captures within the paper's 6.87 s, and at most 0.70 of
// the pure point-tracking time, without hitting the ball, for several noise seeds.
TEST(InterceptClosedLoop, CombinedFasterThanPureTracking) {
  for (unsigned seed : {1u, 2u, 3u}) {
    const auto w = fig9World(seed);
    intercept::ControllerParams cp;
    const auto comb = test::runKinematicIntercept(w, cp);
    cp.pure_tracking = true;
    const auto pt = test::runKinematicIntercept(w, cp);
    std::printf("seed %u: combined %.2f s (IPNG %.2f s), pure tracking %.2f s, ratio %.3f\n", seed,
                comb.t_capture, comb.time_in_ipng, pt.t_capture, comb.t_capture / pt.t_capture);
    ASSERT_TRUE(comb.captured) << seed;
    ASSERT_TRUE(pt.captured) << seed;
    EXPECT_LE(comb.t_capture, 6.87) << seed;
    EXPECT_LE(comb.t_capture / pt.t_capture, 0.70) << seed;
    EXPECT_GT(comb.time_in_ipng, 0.5) << seed;
    EXPECT_EQ(pt.time_in_ipng, 0.0);
    EXPECT_EQ(comb.ball_hits, 0) << seed;
    EXPECT_EQ(pt.ball_hits, 0) << seed;
    EXPECT_EQ(comb.collisions, 0) << seed;
    EXPECT_EQ(pt.collisions, 0) << seed;
  }
}

// Debugging aid: prints the controller's info every 0.2 s (L0=lambda, PT=1 pure tracking).
TEST(InterceptClosedLoop, DISABLED_Trace) {
  auto w = fig9World();
  w.verbose_every = 10;
  w.max_time = 15;
  intercept::ControllerParams cp;
  if (getenv("L0")) cp.lambda_nominal = atof(getenv("L0"));
  cp.pure_tracking = getenv("PT") != nullptr;
  test::runKinematicIntercept(w, cp);
}

// Debugging aid: capture times over the nominal pole and the noise seed.
TEST(InterceptClosedLoop, DISABLED_Sweep) {
  const double rx = getenv("RX") ? atof(getenv("RX")) : 2.5;
  const double ry = getenv("RY") ? atof(getenv("RY")) : -3.0;
  for (double l0 : {0.7, 0.8, 0.9, 1.0, 1.1, 1.2}) {
    for (unsigned seed : {1u, 2u, 3u}) {
      intercept::ControllerParams cp;
      cp.lambda_nominal = l0;
      auto w = fig9World(seed);
      w.robot_p = {rx, ry};
      const auto c = test::runKinematicIntercept(w, cp);
      cp.pure_tracking = true;
      const auto p = test::runKinematicIntercept(w, cp);
      std::printf("lambda0 %.1f seed %u: combined %.2f pure %.2f ratio %.3f\n", l0, seed,
                  c.t_capture, p.t_capture, c.t_capture / p.t_capture);
    }
  }
}
