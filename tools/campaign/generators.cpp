#include "generators.h"

#include <cmath>
#include <functional>
#include <map>
#include <random>

namespace ms::campaign {
namespace {

using Rng = std::mt19937;

double U(Rng& g, double a, double b) {
  return std::uniform_real_distribution<double>(a, b)(g);
}
int I(Rng& g, int a, int b) {
  return std::uniform_int_distribution<int>(a, b)(g);
}
Vec2 unit(double a) {
  return {std::cos(a), std::sin(a)};
}
Vec2 perp(const Vec2& v) {
  return {-v.y(), v.x()};
}

Obstacle cyl(const std::string& name, const Vec2& p, double r, double h = 0.5) {
  Obstacle o;
  o.name = name;
  o.shape = "cylinder";
  o.x = p.x();
  o.y = p.y();
  o.r = r;
  o.height = h;
  return o;
}

Obstacle box(const std::string& name, const Vec2& p, double yaw, double lx, double ly,
             double h = 0.5) {
  Obstacle o;
  o.name = name;
  o.shape = "box";
  o.x = p.x();
  o.y = p.y();
  o.yaw = yaw;
  o.lx = lx;
  o.ly = ly;
  o.height = h;
  return o;
}

Vec2 inField(Rng& g, const World& w, double margin) {
  return {U(g, w.fx_min + margin, w.fx_max - margin), U(g, w.fy_min + margin, w.fy_max - margin)};
}

// Adds up to n random cylinders (radius r) in a disc, each with every gap to the others
// either closed (<= 0.35 m) or open (>= 0.85 m) — the u_trap / moving gap rule with margin.
void addCluster(Rng& g, World& w, const Vec2& c, double radius, int n, double r,
                const std::string& prefix) {
  std::vector<Obstacle> mine;
  for (int k = 0, tries = 0; k < n && tries < 400; ++tries) {
    Vec2 p;
    if (!mine.empty() && U(g, 0, 1) < 0.5) {  // grow a wall from a random member
      const auto& m = mine[I(g, 0, static_cast<int>(mine.size()) - 1)];
      p = Vec2(m.x, m.y) + unit(U(g, 0, 2 * M_PI)) * (2 * r + U(g, 0.0, 0.3));
    } else {
      p = c + unit(U(g, 0, 2 * M_PI)) * radius * std::sqrt(U(g, 0, 1));
    }
    Obstacle o = cyl(prefix + std::to_string(k), p, r);
    std::vector<const Obstacle*> all;
    for (const auto& m : w.obstacles) all.push_back(&m);
    all.push_back(&o);
    bool ok = true;
    for (std::size_t i = 0; i + 1 < all.size(); ++i) {
      const double gap = (Vec2(all[i]->x, all[i]->y) - p).norm() - all[i]->r - r;
      if (gap < 0 || (gap > 0.35 && gap < 0.85 && !blockedPair(all, i, all.size() - 1))) ok = false;
    }
    if (!ok) continue;
    w.obstacles.push_back(o);
    mine.push_back(o);
    ++k;
  }
}

void genIntercept(Rng& g, World& w) {
  w.duration_s = 20;
  const int variant = w.index % 3;  // 0 random, 1 ball to a wall, 2 bounce back at the robot
  const Vec2 r = inField(g, w, 0.6);
  w.rx = r.x();
  w.ry = r.y();
  w.rtheta = U(g, -M_PI, M_PI);
  const Vec2 b = inField(g, w, 0.5);
  w.bx = b.x();
  w.by = b.y();
  const double speed = U(g, 0.5, 1.0);
  double dir = U(g, -M_PI, M_PI);
  if (variant == 1) {  // toward one wall, within 35 deg of its normal
    const double normals[4] = {0, M_PI / 2, M_PI, -M_PI / 2};
    dir = normals[I(g, 0, 3)] + U(g, -0.6, 0.6);
  } else if (variant == 2) {  // away from the robot, then a post sends it back
    const Vec2 away = (b - r).normalized();
    dir = std::atan2(away.y(), away.x()) + U(g, -0.4, 0.4);
  }
  const Vec2 u = unit(dir);
  w.bvx = speed * u.x();
  w.bvy = speed * u.y();
  const int posts = I(g, 1, 3);
  int k = 0;
  if (variant == 2 || U(g, 0, 1) < 0.5) {  // a post on the ball's way
    const double pr = U(g, 0.15, 0.3);
    const double lat = variant == 2 ? U(g, -0.3, 0.3) * pr : U(g, -1, 1) * (pr + kBallRadius);
    w.obstacles.push_back(
        cyl("post" + std::to_string(k++), b + u * U(g, 1.2, 2.8) + perp(u) * lat, pr));
    w.tags.push_back(variant == 2 ? "bounce_back" : "bounce");
  }
  while (k < posts)
    w.obstacles.push_back(cyl("post" + std::to_string(k++), inField(g, w, 1.1), U(g, 0.15, 0.3)));
  // Does the ball reach a wall before stopping (per-axis deceleration 0.025 m/s^2)?
  const double sx = w.bvx * w.bvx / (2 * 0.025) * (w.bvx > 0 ? 1 : -1);
  const double sy = w.bvy * w.bvy / (2 * 0.025) * (w.bvy > 0 ? 1 : -1);
  if (b.x() + sx > w.fx_max || b.x() + sx < w.fx_min || b.y() + sy > w.fy_max ||
      b.y() + sy < w.fy_min)
    w.tags.push_back("wall_ball");
}

// Dribbling (issue 12, seed 000 Sec. IV): the robot starts in possession (the ball resting
// on its front face, R_f = 0.37 m, any heading), the goal for the ball 3-5 m away; 1-5 posts
// near the ball's straight way, some of them in pairs whose gap passes the robot alone but
// not the robot with the ball (the with-ball radius R_f + robot radius round the ball).
void genDribble(Rng& g, World& w) {
  const double rho = kFrontRf + kOmniRadius;  // with-ball radius
  const Vec2 b = inField(g, w, rho + 0.6);
  w.bx = b.x();
  w.by = b.y();
  w.bvx = w.bvy = 0;
  w.rtheta = U(g, -M_PI, M_PI);
  const Vec2 r = b - kFrontRf * unit(w.rtheta);
  w.rx = r.x();
  w.ry = r.y();
  const Vec2 goal = b + unit(U(g, -M_PI, M_PI)) * U(g, 3.0, 5.0);
  w.gx = goal.x();
  w.gy = goal.y();
  w.duration_s = std::ceil(25.0 + 6.0 * (goal - b).norm());
  const Vec2 d = (goal - b).normalized();
  const int n = I(g, 1, 4);
  for (int k = 0; k < n; ++k) {
    const double pr = U(g, 0.1, 0.25);
    const Vec2 c = b + d * U(g, 1.2, (goal - b).norm() - 1.0) + perp(d) * U(g, -1.2, 1.2);
    w.obstacles.push_back(cyl("post" + std::to_string(k), c, pr));
    if (k + 1 < n && U(g, 0, 1) < 0.5) {  // a pair: the robot passes, robot + ball do not
      const double pr2 = U(g, 0.1, 0.25);
      const double gap = U(g, 2 * kOmniRadius + 0.15, 2 * rho - 0.15);
      const Vec2 c2 = c + unit(U(g, -M_PI, M_PI)) * (pr + gap + pr2);
      w.obstacles.push_back(cyl("post" + std::to_string(++k), c2, pr2));
      w.tags.push_back("narrow_pair");
    }
  }
}

void genUTrap(Rng& g, World& w) {
  w.duration_s = 30;
  const int variant = w.index % 4;  // 0 U, 1 L, 2 line, 3 random cluster
  const double r = 0.2, s = 0.45;   // the shipped U's cylinders and spacing (gap 0.05 m)
  const Vec2 c = inField(g, w, 2.2);
  const Vec2 o = unit(U(g, -M_PI, M_PI)), t = perp(o);
  bool inside = false;
  Vec2 start, goal;
  if (variant == 0) {
    w.tags.push_back("u");
    const int m = I(g, 4, 5), k = I(g, 1, 4);  // base cylinders, arm cylinders per side
    for (int j = 0; j < m; ++j)
      w.obstacles.push_back(cyl("u" + std::to_string(j), c + t * (j - (m - 1) / 2.0) * s, r));
    for (int side : {-1, 1})
      for (int i = 1; i <= k; ++i)
        w.obstacles.push_back(cyl("u" + std::to_string(w.obstacles.size()),
                                  c + t * side * (m - 1) / 2.0 * s + o * i * s, r));
    inside = k >= 2 && U(g, 0, 1) < 0.6;
    start = inside ? c + o * std::max(0.62, 0.5 * k * s) + t * U(g, -0.1, 0.1) : inField(g, w, 0.6);
    goal = c - o * U(g, 1.2, 4.0) + t * U(g, -1.5, 1.5);
  } else if (variant == 1) {
    w.tags.push_back("l");
    const int k1 = I(g, 2, 7), k2 = I(g, 2, 7);
    w.obstacles.push_back(cyl("l0", c, r));
    for (int i = 1; i <= k1; ++i)
      w.obstacles.push_back(cyl("l" + std::to_string(w.obstacles.size()), c + o * i * s, r));
    for (int i = 1; i <= k2; ++i)
      w.obstacles.push_back(cyl("l" + std::to_string(w.obstacles.size()), c + t * i * s, r));
    inside = U(g, 0, 1) < 0.5;
    start = inside ? c + (o + t).normalized() * U(g, 0.75, 1.0) : inField(g, w, 0.6);
    goal = c - (o + t).normalized() * U(g, 1.5, 4.0);
  } else if (variant == 2) {
    w.tags.push_back("line");
    const int n = I(g, 3, 15);
    for (int j = 0; j < n; ++j)
      w.obstacles.push_back(cyl("line" + std::to_string(j), c + t * (j - (n - 1) / 2.0) * s, r));
    start = c + o * U(g, 0.8, 3.0) + t * U(g, -1.5, 1.5);
    goal = c - o * U(g, 0.8, 3.0) + t * U(g, -1.5, 1.5);
  } else {
    w.tags.push_back("cluster");
    const double R = U(g, 1.0, 2.2);
    addCluster(g, w, c, R, I(g, 3, 15), r, "c");
    start = c + o * (R + U(g, 0.5, 1.5));
    goal = c - o * (R + U(g, 0.5, 1.5)) + t * U(g, -1.0, 1.0);
  }
  w.tags.push_back(inside ? "inside" : "outside");
  w.rx = start.x();
  w.ry = start.y();
  w.rtheta = U(g, -M_PI, M_PI);
  w.gx = goal.x();
  w.gy = goal.y();
  w.gtheta = U(g, -M_PI, M_PI);
}

void genMoving(Rng& g, World& w) {
  w.duration_s = 30;
  const Vec2 start = inField(g, w, 0.7), goal = inField(g, w, 0.7);
  w.rx = start.x();
  w.ry = start.y();
  w.rtheta = U(g, -M_PI, M_PI);
  w.gx = goal.x();
  w.gy = goal.y();
  w.gtheta = U(g, -M_PI, M_PI);
  const int nstatic = I(g, 0, 6);
  if (nstatic > 0)
    addCluster(g, w, start + (goal - start) * U(g, 0.3, 0.7), 1.5, nstatic, 0.2, "s");
  const int movers = I(g, 1, 3);
  const bool fast = w.index % 2 == 1;  // odd worlds: one mover faster than the robot's cruise
  if (fast) w.tags.push_back("fast");
  const Vec2 d = goal - start;
  for (int m = 0; m < movers; ++m) {
    const Vec2 x = start + d * U(g, 0.25, 0.75);  // where it crosses the robot's straight way
    const double a = std::atan2(d.y(), d.x()) + M_PI / 2 + U(g, -0.7, 0.7);
    const Vec2 e = unit(a);
    const Vec2 A = x - e * U(g, 1.2, 3.0), B = x + e * U(g, 1.2, 3.0);
    Obstacle o = cyl("mover" + std::to_string(m), A + (B - A) * U(g, 0, 1), 0.25);
    o.path = {Vec2(o.x, o.y), B, A};
    // Cruise of ms-posture: 1.8 m/s (v_max); "fast" movers go 1.9-2.5 m/s.
    o.speed = (fast && m == 0) ? U(g, 1.9, 2.5) : U(g, 0.4, 1.5);
    w.obstacles.push_back(o);
  }
}

void genDiffdrive(Rng& g, World& w) {
  w.fx_min = -5;
  w.fx_max = 5;
  w.fy_min = -4.5;
  w.fy_max = 4.5;
  w.walls = false;
  const Vec2 start = inField(g, w, 1.2), goal = inField(g, w, 1.0);
  w.rx = start.x();
  w.ry = start.y();
  w.rtheta = U(g, -M_PI, M_PI);
  w.gx = goal.x();
  w.gy = goal.y();
  const double dist = (goal - start).norm();
  w.duration_s = std::min(120.0, std::round(3.0 * dist / 0.5 + 20));
  const int n = I(g, 3, 10);
  bool rotated = false;
  for (int k = 0, tries = 0; k < n && tries < 400; ++tries) {
    // Half of them near the straight way, so that they matter.
    const Vec2 p = U(g, 0, 1) < 0.5 ? start + (goal - start) * U(g, 0.15, 0.85) +
                                          perp((goal - start).normalized()) * U(g, -1.2, 1.2)
                                    : inField(g, w, 0.9);
    const bool rot = U(g, 0, 1) < 0.5;
    Obstacle o = box("box" + std::to_string(k), p, rot ? U(g, -M_PI / 2, M_PI / 2) : 0.0,
                     U(g, 0.4, 1.2), U(g, 0.4, 1.2));
    bool ok = surfaceDistance(start, o) >= 2 * kDdRmin + kDdRadius &&
              surfaceDistance(goal, o) >= kDdRmin + kDdRadius + 0.2;
    for (const auto& m : w.obstacles) ok = ok && obstacleGap(o, m) >= kDdDmax + 0.02;
    if (!ok) continue;
    w.obstacles.push_back(o);
    rotated = rotated || rot;
    ++k;
  }
  if (rotated) w.tags.push_back("rotated");
}

void genCart(Rng& g, World& w) {
  w.fx_min = -1.5;
  w.fx_max = 6.5;
  w.fy_min = -3;
  w.fy_max = 3;
  w.walls = false;
  w.duration_s = 45;
  w.tx = 5.0;
  w.ty = U(g, -0.3, 0.3);
  w.tyaw = M_PI + U(g, -0.2, 0.2);
  w.rx = 0;
  w.ry = U(g, -0.4, 0.4);
  const Vec2 tgt(w.tx, w.ty), start(w.rx, w.ry);
  w.rtheta = std::atan2(w.ty - w.ry, w.tx - w.rx) + U(g, -0.2, 0.2);
  const Vec2 fin = tgt + unit(w.tyaw) * 1.0;  // the camera's goal, 1 m in front of the target
  const Vec2 way = (fin - start).normalized(), side = perp(way);
  // A low obstacle (below the camera, seen by the sonars) near the straight way.
  const double lat_ob = U(g, -0.2, 0.2);
  const Vec2 pob = start + (fin - start) * U(g, 0.3, 0.5) + side * lat_ob;
  w.obstacles.push_back(cyl("obs_collision", pob, U(g, 0.15, 0.25), 0.3));
  // A tall occluder.
  const int variant = w.index % 3;
  const Vec2 los = (tgt - start).normalized(), los_side = perp(los);
  Vec2 poc;
  if (variant == 0) {  // near the line of sight: D_occ gets small
    w.tags.push_back("near_los");
    poc = start + (tgt - start) * U(g, 0.45, 0.7) +
          los_side * (I(g, 0, 1) ? 1 : -1) * U(g, 0.38, 0.5);
  } else if (variant == 1) {  // on the side the cart would pass the obstacle geometrically
    w.tags.push_back("hide_side");
    const double pass = lat_ob >= 0 ? -1 : 1;  // pass on the side away from its centre
    poc = pob + way * U(g, 0.6, 1.0) + side * pass * U(g, 0.55, 0.8);
  } else {
    w.tags.push_back("random_occluder");
    poc = start + (tgt - start) * U(g, 0.35, 0.75) +
          los_side * (I(g, 0, 1) ? 1 : -1) * U(g, 0.45, 1.0);
  }
  w.obstacles.push_back(box("obs_occlusion", poc, U(g, -0.5, 0.5), 0.3, 0.3, 0.9));
}

}  // namespace

const std::vector<std::string>& families() {
  static const std::vector<std::string> f = {"intercept", "u_trap", "moving",
                                             "diffdrive", "cart",   "dribble"};
  return f;
}

GenResult generate(const std::string& family, uint32_t seed, int index, Rules rules,
                   Sensing sensing) {
  GenResult res;
  const std::map<std::string, std::function<void(Rng&, World&)>> gens = {
      {"intercept", genIntercept}, {"u_trap", genUTrap}, {"moving", genMoving},
      {"diffdrive", genDiffdrive}, {"cart", genCart},    {"dribble", genDribble}};
  const auto it = gens.find(family);
  if (it == gens.end()) {
    res.error = "unknown family '" + family + "'";
    return res;
  }
  uint32_t fam_hash = 2166136261u;  // FNV-1a: the same on every platform
  for (unsigned char ch : family) fam_hash = (fam_hash ^ ch) * 16777619u;
  std::seed_seq ss{seed, static_cast<uint32_t>(index), fam_hash};
  Rng g(ss);
  std::vector<std::string> last;
  for (res.attempts = 1; res.attempts <= kMaxAttempts; ++res.attempts) {
    World w;
    w.family = family;
    w.index = index;
    w.name = family + "_" + (index < 10 ? "00" : index < 100 ? "0" : "") + std::to_string(index);
    w.seed = seed * 1000u + static_cast<uint32_t>(index) + 1u;
    w.rules = rules;
    w.sensing = sensing;
    it->second(g, w);
    last = validate(w);
    if (last.empty()) {
      res.world = w;
      return res;
    }
  }
  res.attempts = kMaxAttempts;
  res.error = "no valid " + family + " world in " + std::to_string(kMaxAttempts) +
              " draws; last: " + (last.empty() ? "" : last.front());
  return res;
}

}  // namespace ms::campaign
