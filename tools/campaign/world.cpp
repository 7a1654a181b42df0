#include "world.h"

#include <algorithm>
#include <cmath>
#include <iomanip>
#include <sstream>

#include "metrics.h"  // ms::tools::shortestPath (the scenario runner's visibility graph)

namespace ms::campaign {
namespace {

std::vector<Vec2> boxCorners(const Obstacle& o) {
  const double c = std::cos(o.yaw), s = std::sin(o.yaw);
  std::vector<Vec2> v;
  for (const auto& [u, w] : {std::pair{1., 1.}, {-1., 1.}, {-1., -1.}, {1., -1.}}) {
    const double px = u * o.lx / 2, py = w * o.ly / 2;
    v.emplace_back(o.x + c * px - s * py, o.y + s * px + c * py);
  }
  return v;  // CCW
}

double pointSegment(const Vec2& p, const Vec2& a, const Vec2& b) {
  const Vec2 d = b - a;
  const double l2 = d.squaredNorm();
  const double t = l2 > 0 ? std::clamp((p - a).dot(d) / l2, 0.0, 1.0) : 0.0;
  return (p - (a + t * d)).norm();
}

bool segmentsCross(const Vec2& a, const Vec2& b, const Vec2& c, const Vec2& d) {
  auto cross = [](const Vec2& u, const Vec2& v) { return u.x() * v.y() - u.y() * v.x(); };
  const double d1 = cross(b - a, c - a), d2 = cross(b - a, d - a);
  const double d3 = cross(d - c, a - c), d4 = cross(d - c, b - c);
  return ((d1 > 0) != (d2 > 0)) && ((d3 > 0) != (d4 > 0));
}

double segmentSegment(const Vec2& a, const Vec2& b, const Vec2& c, const Vec2& d) {
  if (segmentsCross(a, b, c, d)) return 0;
  return std::min(
      {pointSegment(a, c, d), pointSegment(b, c, d), pointSegment(c, a, b), pointSegment(d, a, b)});
}

ms::tools::Shape2 shape2(const Obstacle& o) {
  ms::tools::Shape2 s;
  s.c = {o.x, o.y};
  s.yaw = o.yaw;
  if (o.shape == "box") {
    s.lx = o.lx;
    s.ly = o.ly;
  } else {
    s.r = o.r;
  }
  return s;
}

// Distance from p to the field walls (positive inside the field).
double wallDistance(const Vec2& p, const World& w) {
  return std::min({p.x() - w.fx_min, w.fx_max - p.x(), p.y() - w.fy_min, w.fy_max - p.y()});
}

// Smallest distance of an obstacle's outline to the walls (negative: sticks out).
double obstacleWallDistance(const Obstacle& o, const World& w) {
  if (o.shape == "box") {
    double m = 1e9;
    for (const Vec2& c : boxCorners(o)) m = std::min(m, wallDistance(c, w));
    return m;
  }
  return wallDistance({o.x, o.y}, w) - o.r;
}

double halfLineDistance(const Vec2& p, const Vec2& a, const Vec2& dir) {
  const double t = std::max(0.0, (p - a).dot(dir));
  return (p - (a + t * dir)).norm();
}

std::string num(double v) {
  std::ostringstream s;
  s << std::setprecision(6) << (std::abs(v) < 1e-12 ? 0.0 : v);
  return s.str();
}

}  // namespace

bool blockedPair(const std::vector<const Obstacle*>& obs, std::size_t i, std::size_t j) {
  const Vec2 a(obs[i]->x, obs[i]->y), b(obs[j]->x, obs[j]->y);
  for (std::size_t k = 0; k < obs.size(); ++k)
    if (k != i && k != j && segmentDistance(a, b, *obs[k]) < kOmniRadius) return true;
  return false;
}

const char* rulesName(Rules r) {
  return r == Rules::Paper ? "paper" : "project";
}
const char* sensingName(Sensing s) {
  return s == Sensing::Optical ? "optical" : "ideal";
}

double surfaceDistance(const Vec2& p, const Obstacle& o) {
  if (o.shape == "box") {
    const double c = std::cos(o.yaw), s = std::sin(o.yaw);
    const Vec2 d = p - Vec2(o.x, o.y);
    const double lx = c * d.x() + s * d.y(), ly = -s * d.x() + c * d.y();
    const double qx = std::abs(lx) - o.lx / 2, qy = std::abs(ly) - o.ly / 2;
    const double out = std::hypot(std::max(qx, 0.0), std::max(qy, 0.0));
    return out > 0 ? out : std::max(qx, qy);
  }
  return (p - Vec2(o.x, o.y)).norm() - o.r;
}

double segmentDistance(const Vec2& a, const Vec2& b, const Obstacle& o) {
  if (o.shape == "box") {
    const auto v = boxCorners(o);
    if (surfaceDistance(a, o) <= 0 || surfaceDistance(b, o) <= 0) return 0;
    double m = 1e9;
    for (int i = 0; i < 4; ++i) m = std::min(m, segmentSegment(a, b, v[i], v[(i + 1) % 4]));
    return m;
  }
  return pointSegment({o.x, o.y}, a, b) - o.r;
}

double obstacleGap(const Obstacle& a, const Obstacle& b) {
  if (a.shape != "box" && b.shape != "box")
    return std::max(0.0, (Vec2(a.x, a.y) - Vec2(b.x, b.y)).norm() - a.r - b.r);
  if (a.shape != "box") return std::max(0.0, surfaceDistance({a.x, a.y}, b) - a.r);
  if (b.shape != "box") return std::max(0.0, surfaceDistance({b.x, b.y}, a) - b.r);
  const auto va = boxCorners(a), vb = boxCorners(b);
  double m = 1e9;
  for (int i = 0; i < 4; ++i)
    for (int j = 0; j < 4; ++j)
      m = std::min(m, segmentSegment(va[i], va[(i + 1) % 4], vb[j], vb[(j + 1) % 4]));
  // One inside the other (no edge crossing): a corner is inside.
  if (surfaceDistance(va[0], b) <= 0 || surfaceDistance(vb[0], a) <= 0) return 0;
  return m;
}

std::vector<std::string> validate(const World& w) {
  std::vector<std::string> bad;
  auto fail = [&](const std::string& s) { bad.push_back(s); };
  const Vec2 start(w.rx, w.ry), goal(w.gx, w.gy);
  const bool omni = w.family == "intercept" || w.family == "u_trap" || w.family == "moving" ||
                    w.family == "dribble";
  const double radius = omni ? kOmniRadius : (w.family == "diffdrive" ? kDdRadius : kCartRadius);

  std::vector<const Obstacle*> statics, movers;
  for (const auto& o : w.obstacles) (o.moving() ? movers : statics).push_back(&o);

  // Field: the robot, its goal and every obstacle inside, away from the walls.
  if (wallDistance(start, w) < radius + 0.3) fail("robot start within 0.3 m of the field edge");
  for (const auto* o : statics) {
    if (obstacleWallDistance(*o, w) < (omni ? 0.8 : 0.0))
      fail("obstacle " + o->name +
           " outside the field or closer than the robot can pass to a wall");
    if (o->shape == "box" ? (o->lx <= 0 || o->ly <= 0) : o->r <= 0)
      fail("obstacle " + o->name + " has no size");
  }

  // Start clearance per family (so the robot can move at all).
  const double start_clear = w.family == "diffdrive"   ? 2 * kDdRmin + kDdRadius
                             : w.family == "cart"      ? radius + 0.3
                             : w.family == "intercept" ? radius + 0.5
                                                       : radius + 0.15;
  for (const auto* o : statics)
    if (surfaceDistance(start, *o) < start_clear)
      fail("robot start closer than " + num(start_clear) + " m to " + o->name);
  for (const auto* o : movers)
    for (std::size_t i = 0; i + 1 < o->path.size() + 1; ++i) {
      const Vec2 a = o->path[i], b = o->path[(i + 1) % o->path.size()];
      if (pointSegment(start, a, b) < radius + o->r + 0.5)
        fail("mover " + o->name + " passes within 0.5 m of the robot start");
      if (pointSegment(goal, a, b) < radius + o->r + 0.5)
        fail("mover " + o->name + " passes within 0.5 m of the goal");
      if (std::min(wallDistance(a, w), wallDistance(b, w)) < o->r + 0.1)
        fail("mover " + o->name + " path leaves the field");
      for (const auto* s : statics)
        if (segmentDistance(a, b, *s) < o->r + 0.1)
          fail("mover " + o->name + " path runs through " + s->name);
    }

  if (w.family == "intercept") {
    const Vec2 ball(w.bx, w.by), v(w.bvx, w.bvy);
    const double speed = v.norm();
    if ((ball - start).norm() < 3.0) fail("robot-ball distance at start < 3 m");
    if (speed < 0.3 || speed > 1.2) fail("ball speed outside [0.3, 1.2] m/s");
    if (speed > 0 && halfLineDistance(start, ball, v / speed) < 1.0)
      fail("the ball's initial line passes within 1 m of the robot");
    if (wallDistance(ball, w) < kBallRadius + 0.3) fail("ball start within 0.3 m of a wall");
    if (statics.empty() || statics.size() > 3) fail("intercept needs 1-3 posts");
    for (const auto* o : statics)
      if (surfaceDistance(ball, *o) < kBallRadius + 0.1)
        fail("ball start closer than 0.1 m to " + o->name);
    for (std::size_t i = 0; i < statics.size(); ++i)
      for (std::size_t j = i + 1; j < statics.size(); ++j)
        if (obstacleGap(*statics[i], *statics[j]) < 2 * kOmniRadius + 0.2)
          fail("posts " + statics[i]->name + " and " + statics[j]->name + " closer than 0.7 m");
  }

  if (w.family == "dribble") {
    // Issue 12: everything the robot may do round the ball stays clear: the with-ball
    // circle (R_f + robot radius round the ball centre) at the start and at the goal.
    const double rho = kFrontRf + kOmniRadius;
    const Vec2 ball(w.bx, w.by);
    if (statics.size() > 5) fail("dribble has at most 5 posts");
    if (wallDistance(ball, w) < rho + 0.3) fail("ball start within rho + 0.3 m of a wall");
    if (wallDistance(goal, w) < rho + 0.3) fail("goal within rho + 0.3 m of a wall");
    if ((goal - ball).norm() < 3.0) fail("ball-goal distance < 3 m");
    for (const auto* o : statics) {
      if (surfaceDistance(ball, *o) < rho + 0.3)
        fail("ball start within rho + 0.3 m of " + o->name);
      if (surfaceDistance(goal, *o) < rho + 0.2) fail("goal within rho + 0.2 m of " + o->name);
    }
    for (std::size_t i = 0; i < statics.size(); ++i)
      for (std::size_t j = i + 1; j < statics.size(); ++j) {
        const double gp = obstacleGap(*statics[i], *statics[j]);
        // A gap is for the robot alone (>= its diameter + 0.15, < the with-ball diameter -
        // 0.1) or clearly open for robot and ball (>= 2 rho + 0.3): never in between.
        if (gp < 2 * kOmniRadius + 0.15 || (gp > 2 * rho - 0.1 && gp < 2 * rho + 0.3))
          fail("gap " + num(gp) + " m between " + statics[i]->name + " and " + statics[j]->name +
               " is neither a robot-only gap nor open with the ball");
      }
    std::vector<ms::tools::Shape2> shapes;
    for (const auto* o : statics) shapes.push_back(shape2(*o));
    if (!ms::tools::shortestPath(ball, goal, shapes, rho + 0.05))
      fail("goal unreachable with the ball around the posts");
  }

  if (w.family == "u_trap" || w.family == "moving") {
    if (w.family == "u_trap" && (statics.size() < 3 || statics.size() > 15))
      fail("u_trap needs 3-15 cylinders");
    if (w.family == "moving" && (movers.empty() || movers.size() > 3))
      fail("moving needs 1-3 movers");
    // A gap is either closed (the robot's diameter does not fit: <= 0.4 m) or clearly
    // open (>= 0.8 m): never ambiguous.
    // Pairs with a third cylinder across the way between them are no gap.
    for (std::size_t i = 0; i < statics.size(); ++i)
      for (std::size_t j = i + 1; j < statics.size(); ++j) {
        const double g = obstacleGap(*statics[i], *statics[j]);
        if (g > 0.4 && g < 0.8 && !blockedPair(statics, i, j))
          fail("gap " + num(g) + " m between " + statics[i]->name + " and " + statics[j]->name +
               " is neither closed (<= 0.4) nor open (>= 0.8)");
      }
    if (wallDistance(goal, w) < radius + 0.3) fail("goal within 0.3 m of the field edge");
    for (const auto* o : statics)
      if (surfaceDistance(goal, *o) < radius + 0.15) fail("goal closer than 0.15 m to " + o->name);
    if ((goal - start).norm() < 3.0) fail("start-goal distance < 3 m");
  }

  if (w.family == "diffdrive") {
    if (statics.size() < 3 || statics.size() > 10) fail("diffdrive needs 3-10 rectangles");
    for (std::size_t i = 0; i < statics.size(); ++i)
      for (std::size_t j = i + 1; j < statics.size(); ++j)
        if (obstacleGap(*statics[i], *statics[j]) < kDdDmax)
          fail("A6: gap between " + statics[i]->name + " and " + statics[j]->name + " below d_max");
    for (const auto* o : statics)
      if (surfaceDistance(goal, *o) < kDdRmin + kDdRadius + 0.2)
        fail("goal closer than r_min + 0.35 m to " + o->name);
    if ((goal - start).norm() < 4.0) fail("start-goal distance < 4 m");
    if (wallDistance(goal, w) < 1.0) fail("goal within 1 m of the field edge");
  }

  if (w.family == "cart") {
    // The target must be visible at the start, and stay visible at the final pose.
    const Vec2 tgt(w.tx, w.ty), n(std::cos(w.tyaw), std::sin(w.tyaw));
    const Vec2 cam = start + 0.1 * Vec2(std::cos(w.rtheta), std::sin(w.rtheta));
    const Vec2 fin = tgt + 1.0 * n;  // the camera 1 m in front of the target
    const double bearing = std::atan2((tgt - cam).y(), (tgt - cam).x()) - w.rtheta;
    if (std::abs(std::remainder(bearing, 2 * M_PI)) > 0.35)
      fail("target not in the camera's view at the start");
    for (const auto* o : statics) {
      if (o->height > 0.5 && segmentDistance(cam, tgt, *o) < 0.15)
        fail("occluder " + o->name + " hides the target at the start");
      if (segmentDistance(fin, tgt, *o) < 0.35) fail(o->name + " on the final line of sight");
      if (surfaceDistance(fin, *o) < kCartRadius + 0.5)
        fail(o->name + " within 0.5 m of the final pose");
    }
    for (std::size_t i = 0; i < statics.size(); ++i)
      for (std::size_t j = i + 1; j < statics.size(); ++j)
        if (obstacleGap(*statics[i], *statics[j]) < 2 * kCartRadius + 0.2)
          fail("gap between " + statics[i]->name + " and " + statics[j]->name + " < 0.6 m");
  }

  // Reachability of the goal (not for intercept: the ball moves; nor cart: camera task).
  if (w.family == "u_trap" || w.family == "moving" || w.family == "diffdrive") {
    std::vector<ms::tools::Shape2> shapes;
    for (const auto* o : statics) shapes.push_back(shape2(*o));
    if (!ms::tools::shortestPath(start, goal, shapes, radius + 0.03))
      fail("goal unreachable around the static obstacles");
  }
  return bad;
}

std::string toYaml(const World& w, const std::string& source_dir) {
  std::ostringstream y;
  const bool omni = w.family == "intercept" || w.family == "u_trap" || w.family == "moving" ||
                    w.family == "dribble";
  y << "# Generated by ms-campaign: family " << w.family << ", world " << w.index << ", rules "
    << rulesName(w.rules) << ", sensing " << sensingName(w.sensing) << ".\n";
  if (!w.tags.empty()) {
    y << "# tags:";
    for (const auto& t : w.tags) y << " " << t;
    y << "\n";
  }
  y << "name: " << w.name << "\n";
  y << "description: ms-campaign " << w.family << " world " << w.index << "\n";
  y << "duration_s: " << num(w.duration_s) << "\n";
  y << "seed: " << w.seed << "\n";
  y << "physics_hz: 1000\n";
  y << "field: {x_min: " << num(w.fx_min) << ", x_max: " << num(w.fx_max)
    << ", y_min: " << num(w.fy_min) << ", y_max: " << num(w.fy_max)
    << ", walls: " << (w.walls ? "true" : "false") << "}\n";
  y << "robots:\n";
  const std::string pose = "[" + num(w.rx) + ", " + num(w.ry) + ", " + num(w.rtheta) + "]";
  const std::string goal = "[" + num(w.gx) + ", " + num(w.gy) + ", " + num(w.gtheta) + "]";
  const std::string rules_dir = source_dir + "/tools/campaign/rules";
  const bool paper = w.rules == Rules::Paper;
  if (omni) {
    const std::string scan = w.sensing == Sensing::Optical
                                 ? "{n: 60, max_range: 6.0, noise: 0.03, dropout: 0.05}"
                                 : "{n: 360, max_range: 6.0, noise: 0.003}";
    y << "  - name: omni1\n    model: omni3\n    pose: " << pose << "\n";
    y << "    control_period_s: 0.02\n    params: {v_max: 2.0, accel_max: 2.5}\n";
    y << "    sensors:\n";
    if (w.family == "intercept") y << "      ball: {noise: 0.01}\n";
    if (w.family == "dribble") y << "      ball: {noise: 0.002}\n";
    y << "      scan: " << scan << "\n";
    y << "      state: {noise_xy: 0.002, noise_theta: 0.002, noise_v: 0.01, noise_omega: 0.01}\n";
    y << "    stack: robots/omni3/stack.yaml\n";
    // Seed 000's rules (posture_paper.yaml, intercept_paper.yaml); the optical profile's
    // fusion parameters (the perception configured for its sensor).
    std::string sp;
    if (paper)
      sp += "posture_params: " + rules_dir + "/posture_paper.yaml, intercept_params: " + rules_dir +
            "/intercept_paper.yaml";
    if (w.sensing == Sensing::Optical)
      sp += std::string(sp.empty() ? "" : ", ") + "fusion_params: " + source_dir +
            "/robots/omni3/params/range_fusion_optical.yaml";
    if (!sp.empty()) y << "    stack_params: {" << sp << "}\n";
    if (w.family == "intercept")
      y << "    task: {task: intercept, params: {pure_tracking: 0}}\n";
    else if (w.family == "dribble")
      y << "    task: {task: dribble, goal: " << goal << "}\n";
    else
      y << "    task: {task: stabilize, goal: " << goal << "}\n";
  } else if (w.family == "diffdrive") {
    y << "  - name: dd1\n    model: diffdrive\n    pose: " << pose << "\n";
    y << "    control_period_s: 0.02\n";
    y << "    params: {v_max: 0.5, r_min: 0.5, radius: 0.15, omega_max: 3.0}\n";
    y << "    sensors:\n      ranges3: {psi: 1.0471975512, max_range: 0.7, origin_radius: 0.15}\n";
    y << "    stack: robots/diffdrive/stack.yaml\n";
    if (paper) y << "    stack_params: {nav_params: " << rules_dir << "/adaptive_nav_paper.yaml}\n";
    y << "    task: {task: navigate, goal: " << goal << ", params: {v: 0.5, r_min: 0.5}}\n";
  } else {  // cart
    y << "  - name: cart1\n    model: cart_pan\n    pose: " << pose << "\n";
    y << "    control_period_s: 0.15\n";
    y << "    params: {radius: 0.2, v_max: 0.6, v_min: -0.6, omega_max: 1.5, pan_rate_max: 1.5,\n"
      << "             Dx: 0.1, a: 0.0, b: 0.0, camera_height: 0.5}\n";
    y << "    sensors:\n";
    y << "      sonar: {cone_half_angle: 0.1309, rays_per_cone: 7, max_range: 3.0, noise: 0.005}\n";
    y << "      camera: {width: 640, height: 480, fx: 500, fy: 500}\n";
    y << "    stack: robots/cart_pan/stack.yaml\n";
    if (paper) y << "    stack_params: {o2a_params: " << rules_dir << "/o2a_paper.yaml}\n";
    y << "    task: {task: visual_servo}\n";
  }
  if (w.family == "intercept" || w.family == "dribble")
    y << "ball: {position: [" << num(w.bx) << ", " << num(w.by) << "], velocity: [" << num(w.bvx)
      << ", " << num(w.bvy) << "], decel_per_axis: 0.025}\n";
  y << "obstacles:\n";
  if (w.obstacles.empty()) y << "  []\n";
  for (const auto& o : w.obstacles) {
    y << "  - {name: " << o.name << ", shape: " << o.shape << ", ";
    if (o.shape == "box")
      y << "pose: [" << num(o.x) << ", " << num(o.y) << ", " << num(o.yaw) << "], size: ["
        << num(o.lx) << ", " << num(o.ly) << ", " << num(o.height) << "]";
    else
      y << "pose: [" << num(o.x) << ", " << num(o.y) << "], size: [" << num(o.r) << ", "
        << num(o.height) << "]";
    if (o.moving()) {
      y << ",\n     path: {type: loop, points: [";
      for (std::size_t i = 0; i < o.path.size(); ++i)
        y << (i ? ", " : "") << "[" << num(o.path[i].x()) << ", " << num(o.path[i].y()) << "]";
      y << "], speed: " << num(o.speed) << "}";
    }
    y << "}\n";
  }
  if (w.family == "cart") {
    y << "targets:\n  - {pose: [" << num(w.tx) << ", " << num(w.ty) << ", 0.5, " << num(w.tyaw)
      << "], square: 0.2, dot_radius: 0.02}\n";
    y << "end: {type: duration}\nmetrics: {safety_radius_m: 0.2}\n";
    y << "expect:\n  collisions: {max: 0}\n  target_visible_fraction: {min: 1.0}\n";
  } else if (w.family == "dribble") {
    y << "end: {type: duration}\n";
    y << "expect:\n  collisions: {max: 0}\n  ball_lost: {max: 0}\n"
      << "  possession_fraction: {min: 0.95}\n  ball_final_error_m: {max: 0.05}\n"
      << "  narrow_gap_crossings: {max: 0}\n";
  } else if (w.family == "intercept") {
    y << "end: {type: ball_held, robot: omni1}\n";  // issue 12: held at the front, at rest
    y << "expect:\n  outcome: {equals: success}\n  collisions: {max: 0}\n";
  } else if (w.family == "diffdrive") {
    y << "end: {type: at_goal, robot: dd1, tol_m: 0.1, settle_s: 1.5}\n";
    y << "metrics: {safety_radius_m: 0.15}\n";
    y << "expect:\n  outcome: {equals: success}\n  collisions: {max: 0}\n";
  } else {
    y << "end: {type: at_goal, robot: omni1, tol_m: 0.05, settle_s: 0.5}\n";
    y << "metrics: {safety_radius_m: 0.25}\n";
    y << "expect:\n  outcome: {equals: success}\n  collisions: {max: 0}\n";
  }
  return y.str();
}

}  // namespace ms::campaign
