// ms-posture's control law as a pure class; see ms/posture/controller.h.
#include "ms/posture/controller.h"

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "ms/geometry.h"

namespace ms::posture {
namespace {

Eigen::Vector2d clampNorm(const Eigen::Vector2d& v, double m) {
  const double n = v.norm();
  return n > m && n > 0 ? Eigen::Vector2d(v * (m / n)) : v;
}

std::string fmt(const char* f, double a, double b) {
  char buf[160];
  std::snprintf(buf, sizeof buf, f, a, b);
  return buf;
}

}  // namespace

Controller::Controller(Config c) : cfg_(std::move(c)) {
  if (cfg_.walls) {  // the avoidance keeps the same field boundary
    cfg_.avoid.walls = true;
    cfg_.avoid.wall_x_min = cfg_.field.x_min;
    cfg_.avoid.wall_x_max = cfg_.field.x_max;
    cfg_.avoid.wall_y_min = cfg_.field.y_min;
    cfg_.avoid.wall_y_max = cfg_.field.y_max;
    cfg_.avoid.wall_clearance = cfg_.robot_radius + cfg_.wall_margin;
  }
  tg_ = trackGains(cfg_.track_lambda1, cfg_.track_lambda2, cfg_.T);
  tgt_ = trackGains(cfg_.track_theta_lambda, cfg_.track_theta_lambda, cfg_.T);
}

void Controller::fail(const std::string& reason) {
  mode_ = Mode::Failed;
  fail_reason_ = reason;
  started_ = false;
}

std::string Controller::setTask(const TaskIn& t) {
  task_ = t;
  task_name_ = t.task;
  started_ = false;
  done_ = false;
  settled_ = 0;
  mem_ = avoid::Memory{};
  if (t.task != "stabilize" && t.task != "track") {
    mode_ = Mode::Idle;
    return "";
  }
  auto reject = [&](const std::string& why) {
    fail(t.task + " rejected: " + why);
    return fail_reason_;
  };
  const double r = cfg_.robot_radius;
  auto inField = [&](double x, double y) { return cfg_.field.contains(x, y, r); };
  if (t.has_goal || t.task == "stabilize") {
    if (!t.has_goal) return reject("no goal");
    if (!allFinite({t.goal_x, t.goal_y, t.goal_theta})) return reject("non-finite goal");
    if (!inField(t.goal_x, t.goal_y))
      return reject(
          fmt("goal (%.3f, %.3f) outside the field (less the robot radius)", t.goal_x, t.goal_y));
  }
  for (const auto& kv : t.params)
    if (!std::isfinite(kv.second)) return reject("non-finite parameter " + kv.first);
  {
    // Task parameters of this controller (a misspelt one must not run another experiment).
    static const std::vector<std::string> kStabilize = {"d_safe"};
    static const std::vector<std::string> kTrack = {"d_safe", "traj",  "cx",  "cy",   "radius",
                                                    "period", "phase", "dir", "n_wp", "theta_mode"};
    const auto& known = t.task == "track" ? kTrack : kStabilize;
    for (const auto& kv : t.params) {
      const std::string& k = kv.first;
      if (std::find(known.begin(), known.end(), k) != known.end()) continue;
      // Waypoints of a track task: wp<i>_x, wp<i>_y, wp<i>_t.
      const bool wp = t.task == "track" && k.size() > 4 && k.compare(0, 2, "wp") == 0 &&
                      k.find_first_not_of("0123456789", 2) == k.size() - 2 &&
                      k[k.size() - 2] == '_' &&
                      (k.back() == 'x' || k.back() == 'y' || k.back() == 't') &&
                      std::isdigit(static_cast<unsigned char>(k[2]));
      if (wp) continue;
      std::string list;
      for (const auto& n : known) list += (list.empty() ? "" : ", ") + n;
      if (t.task == "track") list += ", wp<i>_x, wp<i>_y, wp<i>_t";
      return reject("unknown task parameter '" + k + "' (known: " + list + ")");
    }
  }
  d_safe_override_ = t.param("d_safe", -1.0);
  if (t.task == "track") {
    traj_ = Trajectory{};
    const int type = static_cast<int>(t.param("traj", 0));
    if (type < 0 || type > 2)
      return reject("traj must be 0 (circle), 1 (lemniscate) or 2 (waypoints)");
    traj_.type = static_cast<Trajectory::Type>(type);
    traj_.centre = {t.param("cx", t.has_goal ? t.goal_x : 0.0),
                    t.param("cy", t.has_goal ? t.goal_y : 0.0)};
    traj_.radius = t.param("radius", 1.0);
    traj_.period = t.param("period", 10.0);
    traj_.phase = t.param("phase", 0.0);
    traj_.dir = t.param("dir", 1.0) < 0 ? -1.0 : 1.0;
    if (traj_.type == Trajectory::Type::Waypoints) {
      const int n = static_cast<int>(t.param("n_wp", 0));
      for (int i = 0; i < n; ++i) {
        const std::string k = "wp" + std::to_string(i) + "_";
        Waypoint w;
        w.p = {t.param(k + "x", NAN), t.param(k + "y", NAN)};
        w.t = t.param(k + "t", NAN);
        traj_.waypoints.push_back(w);
      }
    }
    theta_mode_ = static_cast<int>(t.param("theta_mode", 0));
    const std::string why = traj_.check();
    if (!why.empty()) return reject(why);
    // The whole reference must stay inside the field.
    const double span =
        traj_.type == Trajectory::Type::Waypoints ? traj_.waypoints.back().t : traj_.period;
    for (int i = 0; i <= 200; ++i) {
      const Eigen::Vector2d q = traj_.at(span * i / 200.0).p;
      if (!inField(q.x(), q.y()))
        return reject(fmt("reference leaves the field at (%.3f, %.3f)", q.x(), q.y()));
    }
    mode_ = Mode::Track;
  } else {
    mode_ = Mode::Stabilize;
  }
  return "";
}

std::vector<avoid::Obstacle> Controller::toAvoid(const std::vector<ObstacleIn>& obs) const {
  std::vector<avoid::Obstacle> out;
  out.reserve(obs.size());
  for (const auto& o : obs) {
    avoid::Obstacle a;
    a.c = {o.x, o.y};
    a.v = {o.vx, o.vy};
    a.id = o.id;
    // Task-specific configuration-space radius (Section V): robot + obstacle + margin, or
    // the task's d_safe.
    a.d_safe = d_safe_override_ > 0 ? d_safe_override_
                                    : avoid::dSafe(cfg_.robot_radius, o.r, cfg_.obstacle_margin);
    out.push_back(a);
  }
  return out;
}

// Acceleration limit, wheel-set scaling, body-frame conversion; remembers what was sent.
Output Controller::finish(const StateIn& s, Eigen::Vector2d u, double omega, Output out) {
  // Acceleration limit on the commanded world velocity (direction of the change kept).
  const Eigen::Vector2d du = clampNorm(u - u_prev_, cfg_.a_max * cfg_.T);
  u = u_prev_ + du;
  omega = std::clamp(omega, -cfg_.omega_max, cfg_.omega_max);
  omega = omega_prev_ +
          std::clamp(omega - omega_prev_, -cfg_.alpha_max * cfg_.T, cfg_.alpha_max * cfg_.T);
  Eigen::Vector2d vb = toBody(u, s.theta, omega, cfg_.T);
  double vx = vb.x(), vy = vb.y();
  const double f = scaleToWheelLimits(cfg_.wheels, &vx, &vy, &omega);
  out.vx = vx;
  out.vy = vy;
  out.omega = omega;
  // What will actually be realized (after scaling) is the memory of the discrete laws.
  u_prev_ = rot2(s.theta + 0.5 * omega * cfg_.T) * Eigen::Vector2d(vx, vy);
  omega_prev_ = omega;
  out.diag.push_back({"wheel_scale", f});
  return out;
}

// Braking-distance guard toward the field boundary (as ms-intercept's toward its walls):
// the speed along a wall's outward normal is limited to sqrt(2 a gap), the gap being what
// is left of the margin after the command lag. A goal (or reference) closer to a wall than
// the margin may be approached: the margin shrinks to the target's own gap.
Eigen::Vector2d Controller::wallGuard(const StateIn& s, Eigen::Vector2d u,
                                      const Eigen::Vector2d& target, Output* out) const {
  if (!cfg_.walls) return u;
  const FieldRect& f = cfg_.field;
  const struct {
    double gap, target_gap;
    Eigen::Vector2d n;
  } walls[4] = {{s.x - f.x_min, target.x() - f.x_min, {-1, 0}},
                {f.x_max - s.x, f.x_max - target.x(), {1, 0}},
                {s.y - f.y_min, target.y() - f.y_min, {0, -1}},
                {f.y_max - s.y, f.y_max - target.y(), {0, 1}}};
  const Eigen::Vector2d v(s.vx, s.vy);
  bool guarded = false;
  for (const auto& w : walls) {
    const double margin =
        std::min(cfg_.wall_margin, std::max(0.0, w.target_gap - cfg_.robot_radius - 0.01));
    const double lag = std::max(0.0, v.dot(w.n)) * cfg_.wall_lag_s;
    const double gap = std::max(0.0, w.gap - cfg_.robot_radius - margin - lag);
    const double closing = u.dot(w.n), allowed = std::sqrt(2.0 * cfg_.wall_decel * gap);
    if (closing > allowed) {
      u -= (closing - allowed) * w.n;
      guarded = true;
    }
  }
  if (guarded) out->info += " (wall guard)";
  return u;
}

double Controller::detourSpeed(double dsafe_min) const {
  return std::sqrt(cfg_.detour_lat_acc * dsafe_min);
}

// The tangent directions of a static obstacle do not depend on the speed, but those of
// a moving one do (eq. 26: the relative velocity must be tangent). The speed is capped
// while detouring, so a direction planned at the nominal speed and then driven slower can
// be unsafe for a mover (measured: the campaign's moving worlds, a robot planned at
// 1.8 m/s and driven at 0.86 m/s into a 0.5 m/s mover). Plan again at the driven speed.
avoid::Result Controller::planAtDetourSpeed(const StateIn& st, const Eigen::Vector2d& v,
                                            const Eigen::Vector2d& goal,
                                            const std::vector<avoid::Obstacle>& obs,
                                            double dsafe_min) {
  const Eigen::Vector2d p(st.x, st.y);
  avoid::Dynamics dyn;
  dyn.v_now = {st.vx, st.vy};
  dyn.a_max = cfg_.a_max;
  dyn.v_max = cfg_.v_max;
  dyn.delay_s = cfg_.avoid_delay_s;
  auto planOnce = [&](const Eigen::Vector2d& vd) {
    return cfg_.avoid_dynamics ? avoid::plan(p, vd, goal, obs, cfg_.avoid, &mem_, dyn)
                               : avoid::plan(p, vd, goal, obs, cfg_.avoid, &mem_);
  };
  const avoid::Memory before = mem_;
  avoid::Result r = planOnce(v);
  if (r.speed >= 0) return r;  // chosen with the dynamics: speed included
  const double sp = detourSpeed(dsafe_min);
  bool moving = false;
  for (const auto& o : obs) moving = moving || o.v.norm() > cfg_.avoid.moving_speed_min;
  if (r.status != avoid::Status::Detour || !moving || v.norm() <= sp) return r;
  mem_ = before;
  const Eigen::Vector2d vs = v * (sp / v.norm());
  avoid::Result rs = planOnce(vs);
  if (rs.status == avoid::Status::Clear) {  // safe at the driven speed as it is
    rs.status = avoid::Status::Detour;
    rs.dir = vs / sp;
    rs.gamma = 0;
  }
  return rs;
}

Output Controller::step(const StateIn& s, const std::vector<ObstacleIn>& obstacles) {
  Output out;
  const Eigen::Vector2d p(s.x, s.y), v_meas(s.vx, s.vy);
  if (mode_ == Mode::Idle || mode_ == Mode::Failed) {
    out.status = mode_ == Mode::Idle ? kIdle : kFailed;
    out.info = mode_ == Mode::Idle ? "idle (task: " + task_name_ + ")" : fail_reason_;
    u_prev_ = v_meas;
    omega_prev_ = s.omega;
    return out;
  }
  if (!started_) {  // first tick of the task: start from the robot's actual motion
    started_ = true;
    t0_ = s.t;
    u_prev_ = v_meas;
    omega_prev_ = s.omega;
    if (mode_ == Mode::Track) {
      rd_prev_ = traj_.at(0.0).v;
      omegard_prev_ = 0.0;
    }
  }
  const auto obs = cfg_.avoidance ? toAvoid(obstacles) : std::vector<avoid::Obstacle>{};
  double dsafe_min = 1e9;
  for (const auto& o : obs) dsafe_min = std::min(dsafe_min, o.d_safe);
  out.status = kActive;
  Eigen::Vector2d u;
  double omega;
  if (mode_ == Mode::Stabilize) {
    const Eigen::Vector2d g(task_.goal_x, task_.goal_y);
    last_ref_ = g;
    const Eigen::Vector2d e = p - g;
    // Eq. 2 (discrete-exact gain): world velocity A (p - p_g), speed-capped.
    Eigen::Vector2d u_nom = clampNorm(-stabGain(cfg_.stab_pole, cfg_.T) * e, cfg_.v_max);
    u = u_nom;
    out.diag.push_back({"side_in", static_cast<double>(mem_.side)});  // detour side memory
    const auto r = planAtDetourSpeed(s, u_nom, g, obs, dsafe_min);
    if (r.status == avoid::Status::Detour) {
      u = (r.speed >= 0 ? r.speed : std::min(u_nom.norm(), detourSpeed(dsafe_min))) * r.dir;
      out.info = "stabilize: detour gamma=" + std::to_string(r.gamma) + " around obstacle " +
                 std::to_string(r.tangent_id) + " (cluster " + std::to_string(r.cluster_size) +
                 (r.moving ? ", moving" : "") +
                 (r.speed >= 0 ? ", speed " + std::to_string(r.speed) + ")" : ")") +
                 (r.moving ? " " + r.reason : "");
    } else if (r.status == avoid::Status::Unreachable) {
      u.setZero();
      out.status = kFailed;
      out.info = "stabilize: goal unreachable: " + r.reason;
    } else {
      out.info = "stabilize";
    }
    out.diag.push_back({"gamma", r.gamma});
    if (r.status == avoid::Status::Detour && !r.moving) {  // the tangent point P (eq. 24)
      out.diag.push_back({"tangent_x", r.endpoint.x()});
      out.diag.push_back({"tangent_y", r.endpoint.y()});
    }
    out.diag.push_back({"avoid_clear", r.clearance});
    out.diag.push_back({"avoid", static_cast<double>(r.status)});
    // First-order orientation law (discrete-exact pole).
    const double eth = wrapAngle(s.theta - task_.goal_theta);
    omega = -stabGain(cfg_.stab_theta_pole, cfg_.T) * eth;
    out.diag.push_back({"err", e.norm()});
    out.diag.push_back({"err_theta", eth});
    // Settled at the goal: DONE (keeps holding the posture).
    const bool in = e.norm() < cfg_.done_tol_m && std::abs(eth) < cfg_.done_tol_rad &&
                    v_meas.norm() < cfg_.done_speed;
    settled_ = in ? settled_ + 1 : 0;
    if (settled_ >= cfg_.done_ticks) done_ = true;
    if (done_ && e.norm() > 3 * cfg_.done_tol_m) done_ = false;
    if (done_ && out.status == kActive) {
      out.status = kDone;
      out.info = "stabilize: settled at the goal";
    }
  } else {
    // Eq. 3 in discrete time (law.h).
    const double tau = s.t - t0_;
    const RefSample r0 = traj_.at(tau), r1 = traj_.at(tau + cfg_.T);
    last_ref_ = r0.p;
    const Eigen::Vector2d rd = (r1.p - r0.p) / cfg_.T;
    const Eigen::Vector2d e = p - r0.p;
    const Eigen::Vector2d d = u_prev_ - rd_prev_;
    u = clampNorm(trackStep(e, d, rd, tg_, cfg_.T), cfg_.v_max);
    rd_prev_ = rd;
    out.info = "track";
    if (!obs.empty() && u.norm() > 1e-6) {
      const Eigen::Vector2d look =
          p + u.normalized() * std::max(e.norm(), u.norm() * cfg_.track_lookahead_s);
      const auto a = planAtDetourSpeed(s, u, look, obs, dsafe_min);
      if (a.status == avoid::Status::Detour) {
        u = (a.speed >= 0 ? a.speed : std::min(u.norm(), detourSpeed(dsafe_min))) * a.dir;
        out.info = "track: detour gamma=" + std::to_string(a.gamma);
      } else if (a.status == avoid::Status::Unreachable) {
        u.setZero();
        out.info = "track: blocked: " + a.reason;
      }
    }
    // Orientation: critically damped second order (same discrete design, z1 = z2).
    const double th0 =
        theta_mode_ == 1 && r0.v.norm() > 1e-6 ? std::atan2(r0.v.y(), r0.v.x()) : task_.goal_theta;
    const double th1 =
        theta_mode_ == 1 && r1.v.norm() > 1e-6 ? std::atan2(r1.v.y(), r1.v.x()) : task_.goal_theta;
    const double omegard = wrapAngle(th1 - th0) / cfg_.T;
    const double eth = wrapAngle(s.theta - th0);
    omega = trackStep1(eth, omega_prev_ - omegard_prev_, omegard, tgt_, cfg_.T);
    omegard_prev_ = omegard;
    out.diag.push_back({"err", e.norm()});
    out.diag.push_back({"err_theta", eth});
    if (traj_.type == Trajectory::Type::Waypoints && tau > traj_.waypoints.back().t &&
        e.norm() < cfg_.done_tol_m) {
      out.status = kDone;
      out.info = "track: reached the last waypoint";
    }
  }
  out.diag.push_back({"ref_x", last_ref_.x()});
  out.diag.push_back({"ref_y", last_ref_.y()});
  u = wallGuard(s, u, last_ref_, &out);
  return finish(s, u, omega, out);
}

}  // namespace ms::posture
