// A tiny kinematic test plant for the diffdrive tests: exact unicycle arcs, rectangular
// obstacles, three range rays cast analytically, clearance of a disc to the rectangles.
// Test support only: the real world is ms-sim (ODE); this lets unit tests close the loop
// around the pure controller, and lets integration tests drive the real processes in
// lock-step before/without the simulator.
#pragma once

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <vector>

#include "ms/geometry.h"

namespace ms::test::dd {

struct Rect {
  double cx, cy, lx, ly, yaw = 0.0;  // centre, side lengths, orientation
};

/// Ray from (ox, oy) along angle a: distance to the first rectangle hit, or -1 when
/// nothing is hit within max_range.
inline double castRay(double ox, double oy, double a, double max_range,
                      const std::vector<Rect>& rects) {
  double best = std::numeric_limits<double>::infinity();
  const double dx = std::cos(a), dy = std::sin(a);
  for (const Rect& r : rects) {
    // Into the rectangle's frame, then slab test.
    const double c = std::cos(r.yaw), s = std::sin(r.yaw);
    const double px = c * (ox - r.cx) + s * (oy - r.cy);
    const double py = -s * (ox - r.cx) + c * (oy - r.cy);
    const double ux = c * dx + s * dy, uy = -s * dx + c * dy;
    double t0 = -std::numeric_limits<double>::infinity();
    double t1 = std::numeric_limits<double>::infinity();
    const double h[2] = {r.lx / 2, r.ly / 2}, p[2] = {px, py}, u[2] = {ux, uy};
    bool miss = false;
    for (int k = 0; k < 2; ++k) {
      if (std::fabs(u[k]) < 1e-15) {
        if (std::fabs(p[k]) > h[k]) miss = true;
        continue;
      }
      double a0 = (-h[k] - p[k]) / u[k], a1 = (h[k] - p[k]) / u[k];
      if (a0 > a1) std::swap(a0, a1);
      t0 = std::max(t0, a0);
      t1 = std::min(t1, a1);
    }
    if (miss || t0 > t1 || t1 < 0) continue;
    best = std::min(best, std::max(t0, 0.0));
  }
  return best <= max_range ? best : -1.0;
}

/// Signed distance from the disc (x, y, radius) to the nearest rectangle (< 0: overlap).
inline double clearance(double x, double y, double radius, const std::vector<Rect>& rects) {
  double best = std::numeric_limits<double>::infinity();
  for (const Rect& r : rects) {
    const double c = std::cos(r.yaw), s = std::sin(r.yaw);
    const double px = c * (x - r.cx) + s * (y - r.cy);
    const double py = -s * (x - r.cx) + c * (y - r.cy);
    const double qx = std::fabs(px) - r.lx / 2, qy = std::fabs(py) - r.ly / 2;
    const double outside = std::hypot(std::max(qx, 0.0), std::max(qy, 0.0));
    const double inside = std::min(std::max(qx, qy), 0.0);
    best = std::min(best, outside + inside - radius);
  }
  return best;
}

struct Pose {
  double x = 0, y = 0, theta = 0;
};

/// Exact unicycle motion at constant (v, omega) for dt.
inline Pose unicycleStep(Pose p, double v, double omega, double dt) {
  if (std::fabs(omega) < 1e-12) {
    p.x += v * dt * std::cos(p.theta);
    p.y += v * dt * std::sin(p.theta);
  } else {
    const double th1 = p.theta + omega * dt;
    p.x += v / omega * (std::sin(th1) - std::sin(p.theta));
    p.y += -v / omega * (std::cos(th1) - std::cos(p.theta));
    p.theta = th1;
  }
  p.theta = ms::wrapAngle(p.theta);
  return p;
}

/// The three rays (centre, left +psi, right -psi), each starting origin_radius out.
inline std::array<double, 3> ranges3(const Pose& p, double psi, double origin_radius,
                                     double max_range, const std::vector<Rect>& rects) {
  std::array<double, 3> out{};
  const double a[3] = {0.0, psi, -psi};
  for (int i = 0; i < 3; ++i) {
    const double ang = p.theta + a[i];
    out[i] = castRay(p.x + origin_radius * std::cos(ang), p.y + origin_radius * std::sin(ang), ang,
                     max_range, rects);
  }
  return out;
}

}  // namespace ms::test::dd
