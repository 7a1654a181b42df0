// ms-dribble's control law as a pure class; see ms/dribble/controller.h.
#include "ms/dribble/controller.h"

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "ms/geometry.h"

namespace ms::dribble {
namespace {

template <class... A>
std::string fmt(const char* f, A... a) {
  char buf[240];
  std::snprintf(buf, sizeof buf, f, a...);
  return buf;
}

}  // namespace

Config Config::fromParams(const Params& p) {
  Config c;
  if (p.isNull()) return c;
  p.requireOnly({"T",
                 "ball_mass",
                 "ball_radius",
                 "robot_radius",
                 "R_f",
                 "kp",
                 "v_ball_max",
                 "brake_decel",
                 "coast_speed",
                 "force_min",
                 "T_f",
                 "align_w",
                 "theta_rate_max",
                 "recover_r_w",
                 "recover_th_w",
                 "recover_r_clip",
                 "recover_th_clip",
                 "lim",
                 "avoidance",
                 "obstacle_margin",
                 "detour_lat_acc",
                 "avoid",
                 "possess_dist_tol",
                 "possess_angle_tol",
                 "lost_dist",
                 "lost_angle",
                 "lost_fail_s",
                 "done_tol_m",
                 "done_speed",
                 "done_ticks",
                 "field",
                 "obstacles_input"});
  auto num = [&](const char* k, double* v) { *v = p.get<double>(k, *v); };
  num("T", &c.T);
  num("ball_mass", &c.ball_mass);
  num("ball_radius", &c.ball_radius);
  num("robot_radius", &c.robot_radius);
  num("R_f", &c.R_f);
  num("kp", &c.kp);
  num("v_ball_max", &c.v_ball_max);
  num("brake_decel", &c.brake_decel);
  num("coast_speed", &c.coast_speed);
  num("force_min", &c.force_min);
  num("T_f", &c.T_f);
  num("align_w", &c.align_w);
  num("theta_rate_max", &c.theta_rate_max);
  num("recover_r_w", &c.recover_r_w);
  num("recover_th_w", &c.recover_th_w);
  num("recover_r_clip", &c.recover_r_clip);
  num("recover_th_clip", &c.recover_th_clip);
  num("obstacle_margin", &c.obstacle_margin);
  num("detour_lat_acc", &c.detour_lat_acc);
  num("possess_dist_tol", &c.possess_dist_tol);
  num("possess_angle_tol", &c.possess_angle_tol);
  num("lost_dist", &c.lost_dist);
  num("lost_angle", &c.lost_angle);
  num("lost_fail_s", &c.lost_fail_s);
  num("done_tol_m", &c.done_tol_m);
  num("done_speed", &c.done_speed);
  c.done_ticks = p.get<int>("done_ticks", c.done_ticks);
  c.avoidance = p.get<bool>("avoidance", c.avoidance);
  if (p.has("lim")) {
    const Params l = p["lim"];
    l.requireOnly({"a_max", "alpha_max", "wheels"});
    c.lim.a_max = l.get<double>("a_max", c.lim.a_max);
    c.lim.alpha_max = l.get<double>("alpha_max", c.lim.alpha_max);
    if (l.has("wheels")) {
      const Params w = l["wheels"];
      w.requireOnly({"wheel_radius", "wheel_base", "angles_deg", "wheel_speed_max"});
      auto& g = c.lim.wheels;
      g.wheel_radius = w.get<double>("wheel_radius", g.wheel_radius);
      g.wheel_base = w.get<double>("wheel_base", g.wheel_base);
      g.wheel_speed_max = w.get<double>("wheel_speed_max", g.wheel_speed_max);
      if (w.has("angles_deg")) {
        const auto a = w.get<std::vector<double>>("angles_deg");
        if (a.size() != 3) w.fail("angles_deg", "needs 3 values");
        for (int i = 0; i < 3; ++i) g.angles_deg[i] = a[i];
      }
    }
  }
  if (p.has("avoid")) {
    const Params a = p["avoid"];
    a.requireOnly({"c1", "horizon_s", "moving_speed_min", "side_hysteresis", "heading_samples"});
    c.avoid.c1 = a.get<double>("c1", c.avoid.c1);
    c.avoid.horizon_s = a.get<double>("horizon_s", c.avoid.horizon_s);
    c.avoid.moving_speed_min = a.get<double>("moving_speed_min", c.avoid.moving_speed_min);
    c.avoid.side_hysteresis = a.get<double>("side_hysteresis", c.avoid.side_hysteresis);
    c.avoid.heading_samples = a.get<int>("heading_samples", c.avoid.heading_samples);
  }
  if (p.has("field")) {
    const Params f = p["field"];
    f.requireOnly({"x_min", "x_max", "y_min", "y_max"});
    c.field_x_min = f.get<double>("x_min", c.field_x_min);
    c.field_x_max = f.get<double>("x_max", c.field_x_max);
    c.field_y_min = f.get<double>("y_min", c.field_y_min);
    c.field_y_max = f.get<double>("y_max", c.field_y_max);
  }
  if (!(c.T > 0)) p.fail("T", "must be > 0");
  if (!(c.ball_mass > 0)) p.fail("ball_mass", "must be > 0");
  if (!(c.R_f > 0)) p.fail("R_f", "must be > 0");
  if (!(c.kp > 0)) p.fail("kp", "must be > 0");
  if (!(c.v_ball_max > 0)) p.fail("v_ball_max", "must be > 0");
  if (!(c.T_f > 0)) p.fail("T_f", "must be > 0 (eq. 19)");
  if (!(c.lim.a_max > 0) || !(c.lim.alpha_max > 0)) p.fail("lim", "a_max, alpha_max must be > 0");
  if (c.avoid.c1 <= 0 || c.avoid.c1 >= 1) p.fail("avoid", "c1 must be in (0, 1)");
  return c;
}

Controller::Controller(Config c) : cfg_(std::move(c)), g_(criticallyDamped(cfg_.kp)) {}

void Controller::fail(const std::string& reason) {
  mode_ = Mode::Failed;
  fail_reason_ = reason;
  started_ = false;
}

std::string Controller::setTask(const TaskIn& t) {
  task_name_ = t.task;
  started_ = false;
  done_ = false;
  settled_ = 0;
  not_held_s_ = 0;
  wait_s_ = 0;
  mem_ = avoid::Memory{};
  if (t.task != "dribble") {
    mode_ = Mode::Idle;
    return "";
  }
  auto reject = [&](const std::string& why) {
    fail("dribble rejected: " + why);
    return fail_reason_;
  };
  if (!t.has_goal) return reject("no goal for the ball");
  if (!allFinite({t.goal_x, t.goal_y})) return reject("non-finite goal");
  for (const auto& kv : t.params)
    if (!std::isfinite(kv.second)) return reject("non-finite parameter " + kv.first);
  const double m = cfg_.ball_radius;
  if (t.goal_x < cfg_.field_x_min + m || t.goal_x > cfg_.field_x_max - m ||
      t.goal_y < cfg_.field_y_min + m || t.goal_y > cfg_.field_y_max - m)
    return reject(fmt("goal (%.3f, %.3f) outside the field", t.goal_x, t.goal_y));
  goal_ = {t.goal_x, t.goal_y};
  mode_ = Mode::Dribble;
  return "";
}

// No usable ball: brake the robot to rest within the limits.
Output Controller::hold(const RobotIn& r, Output out) const {
  const Vec2 vb = rot2(r.theta).transpose() * r.v;
  Vec3 a(-vb.x() / cfg_.T, -vb.y() / cfg_.T, -r.omega / cfg_.T);
  const double n = a.head<2>().norm(), am = 0.5 * cfg_.lim.a_max;
  if (n > am) a.head<2>() *= am / n;
  a.z() = std::clamp(a.z(), -0.5 * cfg_.lim.alpha_max, 0.5 * cfg_.lim.alpha_max);
  const Vec3 v = Vec3(vb.x(), vb.y(), r.omega) + cfg_.T * a;
  out.vx = v.x();
  out.vy = v.y();
  out.omega = v.z();
  out.a_body = a;
  return out;
}

Output Controller::step(const RobotIn& r, const BallIn& b,
                        const std::vector<ObstacleIn>& obstacles) {
  Output out;
  if (mode_ != Mode::Dribble) {
    out.status = mode_ == Mode::Idle ? kIdle : kFailed;
    out.info = mode_ == Mode::Idle ? "idle (task: " + task_name_ + ")" : fail_reason_;
    return out;
  }
  out.status = kActive;
  const bool ball_ok = b.valid && b.p.allFinite() && b.v.allFinite() && b.a.allFinite();
  const Vec3 q(r.p.x() - b.p.x(), r.p.y() - b.p.y(), r.theta);
  const double dist = ball_ok ? q.head<2>().norm() : 0.0;
  if (ball_ok && dist > 1e-6) {
    out.c = constraintError(q, cfg_.R_f);
    out.held = std::abs(out.c.x()) <= cfg_.lost_dist && std::abs(out.c.y()) <= cfg_.lost_angle;
  }
  if (!started_) {
    // The estimator needs a few detections: wait up to lost_fail_s for a valid estimate.
    if (!ball_ok) {
      wait_s_ += cfg_.T;
      if (wait_s_ > cfg_.lost_fail_s) {
        fail("dribble: no possession: no valid ball estimate");
        out.status = kFailed;
        out.info = fail_reason_;
        return out;
      }
      out.info = "dribble: waiting for a valid ball estimate";
      return hold(r, out);
    }
    started_ = true;
    if (std::abs(out.c.x()) > cfg_.possess_dist_tol ||
        std::abs(out.c.y()) > cfg_.possess_angle_tol) {
      fail(
          fmt("dribble: no possession: ball centre %.3f m from the robot (R_f %.3f), %.2f rad "
              "off the heading (tolerances %.2f m, %.2f rad)",
              dist, cfg_.R_f, out.c.y(), cfg_.possess_dist_tol, cfg_.possess_angle_tol));
      out.status = kFailed;
      out.info = fail_reason_;
      return out;
    }
    theta_f_ = r.theta;
  }
  // Possession loss: FAILED after lost_fail_s without the ball (or without an estimate).
  not_held_s_ = out.held ? 0.0 : not_held_s_ + cfg_.T;
  if (not_held_s_ > cfg_.lost_fail_s) {
    fail(ball_ok ? fmt("dribble: ball lost (distance error %.3f m, angle error %.2f rad for "
                       "%.1f s)",
                       out.c.x(), out.c.y(), not_held_s_)
                 : std::string("dribble: ball lost (no valid ball estimate)"));
    out.status = kFailed;
    out.info = fail_reason_;
    return hold(r, out);
  }
  if (!ball_ok || dist <= 1e-6) {
    out.info = "dribble: no valid ball estimate, braking";
    return hold(r, out);
  }

  // --- object controller (eqs. 9-11), ball-speed limit, avoidance (eqs. 22-26) ------------
  const Vec2 e = b.p - goal_;
  const double de = e.norm();
  double speed =
      std::min({cfg_.v_ball_max, (g_.kp / g_.kd) * de, std::sqrt(2.0 * cfg_.brake_decel * de)});
  Vec2 dir = de > 1e-9 ? Vec2(-e / de) : Vec2::UnitX();
  std::string what = "dribble";
  double avoid_status = 0;
  if (cfg_.avoidance && !obstacles.empty() && speed > 1e-6) {
    // Robot and ball as one circle round the ball centre that holds the robot on whatever
    // side of the ball it turns to (radius rho = R_f + robot radius); each obstacle is
    // inflated by rho + margin (the task-specific d_safe of Section V).
    const double rho = cfg_.withBallRadius();
    std::vector<avoid::Obstacle> obs;
    double dsafe_min = 1e9;
    for (const auto& o : obstacles) {
      avoid::Obstacle a;
      a.c = {o.x, o.y};
      a.v = {o.vx, o.vy};
      a.id = o.id;
      a.d_safe = avoid::dSafe(rho, o.r, cfg_.obstacle_margin);
      dsafe_min = std::min(dsafe_min, a.d_safe);
      obs.push_back(a);
    }
    const auto res = avoid::plan(b.p, speed * dir, goal_, obs, cfg_.avoid, &mem_);
    avoid_status = static_cast<double>(res.status);
    if (res.status == avoid::Status::Detour) {
      dir = res.dir;
      speed = std::min(speed, std::sqrt(cfg_.detour_lat_acc * dsafe_min));
      what = "dribble: detour around obstacle " + std::to_string(res.tangent_id);
    } else if (res.status == avoid::Status::Unreachable) {
      speed = 0.0;
      what = "dribble: goal unreachable with the ball: " + res.reason;
    }
  }
  out.v_ref = speed * dir;
  // Eq. 10 with the reference speed folded into the position error: -K x - f_r with
  // x = (-(kd/kp) v_ref, v_b) gives m_b kd (v_ref - v_b) - f_r, which is exactly eq. 10's
  // m_b(-kp e - kd v_b) - f_r while v_ref = -(kp/kd) e is within the limits.
  const Vec2 f_r = cfg_.ball_mass * b.a;
  Vec2 f = objectForce(cfg_.ball_mass, g_, -(g_.kd / g_.kp) * out.v_ref, b.v, f_r);
  // Push only: the robot cannot pull. A braking demand while the ball rolls on course is
  // left to friction (the reference is brakeable by it: brake_decel); elsewhere the robot
  // turns round the ball to push from the other side, as in the seed.
  const double vb = b.v.norm();
  bool coast = false;
  if (vb > cfg_.coast_speed && f.dot(b.v) < 0 && b.v.dot(dir) > 0.5 * vb) coast = true;
  double F = 0;
  if (de <= cfg_.done_tol_m && vb <= cfg_.done_speed) {
    // At the goal: no more pushing, no turning round the ball for the last millimetres.
    theta_f_ = r.theta;
    f.setZero();
  } else if (coast) {
    theta_f_ = std::atan2(b.v.y(), b.v.x());
    f.setZero();
  } else if (f.norm() < cfg_.force_min) {
    if (vb > 0.05) theta_f_ = std::atan2(b.v.y(), b.v.x());
  } else {
    F = f.norm();
    theta_f_ = std::atan2(f.y(), f.x());
  }
  out.f = f;
  out.F = F;
  out.theta_f = theta_f_;

  // --- robot controller (eqs. 12-21) ---------------------------------------------------------
  const Vec3 qd(r.v.x() - b.v.x(), r.v.y() - b.v.y(), r.omega);
  const Vec2 cd = constraintRate(q, qd);
  // Alignment theta_r -> theta_f through theta_dd (eq. 17): rate-limited reference.
  const double e_al = wrapAngle(r.theta - theta_f_);
  const double rate_ref =
      std::clamp(-cfg_.align_w * e_al, -cfg_.theta_rate_max, cfg_.theta_rate_max);
  const double theta_dd = 2.0 * cfg_.align_w * (rate_ref - r.omega);
  // Recovery (eq. 20): critically damped on both constraint errors, errors clipped.
  const double a_rS = pd2(cfg_.recover_r_w,
                          std::clamp(out.c.x(), -cfg_.recover_r_clip, cfg_.recover_r_clip), cd.x());
  const double al_S =
      pd2(cfg_.recover_th_w, std::clamp(out.c.y(), -cfg_.recover_th_clip, cfg_.recover_th_clip),
          cd.y());
  const Vec3 a_con = aP(q, qd, 0.0, b.a) + aS(q, a_rS, al_S);
  const Vec3 a_al = aPAlign(q, theta_dd);
  const Vec3 a_f = aF(q, F, cfg_.ball_mass, theta_f_, cfg_.T_f);
  // Robot frame (eq. 17's R^-1 and -R_dot (q_dot_Rr - q_dot_Rb) terms): the base holds a
  // body-frame velocity, so the body acceleration is R^T p_dd - R^T R_dot v_body; the
  // second term (omega x v_body) belongs to keeping the constraints (a body velocity held
  // while turning already curves the path).
  const Eigen::Matrix2d Rt = rot2(r.theta).transpose();
  auto body = [&](const Vec3& a) {
    const Vec2 xy = Rt * a.head<2>();
    return Vec3(xy.x(), xy.y(), a.z());
  };
  const Vec2 v0xy = Rt * r.v;
  const Vec3 v0(v0xy.x(), v0xy.y(), r.omega);
  const Vec3 turn(r.omega * v0xy.y(), -r.omega * v0xy.x(), 0.0);  // -R^T R_dot v_body
  // Eq. 21 with the effort split: a_C = a_P + a_S whole, then alignment, then s a_F.
  out.split = splitEffort(cfg_.lim, v0, cfg_.T, body(a_con) + turn, body(a_al), body(a_f));
  out.a_body = out.split.a;
  const Vec3 v = v0 + cfg_.T * out.split.a;
  out.vx = v.x();
  out.vy = v.y();
  out.omega = v.z();

  // Done: ball settled at the goal with the robot at rest behind it (the arbiter applies
  // zero on DONE: a robot still moving would kick the ball off its face, which then rolls
  // on — a campaign world lost possession 2.9 cm that way after DONE).
  const bool in = de <= cfg_.done_tol_m && vb <= cfg_.done_speed && r.v.norm() <= cfg_.done_speed;
  settled_ = in ? settled_ + 1 : 0;
  if (settled_ >= cfg_.done_ticks) done_ = true;
  if (done_ && de > 3 * cfg_.done_tol_m) done_ = false;
  if (done_) {
    out.status = kDone;
    what = "dribble: ball at the goal";
  }
  if (!out.split.constraint_whole) what += " (limits: constraints not kept whole)";
  out.info = what;
  out.diag = {{"f_x", f.x()},
              {"f_y", f.y()},
              {"F", F},
              {"theta_f", theta_f_},
              {"theta_r", r.theta},
              {"c_r", out.c.x()},
              {"c_theta", out.c.y()},
              {"s_align", out.split.s_align},
              {"s_force", out.split.s_force},
              {"held", out.held ? 1.0 : 0.0},
              {"coast", coast ? 1.0 : 0.0},
              {"avoid", avoid_status},
              {"ref_x", goal_.x()},
              {"ref_y", goal_.y()},
              {"ball_err", de}};
  return out;
}

}  // namespace ms::dribble
