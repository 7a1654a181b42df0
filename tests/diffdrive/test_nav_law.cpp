// Unit tests of the adaptive-navigation law (seed 001): Fig. 3 detection cases against
// hand-computed walls, the mode algorithm branch by branch, Theorems 1 and 2, the final
// mode's arrival error.
#include <gtest/gtest.h>

#include <cmath>

#include "ms/adaptive_nav/controller.h"
#include "ms/adaptive_nav/nav_law.h"
#include "ms/geometry.h"
#include "plant.h"

using namespace ms::adaptive_nav;
using ms::kPi;
namespace dd = ms::test::dd;

namespace {
constexpr double kDeg = kPi / 180.0;
const double kS3 = std::sqrt(3.0);
SensorGeometry geom30() {
  return SensorGeometry{30 * kDeg, 0.0};
}
}  // namespace

// ---------------------------------------------------------------------------------------
// Sine integral and helpers.

TEST(NavLaw, SineIntegralKnownValues) {
  // Abramowitz & Stegun table 5.1: Si(1) = 0.946083070367, Si(pi/2) = 1.370762168154,
  // Si(pi) = 1.851937051982, Si(10) = 1.658347594218.
  EXPECT_NEAR(sineIntegral(1.0), 0.946083070367, 1e-11);
  EXPECT_NEAR(sineIntegral(kPi / 2), 1.370762168154, 1e-11);
  EXPECT_NEAR(sineIntegral(kPi), 1.851937051982, 1e-11);
  EXPECT_NEAR(sineIntegral(10.0), 1.658347594218, 1e-9);
  EXPECT_NEAR(sineIntegral(40.0), 1.586985119, 1e-6);
  EXPECT_NEAR(sineIntegral(-1.0), -0.946083070367, 1e-11);
  // The paper's eq. 36 rounds Si(pi/2) to 7/5.
  EXPECT_NEAR(sineIntegral(kPi / 2), 1.4, 0.03);
}

TEST(NavLaw, GoalDirectionMatchesPaperEq5) {
  // Goal at the origin: theta_t = phi - pi (phi > 0) or phi + pi (phi <= 0), phi = atan2(y, x).
  for (double x : {-3.0, -0.5, 2.0}) {
    for (double y : {-2.0, 0.7, 4.0}) {
      const double phi = std::atan2(y, x);
      const double paper = phi > 0 ? phi - kPi : phi + kPi;
      EXPECT_NEAR(ms::wrapAngle(goalDirection(x, y, 0, 0) - paper), 0.0, 1e-12);
    }
  }
}

TEST(NavLaw, NavigationRateIsEq4Saturated) {
  EXPECT_NEAR(navigationRate(0.3, 0.1, 2.0, 10.0), -0.4, 1e-12);
  EXPECT_NEAR(navigationRate(0.1, 0.3, 2.0, 10.0), 0.4, 1e-12);
  EXPECT_NEAR(navigationRate(1.5, 0.0, 2.0, 1.0), -1.0, 1e-12);  // |theta_dot| <= v/r_min
  // Wrapped: from 170 deg to -170 deg is a 20 deg left turn, not 340 deg right.
  EXPECT_NEAR(navigationRate(170 * kDeg, -170 * kDeg, 1.0, 10.0), 20 * kDeg, 1e-12);
}

TEST(NavLaw, ArrivalErrorEq35) {
  EXPECT_NEAR(arrivalError(0.5, 0.0, 0.0), 0.0, 1e-15);
  EXPECT_NEAR(arrivalError(0.5, kPi / 3, 0.0), 2 * 0.5 * 0.5, 1e-12);  // 2 r sin(30 deg)
  EXPECT_NEAR(arrivalError(1.0, 179 * kDeg, -179 * kDeg), 2 * std::sin(1 * kDeg), 1e-12);
}

// ---------------------------------------------------------------------------------------
// Fig. 3: the avoidance command of every detection case, on hand-computed walls.
// psi = 30 deg. A straight wall through the centre hit (1, 0) at 60 deg to the heading:
// the left beam (t cos30, t sin30) meets it at t = sqrt(3), the right beam at
// t = sqrt(3)/2 (solved by hand: see the comment in each test). Its direction is 60 deg.

TEST(Fig3, PlantRayCasterMatchesHandComputedWall) {
  // A long thin rectangle along the 60 deg line through (1, 0), seen from the origin.
  const double L = 20.0;
  // Centre 5 m along the line, offset by half the thickness away from the robot.
  std::vector<dd::Rect> wall = {{1.0 + 5.0 * std::cos(60 * kDeg) + 0.0005 * std::sin(60 * kDeg),
                                 0.0 + 5.0 * std::sin(60 * kDeg) - 0.0005 * std::cos(60 * kDeg), L,
                                 0.001, 60 * kDeg}};
  const auto r = dd::ranges3({0, 0, 0}, 30 * kDeg, 0.0, 5.0, wall);
  EXPECT_NEAR(r[0], 1.0, 1e-9);
  EXPECT_NEAR(r[1], kS3, 1e-9);
  EXPECT_NEAR(r[2], kS3 / 2, 1e-9);
}

TEST(Fig3, CaseA_ThreeDetectionsTurnTowardFartherSideParallelToWall) {
  // d_l = sqrt(3) > d_r = sqrt(3)/2: turn left by eps = 60 deg (the wall direction).
  const double theta = 0.4;
  const Avoidance a = avoidanceCommand(theta, {1.0, kS3, kS3 / 2}, geom30());
  EXPECT_EQ(a.detection, Detection::A_Three);
  EXPECT_NEAR(a.delta, 60 * kDeg, 1e-12);
  EXPECT_NEAR(a.theta_a, theta + 60 * kDeg, 1e-12);
  // Mirror image (wall at -60 deg): d_l < d_r, turn right by 60 deg.
  const Avoidance m = avoidanceCommand(theta, {1.0, kS3 / 2, kS3}, geom30());
  EXPECT_EQ(m.detection, Detection::A_Three);
  EXPECT_NEAR(m.theta_a, theta - 60 * kDeg, 1e-12);
  // A wall perpendicular to the heading at distance 1: d_l = d_r = 1/cos30; sgn(0) = +1
  // (eq. 10) turns left, by 90 deg.
  const double d = 1.0 / std::cos(30 * kDeg);
  const Avoidance p = avoidanceCommand(0.0, {1.0, d, d}, geom30());
  EXPECT_NEAR(p.delta, kPi / 2, 1e-12);
}

TEST(Fig3, CaseA_WedgeIsClampedToQuarterTurn) {
  // A wedge pointing at the robot: tip at (1, 0), faces back to (0.6, +-0.3464) (both side
  // hits nearer in x than the centre hit). Three hits, left farther: turn left, clamped.
  const double dl = std::hypot(0.8, 0.8 * std::tan(30 * kDeg));
  const double dr = std::hypot(0.6, 0.6 * std::tan(30 * kDeg));
  const Avoidance a = avoidanceCommand(0.0, {1.0, dl, dr}, geom30());
  EXPECT_EQ(a.detection, Detection::A_Three);
  EXPECT_NEAR(a.delta, kPi / 2, 1e-12);
}

TEST(Fig3, CaseB_CentreAndRightWallRecedingLeftTurnsLeftParallel) {
  // Same 60 deg wall, left beam beyond d_max (negative). d_c = 1 > d_r cos30 = 0.75.
  // The wall from the right hit (0.75, -0.433) to the centre hit (1, 0) points at 60 deg.
  const Avoidance a = avoidanceCommand(0.2, {1.0, -1.0, kS3 / 2}, geom30());
  EXPECT_EQ(a.detection, Detection::B_CentreRight);
  EXPECT_NEAR(a.theta_a, 0.2 + 60 * kDeg, 1e-12);
  // A wall straight across (perpendicular): d_c = d_r cos psi, still (b): +90 deg.
  const Avoidance p = avoidanceCommand(0.0, {1.0, -1.0, 1.0 / std::cos(30 * kDeg)}, geom30());
  EXPECT_EQ(p.detection, Detection::B_CentreRight);
  EXPECT_NEAR(p.delta, kPi / 2, 1e-12);
}

TEST(Fig3, CaseC_CentreAndLeftWallRecedingLeftTurnsLeftByEps) {
  // A wall at 45 deg through (1, 0): left beam t cos30 = 1 + t sin30 -> t = 1/(cos30 -
  // sin30) = 2.7321; the right beam sees nothing (the obstacle ends at the centre hit).
  const double dl = 1.0 / (std::cos(30 * kDeg) - std::sin(30 * kDeg));
  const Avoidance a = avoidanceCommand(-0.3, {1.0, dl, -1.0}, geom30());
  EXPECT_EQ(a.detection, Detection::C_CentreLeft);
  EXPECT_NEAR(a.theta_a, -0.3 + 45 * kDeg, 1e-12);
}

TEST(Fig3, MirroredTwoDetectionCasesTurnRight) {
  const double dl = 1.0 / (std::cos(30 * kDeg) - std::sin(30 * kDeg));
  // Mirror of (c): centre + right, wall receding right at -45 deg.
  const Avoidance c = avoidanceCommand(0.0, {1.0, -1.0, dl}, geom30());
  EXPECT_EQ(c.detection, Detection::C_Mirror);
  EXPECT_NEAR(c.delta, -45 * kDeg, 1e-12);
  // Mirror of (b): centre + left, d_c > d_l cos psi, wall at -60 deg.
  const Avoidance b = avoidanceCommand(0.0, {1.0, kS3 / 2, -1.0}, geom30());
  EXPECT_EQ(b.detection, Detection::B_Mirror);
  EXPECT_NEAR(b.delta, -60 * kDeg, 1e-12);
}

TEST(Fig3, CaseD_BothSidesNoCentreKeepsHeading) {
  const Avoidance a = avoidanceCommand(1.1, {-1.0, 0.8, 0.9}, geom30());
  EXPECT_EQ(a.detection, Detection::D_Sides);
  EXPECT_NEAR(a.theta_a, 1.1, 1e-12);
}

TEST(Fig3, CaseE_OneSideKeepsHeading) {
  EXPECT_EQ(avoidanceCommand(1.1, {-1.0, 0.8, -1.0}, geom30()).detection, Detection::E_OneSide);
  EXPECT_NEAR(avoidanceCommand(1.1, {-1.0, 0.8, -1.0}, geom30()).theta_a, 1.1, 1e-12);
  EXPECT_NEAR(avoidanceCommand(1.1, {-1.0, -1.0, 0.5}, geom30()).theta_a, 1.1, 1e-12);
}

TEST(Fig3, CaseF_CentreOnlyTurnsLeftQuarter) {
  const Avoidance a = avoidanceCommand(3.0, {0.7, -1.0, -1.0}, geom30());
  EXPECT_EQ(a.detection, Detection::F_Centre);
  EXPECT_NEAR(a.theta_a, ms::wrapAngle(3.0 + kPi / 2), 1e-12);  // eq. 11, wrapped
}

TEST(Fig3, OriginRadiusIsPartOfTheGeometry) {
  // Beams start 0.2 m out. Perpendicular wall 1 m ahead of the body origin: d_c = 0.8,
  // d_l = d_r = 1/cos30 - 0.2. Parallel to the wall is exactly 90 deg; ignoring the origin
  // radius would give atan2(d sin30, d cos30 - d_c) = 86.8 deg.
  const double d = 1.0 / std::cos(30 * kDeg) - 0.2;
  const Avoidance a = avoidanceCommand(0.0, {0.8, d, d}, SensorGeometry{30 * kDeg, 0.2});
  EXPECT_NEAR(a.delta, kPi / 2, 1e-12);
}

TEST(Fig3, NothingDetected) {
  const Avoidance a = avoidanceCommand(0.5, {-1, -1, -1}, geom30());
  EXPECT_EQ(a.detection, Detection::None);
  EXPECT_NEAR(a.theta_a, 0.5, 1e-12);
}

// ---------------------------------------------------------------------------------------
// The mode algorithm of Section V-A, branch by branch. theta = 0 throughout, so angles are
// relative to the heading.

TEST(ModeAlgorithm, NothingDetectedNavigates) {
  for (double t : {-3.0, -0.5, 0.0, 0.5, 3.0}) {
    const Ranges3 r{-1, -1, -1};
    const Decision d = decideMode(0, t, avoidanceCommand(0, r, geom30()), r);
    EXPECT_EQ(d.mode, Mode::Navigation);
    EXPECT_NEAR(d.theta_d, t, 1e-12);
  }
}

TEST(ModeAlgorithm, SidesWithoutCentreAvoidStraight) {
  const Ranges3 r{-1, 0.8, 0.9};  // case (d), whatever the goal
  const Decision d = decideMode(0, 1.0, avoidanceCommand(0, r, geom30()), r);
  EXPECT_EQ(d.mode, Mode::Avoidance);
  EXPECT_NEAR(d.theta_d, 0.0, 1e-12);
}

TEST(ModeAlgorithm, CentreDetectedGoalBeyondAvoidanceNavigates) {
  const Ranges3 r{0.7, -1, -1};  // (f): theta_a = +90 deg
  const Avoidance a = avoidanceCommand(0, r, geom30());
  // theta_t = 120 deg >= theta_a = 90 deg >= 0: eq. 26, navigating avoids.
  Decision d = decideMode(0, 120 * kDeg, a, r);
  EXPECT_EQ(d.mode, Mode::Navigation);
  EXPECT_NEAR(d.theta_d, 120 * kDeg, 1e-12);
  // theta_t = 60 deg lies between the heading and theta_a: avoid.
  d = decideMode(0, 60 * kDeg, a, r);
  EXPECT_EQ(d.mode, Mode::Avoidance);
  EXPECT_NEAR(d.theta_d, 90 * kDeg, 1e-12);
  // Goal on the other side: avoid.
  d = decideMode(0, -120 * kDeg, a, r);
  EXPECT_EQ(d.mode, Mode::Avoidance);
}

TEST(ModeAlgorithm, CentreDetectedRightTurnEq27) {
  const Ranges3 r{1.0, kS3 / 2, kS3};  // (a) mirrored: theta_a = -60 deg
  const Avoidance a = avoidanceCommand(0, r, geom30());
  Decision d = decideMode(0, -80 * kDeg, a, r);  // theta_t <= theta_a <= theta
  EXPECT_EQ(d.mode, Mode::Navigation);
  d = decideMode(0, -30 * kDeg, a, r);
  EXPECT_EQ(d.mode, Mode::Avoidance);
  EXPECT_NEAR(d.theta_d, -60 * kDeg, 1e-12);
}

TEST(ModeAlgorithm, OneSideDetectedEq28And29) {
  const Ranges3 left{-1, 0.8, -1}, right{-1, -1, 0.8};
  // Left sees something: going right (theta_t <= theta) is free: navigate (eq. 29).
  Decision d = decideMode(0, -0.5, avoidanceCommand(0, left, geom30()), left);
  EXPECT_EQ(d.mode, Mode::Navigation);
  // ...going left into it: keep straight (theta_d = theta_a = theta).
  d = decideMode(0, 0.5, avoidanceCommand(0, left, geom30()), left);
  EXPECT_EQ(d.mode, Mode::Avoidance);
  EXPECT_NEAR(d.theta_d, 0.0, 1e-12);
  // Right sees something: left is free (eq. 28); right is not.
  d = decideMode(0, 0.5, avoidanceCommand(0, right, geom30()), right);
  EXPECT_EQ(d.mode, Mode::Navigation);
  d = decideMode(0, -0.5, avoidanceCommand(0, right, geom30()), right);
  EXPECT_EQ(d.mode, Mode::Avoidance);
}

TEST(ModeAlgorithm, FinalModeAtRMinFreezesHeading) {
  Controller c;
  NavParams p;
  p.v = 0.5;
  p.r_min = 0.5;
  c.start(0, 0, p);
  // rho = 0.6 > r_min: navigation.
  NavOutput o = c.step(0, -0.6, 0.0, 0.3, {}, geom30());
  EXPECT_EQ(o.mode, Mode::Navigation);
  EXPECT_TRUE(std::isnan(o.e_f));
  // rho = 0.45 <= r_min: final mode, theta_d frozen at theta(t_f) even with obstacles seen.
  o = c.step(20000, -0.45, 0.0, 0.3, {0.2, 0.3, 0.3}, geom30());
  EXPECT_EQ(o.mode, Mode::Final);
  EXPECT_NEAR(o.theta_d, 0.3, 1e-12);
  EXPECT_NEAR(o.theta_f, 0.3, 1e-12);
  EXPECT_NEAR(o.e_f, arrivalError(0.5, 0.3, 0.0), 1e-12);
  const NavOutput o2 = c.step(40000, -0.44, 0.0, 0.25, {}, geom30());
  EXPECT_EQ(o2.mode, Mode::Final);
  EXPECT_NEAR(o2.theta_d, 0.3, 1e-12);  // still theta(t_f), not the new heading
  EXPECT_LT(o2.v, o.v);                 // ramping down
  EXPECT_GT(o2.omega, 0.0);             // turning back toward theta(t_f)
}

// ---------------------------------------------------------------------------------------
// Theorem 1: no obstacle, rho > r_min (= v/eta): E(t) = 1/2 (theta - theta_t)^2 decreases
// monotonically, in a simulated run of the (saturated) law from many starts.

TEST(Theorem1, LyapunovDecreasesOutsideTheSwitchingCircle) {
  NavParams p;
  p.v = 0.5;
  p.r_min = 0.5;
  const double dt = 0.001;
  int runs = 0;
  for (double x0 : {-6.0, -2.0, 1.5}) {
    for (double y0 : {-3.0, 0.8, 4.0}) {
      for (double th0 = -175 * kDeg; th0 <= 176 * kDeg; th0 += 35 * kDeg) {
        Controller c;
        c.start(0, 0, p);
        dd::Pose q{x0, y0, th0};
        double prevE = lyapunovE(q.theta, goalDirection(q.x, q.y, 0, 0));
        int steps = 0;
        for (int k = 0; k < 200000; ++k) {
          const NavOutput o =
              c.step(static_cast<int64_t>(k) * 1000, q.x, q.y, q.theta, {}, geom30());
          if (o.mode != Mode::Navigation) break;  // reached the circle rho = r_min
          ASSERT_LE(o.E_dot, 1e-12) << "x0=" << x0 << " y0=" << y0 << " th0=" << th0;
          q = dd::unicycleStep(q, o.v, o.omega, dt);
          const double E = lyapunovE(q.theta, goalDirection(q.x, q.y, 0, 0));
          if (std::hypot(q.x, q.y) > p.r_min) {
            ASSERT_LE(E, prevE + 1e-12)
                << "E rose at step " << k << " from x0=" << x0 << " y0=" << y0 << " th0=" << th0;
          }
          prevE = E;
          ++steps;
        }
        EXPECT_GT(steps, 100);
        EXPECT_LT(std::hypot(q.x, q.y), p.r_min + 0.01);  // it did reach the circle
        ++runs;
      }
    }
  }
  EXPECT_EQ(runs, 3 * 3 * 11);
}

TEST(Theorem1, InsideTheCircleTheConditionMattersEIncreases) {
  // The test above can fail: inside rho < v/eta the goal bearing moves faster than the law
  // turns. Start 0.2 m from the goal, heading 90 deg off it, no final mode (large r_min in
  // the controller's switching test is avoided by computing the law by hand).
  const double v = 0.5, eta = 1.0;  // v/eta = 0.5 m
  dd::Pose q{-0.2, 0.0, kPi / 2};
  const double E0 = lyapunovE(q.theta, goalDirection(q.x, q.y, 0, 0));
  for (int k = 0; k < 50; ++k) {
    const double w = navigationRate(q.theta, goalDirection(q.x, q.y, 0, 0), eta, v / 0.5);
    q = dd::unicycleStep(q, v, w, 0.001);
  }
  EXPECT_GT(lyapunovE(q.theta, goalDirection(q.x, q.y, 0, 0)), E0);
}

// ---------------------------------------------------------------------------------------
// Theorem 2: with theta_a = theta(0) + Delta held constant (eq. 19) and |Delta| <= pi/2,
// the robot moves toward the wall by (v/eta) Si(|Delta|) <= (v/eta) Si(pi/2) (eq. 24-25).

namespace {
/// Integrates the pure law (eq. 4, no saturation, as in the proof) with constant theta_a;
/// returns the distance moved along `dir` until the heading is within 1e-9 of theta_a.
double travelAlong(double delta, double dir, double v, double eta, double dt) {
  double theta = 0.0, s = 0.0;
  const double theta_a = delta;
  for (int k = 0; k < 10000000 && std::fabs(theta - theta_a) > 1e-9; ++k) {
    // RK2 on theta, midpoint heading for the distance.
    const double th_mid = theta + 0.5 * dt * (-eta * (theta - theta_a));
    s += v * dt * std::cos(th_mid - dir);
    theta += dt * (-eta * (th_mid - theta_a));
  }
  return s;
}
}  // namespace

TEST(Theorem2, QuarterTurnDistanceAlongOriginalDirectionIsSiPiOver2) {
  const double v = 0.5, eta = 1.0;
  // Delta = pi/2: the wall is perpendicular to the original direction.
  EXPECT_NEAR(travelAlong(kPi / 2, 0.0, v, eta, 1e-4), avoidanceBound(v, eta), 1e-4);
  EXPECT_NEAR(travelAlong(-kPi / 2, 0.0, v, eta, 1e-4), avoidanceBound(v, eta), 1e-4);
  EXPECT_NEAR(avoidanceBound(v, eta), 0.5 * 1.370762168, 1e-8);
}

TEST(Theorem2, PenetrationTowardAnyWallNeverExceedsBound) {
  const double v = 0.7, eta = 1.4;
  double worst = 0.0;
  for (double delta = -kPi / 2; delta <= kPi / 2 + 1e-12; delta += kPi / 36) {
    if (std::fabs(delta) < 1e-9) continue;
    // The wall runs along theta_a; its normal pointing into the wall is theta_a -+ pi/2.
    const double normal = delta > 0 ? delta - kPi / 2 : delta + kPi / 2;
    const double pen = travelAlong(delta, normal, v, eta, 2e-4);
    EXPECT_NEAR(pen, v / eta * sineIntegral(std::fabs(delta)), 2e-4) << delta;
    EXPECT_LE(pen, avoidanceBound(v, eta) + 1e-4) << delta;
    worst = std::max(worst, pen);
  }
  EXPECT_NEAR(worst, avoidanceBound(v, eta), 2e-4);  // attained at |Delta| = pi/2
}

TEST(Theorem2, SaturatedSingleGainExceedsTheBound) {
  // Why the controller uses a larger gain in avoidance mode (controller.h, eta_avoid_scale):
  // under A2 (|theta_dot| <= v/r_min) the paper's single eta = v/r_min needs
  // r_min (cos 1 + Si(1)) = 1.486 r_min for a quarter turn, more than d_max = 1.4 r_min.
  const double v = 0.5, r = 0.5, eta = v / r;
  EXPECT_NEAR(saturatedQuarterTurnPenetration(v, eta, r), r * (std::cos(1.0) + 0.946083070367),
              1e-9);
  EXPECT_GT(saturatedQuarterTurnPenetration(v, eta, r), 1.4 * r);
  EXPECT_LE(saturatedQuarterTurnPenetration(v, 2 * eta, r), avoidanceBound(v, eta));
  // Check the closed form against a saturated simulation of eq. 4 (theta_a = pi/2 held).
  for (double gain : {eta, 2 * eta, 0.5 * eta}) {
    double th = 0, x = 0;
    const double dt = 1e-5;
    for (int k = 0; k < 5000000 && std::fabs(th - kPi / 2) > 1e-9; ++k) {
      const double w = navigationRate(th, kPi / 2, gain, v / r);
      x += v * dt * std::cos(th + 0.5 * dt * w);
      th += w * dt;
    }
    EXPECT_NEAR(x, saturatedQuarterTurnPenetration(v, gain, r), 2e-4) << gain;
  }
}

namespace {
struct WallRun {
  double x_detect = NAN;  // where the first beam fired
  double x_max = -1e9;    // farthest the robot got toward the wall
};
/// The deployed controller (theta_a recomputed every tick from the three rays, A2
/// saturation, 20 ms ticks) against a long wall at x = X, beams from the body origin. The
/// goal is far behind the wall along the approach direction, so navigation keeps pushing.
WallRun runAtWall(const NavParams& p, double app_deg, double dmax, double X) {
  const std::vector<dd::Rect> wall = {{X + 0.5, 0.0, 1.0, 200.0, 0.0}};
  Controller c;
  c.start(60 * std::cos(app_deg * kDeg), 60 * std::sin(app_deg * kDeg), p);
  dd::Pose q{0.0, 0.0, app_deg * kDeg};
  WallRun w;
  for (int k = 0; k < 1500; ++k) {
    const auto r = dd::ranges3(q, 30 * kDeg, 0.0, dmax, wall);
    if (std::isnan(w.x_detect) && (r[0] > 0 || r[1] > 0 || r[2] > 0)) w.x_detect = q.x;
    const NavOutput o =
        c.step(static_cast<int64_t>(k) * 20000, q.x, q.y, q.theta, {r[0], r[1], r[2]}, geom30());
    q = dd::unicycleStep(q, o.v, o.omega, 0.02);
    w.x_max = std::max(w.x_max, q.x);
  }
  return w;
}
}  // namespace

TEST(Theorem2, ClosedLoopPenetrationAfterDetectionWithinBound) {
  // Approach angles 0..80 deg to the wall normal, d_max = 1.4 r_min: the robot never
  // moves more than (v/eta) Si(pi/2) toward the wall after its first detection, and never
  // reaches it.
  NavParams p;
  p.v = 0.5;
  p.r_min = 0.5;
  const double bound = avoidanceBound(p.v, p.etaValue());
  for (double app = 0.0; app <= 80.0; app += 5.0) {
    const WallRun w = runAtWall(p, app, 1.4 * p.r_min, 3.0);
    ASSERT_FALSE(std::isnan(w.x_detect)) << app;
    EXPECT_LT(w.x_max, 3.0) << "reached the wall at approach " << app << " deg";
    EXPECT_LE(w.x_max - w.x_detect, bound) << "approach " << app << " deg";
  }
}

TEST(Theorem2, ClosedLoopPaperSingleGainReachesWallAtDmax1p4) {
  // The same run with the paper's single gain (eta_avoid_scale = 1): head-on, the robot
  // needs more than 1.4 r_min and reaches the wall, as saturatedQuarterTurnPenetration
  // predicts. This is the reason for eta_avoid_scale = 2.
  NavParams p;
  p.v = 0.5;
  p.r_min = 0.5;
  p.eta_avoid_scale = 1.0;
  const WallRun w = runAtWall(p, 0.0, 1.4 * p.r_min, 3.0);
  EXPECT_GE(w.x_max, 3.0);
}

// ---------------------------------------------------------------------------------------
// Final mode: arrival error matches eq. 35 within 1 cm.

TEST(FinalMode, ArrivalErrorMatchesFormulaWithin1cm) {
  NavParams p;
  p.v = 0.5;
  p.r_min = 0.5;
  int checked = 0;
  for (double th0 = -170 * kDeg; th0 <= 171 * kDeg; th0 += 20 * kDeg) {
    for (double start : {1.0, 2.5}) {
      Controller c;
      c.start(0, 0, p);
      dd::Pose q{-start, 0.3 * start, th0};
      NavOutput o;
      NavOutput fin;
      bool done = false;
      for (int k = 0; k < 5000 && !done; ++k) {
        o = c.step(static_cast<int64_t>(k) * 20000, q.x, q.y, q.theta, {}, geom30());
        if (o.mode == Mode::Final) fin = o;
        done = o.done;
        q = dd::unicycleStep(q, o.v, o.omega, 0.02);
      }
      ASSERT_TRUE(done);
      const double err = std::hypot(q.x, q.y);
      const double ef = arrivalError(p.r_min, fin.theta_f, fin.theta_t_f);
      EXPECT_NEAR(err, ef, 0.01) << "th0=" << th0 << " start=" << start;
      EXPECT_NEAR(fin.e_f, ef, 1e-12);
      EXPECT_LE(fin.rho_f, p.r_min);
      EXPECT_GT(fin.rho_f, p.r_min - p.v * 0.02 - 1e-9);
      ++checked;
    }
  }
  EXPECT_EQ(checked, 18 * 2);
}

// Issue 14 (ground campaign): final_arc follows the arc through the goal. Entering the
// circle up to 30 deg off, the robot arrives within 1 cm (the paper's frozen heading misses
// by e_f, eq. 35), never turning faster than A2 allows; beyond 30 deg the paper's mode.
TEST(FinalMode, FinalArcReachesTheGoalWithinA2) {
  NavParams p;
  p.v = 0.5;
  p.r_min = 0.5;
  p.final_arc = true;
  int arcs = 0;
  for (double off : {-28.0, -15.0, -5.0, 0.0, 8.0, 15.0, 28.0, 45.0}) {
    Controller c;
    c.start(0, 0, p);
    // Enter the circle (rho = r_min) with the heading `off` deg from the goal direction.
    dd::Pose q{-0.5, 0.0, off * kDeg};
    NavOutput o, fin;
    bool done = false, entered = false;
    for (int k = 0; k < 2000 && !done; ++k) {
      o = c.step(static_cast<int64_t>(k) * 20000, q.x, q.y, q.theta, {}, geom30());
      ASSERT_LE(std::abs(o.omega), o.v / p.r_min + 1e-12) << "A2";
      if (o.mode == Mode::Final && !entered) {
        fin = o;
        entered = true;
      }
      done = o.done;
      q = dd::unicycleStep(q, o.v, o.omega, 0.02);
    }
    ASSERT_TRUE(done);
    const double err = std::hypot(q.x, q.y);
    const double ef = arrivalError(p.r_min, fin.theta_f, fin.theta_t_f);
    if (std::abs(off) <= 30) {
      EXPECT_LT(err, 0.01) << off;
      if (std::abs(off) >= 15) {
        EXPECT_GT(ef, 0.1) << "the paper's mode would miss: " << off;
      }
      ++arcs;
    } else {
      EXPECT_NEAR(err, ef, 0.01) << "beyond the arc's reach: the paper's frozen heading";
    }
  }
  EXPECT_EQ(arcs, 7);
}

TEST(FinalMode, RampTakesTsAndTravelsRhoF) {
  NavParams p;
  p.v = 0.4;
  p.r_min = 0.6;
  Controller c;
  c.start(0, 0, p);
  // Enter exactly on the circle, heading at the goal: 2 r_min / v = 3 s of ramp.
  dd::Pose q{-0.6, 0.0, 0.0};
  double travelled = 0;
  int k = 0;
  NavOutput o;
  for (; k < 1000; ++k) {
    o = c.step(static_cast<int64_t>(k) * 20000, q.x, q.y, q.theta, {}, geom30());
    if (o.done) break;
    EXPECT_LE(o.v, p.v + 1e-12);
    travelled += o.v * 0.02;
    q = dd::unicycleStep(q, o.v, o.omega, 0.02);
  }
  EXPECT_EQ(k, 150);  // t_s / dt
  EXPECT_NEAR(travelled, 0.6, 1e-9);
  EXPECT_NEAR(std::hypot(q.x, q.y), 0.0, 1e-9);
  EXPECT_EQ(o.v, 0.0);
}

// ---------------------------------------------------------------------------------------
// The two controller rules beyond the paper (controller.cpp): holding the wall direction
// through case (e), and the optional body corridor.

TEST(ControllerRules, WallDirectionIsHeldThroughCaseEOnTheWallSide) {
  NavParams p;
  Controller c;
  c.start(10, -5, p);  // goal to the right, so case (e) on the right means "avoid"
  // (b): wall receding left at 60 deg (same hand-computed wall as Fig3.CaseB).
  NavOutput o = c.step(0, 0, 0, 0.2, {1.0, -1.0, kS3 / 2}, geom30());
  EXPECT_EQ(o.detection, Detection::B_CentreRight);
  EXPECT_NEAR(o.theta_a, 0.2 + 60 * kDeg, 1e-12);
  // The centre leaves the wall, only the right beam (the wall side) sees it: held.
  o = c.step(20000, 0.01, 0.005, 0.4, {-1.0, -1.0, 0.6}, geom30());
  EXPECT_EQ(o.detection, Detection::E_OneSide);
  EXPECT_TRUE(o.held);
  EXPECT_EQ(o.mode, Mode::Avoidance);
  EXPECT_NEAR(o.theta_d, 0.2 + 60 * kDeg, 1e-12);  // world direction of the wall
  EXPECT_GT(o.omega, 0.0);                         // still turning toward parallel
  // Nothing seen: released, navigation.
  o = c.step(40000, 0.02, 0.01, 0.45, {-1.0, -1.0, -1.0}, geom30());
  EXPECT_EQ(o.mode, Mode::Navigation);
  o = c.step(60000, 0.03, 0.01, 0.45, {-1.0, -1.0, 0.6}, geom30());
  EXPECT_FALSE(o.held);
  EXPECT_NEAR(o.theta_d, 0.45, 1e-12);  // the paper's theta_a = theta again
  // With the rule off, case (e) is the paper's straight on.
  p.hold_wall_direction = false;
  Controller q;
  q.start(10, -5, p);
  q.step(0, 0, 0, 0.2, {1.0, -1.0, kS3 / 2}, geom30());
  o = q.step(20000, 0.01, 0.005, 0.4, {-1.0, -1.0, 0.6}, geom30());
  EXPECT_FALSE(o.held);
  EXPECT_NEAR(o.theta_d, 0.4, 1e-12);
}

TEST(ControllerRules, SideHitInsideTheBodyCorridorTurnsAway) {
  NavParams p;
  p.corridor_half_width = 0.2;
  const SensorGeometry g{60 * kDeg, 0.15};
  Controller c;
  c.start(10, -5, p);  // goal to the right
  // Right hit 0.05 m out: lateral offset (0.15 + 0.05) sin 60 = 0.173 m < 0.2 m.
  NavOutput o = c.step(0, 0, 0, 0.0, {-1.0, -1.0, 0.05}, g);
  EXPECT_TRUE(o.corridor);
  EXPECT_EQ(o.mode, Mode::Avoidance);
  EXPECT_NEAR(o.theta_d, kPi / 2, 1e-12);  // away from the right side
  // Farther out (lateral 0.26 m): the paper's rule, navigate to the free... here the goal
  // is on the detected side, so straight on.
  o = c.step(20000, 0, 0, 0.0, {-1.0, -1.0, 0.15}, g);
  EXPECT_FALSE(o.corridor);
  EXPECT_NEAR(o.theta_d, 0.0, 1e-12);
  // corridor_half_width = 0 (default): never.
  Controller d;
  d.start(10, -5, NavParams{});
  EXPECT_FALSE(d.step(0, 0, 0, 0.0, {-1.0, -1.0, 0.05}, g).corridor);
}

TEST(ControllerRules, CaseEFaceTrackedOverConsecutiveHitsStopsConvergence) {
  // A face along y = -0.3 on the right; the robot starts at y = 0 heading -5 deg (into it)
  // and moves 1 cm per tick. The right beam (-30 deg) reads (y + 0.3) / sin(35 deg).
  const double psi = 30 * kDeg;
  auto run = [&](double head, int ticks) {
    Controller c;
    c.start(10, -5, NavParams{});  // goal right: the paper keeps straight on in case (e)
    NavOutput o;
    for (int k = 0; k < ticks; ++k) {
      const double x = 0.01 * k * std::cos(head), y = 0.01 * k * std::sin(head);
      o = c.step(20000LL * k, x, y, head, {-1, -1, (y + 0.3) / std::sin(psi - head)}, geom30());
    }
    return o;
  };
  NavOutput o = run(-5 * kDeg, 2);
  EXPECT_FALSE(o.tracked);  // hits 1 cm apart: too short a baseline
  EXPECT_NEAR(o.theta_d, -5 * kDeg, 1e-12);
  o = run(-5 * kDeg, 8);
  EXPECT_TRUE(o.tracked);
  EXPECT_EQ(o.mode, Mode::Avoidance);
  EXPECT_NEAR(o.theta_d, 0.0, 1e-9);  // parallel to the face
  EXPECT_GT(o.omega, 0.0);
  // Diverging from the face (heading +5 deg): the paper's straight on.
  o = run(5 * kDeg, 8);
  EXPECT_FALSE(o.tracked);
  EXPECT_NEAR(o.theta_d, 5 * kDeg, 1e-12);
}
