// The adaptive-navigation controller as a small state machine around nav_law.h: the
// navigation / avoidance modes (Section V-A) and the final mode (eqs. 30-35). Pure: it is
// handed the robot clock (STATE utime) and never reads the wall clock.
#pragma once

#include <cstdint>
#include <deque>
#include <string>
#include <utility>

#include "ms/adaptive_nav/nav_law.h"

namespace ms {
class Params;
}

namespace ms::adaptive_nav {

struct NavParams {
  double v = 0.5;      // m/s, the constant speed (assumption A3)
  double r_min = 0.5;  // m, minimum turning radius (assumption A2)
  /// eta of eq. 4. <= 0 means the default eta = v / r_min. Reconstructed (docs/DESIGN.md §6.2):
  /// it puts Theorem 1's boundary rho = v/eta at the final-mode circle rho = r_min (eq. 30)
  /// and makes eq. 36 (d_max >= 7/5 r_min) follow from eq. 27.
  double eta = 0.0;
  /// Gain of eq. 4 in avoidance mode, as a multiple of eta. DECIDED DIFFERENTLY from the
  /// paper (one eta for both modes) and docs/DESIGN.md §6.2, because of A2: Theorem 2's bound
  /// (v/eta) Si(pi/2) = 1.37 r_min is for the linear law, whose rate eta*|Delta| reaches
  /// (pi/2) v/r_min > v/r_min. With |theta_dot| saturated at v/r_min (which the sim
  /// enforces) and the same eta, a quarter turn moves the robot
  /// r_min (cos 1 + Si(1)) = 1.486 r_min toward the wall, so d_max = 1.4 r_min would not be
  /// enough (test Theorem2.SaturatedSingleGainExceedsTheBound). With twice the gain the
  /// saturated quarter turn moves r_min (cos 0.5 + Si(0.5)/2) = 1.124 r_min <= 1.37 r_min,
  /// so the paper's design rule d_max >= 7/5 r_min (eq. 36) holds again. 1 = the paper.
  double eta_avoid_scale = 2.0;
  /// Hold a wall-parallel theta_a through case (e) (see Controller::step). false = the
  /// paper's theta_a = theta in case (e).
  bool hold_wall_direction = true;
  /// Case (e): estimate the seen face from the last consecutive hits of the side beam
  /// (world frame, >= 5 cm apart) and keep from converging into it (see Controller::step).
  bool side_wall_tracking = true;
  /// Half-width of the corridor the robot's body sweeps (m); 0 = the paper's point robot.
  /// See Controller::step: a side hit inside it is treated as an obstacle ahead.
  double corridor_half_width = 0.0;
  /// Short-term memory of ray hits in the world frame (odometry), seconds; 0 = off (the
  /// paper). Issue 14: an edge or corner that passes between the three rays (+-psi apart)
  /// is no longer seen but still lies in the body's corridor; remembered hits within
  /// corridor_half_width of the path ahead (up to origin_radius + d_max) are treated like a
  /// side hit in the corridor (turn away at the maximal rate). Needs corridor_half_width > 0.
  double hit_memory_s = 0.0;
  /// How far ahead (m, from the body origin) remembered hits in the corridor count
  /// (origin_radius + d_max = 0.85 is the natural value); 0 = off. Off in the shipped
  /// params: measured, it changed diffdrive_six_obstacles_1's arrival (0.025 -> 0.056 m
  /// > its 0.05 m expect) and the face rule below alone passes the corner scenario.
  double hit_memory_reach = 0.0;
  /// Case (f): centre hits of this many seconds give the face direction (hit_memory_s > 0).
  double face_window_s = 0.3;
  /// ... and must lie within this of one line (m): hits round a corner give no face.
  double face_flatness = 0.02;
  /// Final mode along the arc through the goal (issue 14, ground campaign; false = the
  /// paper's frozen heading, eqs. 31-35). The paper freezes theta_d = theta(t_f), so the
  /// robot misses the goal by e_f = 2 r_min sin(|theta(t_f) - theta_t(t_f)|/2) (eq. 35):
  /// 0.11-0.13 m when it enters the circle 13-15 deg off after an avoidance near the goal
  /// (campaign diffdrive 16, 18, 47 never settled within the 0.1 m tolerance). The arc
  /// tangent to the heading through the goal has radius rho / (2 sin|Delta|), feasible
  /// under A2 while sin|Delta| <= rho / (2 r_min) (30 deg at rho = r_min); then each tick
  /// steers with curvature 2 sin(Delta) / rho (recomputed, so it stays on the arc) and the
  /// eq. 33 ramp covers the arc length rho_f Delta / sin Delta instead of rho_f. Beyond
  /// that angle the paper's frozen heading.
  bool final_arc = false;
  /// Control period used for the first tick of the final-mode ramp, before two STATE
  /// utimes have given the period.
  double default_period_s = 0.02;

  template <class A>
  void visit(A& a) {
    a("v", v, "constant speed (A3), m/s");
    a("r_min", r_min, "minimum turning radius (A2), m");
    a("eta", eta, "eq. 4 gain (<= 0: v / r_min), 1/s");
    a("eta_avoid_scale", eta_avoid_scale, "avoidance gain as a multiple of eta (1 = paper)");
    a("hold_wall_direction", hold_wall_direction, "hold a wall-parallel theta_a in case (e)");
    a("side_wall_tracking", side_wall_tracking, "case (e): keep from converging into a face");
    a("corridor_half_width", corridor_half_width, "body corridor half-width (0 = point), m");
    a("hit_memory_s", hit_memory_s, "memory of ray hits, world frame (0 = off, paper), s");
    a("hit_memory_reach", hit_memory_reach, "remembered hits in the corridor ahead (0 = off), m");
    a("face_window_s", face_window_s, "case (f): centre hits giving the face, s");
    a("face_flatness", face_flatness, "case (f): hits within this of one line, m");
    a("final_arc", final_arc, "final mode along the arc through the goal (false = paper)");
    a("default_period_s", default_period_s, "first-tick control period, s");
  }
  template <class C>
  void check(C& c) const {
    c.require(v > 0, "v", "must be > 0");
    c.require(r_min > 0, "r_min", "must be > 0");
    c.require(eta_avoid_scale > 0, "eta_avoid_scale", "must be > 0");
    c.require(corridor_half_width >= 0, "corridor_half_width", "must be >= 0");
    c.require(hit_memory_s >= 0, "hit_memory_s", "must be >= 0");
    c.require(hit_memory_reach >= 0, "hit_memory_reach", "must be >= 0");
    c.require(face_window_s > 0, "face_window_s", "must be > 0");
    c.require(face_flatness > 0, "face_flatness", "must be > 0");
    c.require(default_period_s > 0, "default_period_s", "must be > 0");
  }

  double etaValue() const { return eta > 0 ? eta : v / r_min; }
  double etaAvoid() const { return etaValue() * eta_avoid_scale; }
};

/// What the controller proposes for one tick, with the diagnostics it publishes.
struct NavOutput {
  double v = 0.0;           // m/s, forward speed (actuation vx)
  double omega = 0.0;       // rad/s, heading rate (actuation omega)
  bool done = false;        // final mode finished: v = 0 and the robot has arrived
  bool held = false;        // theta_a is a wall direction held through case (e)
  bool corridor = false;    // a side hit inside the body's corridor forced a turn away
  bool remembered = false;  // a remembered hit ahead in the corridor forced a turn away
  bool face = false;        // case (f) turned parallel to the face of the remembered centre hits
  bool tracked = false;     // case (e) steered parallel to a face tracked over two ticks
  Mode mode = Mode::Navigation;
  Detection detection = Detection::None;
  double theta = 0, theta_t = 0, theta_a = 0, theta_d = 0;
  double rho = 0;    // distance to the goal
  double E = 0;      // 1/2 wrap(theta - theta_t)^2 (eq. 3 against theta_t; Theorem 1)
  double E_dot = 0;  // its time derivative along the commanded motion (eq. 15)
  // Final mode (NaN until it starts): switching time (s on the robot clock), theta(t_f),
  // theta_t(t_f), rho(t_f) and the predicted arrival error of eq. 35.
  double t_f = 0, theta_f = 0, theta_t_f = 0, rho_f = 0, e_f = 0;
};

class Controller {
 public:
  explicit Controller(NavParams p = {}) : p_(p) {}

  /// Starts navigating to (gx, gy) with the given parameters; resets the final mode.
  void start(double gx, double gy, const NavParams& p);
  void stop() { active_ = false; }
  bool active() const { return active_; }
  const NavParams& params() const { return p_; }

  /// One control tick at robot time `utime` with the pose and the (fused) ranges.
  NavOutput step(int64_t utime, double x, double y, double theta, const Ranges3& r,
                 const SensorGeometry& g);

 private:
  NavParams p_;
  bool active_ = false;
  double gx_ = 0, gy_ = 0;
  int64_t last_utime_ = -1;
  bool final_ = false;
  int64_t tf_utime_ = 0;
  double theta_f_ = 0, theta_t_f_ = 0, rho_f_ = 0, t_s_ = 0;
  bool arc_ = false;  // final_arc: this final mode follows the arc through the goal
  // Wall direction held through case (e): world angle, and the side the wall is on
  // (+1 left, -1 right); 0 = nothing held.
  double held_theta_a_ = 0;
  int held_side_ = 0;
  // The last consecutive side hits in the world frame (side_wall_tracking), per side.
  std::deque<std::pair<double, double>> hits_l_, hits_r_;
  // Every beam's hits (hit_memory_s): world x, y and the robot time of the hit (s).
  struct Hit {
    double x, y, t;
    int beam;  // 0 centre, 1 left, 2 right
  };
  std::deque<Hit> memory_;
  // Case (f) face rule: side latched for the episode (0 undecided, -1 parallel to the face
  // on the right, +1 the paper's left turn) and the face direction it follows.
  int face_side_ = 0;
  double face_theta_ = 0;
};

}  // namespace ms::adaptive_nav
