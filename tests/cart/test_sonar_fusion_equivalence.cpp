// The sonar fusion (modules/range_fusion/sonar_fusion.cpp: a coarse grid, then
// Levenberg-Marquardt with the cone model's analytic Jacobian) against the exhaustive
// search it replaced (sonar_fusion_reference.cpp: 13 radii x 77 bearings, numeric
// Jacobian), on drives past walls, boxes and cylinders of many radii, with noise, dropouts
// and NaN beams. What the faster search guarantees:
//  - the same decisions: valid, and the same returns used (n_returns, n_history), every tick;
//  - a minimum of the same objective as good: its residual (rms) at most the reference's
//    + 0.1 mm on >= 85 % of the ticks, on average at most 2 mm above it (the cost has
//    steps where a return switches between produced and not: on box corners the two
//    searches can end on different steps);
//  - the same obstacle: d_ob within 1 cm of the reference's on >= 85 % of the ticks, the
//    tangent angle alpha within 2 deg on >= 90 %;
//  - no less accurate: the mean |d_ob - true closest distance| at most the reference's
//    + 0.5 mm (measured: 1.5 vs 2.2 mm past cylinders, 19.7 vs 22.0 mm past walls and boxes).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <random>
#include <vector>

#include "ms/range_fusion/sonar_fusion.h"
#include "sonar_fusion_reference.h"

using ms::range_fusion::ClosestObstacle;
using ms::range_fusion::SonarFusion;
using ms::range_fusion::SonarScan;
using ms::range_fusion::reference::SonarFusionRef;

namespace {

constexpr double kDeg = M_PI / 180.0;

struct Circle {
  Eigen::Vector2d c;
  double R;
};
struct Segment {
  Eigen::Vector2d a, b;
};
struct Scene {
  std::vector<Circle> circles;
  std::vector<Segment> segments;
  double cast(const Eigen::Vector2d& o, const Eigen::Vector2d& u) const {
    double best = -1;
    auto take = [&](double t) {
      if (t >= 0 && (best < 0 || t < best)) best = t;
    };
    for (const Circle& c : circles) {
      const Eigen::Vector2d w = c.c - o;
      const double b = u.dot(w), disc = c.R * c.R - (w.squaredNorm() - b * b);
      if (disc >= 0) take(b - std::sqrt(disc));
    }
    for (const Segment& s : segments) {
      const Eigen::Vector2d e = s.b - s.a;
      const double den = u.x() * (-e.y()) - u.y() * (-e.x());
      if (std::abs(den) < 1e-12) continue;
      const Eigen::Vector2d w = s.a - o;
      const double t = (w.x() * (-e.y()) - w.y() * (-e.x())) / den;
      const double v = (u.x() * w.y() - u.y() * w.x()) / den;
      if (v >= 0 && v <= 1) take(t);
    }
    return best;
  }
  // Distance from M to the nearest surface point.
  double closest(const Eigen::Vector2d& M) const {
    double d = 1e9;
    for (const Circle& c : circles) d = std::min(d, (M - c.c).norm() - c.R);
    for (const Segment& s : segments) {
      const Eigen::Vector2d e = s.b - s.a;
      const double t = std::clamp((M - s.a).dot(e) / e.squaredNorm(), 0.0, 1.0);
      d = std::min(d, (s.a + t * e - M).norm());
    }
    return d;
  }
};

// 16 cone sonars, 7 rays per cone (as the cart_pan sim model), optional noise and faults.
SonarScan scan(const Scene& sc, const Eigen::Vector2d& M, double th, std::mt19937& rng,
               double noise, double fault) {
  SonarScan s;
  s.cone_half_angle = 7.5 * kDeg;
  s.max_range = 3.0;
  s.origin_radius = 0.3;
  std::normal_distribution<double> N(0, 1);
  std::uniform_real_distribution<double> U(0, 1);
  for (int i = 0; i < 16; ++i) {
    const double a = std::remainder(i * 22.5 * kDeg, 2 * M_PI);
    s.angles.push_back(a);
    const Eigen::Vector2d o =
        M + s.origin_radius * Eigen::Vector2d(std::cos(th + a), std::sin(th + a));
    double r = -1;
    for (int k = -3; k <= 3; ++k) {
      const double d = th + a + k * s.cone_half_angle / 3;
      const double t = sc.cast(o, Eigen::Vector2d(std::cos(d), std::sin(d)));
      if (t >= 0 && (r < 0 || t < r)) r = t;
    }
    if (r > s.max_range) r = -1;
    if (r >= 0 && noise > 0) r = std::max(0.0, r + noise * N(rng));
    if (fault > 0 && U(rng) < fault) {
      const double f = U(rng);
      r = f < 0.4 ? -1.0 : f < 0.7 ? std::nan("") : f < 0.85 ? INFINITY : 5.0;
    }
    s.ranges.push_back(r);
  }
  return s;
}

// What the comparison counts over many ticks.
struct Tally {
  int valid = 0, ticks = 0;
  int rms_ok = 0, d_ok = 0, alpha_ok = 0, alpha_n = 0;
  double worst_rms = 0;             // max (rms_new - rms_ref), m
  double rms_new = 0, rms_ref = 0;  // sums, m
  double err_new = 0, err_ref = 0;  // sum |d_ob - true|, m (ticks with a true closest < 2 m)
  int err_n = 0;
  void add(const ClosestObstacle& a, const ClosestObstacle& b, double truth, int tick) {
    ++ticks;
    EXPECT_EQ(a.valid, b.valid) << tick;
    EXPECT_EQ(a.n_returns, b.n_returns) << tick;
    EXPECT_EQ(a.n_history, b.n_history) << tick;
    if (!a.valid || !b.valid) return;
    ++valid;
    const double dr = a.rms - b.rms;
    worst_rms = std::max(worst_rms, dr);
    rms_new += a.rms;
    rms_ref += b.rms;
    if (std::getenv("SONAR_VERBOSE") && (dr > 1e-4 || std::abs(a.d_ob - b.d_ob) > 0.01))
      std::printf(
          "tick %d: new psi %.2f d %.4f R %.3g rms %.4f | ref psi %.2f d %.4f R %.3g rms "
          "%.4f (returns %d + %d)\n",
          tick, a.psi / kDeg, a.d_ob, a.R, a.rms, b.psi / kDeg, b.d_ob, b.R, b.rms, a.n_returns,
          a.n_history);
    rms_ok += dr <= 1e-4;
    d_ok += std::abs(a.d_ob - b.d_ob) <= 0.01;
    // Near psi = 0 / pi the side (sigma) flips and alpha jumps by design: compare elsewhere.
    if (std::abs(std::sin(b.psi)) > 0.1) {
      ++alpha_n;
      alpha_ok += std::abs(std::remainder(a.alpha - b.alpha, 2 * M_PI)) <= 2 * kDeg;
    }
    if (truth < 2.0) {
      err_new += std::abs(a.d_ob - truth);
      err_ref += std::abs(b.d_ob - truth);
      ++err_n;
    }
  }
  void check(const char* what) const {
    std::printf(
        "%s: %d valid of %d ticks; rms <= ref + 0.1 mm: %d, mean %.2f mm (ref %.2f mm), worst "
        "+%.2f mm; |d - d_ref| <= 1 cm: %d; |alpha - alpha_ref| <= 2 deg: %d of %d; mean |d - "
        "truth| %.2f mm (ref %.2f mm)\n",
        what, valid, ticks, rms_ok, rms_new / valid * 1e3, rms_ref / valid * 1e3, worst_rms * 1e3,
        d_ok, alpha_ok, alpha_n, err_n ? err_new / err_n * 1e3 : 0.0,
        err_n ? err_ref / err_n * 1e3 : 0.0);
    EXPECT_GT(valid, 150) << "the comparison is over real fits, not empty outputs";
    // the same objective: as good a minimum on most ticks, no worse on average
    EXPECT_GE(rms_ok, 0.85 * valid);
    EXPECT_LE(rms_new, rms_ref + 0.002 * valid);
    // the same obstacle
    EXPECT_GE(d_ok, 0.85 * valid);
    EXPECT_GE(alpha_ok, 0.9 * alpha_n);
    // and no less accurate against the true closest point
    EXPECT_LE(err_new, err_ref + 0.0005 * err_n) << "less accurate than the exhaustive search";
  }
};

// Drives a curved path through the scene and compares both fusions at every tick.
void drive(const Scene& sc, unsigned seed, double noise, double fault, Tally* t, int ticks = 25) {
  std::mt19937 rng(seed), rng2(seed + 1);
  std::uniform_real_distribution<double> U(-1, 1);
  SonarFusion opt;
  SonarFusionRef ref;
  double x = -1.5 + 0.3 * U(rng2), y = 0.4 * U(rng2), th = 0.3 * U(rng2);
  const double v = 0.05, w = 0.04 * U(rng2);
  for (int k = 0; k < ticks; ++k) {
    const SonarScan s = scan(sc, {x, y}, th, rng, noise, fault);
    const ClosestObstacle a = opt.update(s, x, y, th), b = ref.update(s, x, y, th);
    t->add(a, b, sc.closest({x, y}), k);
    x += v * std::cos(th);
    y += v * std::sin(th);
    th = std::remainder(th + w, 2 * M_PI);
  }
}

}  // namespace

TEST(SonarFusionEquivalence, CylindersOfEveryRadius) {
  Tally t;
  unsigned seed = 1;
  for (double R : {0.06, 0.18, 0.4, 1.6}) {
    Scene sc;
    sc.circles.push_back({{0.0, 0.55 + R}, R});
    drive(sc, seed++, 0.0, 0.0, &t);
    drive(sc, seed++, 0.003, 0.0, &t);
  }
  t.check("cylinders");
}

TEST(SonarFusionEquivalence, WallsBoxesAndClutter) {
  Scene corridor;
  corridor.segments = {{{-5, 0.7}, {5, 0.7}}, {{-5, -0.9}, {5, -0.9}}};
  Scene box;
  box.segments = {{{0.2, 0.5}, {0.8, 0.5}},
                  {{0.8, 0.5}, {0.8, 1.2}},
                  {{0.8, 1.2}, {0.2, 1.2}},
                  {{0.2, 1.2}, {0.2, 0.5}}};
  Scene clutter = box;
  clutter.circles = {{{-0.5, -0.8}, 0.25}, {{1.0, -0.6}, 0.12}};
  clutter.segments.push_back({{1.5, -2}, {1.5, 2}});
  Tally t;
  unsigned seed = 100;
  for (const Scene* sc : {&corridor, &box, &clutter}) {
    drive(*sc, seed++, 0.0, 0.0, &t);
    drive(*sc, seed++, 0.005, 0.0, &t);
    drive(*sc, seed++, 0.003, 0.15, &t);  // dropouts, NaN, inf, out of range
  }
  t.check("walls, boxes, clutter");
}

// Degenerate scans: both agree on validity and on the returns used; no NaN comes out.
TEST(SonarFusionEquivalence, DegenerateScans) {
  SonarFusion opt;
  SonarFusionRef ref;
  SonarScan s;
  s.cone_half_angle = 0.0;  // a zero cone
  s.max_range = 3.0;
  s.origin_radius = 0.3;
  for (int i = 0; i < 16; ++i) {
    s.angles.push_back(std::remainder(i * 22.5 * kDeg, 2 * M_PI));
    s.ranges.push_back(i == 3 ? 0.5 : i == 4 ? 0.6 : -1.0);
  }
  auto same = [&](const ClosestObstacle& a, const ClosestObstacle& b, int k) {
    EXPECT_EQ(a.valid, b.valid) << k;
    EXPECT_EQ(a.n_returns, b.n_returns) << k;
    EXPECT_EQ(a.n_history, b.n_history) << k;
    if (!a.valid) return;
    EXPECT_TRUE(std::isfinite(a.d_ob) && std::isfinite(a.alpha) && std::isfinite(a.rms)) << k;
    EXPECT_LE(a.rms, b.rms + 0.005) << k;
  };
  for (int k = 0; k < 5; ++k) same(opt.update(s, 0, 0, 0), ref.update(s, 0, 0, 0), k);
  s.cone_half_angle = 1.2;  // a very wide cone
  for (int k = 0; k < 5; ++k) same(opt.update(s, 0.01 * k, 0, 0), ref.update(s, 0.01 * k, 0, 0), k);
  s.ranges.assign(16, -1.0);  // nothing seen
  same(opt.update(s, 0, 0, 0), ref.update(s, 0, 0, 0), 99);
  s.ranges.resize(3);  // fewer ranges than angles
  s.ranges[1] = 0.4;
  same(opt.update(s, 0, 0, 0), ref.update(s, 0, 0, 0), 100);
}
