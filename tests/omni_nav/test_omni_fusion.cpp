// range_fusion omni mode: clustering, circle fit, splitting, walls, tracking.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <random>

#include "ms/geometry.h"
#include "ms/range_fusion/omni_fusion.h"

using Eigen::Vector2d;
using ms::kPi;
namespace rf = ms::range_fusion;

namespace {

struct World {
  std::vector<std::pair<Vector2d, double>> circles;  // centre, radius
  std::vector<std::pair<Vector2d, Vector2d>> walls;  // segments
};

// Ray cast of a 360 deg scan (n beams from the body front, CCW), beams starting at
// origin_radius, as the simulator's scan is specified.
rf::ScanIn castScan(const World& w, const rf::Pose2& pose, int n, double origin, double max_range,
                    double noise = 0.0, unsigned seed = 1) {
  std::mt19937 rng(seed);
  std::normal_distribution<double> N(0.0, noise > 0 ? noise : 1.0);
  rf::ScanIn s;
  s.origin_radius = origin;
  s.max_range = max_range;
  for (int i = 0; i < n; ++i) {
    const double a = -kPi + 2 * kPi * (i + 0.5) / n;
    s.angles.push_back(a);
    const Vector2d u(std::cos(pose.theta + a), std::sin(pose.theta + a));
    const Vector2d o = Vector2d(pose.x, pose.y) + origin * u;
    double best = 1e9;
    for (const auto& [c, r] : w.circles) {
      const Vector2d d = o - c;
      const double b = d.dot(u), cc = d.squaredNorm() - r * r, disc = b * b - cc;
      if (disc < 0) continue;
      const double t = -b - std::sqrt(disc);
      if (t >= 0) best = std::min(best, t);
    }
    for (const auto& [p, q] : w.walls) {
      const Vector2d e = q - p;
      const double den = ms::cross2(u, e);
      if (std::abs(den) < 1e-12) continue;
      const double t = ms::cross2(p - o, e) / den, sgm = ms::cross2(p - o, u) / den;
      if (t >= 0 && sgm >= 0 && sgm <= 1) best = std::min(best, t);
    }
    double r = best <= max_range ? best : -1.0;
    if (r >= 0 && noise > 0) r = std::max(0.0, r + noise * N(rng));
    s.ranges.push_back(r);
  }
  return s;
}

}  // namespace

TEST(OmniFusion, AlgebraicCircleFitExact) {
  std::vector<Vector2d> pts;
  for (int i = 0; i < 8; ++i) {
    const double a = 2.0 + 0.1 * i;
    pts.push_back(Vector2d(1.0, -2.0) + 0.3 * Vector2d(std::cos(a), std::sin(a)));
  }
  Vector2d c;
  double r, rms;
  ASSERT_TRUE(rf::fitCircle(pts, &c, &r, &rms));
  EXPECT_LT((c - Vector2d(1.0, -2.0)).norm(), 1e-9);
  EXPECT_NEAR(r, 0.3, 1e-9);
  EXPECT_LT(rms, 1e-9);
}

TEST(OmniFusion, DetectsSeparateAndTouchingCylindersDropsWalls) {
  World w;
  w.circles = {{{2.0, 0.0}, 0.2}, {{-1.0, 1.5}, 0.25}, {{0.0, -2.0}, 0.2}, {{0.45, -2.0}, 0.2}};
  w.walls = {{{-4, -3.5}, {4, -3.5}}};
  const rf::Pose2 pose{0.1, 0.2, 0.7};
  const auto scan = castScan(w, pose, 720, 0.25, 8.0);
  rf::OmniConfig cfg;
  const auto circles = rf::detectCircles(scan, pose, cfg);
  ASSERT_EQ(circles.size(), 4u);
  for (const auto& [c, r] : w.circles) {
    double best = 1e9, br = 0;
    for (const auto& z : circles)
      if ((z.c - c).norm() < best) {
        best = (z.c - c).norm();
        br = z.r;
      }
    EXPECT_LT(best, 0.01) << c.transpose();
    EXPECT_NEAR(br, r, 0.01);
  }
}

TEST(OmniFusion, ClusterAcrossScanSeam) {
  World w;
  w.circles = {{{-2.0, 0.0}, 0.3}};  // straight behind: beams near +-pi
  const rf::Pose2 pose{0, 0, 0};
  const auto scan = castScan(w, pose, 360, 0.25, 8.0);
  const auto pts = rf::scanPoints(scan, pose);
  EXPECT_EQ(rf::clusterPoints(pts, scan, rf::OmniConfig{}).size(), 1u);
  const auto c = rf::detectCircles(scan, pose, rf::OmniConfig{});
  ASSERT_EQ(c.size(), 1u);
  EXPECT_LT((c[0].c - Vector2d(-2, 0)).norm(), 1e-6);
}

TEST(OmniFusion, NoisyScanKnownRadiusFallbackStaysClose) {
  World w;
  w.circles = {{{3.0, 0.5}, 0.2}};
  const rf::Pose2 pose{0, 0, 0};
  rf::OmniConfig cfg;
  double worst = 0;
  for (unsigned seed = 1; seed <= 20; ++seed) {
    const auto c = rf::detectCircles(castScan(w, pose, 360, 0.25, 8.0, 0.01, seed), pose, cfg);
    ASSERT_EQ(c.size(), 1u) << seed;
    worst = std::max(worst, (c[0].c - Vector2d(3.0, 0.5)).norm());
  }
  EXPECT_LT(worst, 0.08);
}

TEST(OmniFusion, TracksMovingObstacleVelocityAndKeepsIds) {
  rf::OmniTracker tr;
  const Vector2d v(0.6, -0.3);
  std::vector<rf::Track> out;
  int id = -1;
  for (int k = 0; k < 150; ++k) {
    const double t = k * 0.02;
    World w;
    w.circles = {{Vector2d(1.0, 1.0) + v * t, 0.25}, {{-2.0, 0.0}, 0.2}};
    const rf::Pose2 pose{0.3 * t, 0, 0.1 * t};  // the robot moves too
    out = tr.update(t, castScan(w, pose, 360, 0.25, 8.0, 0.002, k + 1), pose);
    if (k == 10) {
      ASSERT_EQ(out.size(), 2u);
      for (const auto& o : out)
        if ((o.p - Vector2d(1.0, 1.0) - v * t).norm() < 0.2) id = o.id;
      ASSERT_GE(id, 0);
    }
  }
  ASSERT_EQ(out.size(), 2u);
  for (const auto& o : out) {
    if (o.id == id) {
      EXPECT_LT((o.v - v).norm(), 0.05) << o.v.transpose();
      EXPECT_LT((o.p - (Vector2d(1.0, 1.0) + v * 149 * 0.02)).norm(), 0.03);
    } else {
      EXPECT_EQ(o.v.norm(), 0.0);  // static: inside the dead band
      EXPECT_LT((o.p - Vector2d(-2, 0)).norm(), 0.02);
    }
  }
}

TEST(OmniFusion, OccludedTrackKeptSeenThroughDropped) {
  rf::OmniTracker tr;
  const rf::Pose2 pose{0, 0, 0};
  World both;
  both.circles = {{{1.0, 0.0}, 0.2}, {{3.0, 0.7}, 0.2}};
  for (int k = 0; k < 10; ++k) tr.update(k * 0.02, castScan(both, pose, 360, 0.25, 8.0), pose);
  // The far cylinder is now hidden behind a big near one: kept.
  World hidden;
  hidden.circles = {{{1.0, 0.0}, 0.45}};
  std::vector<rf::Track> out;
  for (int k = 10; k < 40; ++k)
    out = tr.update(k * 0.02, castScan(hidden, pose, 360, 0.25, 8.0), pose);
  bool far_kept = false;
  for (const auto& o : out) far_kept |= (o.p - Vector2d(3, 0.7)).norm() < 0.05;
  EXPECT_TRUE(far_kept);
  // Both gone and the beams see through: dropped within a few scans.
  World none;
  for (int k = 40; k < 50; ++k)
    out = tr.update(k * 0.02, castScan(none, pose, 360, 0.25, 8.0), pose);
  EXPECT_TRUE(out.empty());
}

// A mover going to and fro (instant reversal, as the simulator's loop paths do): the
// velocity estimate must follow the reversal within a few scans (the alpha-beta filter
// of the first version still reported the old direction 0.2 s after it, so posture took
// a mover driving at the robot for one driving away) and a new track must have its
// velocity when it is first published.
TEST(OmniFusion, MoverReversalAndNewTrackVelocity) {
  for (const double speed : {0.5, 2.4}) {
    rf::OmniTracker tr;
    const rf::Pose2 pose{0, 0, 0};
    const Vector2d a(1.5, -1.5), e(0, 1);  // along +y, reverses at t = 1 s
    auto at = [&](double t) {
      return t < 1.0 ? Vector2d(a + e * speed * t) : Vector2d(a + e * speed * (2.0 - t));
    };
    std::vector<rf::Track> out;
    for (int k = 0; k < 80; ++k) {
      const double t = k * 0.02;
      World w;
      w.circles = {{at(t), 0.25}};
      out = tr.update(t, castScan(w, pose, 360, 0.25, 8.0, 0.003, k + 1), pose);
      if (k == 2) {  // first published scan (confirm_hits = 3)
        ASSERT_EQ(out.size(), 1u);
        EXPECT_LT((out[0].v - e * speed).norm(), 0.25 * speed + 0.1) << out[0].v.transpose();
      }
      if (k == 45) {  // 40 ms before the reversal
        ASSERT_EQ(out.size(), 1u);
        EXPECT_LT((out[0].v - e * speed).norm(), 0.05 + 0.05 * speed) << out[0].v.transpose();
      }
      if (k == 55) {  // 100 ms after it
        ASSERT_EQ(out.size(), 1u);
        EXPECT_LT((out[0].v + e * speed).norm(), 0.1 + 0.1 * speed)
            << "speed " << speed << ": " << out[0].v.transpose();
        EXPECT_LT((out[0].p - at(t)).norm(), 0.03);
      }
    }
  }
}

TEST(OmniFusion, LineFitCutsAtManoeuvre) {
  std::vector<std::pair<double, Vector2d>> h;
  for (int k = 0; k < 8; ++k) {  // 5 points forward, then 3 back
    const double t = 0.1 * k;
    h.push_back({t, Vector2d(k <= 4 ? t : 0.8 - t, 0.0)});
  }
  Vector2d p, v(0.3, 0.0);
  const int n = rf::lineFitTrack(&h, 0.01, &p, &v, 3);
  EXPECT_LE(n, 4);
  EXPECT_NEAR(v.x(), -1.0, 1e-9);
  EXPECT_NEAR(p.x(), 0.1, 1e-9);
  // A static centre that jumps by 3 cm (a split that changed): no 2-point velocity
  // (1.5 m/s here); the velocity held, the latest centre taken.
  std::vector<std::pair<double, Vector2d>> j;
  for (int k = 0; k < 8; ++k) j.push_back({0.02 * k, Vector2d(k < 7 ? 0.0 : 0.03, 0.0)});
  v.setZero();
  rf::lineFitTrack(&j, 0.01, &p, &v);
  EXPECT_EQ(v.norm(), 0.0);
  EXPECT_NEAR(p.x(), 0.03, 1e-12);
  // A straight run keeps every point.
  std::vector<std::pair<double, Vector2d>> s;
  for (int k = 0; k < 8; ++k) s.push_back({0.1 * k, Vector2d(0.5 * 0.1 * k, 1.0)});
  EXPECT_EQ(rf::lineFitTrack(&s, 0.01, &p, &v, 3), 8);
  EXPECT_NEAR(v.x(), 0.5, 1e-9);
  EXPECT_NEAR(v.y(), 0.0, 1e-9);
}

// The optical profile (60 beams, 3 cm noise): the base of a U trap, five touching
// cylinders (r 0.2 m, 0.45 m apart) seen from 0.7 m, looks straight within the noise and
// was dropped as a wall (the campaign's optical u_trap: robots driving into the base).
// With flat_as_circles every cylinder stays covered by a circle.
TEST(OmniFusion, OpticalRowOfCylindersIsNotAWall) {
  World w;
  for (int j = -2; j <= 2; ++j) w.circles.push_back({Vector2d(0.45 * j, 0.0), 0.2});
  const rf::Pose2 pose{0.1, 0.7, -1.0};
  auto covered = [&](bool flat_as_circles, int* n_cover) {
    rf::OmniConfig cfg;
    cfg.range_sigma = 0.03;
    cfg.fit_rms_max = 0.04;
    cfg.flat_as_circles = flat_as_circles;
    int all = 0;
    *n_cover = 0;
    for (unsigned seed = 1; seed <= 20; ++seed) {
      const auto c = rf::detectCircles(castScan(w, pose, 60, 0.25, 6.0, 0.03, seed), pose, cfg);
      int ok = 0;
      for (const auto& [centre, r] : w.circles) {
        // Near the robot (within 1.2 m: the cylinders that matter now).
        if ((centre - Vector2d(pose.x, pose.y)).norm() > 1.2) {
          ++ok;
          continue;
        }
        bool hit = false;
        for (const auto& d : c) hit = hit || (d.c - centre).norm() < 0.3;
        ok += hit;
      }
      *n_cover += ok;
      all += ok == static_cast<int>(w.circles.size());
    }
    return all;
  };
  int n_with = 0, n_without = 0;
  const int with = covered(true, &n_with), without = covered(false, &n_without);
  EXPECT_GE(with, 19) << "cylinders covered: " << n_with << " of 100";
  std::printf(
      "row of 5 at 0.7 m, 20 noisy optical scans: all near cylinders covered in %d "
      "(flat_as_circles) vs %d (dropped as flat)\n",
      with, without);
}

// A static obstacle whose measured centre jitters and jumps by 3 cm now and then (a
// touching cylinder split differently): published static after v_static_s, never a mover.
TEST(OmniFusion, JumpingStaticCentreIsNotAMover) {
  rf::OmniTracker tr;
  const rf::Pose2 pose{0, 0, 0};
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> U(-0.015, 0.015);
  double v_max_late = 0;
  for (int k = 0; k < 100; ++k) {
    World w;
    const double jump = (k / 7) % 2 ? 0.03 : 0.0;
    w.circles = {{Vector2d(1.5 + jump + U(rng), 0.5 + U(rng)), 0.2}};
    const auto out = tr.update(k * 0.02, castScan(w, pose, 360, 0.25, 8.0, 0.003, k + 1), pose);
    if (k >= 30)
      for (const auto& o : out) v_max_late = std::max(v_max_late, o.v.norm());
  }
  EXPECT_EQ(v_max_late, 0.0);
}

// The assignment of least total distance (Hungarian method) against greedy nearest
// neighbour: greedy takes the closest pair (0, 0) and then has to leave row 1 alone or take
// its far pair; the optimum pairs 0 with 1 and 1 with 0. Forbidden (infinite) pairs and
// pairs dearer than leaving both sides unassigned are never taken.
TEST(OmniFusion, AssignmentOfLeastTotalDistance) {
  const double inf = std::numeric_limits<double>::infinity();
  EXPECT_EQ(rf::assignMinCost({{0.10, 0.12}, {0.11, 0.40}}, 0.5), (std::vector<int>{1, 0}));
  EXPECT_EQ(rf::assignMinCost({{0.10, inf}, {inf, inf}}, 0.5), (std::vector<int>{0, -1}));
  EXPECT_EQ(rf::assignMinCost({{0.3, 2.0}}, 0.5), (std::vector<int>{0}));
  EXPECT_EQ(rf::assignMinCost({{1.2}}, 0.5), (std::vector<int>{-1}));
  EXPECT_EQ(rf::assignMinCost({{0.2, 0.1, 0.3}, {0.1, 0.3, 0.3}, {0.3, 0.3, 0.1}}, 0.5),
            (std::vector<int>{1, 0, 2}));
  EXPECT_TRUE(rf::assignMinCost({}, 0.5).empty());
  EXPECT_EQ(rf::assignMinCost({{}, {}}, 0.5), (std::vector<int>{-1, -1}));
}

namespace {

// Two movers (r 0.25) crossing each other in front of a standing robot, the nearer one
// passing in front of the other (campaign world moving_019, seed 1: 2.05 and 1.35 m/s).
// Per scan after the tracks are confirmed: is each mover covered by a published track
// within 0.2 m whose velocity is within 0.4 m/s of the truth, and does the track that had
// each mover at the start still have it at the end?
struct CrossingScore {
  int scans = 0, covered[2] = {0, 0};
  bool ids_kept = false;
};
CrossingScore crossingMovers(const rf::OmniConfig& cfg) {
  rf::OmniTracker tr(cfg);
  const rf::Pose2 pose{0.5, -1.6, 0.3};
  const Vector2d va(2.05, 0.0), vb(-0.9, 1.05), x(0.5, 0.4);
  auto at = [&](int m, double t) { return Vector2d(x + (m == 0 ? va : vb) * (t - 0.8)); };
  CrossingScore sc;
  int id0[2] = {-1, -1}, id1[2] = {-2, -2};
  for (int k = 0; k < 80; ++k) {
    const double t = k * 0.02;
    World w;
    w.circles = {{at(0, t), 0.25}, {at(1, t), 0.25}};
    const auto out = tr.update(t, castScan(w, pose, 360, 0.25, 6.0, 0.003, k + 1), pose);
    if (k < 5) continue;
    ++sc.scans;
    for (int m = 0; m < 2; ++m) {
      const Vector2d v = m == 0 ? va : vb;
      int id = -1;
      for (const auto& o : out)
        if ((o.p - at(m, t)).norm() < 0.2 && (o.v - v).norm() < 0.4) id = o.id;
      if (id >= 0) ++sc.covered[m];
      if (k == 5) id0[m] = id;
      if (k == 79) id1[m] = id;
    }
  }
  sc.ids_kept = id0[0] >= 0 && id0[1] >= 0 && id0[0] == id1[0] && id0[1] == id1[1];
  return sc;
}

}  // namespace

TEST(OmniFusion, CrossingMoversKeepTheirTracks) {
  rf::OmniConfig now;  // the defaults
  rf::OmniConfig first = now;
  first.assoc_global = false;
  first.hidden_hold_s = 0.0;
  const CrossingScore a = crossingMovers(now), b = crossingMovers(first);
  rf::OmniConfig greedy = now, nohold = now;
  greedy.assoc_global = false;
  nohold.hidden_hold_s = 0.0;
  const CrossingScore g = crossingMovers(greedy), h = crossingMovers(nohold);
  std::printf("  greedy + hold %d / %d ids kept %d; global, no hold %d / %d ids kept %d\n",
              g.covered[0], g.covered[1], g.ids_kept, h.covered[0], h.covered[1], h.ids_kept);
  std::printf(
      "crossing movers, scans covered (of %d): defaults %d / %d ids kept %d; greedy, no hold "
      "%d / %d ids kept %d\n",
      a.scans, a.covered[0], a.covered[1], a.ids_kept, b.covered[0], b.covered[1], b.ids_kept);
  // Measured: defaults 75 / 62 of 75, ids kept; the first version 55 / 56, ids lost (the
  // hidden mover's velocity decayed to "static" behind the other one within 0.2 s).
  EXPECT_TRUE(a.ids_kept);
  EXPECT_GE(a.covered[0], a.scans - 3);
  EXPECT_GT(a.covered[1], b.covered[1]);
}
