// Shared definitions of scenario outcomes that several processes must agree on (the sim's
// end condition, the scenario runner's metrics, the intercept controller's goal).
#pragma once

#include <Eigen/Dense>
#include <cmath>

namespace ms {

/// Margin beyond touching (robot radius + ball radius) within which the ball counts as
/// taken, and the largest ball-robot relative speed at which it does.
constexpr double kCaptureMarginM = 0.05;
constexpr double kCaptureRelSpeedMps = 0.5;

/// True when the robot has the ball: centres within robot_r + ball_r + kCaptureMarginM and
/// relative speed at most kCaptureRelSpeedMps (ground truth, world frame).
inline bool ballCaptured(const Eigen::Vector2d& robot_p, const Eigen::Vector2d& robot_v,
                         double robot_r, const Eigen::Vector2d& ball_p,
                         const Eigen::Vector2d& ball_v, double ball_r) {
  return (ball_p - robot_p).norm() <= robot_r + ball_r + kCaptureMarginM &&
         (ball_v - robot_v).norm() <= kCaptureRelSpeedMps;
}

/// Issue 12's capture at the front face (seed 000 Sec. III.A/E: the robot reaches I with the
/// ball's velocity, the ball at its front, then brakes to a full stop). The ball is "at the
/// front" when its centre is within kFrontTolM of R_f (robot centre to ball centre with the
/// ball resting on the face) and within kFrontAngleRad of the robot's x axis; "held" when
/// also the ball-robot relative speed is at most kFrontRelSpeedMps; the robot has stopped
/// below kStoppedMps. Ground truth for the runner, the estimate for the controllers.
constexpr double kFrontTolM = 0.02;
constexpr double kFrontAngleRad = 20.0 * 3.14159265358979323846 / 180.0;
constexpr double kFrontRelSpeedMps = 0.1;
constexpr double kStoppedMps = 0.02;
/// The omni3 front face protrudes this far beyond the body radius (sim default
/// front_protrusion, sim/README.md "Front face"): R_f = radius + this + ball radius = 0.37 m.
constexpr double kOmni3FrontProtrusionM = 0.01;

inline bool ballAtFront(const Eigen::Vector2d& robot_p, double robot_theta, double R_f,
                        const Eigen::Vector2d& ball_p, double tol_m = kFrontTolM,
                        double angle_rad = kFrontAngleRad) {
  const Eigen::Vector2d d = ball_p - robot_p;
  double a = std::atan2(d.y(), d.x()) - robot_theta;
  a = std::atan2(std::sin(a), std::cos(a));
  return std::abs(d.norm() - R_f) <= tol_m && std::abs(a) <= angle_rad;
}

inline bool ballHeldAtFront(const Eigen::Vector2d& robot_p, const Eigen::Vector2d& robot_v,
                            double robot_theta, double R_f, const Eigen::Vector2d& ball_p,
                            const Eigen::Vector2d& ball_v) {
  return ballAtFront(robot_p, robot_theta, R_f, ball_p) &&
         (ball_v - robot_v).norm() <= kFrontRelSpeedMps;
}

/// The end of an interception (end `ball_held`): the robot stopped (≤ kStoppedMps) with the
/// ball held at its front face. The sim's end condition and the runner's outcome.
inline bool ballHeldAtRest(const Eigen::Vector2d& robot_p, const Eigen::Vector2d& robot_v,
                           double robot_theta, double R_f, const Eigen::Vector2d& ball_p,
                           const Eigen::Vector2d& ball_v) {
  return robot_v.norm() <= kStoppedMps &&
         ballHeldAtFront(robot_p, robot_v, robot_theta, R_f, ball_p, ball_v);
}

/// A robot-obstacle contact counts as a collision (metric `collisions`); this is the
/// clearance below which ground truth reports one even when ODE reports no contact.
constexpr double kCollisionClearanceM = 0.0;

}  // namespace ms
