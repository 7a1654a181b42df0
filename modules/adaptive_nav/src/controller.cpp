#include "ms/adaptive_nav/controller.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include "ms/geometry.h"
#include "ms/params.h"

namespace ms::adaptive_nav {

void Controller::start(double gx, double gy, const NavParams& p) {
  p_ = p;
  gx_ = gx;
  gy_ = gy;
  active_ = true;
  final_ = false;
  last_utime_ = -1;
  arc_ = false;
  held_side_ = 0;
  hits_l_.clear();
  hits_r_.clear();
  memory_.clear();
  face_side_ = 0;
}

NavOutput Controller::step(int64_t utime, double x, double y, double theta, const Ranges3& r,
                           const SensorGeometry& g) {
  const double nan = std::numeric_limits<double>::quiet_NaN();
  NavOutput o;
  o.t_f = o.theta_f = o.theta_t_f = o.rho_f = o.e_f = nan;
  const double dt =
      last_utime_ >= 0 && utime > last_utime_ ? (utime - last_utime_) * 1e-6 : p_.default_period_s;
  last_utime_ = utime;
  const double eta = p_.etaValue();
  o.theta = theta;
  o.rho = std::hypot(gx_ - x, gy_ - y);
  o.theta_t = goalDirection(x, y, gx_, gy_);

  // Final mode (eqs. 30-34): at rho = r_min freeze theta_d = theta(t_f) and ramp v to zero.
  if (!final_ && o.rho <= p_.r_min) {
    final_ = true;
    tf_utime_ = utime;
    theta_f_ = theta;
    theta_t_f_ = o.theta_t;
    rho_f_ = o.rho;
    // Eq. 34 gives t_s = 2 r_min / v, so that the linear ramp covers r_min. The switch is
    // only seen at a control instant, up to v*dt inside the circle; ramping over
    // 2 rho(t_f) / v covers exactly the remaining rho(t_f) (identical in continuous time).
    t_s_ = 2.0 * rho_f_ / p_.v;
    // final_arc (see NavParams): the arc through the goal when A2 allows it.
    const double delta = wrapAngle(o.theta_t - theta);
    arc_ = p_.final_arc && rho_f_ > 1e-6 && std::sin(std::abs(delta)) <= rho_f_ / (2.0 * p_.r_min);
    if (arc_ && std::abs(delta) > 1e-9) t_s_ = 2.0 * rho_f_ * (delta / std::sin(delta)) / p_.v;
  }
  if (final_) {
    o.mode = Mode::Final;
    o.t_f = tf_utime_ * 1e-6;
    o.theta_f = theta_f_;
    o.theta_t_f = theta_t_f_;
    o.rho_f = rho_f_;
    o.e_f = arrivalError(p_.r_min, theta_f_, theta_t_f_);  // eq. 35
    o.theta_d = theta_f_;
    o.theta_a = nan;
    // v(t) = v (1 - (t - t_f) / t_s) (eq. 33). The sim holds the command for one control
    // period, so we command the mean of the ramp over [t, t + dt]: the travelled distance
    // is then exactly the integral of eq. 33.
    const double s0 = (utime - tf_utime_) * 1e-6;
    const double a = std::clamp(s0, 0.0, t_s_), b = std::clamp(s0 + dt, 0.0, t_s_);
    const double integral = p_.v * ((b - a) - (b * b - a * a) / (2.0 * t_s_));
    o.v = t_s_ > 0 ? std::max(0.0, integral / dt) : 0.0;
    o.done = s0 >= t_s_;
    if (o.done) o.v = 0.0;
    o.omega = o.v > 0 ? navigationRate(theta, theta_f_, eta, o.v / p_.r_min) : 0.0;
    if (arc_ && o.v > 0) {
      // Curvature of the arc tangent to the heading through the goal, within A2.
      const double kappa =
          o.rho > 1e-3 ? 2.0 * std::sin(wrapAngle(o.theta_t - theta)) / o.rho : 0.0;
      o.omega = o.v * std::clamp(kappa, -1.0 / p_.r_min, 1.0 / p_.r_min);
      o.theta_d = o.theta_t;
    }
    o.E = lyapunovE(theta, o.theta_t);
    o.E_dot = lyapunovEDot(theta, o.theta_t, o.omega, o.v, o.rho);
    return o;
  }

  // Navigation / avoidance (Section V-A).
  Avoidance av = avoidanceCommand(theta, r, g);
  // Reconstructed / decided: in case (e) the paper sets theta_a = theta ("steering is not
  // needed"). Right after a wall-parallel command (cases a, b, c and mirrors) that is the
  // moment the centre beam leaves the wall while the robot still points into it by
  // asin(d_n / d_max); going straight brings the wall back into the centre beam, and the
  // repeated b -> e -> b switching steers the robot along a curve that ends tangent to the
  // wall (d_n -> 0: a point robot survives it, a robot with a body does not). Theorem 2's
  // proof holds theta_a constant (eq. 19) for the whole manoeuvre, so while only the beam on
  // the wall's side still sees the obstacle we keep the wall direction as theta_a.
  const bool wall_case = av.detection == Detection::A_Three ||
                         av.detection == Detection::B_CentreRight ||
                         av.detection == Detection::C_CentreLeft ||
                         av.detection == Detection::B_Mirror || av.detection == Detection::C_Mirror;
  if (wall_case && p_.hold_wall_direction) {
    held_theta_a_ = av.theta_a;
    held_side_ = av.delta >= 0 ? -1 : +1;  // turning left: the wall is on the right
  } else if (av.detection == Detection::E_OneSide && held_side_ != 0 &&
             ((held_side_ < 0 && r.dr > 0) || (held_side_ > 0 && r.dl > 0))) {
    av.theta_a = held_theta_a_;
    av.delta = wrapAngle(held_theta_a_ - theta);
    o.held = true;
  } else {
    held_side_ = 0;
  }
  // Decided (not in the paper), option side_wall_tracking: in case (e) one side hit does not
  // give the face's direction, but the last few consecutive hits of the same beam do (they
  // lie on the face for a flat side; >= 5 cm apart so range noise does not swamp the
  // direction). If the robot converges into that face (heading toward the side that sees
  // it), steer parallel to it, as in cases (a)-(c).
  auto record = [&](std::deque<std::pair<double, double>>& h, double d, double a) {
    if (d <= 0) {
      h.clear();
      return;
    }
    h.emplace_back(x + (g.origin_radius + d) * std::cos(theta + a),
                   y + (g.origin_radius + d) * std::sin(theta + a));
    while (h.size() > 10) h.pop_front();
  };
  record(hits_l_, r.dl, g.psi);
  record(hits_r_, r.dr, -g.psi);
  if (p_.side_wall_tracking && av.detection == Detection::E_OneSide && !o.held) {
    const bool left = r.dl > 0;
    const auto& h = left ? hits_l_ : hits_r_;
    const double dx = h.back().first - h.front().first, dy = h.back().second - h.front().second;
    if (h.size() >= 2 && std::hypot(dx, dy) >= 0.05) {
      double face = std::atan2(dy, dx);
      if (std::cos(face - theta) < 0) face = wrapAngle(face + kPi);  // along the motion
      const double rel = wrapAngle(theta - face);  // > 0: heading left of the face
      // Converging: a face on the right with the heading pointing right of it, or the mirror.
      if ((!left && rel < 0) || (left && rel > 0)) {
        av.theta_a = face;
        av.delta = wrapAngle(face - theta);
        o.tracked = true;
      }
    }
  }
  Decision d = decideMode(theta, o.theta_t, av, r);
  // Decided (not in the paper, whose robot is a point): in cases (d) and (e) the paper
  // drives straight on. A robot with a body of radius b sweeps a corridor of half-width b;
  // a side hit at lateral offset (origin_radius + d) sin psi < w (w = corridor_half_width,
  // b plus a margin) lies in or near it and would be grazed (or hit) going straight, e.g. a
  // corner passing by the flank. We then treat it as an obstacle ahead and turn away from
  // that side at the maximal rate (theta_a = theta -+ pi/2, recomputed every tick like
  // case (f)) until the hit leaves the corridor.
  if (p_.corridor_half_width > 0 && r.dc <= 0) {
    const double lat_l = r.dl > 0 ? (g.origin_radius + r.dl) * std::sin(g.psi) : 1e9;
    const double lat_r = r.dr > 0 ? (g.origin_radius + r.dr) * std::sin(g.psi) : 1e9;
    const double lat = std::min(lat_l, lat_r);
    if (lat < p_.corridor_half_width) {
      const double away = lat_l <= lat_r ? -kPi / 2 : kPi / 2;
      av.theta_a = wrapAngle(theta + away);
      av.delta = away;
      d.mode = Mode::Avoidance;
      d.theta_d = av.theta_a;
      held_side_ = 0;
      o.held = false;
      o.corridor = true;
    }
  }
  // Decided (not in the paper; issue 14): short-term memory of the hits of every beam in
  // the world frame (the robot's odometry). The three rays are psi = 60 deg apart, so a
  // corner can pass between them into the body's corridor unseen; a remembered hit ahead
  // within corridor_half_width of the robot's line (0 < forward <= hit_memory_reach)
  // is treated as a side hit in the corridor: turn away from its side at the maximal rate.
  const double now = utime * 1e-6;
  if (p_.hit_memory_s > 0) {
    const double beam[3][2] = {{r.dc, 0.0}, {r.dl, g.psi}, {r.dr, -g.psi}};
    for (int k = 0; k < 3; ++k)
      if (beam[k][0] > 0)
        memory_.push_back({x + (g.origin_radius + beam[k][0]) * std::cos(theta + beam[k][1]),
                           y + (g.origin_radius + beam[k][0]) * std::sin(theta + beam[k][1]), now,
                           k});
    while (!memory_.empty() && (memory_.front().t < now - p_.hit_memory_s || memory_.size() > 600))
      memory_.pop_front();
  }
  // Case (f) with memory: the paper turns left by pi/2 because one centre hit says nothing
  // about the face. The centre hits of the last face_window_s do (they lie on the face):
  // when the paper's left turn cannot fit before the body reaches the face, turn parallel
  // to it on the other (short) side, as in cases (a)-(c). A face met at 28 deg was otherwise
  // turned into (diffdrive_six_obstacles_corner: the left turn moves r_min (cos 28 + 1) =
  // 0.94 m toward the face, 0.25 m were left; the corner between the rays was hit).
  // The choice is latched for the whole case-(f) episode (a face met head-on gives rel
  // near +-pi/2 and the side would chatter tick to tick).
  if (av.detection != Detection::F_Centre) face_side_ = 0;
  if (p_.hit_memory_s > 0 && av.detection == Detection::F_Centre) {
    const Hit* first = nullptr;
    const Hit* last = nullptr;
    for (const Hit& h : memory_)
      if (h.beam == 0 && h.t >= now - p_.face_window_s) {
        if (!first) first = &h;
        last = &h;
      }
    // One flat face: every centre hit of the window within face_flatness of the line.
    bool flat = first && last && std::hypot(last->x - first->x, last->y - first->y) >= 0.03;
    if (flat) {
      const double ux = last->x - first->x, uy = last->y - first->y, n = std::hypot(ux, uy);
      for (const Hit& h : memory_)
        if (h.beam == 0 && h.t >= first->t &&
            std::abs(ux * (h.y - first->y) - uy * (h.x - first->x)) / n > p_.face_flatness)
          flat = false;
    }
    if (flat) {
      double face = std::atan2(last->y - first->y, last->x - first->x);
      if (std::cos(face - theta) < 0) face = wrapAngle(face + kPi);  // the smaller turn
      const double rel = wrapAngle(theta - face);  // > 0: the paper's left turn is the long way
      // Travel toward the face while turning at radius r_min from rel to pi (left, the
      // paper) and what is left before the body touches it; keep the paper's turn when it fits.
      const double need_left = p_.r_min * (std::cos(rel) + 1.0);
      const double avail = (g.origin_radius + r.dc) * std::abs(std::sin(rel)) - g.origin_radius;
      if (face_side_ == 0) face_side_ = (rel > 0 && need_left > avail) ? -1 : +1;
      if (face_side_ < 0) face_theta_ = face;
    }
    if (face_side_ < 0) {
      av.theta_a = face_theta_;
      av.delta = wrapAngle(face_theta_ - theta);
      d = decideMode(theta, o.theta_t, av, r);
      o.face = true;
    }
  }
  if (p_.hit_memory_s > 0 && p_.hit_memory_reach > 0 && p_.corridor_half_width > 0 && r.dc <= 0 &&
      !o.corridor) {
    const double c = std::cos(theta), sn = std::sin(theta);
    const double reach = p_.hit_memory_reach;
    double best_fwd = 1e9, best_lat = 0;
    for (const Hit& h : memory_) {
      const double fwd = c * (h.x - x) + sn * (h.y - y);
      const double lat = -sn * (h.x - x) + c * (h.y - y);
      if (fwd > 0 && fwd <= reach && std::abs(lat) < p_.corridor_half_width && fwd < best_fwd) {
        best_fwd = fwd;
        best_lat = lat;
      }
    }
    if (best_fwd < 1e9) {
      const double away = best_lat >= 0 ? -kPi / 2 : kPi / 2;  // hit on the left: turn right
      av.theta_a = wrapAngle(theta + away);
      av.delta = away;
      d.mode = Mode::Avoidance;
      d.theta_d = av.theta_a;
      held_side_ = 0;
      o.held = false;
      o.remembered = true;
    }
  }
  o.detection = av.detection;
  o.theta_a = av.theta_a;
  o.theta_d = d.theta_d;
  o.mode = d.mode;
  o.v = p_.v;
  const double gain = d.mode == Mode::Avoidance ? p_.etaAvoid() : eta;
  o.omega = navigationRate(theta, d.theta_d, gain, p_.v / p_.r_min);  // eqs. 2, 4
  o.E = lyapunovE(theta, o.theta_t);
  o.E_dot = lyapunovEDot(theta, o.theta_t, o.omega, o.v, o.rho);
  return o;
}

}  // namespace ms::adaptive_nav
