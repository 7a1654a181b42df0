#include "intercept_controller.h"

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "ms/capture.h"
#include "ms/geometry.h"

namespace ms::intercept {

const char* phaseName(Phase p) {
  switch (p) {
    case Phase::Hold:
      return "hold";
    case Phase::PtStart:
      return "pt";
    case Phase::Ipng:
      return "ipng";
    case Phase::PtFinal:
      return "pt_final";
    case Phase::Brake:
      return "brake";
    case Phase::Done:
      return "done";
  }
  return "?";
}

bool avoidCircles(const Vec2& p_r, Vec2* v_cmd, const std::vector<Circle>& obs, double robot_r,
                  double margin, double lookahead_s, double min_detour_speed) {
  bool changed = false;
  for (const auto& o : obs) {
    const Vec2 d = o.p - p_r;
    const double dist = d.norm();
    if (dist < 1e-9) continue;
    const double d_safe = robot_r + o.r + margin;
    Vec2 v_rel = *v_cmd - o.v;  // eq. (26): moving obstacles through the relative velocity
    const double speed = v_rel.norm();
    if (speed < 1e-9 || v_rel.dot(d) <= 0.0) continue;  // not approaching
    if (dist - d_safe > speed * lookahead_s) continue;  // out of reach for now
    const Vec2 dh = d / dist;
    if (dist <= d_safe) {
      v_rel -= v_rel.dot(dh) * dh;  // inside the safety circle: no approaching component
    } else {
      const double beta = std::asin(std::min(1.0, d_safe / dist));  // eq. (23)
      // alpha: angle from the obstacle direction to the motion direction
      const double alpha = wrapAngle(std::atan2(v_rel.y(), v_rel.x()) - std::atan2(d.y(), d.x()));
      if (std::abs(alpha) >= beta) continue;  // eq. (22): d_min = d_obs sin|alpha| >= d_safe
      const double gamma = (alpha >= 0.0 ? beta : -beta) - alpha;  // eq. (24): |alpha+gamma|=beta
      v_rel = rot2(gamma) * v_rel;
      // A slow detour around a moving obstacle (the ball) would shadow it for ever:
      // go round it at least at min_detour_speed relative to it.
      if (v_rel.norm() < min_detour_speed) v_rel *= min_detour_speed / v_rel.norm();
    }
    *v_cmd = v_rel + o.v;
    changed = true;
  }
  return changed;
}

void InterceptController::reset() {
  phase_ = Phase::Hold;
  last_bounces_ = -1;
  captured_ticks_ = lost_ticks_ = 0;
  invalid_since_ = -1.0;
  have_I_ = false;
}

bool InterceptController::feasibleAfter(const Vec2& p_r, const Vec2& v_r, const Vec2& a,
                                        const IPoint& I, double dt, double t_stop) const {
  // State one control period ahead under the candidate command (Section III.E: keep IPNG
  // while point tracking could still take over without overshoot next tick).
  const Vec2 v1 = clampNorm(v_r + a * dt, prm_.lim.v_max);
  const Vec2 p1 = p_r + 0.5 * (v_r + v1) * dt;
  IPoint I1 = I;
  const double tm = std::min(dt, t_stop);
  I1.p = I.p + I.v * tm + 0.5 * I.a * tm * tm;
  I1.v = I.v + I.a * tm;
  if (dt >= t_stop) I1.a.setZero();
  return chooseLambda(p1, v1, I1, prm_.lim, prm_.lambda_nominal, prm_.lambda_min, prm_.lambda_max,
                      prm_.deadband, std::max(0.0, t_stop - dt))
      .feasible;
}

Output InterceptController::step(double t, double dt, const RobotIn& r, const BallIn& b,
                                 const std::vector<Circle>& obstacles) {
  Output o;
  char buf[200];
  if (!(dt > 0.0) || !std::isfinite(dt)) dt = 0.02;
  if (!b.valid) {
    if (invalid_since_ < 0.0) invalid_since_ = t;
    phase_ = Phase::Hold;
    have_I_ = false;
    o.phase = Phase::Hold;
    const double held = t - invalid_since_;
    o.status = held >= prm_.invalid_fail_s ? Output::Failed : Output::Active;
    std::snprintf(buf, sizeof buf, "hold: ball state invalid for %.2f s (%s)", held,
                  b.why.empty() ? "valid=false" : b.why.c_str());
    o.info = buf;
    return o;  // zero command: hold still
  }
  invalid_since_ = -1.0;

  const ControllerParams& P = prm_;
  const IPoint I = interceptPoint(b.p, b.v, b.a, P.d_I, r.p - b.p);
  const double t_stop = P.ball_decel > 0.0 ? b.v.norm() / P.ball_decel : 1e9;
  o.I = I;

  // Events that invalidate the final approach: a bounce/kick or a jump of I.
  const bool bounced = last_bounces_ >= 0 && b.bounces != last_bounces_;
  const bool jumped = have_I_ && (I.p - last_I_).norm() > 0.3;
  last_bounces_ = b.bounces;
  last_I_ = I.p + I.v * dt;  // where I should be next tick
  have_I_ = true;

  if (phase_ == Phase::Hold) phase_ = Phase::PtStart;
  // DONE per ms::ballCaptured on the estimate, held for a few ticks (the estimate is
  // noisy); a ball that gets away again reopens the interception.
  const bool captured = ms::ballCaptured(r.p, r.v, P.robot_radius, b.p, b.v, P.ball_radius);
  captured_ticks_ = captured ? captured_ticks_ + 1 : 0;
  lost_ticks_ = (phase_ == Phase::Done && !captured) ? lost_ticks_ + 1 : 0;
  if (phase_ != Phase::Done && captured_ticks_ >= P.done_ticks) phase_ = Phase::Done;
  if (phase_ == Phase::Done && lost_ticks_ > 2 * P.done_ticks) phase_ = Phase::PtStart;
  if ((bounced || jumped) && (phase_ == Phase::PtFinal || phase_ == Phase::Brake))
    phase_ = Phase::PtStart;

  const Vec2 e = r.p - I.p, ed = r.v - I.v;
  if (phase_ == Phase::Brake && e.norm() > 2.0 * P.ready_dist) phase_ = Phase::PtStart;  // lost
  const bool at_I = e.norm() < P.at_I_pos_tol && ed.norm() < P.at_I_vel_tol;
  if (at_I && (phase_ == Phase::PtStart || phase_ == Phase::Ipng || phase_ == Phase::PtFinal))
    phase_ = Phase::Brake;

  const LambdaChoice ch = chooseLambda(r.p, r.v, I, P.lim, P.lambda_nominal, P.lambda_min,
                                       P.lambda_max, P.deadband, t_stop);
  o.lambda = ch.lambda;
  o.lambda_lo = ch.lambda_lo;
  o.lambda_feasible = ch.feasible;
  const Vec2 a_pt = pointTracking(r.p, r.v, I, ch.lambda);
  auto ipngCmd = [&] {
    const Vec2 rr = I.p - r.p, rd = I.v - r.v;
    const Vec2 a = ipng(rr, rd, P.N);
    return P.boost ? addLosBoost(a, rr, P.lim.a_max) : clampNorm(a, P.lim.a_max);
  };
  const double vr = r.v.norm(), vI = I.v.norm();

  Vec2 a = Vec2::Zero();
  switch (phase_) {
    case Phase::PtStart:
      a = a_pt;
      if (!P.pure_tracking && vr > vI + P.speed_margin) {
        const Vec2 a_ip = ipngCmd();
        if (feasibleAfter(r.p, r.v, a_ip, I, dt, t_stop)) {
          phase_ = Phase::Ipng;
          a = a_ip;
        } else if (ch.feasible) {
          phase_ = Phase::PtFinal;  // already too close for IPNG: finish with PT
        }
      }
      break;
    case Phase::Ipng:
      if (vr < vI - P.speed_margin) {  // slower than the ball: PT is better (Section III.E)
        phase_ = Phase::PtStart;
        a = a_pt;
      } else {
        const Vec2 a_ip = ipngCmd();
        if (feasibleAfter(r.p, r.v, a_ip, I, dt, t_stop)) {
          a = a_ip;
        } else {
          phase_ = Phase::PtFinal;  // t_S2: the last instant a no-overshoot lambda exists
          a = a_pt;
        }
      }
      break;
    case Phase::PtFinal:
      a = a_pt;
      break;
    case Phase::Brake:
    case Phase::Done:
    case Phase::Hold:
      // I-F segment: constant deceleration to rest.
      if (vr > P.brake_decel * dt)
        a = -P.brake_decel * r.v / vr;
      else
        a = -r.v / dt;
      break;
  }
  a = clampNorm(a, P.lim.a_max);
  Vec2 v_cmd = clampNorm(r.v + a * P.cmd_lead_s, P.lim.v_max);

  // The ball (and the obstacles) are obstacles until the robot is ready to capture.
  std::vector<Circle> obs = obstacles;
  const bool ready = phase_ == Phase::Brake || phase_ == Phase::Done || e.norm() < P.ready_dist;
  if (P.avoid_ball && !ready) obs.push_back({b.p, b.v, P.ball_radius + P.ball_safe_margin});
  if (!obs.empty())
    o.avoiding = avoidCircles(r.p, &v_cmd, obs, P.robot_radius, P.obstacle_margin,
                              P.avoid_lookahead_s, P.min_detour_speed);
  v_cmd = clampNorm(v_cmd, P.lim.v_max);

  // Orientation: independent first-order law keeping the robot facing the ball.
  const Vec2 to_ball = b.p - r.p;
  const double th_d = std::atan2(to_ball.y(), to_ball.x());
  o.omega = std::clamp(P.k_theta * wrapAngle(th_d - r.theta), -P.omega_max, P.omega_max);
  // World -> body with the heading at mid-period (the robot turns during the tick):
  // v_body = B^-1(theta) p_dot, the B^-1 of eqs. (2), (3), (7).
  o.v_body = rot2(r.theta + 0.5 * o.omega * dt).transpose() * v_cmd;
  o.v_cmd = v_cmd;
  o.a = a;
  o.phase = phase_;
  o.status = phase_ == Phase::Done ? Output::Done : Output::Active;
  std::snprintf(buf, sizeof buf, "%s%s |e|=%.3f m |de|=%.3f m/s lambda=%.2f (lo %.2f, %s)%s",
                phaseName(phase_), P.pure_tracking ? " (pure tracking)" : "", e.norm(), ed.norm(),
                ch.lambda, ch.lambda_lo, ch.feasible ? "feasible" : "infeasible",
                o.avoiding ? " avoiding" : "");
  o.info = buf;
  return o;
}

}  // namespace ms::intercept

namespace ms::intercept {

std::string checkInterceptTask(bool has_goal, double gx, double gy,
                               const std::vector<std::string>& names,
                               const std::vector<double>& values, const Field& field,
                               TaskSettings* out) {
  char buf[200];
  if (has_goal) {
    if (!std::isfinite(gx) || !std::isfinite(gy)) return "goal is not finite";
    if (gx < field.x_min || gx > field.x_max || gy < field.y_min || gy > field.y_max) {
      std::snprintf(buf, sizeof buf, "goal (%.3f, %.3f) out of field [%.2f, %.2f] x [%.2f, %.2f]",
                    gx, gy, field.x_min, field.x_max, field.y_min, field.y_max);
      return buf;
    }
  }
  if (names.size() != values.size()) return "param_names and param_values differ in size";
  TaskSettings s = *out;
  for (std::size_t i = 0; i < names.size(); ++i) {
    const std::string& n = names[i];
    const double v = values[i];
    if (!std::isfinite(v)) return "parameter '" + n + "' is not finite";
    auto boolean = [&](bool* dst) {
      if (v != 0.0 && v != 1.0) return false;
      *dst = v == 1.0;
      return true;
    };
    if (n == "pure_tracking") {
      if (!boolean(&s.pure_tracking)) return "pure_tracking must be 0 or 1";
    } else if (n == "boost") {
      if (!boolean(&s.boost)) return "boost must be 0 or 1";
    } else if (n == "N") {
      if (!(v > 2.0)) return "N must be > 2 (IPNG, eq. 5)";
      s.N = v;
    } else if (n == "lambda_nominal") {
      if (v < 0.0) return "lambda_nominal must be >= 0";
      s.lambda_nominal = v;
    } else if (n == "d_I") {
      if (!(v > 0.0)) return "d_I must be > 0";
      s.d_I = v;
    }
    // Other parameters (d_safe, ...) belong to other modules sharing the task: ignored.
  }
  *out = s;
  return "";
}

}  // namespace ms::intercept
