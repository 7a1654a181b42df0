// Shared definitions of scenario outcomes that several processes must agree on (the sim's
// end condition, the scenario runner's metrics, the intercept controller's goal).
#pragma once

#include <Eigen/Dense>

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

/// A robot-obstacle contact counts as a collision (metric `collisions`); this is the
/// clearance below which ground truth reports one even when ODE reports no contact.
constexpr double kCollisionClearanceM = 0.0;

}  // namespace ms
