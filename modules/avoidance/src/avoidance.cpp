// Seed 000 Section V: tangent obstacle avoidance (eqs. 22-26). See ms/avoidance.h.
#include "ms/avoidance/avoidance.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>

#include "ms/geometry.h"

namespace ms::avoid {
namespace {

constexpr double kTol = 1e-9;

Eigen::Vector2d unit(double phi) {
  return {std::cos(phi), std::sin(phi)};
}
double angleOf(const Eigen::Vector2d& v) {
  return std::atan2(v.y(), v.x());
}

Obstacle asStatic(Obstacle o) {
  o.v.setZero();
  return o;
}

// The first obstacle (smallest entry time, then smallest distance) that violates the
// safety condition for velocity vel; -1 when the velocity is safe.
int firstBlocker(const Eigen::Vector2d& p, const Eigen::Vector2d& vel, double dist_goal,
                 const std::vector<Obstacle>& obs, const Config& cfg, Check* out = nullptr) {
  int best = -1;
  Check bc;
  for (std::size_t i = 0; i < obs.size(); ++i) {
    const Check c = checkObstacle(p, vel, dist_goal, obs[i], cfg);
    if (!c.unsafe) continue;
    if (best < 0 || c.entry_s < bc.entry_s - kTol ||
        (std::abs(c.entry_s - bc.entry_s) <= kTol && c.d_obs < bc.d_obs)) {
      best = static_cast<int>(i);
      bc = c;
    }
  }
  if (out) *out = bc;
  return best;
}

// Endpoint P of a direction tangent to obstacle o: the point of the ray closest to the
// obstacle centre (the tangent point when outside, the robot itself when inside).
Eigen::Vector2d endpointOf(const Eigen::Vector2d& p, double phi, const Obstacle& o) {
  const Eigen::Vector2d u = unit(phi);
  return p + std::max(0.0, (o.c - p).dot(u)) * u;
}

}  // namespace

// Eq. 22 (as a distance: the magnitude).
double dMin(double d_obs, double alpha_obs) {
  return d_obs * std::abs(std::sin(alpha_obs));
}

// Eq. 23.
double betaAngle(double d_safe, double d_obs) {
  if (d_safe <= d_obs && d_obs > 0.0) return std::asin(d_safe / d_obs);
  return kPi / 2.0;
}

// Eq. 24: |alpha + gamma| = beta.
std::array<double, 2> detourAngles(double alpha_obs, double beta) {
  return {beta - alpha_obs, -beta - alpha_obs};
}

// Eq. 25.
double endpointCost(double L_i, double L_1, double L_2, double gamma_i, double c1) {
  const double c2 = 1.0 - c1;
  const double lmax = std::max(L_1, L_2);
  const double l = lmax > 0.0 ? L_i / lmax : 0.0;
  return c1 * l + c2 * std::abs(gamma_i) / kPi;
}

// Eq. 26 (derivation): we need V_R u(alpha) - v_o parallel to u(xi) with a positive
// factor. The cross product with u(xi) vanishes when
//   V_R sin(alpha - xi) = v_oy cos(xi) - v_ox sin(xi),
// i.e. alpha = xi + asin(s) or alpha = xi + pi - asin(s), s = (v_oy cos xi - v_ox sin xi)/V_R.
// With cos xi > 0, s = (-tan(xi) v_ox + v_oy) / (V_R sqrt(1 + tan^2 xi)), the seed's form;
// the seed's "+/-" stands for the two branches. A branch is valid when the relative
// velocity points along +u(xi) (V_R cos(alpha - xi) - v_o . u(xi) > 0).
int headingsForRelative(double xi, const Eigen::Vector2d& v_obs, double speed, double out[2]) {
  if (!(speed > 0.0)) return 0;
  const double s = (v_obs.y() * std::cos(xi) - v_obs.x() * std::sin(xi)) / speed;
  if (std::abs(s) > 1.0) return 0;
  const double as = std::asin(s);
  const double cand[2] = {wrapAngle(xi + as), wrapAngle(xi + kPi - as)};
  const Eigen::Vector2d uxi = unit(xi);
  int n = 0;
  for (double a : cand) {
    const double along = speed * std::cos(a - xi) - v_obs.dot(uxi);
    if (along > kTol) {
      if (n == 1 && std::abs(wrapAngle(a - out[0])) < 1e-12) continue;
      out[n++] = a;
    }
  }
  return n;
}

Check checkObstacle(const Eigen::Vector2d& p, const Eigen::Vector2d& vel, double dist_goal,
                    const Obstacle& o, const Config& cfg) {
  Check c;
  const Eigen::Vector2d d = o.c - p;
  const Eigen::Vector2d w = vel - o.v;  // relative velocity (eq. 26 frame)
  c.d_obs = d.norm();
  c.beta = betaAngle(o.d_safe, c.d_obs);
  const double wn = w.norm();
  if (wn < 1e-9 || c.d_obs < 1e-12) {
    c.alpha = 0.0;
    c.d_min = c.d_obs;
    return c;  // no relative motion: nothing to avoid now
  }
  c.alpha = wrapAngle(angleOf(w) - angleOf(d));
  c.d_min = dMin(c.d_obs, c.alpha);
  if (std::abs(c.alpha) >= c.beta - kTol) return c;  // passes at d_min >= d_safe (or recedes)
  double s_in = 0.0;                                 // relative travel to the circle
  if (c.d_obs > o.d_safe)
    s_in = std::max(0.0, c.d_obs * std::cos(c.alpha) -
                             std::sqrt(std::max(0.0, o.d_safe * o.d_safe - c.d_min * c.d_min)));
  c.entry_s = s_in / wn;
  const double speed = vel.norm();
  double t_lim = speed > 1e-9 ? dist_goal / speed : std::numeric_limits<double>::infinity();
  if (o.v.norm() > cfg.moving_speed_min) t_lim = std::min(t_lim, cfg.horizon_s);
  // The seed: the condition matters for obstacles met before the goal is reached.
  c.relevant = c.d_obs <= o.d_safe || c.entry_s < t_lim;
  c.unsafe = c.relevant;
  return c;
}

const char* statusName(Status s) {
  switch (s) {
    case Status::Clear:
      return "clear";
    case Status::Detour:
      return "detour";
    case Status::Unreachable:
      return "unreachable";
  }
  return "?";
}

// The four-step procedure of Section V.A (Fig. 6), all obstacles taken as static.
// gamma is kept unwrapped (relative to phi0) so that |gamma| > pi can be detected.
Result clusterProcedure(const Eigen::Vector2d& p, double phi0, double speed,
                        const Eigen::Vector2d& goal, const std::vector<Obstacle>& obstacles,
                        const Config& cfg, int prefer_side) {
  Result r;
  std::vector<Obstacle> obs;
  obs.reserve(obstacles.size());
  for (const auto& o : obstacles) obs.push_back(asStatic(o));
  const double dist_goal = (goal - p).norm();
  const double sp = speed > 0.0 ? speed : 1.0;
  r.dir = unit(phi0);
  // 1) the obstacle that violates the safety condition for the current velocity.
  Check ck;
  const int k = firstBlocker(p, sp * unit(phi0), dist_goal, obs, cfg, &ck);
  if (k < 0) {
    r.status = Status::Clear;
    r.endpoint = goal;
    return r;
  }
  r.first_id = obs[k].id;
  r.cluster_size = 1;
  // 2) its two detour angles (eq. 24), one positive, one negative, and their endpoints.
  struct Side {
    double gamma;
    Eigen::Vector2d P;
    int idx;
  };
  const auto g = detourAngles(ck.alpha, ck.beta);
  Side side[2] = {{g[0], endpointOf(p, phi0 + g[0], obs[k]), k},
                  {g[1], endpointOf(p, phi0 + g[1], obs[k]), k}};
  const int max_it =
      cfg.max_iterations > 0 ? cfg.max_iterations : 4 * static_cast<int>(obs.size()) + 8;
  for (int it = 0;; ++it) {
    r.iterations = it;
    // 3) the endpoint of minimal cost (eq. 25) ...
    const double L[2] = {(side[0].P - goal).norm(), (side[1].P - goal).norm()};
    double C[2];
    for (int s = 0; s < 2; ++s) {
      C[s] = endpointCost(L[s], L[0], L[1], side[s].gamma, cfg.c1);
      const int sign = s == 0 ? 1 : -1;
      if (prefer_side != 0 && sign != prefer_side) C[s] += cfg.side_hysteresis;
      // Walls: a tangent point the robot cannot stand on is no way around.
      if (cfg.walls && wallGap(side[s].P, cfg) < 0) C[s] += 1.0;
    }
    int best = C[0] <= C[1] ? 0 : 1;
    if (std::abs(C[0] - C[1]) <= 1e-12 && prefer_side < 0) best = 1;
    const Side& b = side[best];
    r.gamma = b.gamma;
    r.cost = C[best];
    r.endpoint = b.P;
    r.tangent_id = obs[b.idx].id;
    r.dir = unit(phi0 + b.gamma);
    //    ... unreachable when it needs a detour beyond pi.
    if (std::abs(b.gamma) > kPi) {
      r.status = Status::Unreachable;
      r.reason = "cluster detour |gamma| > pi";
      return r;
    }
    //    ... re-checked against every obstacle.
    Check cj;
    const int j = firstBlocker(p, sp * unit(phi0 + b.gamma), dist_goal, obs, cfg, &cj);
    if (j < 0) {
      r.status = Status::Detour;
      return r;
    }
    if (it >= max_it) {
      r.status = Status::Unreachable;
      r.reason = "cluster procedure did not converge";
      return r;
    }
    // 4) obstacle j belongs to the cluster: of its two solutions (eq. 24) the valid one
    //    keeps turning the same way (the other would cross the previous obstacle again);
    //    it overwrites the element of Gamma with the same sign.
    const auto gj = detourAngles(cj.alpha, cj.beta);
    side[best].gamma = b.gamma + (best == 0 ? gj[0] : gj[1]);
    side[best].P = endpointOf(p, phi0 + side[best].gamma, obs[j]);
    side[best].idx = j;
    ++r.cluster_size;
  }
}

bool goalEnclosed(const Eigen::Vector2d& p, const Eigen::Vector2d& goal,
                  const std::vector<Obstacle>& obs, std::string* why) {
  const std::size_t n = obs.size();
  for (const auto& o : obs)
    if ((o.c - goal).norm() < o.d_safe) {
      if (why) *why = "goal inside the safety circle of obstacle " + std::to_string(o.id);
      return true;
    }
  // Connected clusters of overlapping configuration-space circles (union-find).
  std::vector<std::size_t> parent(n);
  std::iota(parent.begin(), parent.end(), 0);
  auto find = [&](std::size_t i) {
    while (parent[i] != i) i = parent[i] = parent[parent[i]];
    return i;
  };
  for (std::size_t i = 0; i < n; ++i)
    for (std::size_t j = i + 1; j < n; ++j)
      if ((obs[i].c - obs[j].c).norm() < obs[i].d_safe + obs[j].d_safe) parent[find(i)] = find(j);
  std::vector<std::vector<std::size_t>> groups(n);
  for (std::size_t i = 0; i < n; ++i) groups[find(i)].push_back(i);
  for (const auto& grp : groups) {
    if (grp.size() < 3) continue;
    // Angular interval of each circle seen from the goal; the cluster surrounds the goal
    // when no interval end is left uncovered (then no gap exists on the circle).
    std::vector<std::pair<double, double>> iv;  // centre angle, half width
    for (std::size_t i : grp) {
      const Eigen::Vector2d d = obs[i].c - goal;
      iv.push_back({angleOf(d), std::asin(std::min(1.0, obs[i].d_safe / d.norm()))});
    }
    bool covered = true;
    for (const auto& a : iv) {
      for (double e : {a.first + a.second + 1e-7, a.first - a.second - 1e-7}) {
        bool in = false;
        for (const auto& b : iv)
          if (std::abs(wrapAngle(e - b.first)) < b.second) {
            in = true;
            break;
          }
        if (!in) {
          covered = false;
          break;
        }
      }
      if (!covered) break;
    }
    if (!covered) continue;
    // ... and the robot is outside it: the segment goal -> robot crosses the cluster.
    for (std::size_t i : grp)
      if (pointSegmentDistance(obs[i].c, goal, p) < obs[i].d_safe) {
        if (why)
          *why = "goal enclosed by a cluster of " + std::to_string(grp.size()) + " obstacles";
        return true;
      }
  }
  return false;
}

double wallGap(const Eigen::Vector2d& p, const Config& cfg) {
  if (!cfg.walls) return std::numeric_limits<double>::infinity();
  const double d = std::min(std::min(p.x() - cfg.wall_x_min, cfg.wall_x_max - p.x()),
                            std::min(p.y() - cfg.wall_y_min, cfg.wall_y_max - p.y()));
  return d - cfg.wall_clearance;
}

DynCheck dynCheck(const Eigen::Vector2d& p, const Eigen::Vector2d& v_cand,
                  const Eigen::Vector2d& goal, const std::vector<Obstacle>& obstacles,
                  const Config& cfg, const Dynamics& dyn) {
  DynCheck out;
  const double dist_goal = (goal - p).norm();
  out.clearance = std::numeric_limits<double>::infinity();
  out.t_enter = std::numeric_limits<double>::infinity();
  const double dt = cfg.dyn_step_s;
  const int steps = static_cast<int>(std::ceil(cfg.dyn_horizon_s / dt - 1e-9));
  const Eigen::Vector2d dv = v_cand - dyn.v_now;
  const double t_acc = dyn.a_max > 0 ? dv.norm() / dyn.a_max : 0.0;
  // A candidate toward the goal (within 30 deg) stops there: the robot would not drive
  // through its goal. Others are followed for the whole horizon.
  const bool to_goal = v_cand.norm() > 1e-9 && dist_goal > 1e-6 &&
                       v_cand.normalized().dot((goal - p) / dist_goal) > 0.866;
  Eigen::Vector2d q = p;
  double travelled = 0;
  // Already closer to a wall than wall_clearance: only getting closer counts.
  const double wall_now = std::min(0.0, wallGap(p, cfg));
  auto velAt = [&](double t) -> Eigen::Vector2d {
    if (t <= dyn.delay_s) return dyn.v_now;
    const double tau = t - dyn.delay_s;
    if (tau >= t_acc || t_acc <= 0) return v_cand;
    return dyn.v_now + dv * (tau / t_acc);
  };
  for (int k = 1; k <= steps; ++k) {
    const double t = k * dt;
    const Eigen::Vector2d step = velAt(t - 0.5 * dt) * dt;
    if (!to_goal || travelled + step.norm() <= dist_goal) {
      q += step;
      travelled += step.norm();
    }
    if (cfg.walls) {  // the walls as one more safety boundary
      const double dw = wallGap(q, cfg) - wall_now;
      out.clearance = std::min(out.clearance, dw);
      if (dw < 0 && t < out.t_enter) out.t_enter = t;
    }
    for (const auto& o : obstacles) {
      const bool mover = o.v.norm() > cfg.moving_speed_min;
      const Eigen::Vector2d c_t = mover ? Eigen::Vector2d(o.c + o.v * t) : o.c;
      double d = (c_t - q).norm() - o.d_safe;
      // A receding mover may come back (a to-and-fro path, a player turning): its mirror.
      if (mover && t <= cfg.reversal_s) d = std::min(d, (o.c - o.v * t - q).norm() - o.d_safe);
      out.clearance = std::min(out.clearance, d);
      if (d < 0 && t < out.t_enter) out.t_enter = t;
    }
  }
  return out;
}

namespace {

// Section V.B with the robot's dynamics (see Dynamics): headings x speeds, each checked on
// the predicted path; the safe candidate closest to the desired velocity (and to the
// current one), else the one with the largest predicted clearance.
Result dynamicSearch(const Eigen::Vector2d& p, const Eigen::Vector2d& v_des,
                     const Eigen::Vector2d& goal, const std::vector<Obstacle>& obstacles,
                     const Result& r_static, const Config& cfg, const Dynamics& dyn, int prefer) {
  const double speed = v_des.norm(), dist_goal = (goal - p).norm();
  const double phi0 = angleOf(v_des);
  std::vector<double> heads = {phi0, angleOf(r_static.dir)};
  if (dyn.v_now.norm() > 1e-3) heads.push_back(angleOf(dyn.v_now));
  std::vector<double> speeds = {0.0, speed};
  for (int k = 1; k <= cfg.dyn_speed_levels; ++k)
    speeds.push_back(dyn.v_max * k / cfg.dyn_speed_levels);
  for (const auto& o : obstacles) {
    const Eigen::Vector2d d = o.c - p;
    const double beta = betaAngle(o.d_safe, d.norm());
    for (double sgn : {1.0, -1.0}) {
      const double xi = wrapAngle(angleOf(d) + sgn * (beta + 1e-3));
      heads.push_back(xi);  // static tangent
      for (double sp : {speed, dyn.v_max}) {
        double h[2];
        const int nh = headingsForRelative(xi, o.v, sp, h);  // eq. 26
        for (int i = 0; i < nh; ++i) heads.push_back(h[i]);
      }
    }
  }
  for (int i = 0; i < cfg.heading_samples; ++i)
    heads.push_back(wrapAngle(phi0 + 2.0 * kPi * i / std::max(1, cfg.heading_samples)));
  const double kTolClear = -cfg.dyn_buffer;  // safe: predicted clearance >= the buffer
  bool found = false;
  double best_cost = std::numeric_limits<double>::infinity();
  double best_clear = -std::numeric_limits<double>::infinity(), best_clear_cost = 0;
  Eigen::Vector2d best_v = Eigen::Vector2d::Zero(), fallback_v = Eigen::Vector2d::Zero();
  DynCheck best_dc, fallback_dc;
  for (double sp : speeds) {
    for (double h : heads) {
      const Eigen::Vector2d v = sp * unit(h);
      double cost = (v - v_des).norm() + cfg.dyn_w_now * (v - dyn.v_now).norm();
      if (prefer != 0 && sp > 0 && wrapAngle(h - phi0) * prefer < 0)
        cost += cfg.side_hysteresis * std::max(speed, 0.1);
      if (found && cost >= best_cost) continue;
      const DynCheck dc = dynCheck(p, v, goal, obstacles, cfg, dyn);
      if (dc.clearance >= -kTolClear) {
        found = true;
        best_cost = cost;
        best_v = v;
        best_dc = dc;
      } else if (!found && (dc.clearance > best_clear + 1e-9 ||
                            (dc.clearance > best_clear - 1e-9 && cost < best_clear_cost))) {
        best_clear = dc.clearance;
        best_clear_cost = cost;
        fallback_v = v;
        fallback_dc = dc;
      }
      if (sp == 0.0) break;  // one heading is enough for standing still
    }
  }
  const Eigen::Vector2d v = found ? best_v : fallback_v;
  Result m;
  m.moving = true;
  m.first_id = r_static.first_id;
  m.status = Status::Detour;
  m.speed = v.norm();
  m.dir = m.speed > 1e-9 ? Eigen::Vector2d(v / m.speed) : unit(phi0);
  m.gamma = wrapAngle(angleOf(m.dir) - phi0);
  m.endpoint = p + dist_goal * m.dir;
  m.clearance = found ? best_dc.clearance : fallback_dc.clearance;
  m.reason = found ? "moving (dynamics): closest safe velocity"
                   : "moving (dynamics): no safe velocity, largest clearance";
  return m;
}

}  // namespace

Result plan(const Eigen::Vector2d& p, const Eigen::Vector2d& v_des, const Eigen::Vector2d& goal,
            const std::vector<Obstacle>& all, const Config& cfg, Memory* mem, const Dynamics& dyn) {
  // Movers that can be met within the horizon decide whether the dynamics matter.
  std::vector<Obstacle> near;
  bool movers = false;
  const double reach_v = dyn.v_max + dyn.v_now.norm();
  for (const auto& o : all) {
    const double gap = (o.c - p).norm() - o.d_safe;
    const double vo = o.v.norm();
    if (gap < (reach_v + vo) * cfg.dyn_horizon_s) {
      near.push_back(o);
      movers = movers || vo > cfg.moving_speed_min;
    }
  }
  const int prefer = mem ? mem->side : 0;
  Result r = plan(p, v_des, goal, all, cfg, mem);
  if (!movers) return r;
  if (r.status == Status::Unreachable) {
    // A mover over the goal covers it for a while only: unreachable for the statics?
    std::vector<Obstacle> statics;
    for (const auto& o : all)
      if (o.v.norm() <= cfg.moving_speed_min) statics.push_back(o);
    if (goalEnclosed(p, goal, statics)) return r;
    if (mem) mem->side = prefer;
    r = plan(p, v_des, goal, statics, cfg, mem);
    if (r.status == Status::Unreachable) return r;
  }
  const double speed = v_des.norm();
  // The static result (the tangent of the cluster procedure, or the desired velocity when
  // clear), driven with the dynamics: safe for the movers (and their mirrors) over the
  // horizon? Static obstacles are the cluster procedure's business here.
  if (!r.moving) {
    std::vector<Obstacle> mv;
    for (const auto& o : near)
      if (o.v.norm() > cfg.moving_speed_min) mv.push_back(o);
    const DynCheck dc = dynCheck(p, speed * r.dir, goal, mv, cfg, dyn);
    if (dc.clearance >= 0) {
      r.clearance = dc.clearance;
      return r;
    }
  }
  Result m = dynamicSearch(p, v_des, goal, near, r, cfg, dyn, prefer);
  if (mem) mem->side = m.speed > 1e-9 ? (m.gamma >= 0 ? 1 : -1) : prefer;
  return m;
}

Result plan(const Eigen::Vector2d& p, const Eigen::Vector2d& v_des, const Eigen::Vector2d& goal,
            const std::vector<Obstacle>& all, const Config& cfg, Memory* mem) {
  const double speed = v_des.norm();
  const double dist_goal = (goal - p).norm();
  // Only obstacles that could be met before the goal (static) or within the horizon
  // (moving) can ever violate the safety condition in any direction: keep those.
  std::vector<Obstacle> obstacles;
  obstacles.reserve(all.size());
  for (const auto& o : all) {
    const double gap = (o.c - p).norm() - o.d_safe;
    const double vo = o.v.norm();
    const double reach =
        vo > cfg.moving_speed_min ? (speed + vo) * cfg.horizon_s : dist_goal + 1e-9;
    if (gap < reach) obstacles.push_back(o);
  }
  Result r;
  if (speed < 1e-9) {
    r.status = Status::Clear;
    r.dir = dist_goal > 1e-12 ? Eigen::Vector2d((goal - p) / dist_goal) : Eigen::Vector2d::UnitX();
    r.endpoint = goal;
    if (mem) mem->side = 0;
    return r;
  }
  const double phi0 = angleOf(v_des);
  if (firstBlocker(p, v_des, dist_goal, obstacles, cfg) < 0) {
    r.status = Status::Clear;
    r.dir = v_des / speed;
    r.endpoint = goal;
    if (mem) mem->side = 0;
    return r;
  }
  std::string why;
  if (goalEnclosed(p, goal, all, &why)) {
    r.status = Status::Unreachable;
    r.dir = v_des / speed;
    r.reason = why;
    return r;
  }
  std::vector<Obstacle> statics, moving;
  for (const auto& o : obstacles)
    (o.v.norm() > cfg.moving_speed_min ? moving : statics).push_back(o);
  const int prefer = mem ? mem->side : 0;
  r = clusterProcedure(p, phi0, speed, goal, statics, cfg, prefer);
  bool moving_ok = true;
  for (const auto& o : moving)
    if (checkObstacle(p, speed * r.dir, dist_goal, o, cfg).unsafe) moving_ok = false;
  if (moving_ok) {
    if (mem) mem->side = r.status == Status::Detour ? (r.gamma >= 0 ? 1 : -1) : 0;
    return r;
  }
  // Section V.B: moving obstacles through the relative velocity. Candidate headings are
  // the ones whose relative velocity is tangent to some obstacle (eq. 24 applied to the
  // relative velocity, converted by eq. 26), the static result, the desired heading and
  // uniform samples; the safe candidate of least deviation from phi0 wins.
  Result m;
  m.moving = true;
  m.first_id = r.first_id;
  std::vector<double> cand = {phi0, angleOf(r.dir)};
  for (const auto& o : obstacles) {
    const Eigen::Vector2d d = o.c - p;
    const double phi_o = angleOf(d);
    const double beta = betaAngle(o.d_safe, d.norm());
    for (double sgn : {1.0, -1.0}) {
      const double xi = wrapAngle(phi_o + sgn * (beta + 1e-6));
      double h[2];
      const int nh = headingsForRelative(xi, o.v, speed, h);
      for (int i = 0; i < nh; ++i) cand.push_back(h[i]);
    }
  }
  for (int i = 0; i < cfg.heading_samples; ++i)
    cand.push_back(wrapAngle(phi0 + 2.0 * kPi * i / std::max(1, cfg.heading_samples)));
  // Least deviation first (with the side hysteresis); the first safe one wins.
  std::vector<std::pair<double, double>> order;  // (deviation cost, heading)
  order.reserve(cand.size());
  for (double h : cand) {
    double dev = std::abs(wrapAngle(h - phi0));
    if (prefer != 0 && wrapAngle(h - phi0) * prefer < 0) dev += cfg.side_hysteresis;
    order.push_back({dev, h});
  }
  std::sort(order.begin(), order.end());
  double best_h = phi0, fallback_h = phi0, fallback_score = -1.0;
  bool found = false;
  for (const auto& [dev, h] : order) {
    const Eigen::Vector2d vel = speed * unit(h);
    bool safe = true;
    for (const auto& o : obstacles)
      if (checkObstacle(p, vel, dist_goal, o, cfg).unsafe) {
        safe = false;
        break;
      }
    if (safe) {
      best_h = h;
      found = true;
      break;
    }
  }
  if (!found) {  // no safe heading at this speed: the one whose first violation is latest
    for (const auto& [dev, h] : order) {
      const Eigen::Vector2d vel = speed * unit(h);
      double worst_entry = std::numeric_limits<double>::infinity();
      for (const auto& o : obstacles) {
        const Check c = checkObstacle(p, vel, dist_goal, o, cfg);
        if (c.unsafe) worst_entry = std::min(worst_entry, c.entry_s);
      }
      if (worst_entry > fallback_score) {
        fallback_score = worst_entry;
        fallback_h = h;
      }
    }
  }
  m.gamma = wrapAngle((found ? best_h : fallback_h) - phi0);
  m.dir = unit(phi0 + m.gamma);
  m.endpoint = p + dist_goal * m.dir;
  m.status = Status::Detour;
  m.reason = found ? "moving: least deviation" : "moving: no safe heading, latest entry";
  if (mem) mem->side = m.gamma >= 0 ? 1 : -1;
  return m;
}

}  // namespace ms::avoid
