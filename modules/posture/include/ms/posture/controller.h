// The posture controller of ms-posture as a pure, stateful class (no LCM): task in,
// one command per control tick out. Stabilization (eq. 2) or tracking (eq. 3) of the
// position, independent orientation control (first order for stabilization, critically
// damped second order for tracking), tangent obstacle avoidance (seed 000 Section V, via
// ms_avoidance), acceleration limit, and scaling into the 3-wheel feasible set.
#pragma once

#include <map>
#include <string>
#include <utility>
#include <vector>

#include "ms/avoidance/avoidance.h"
#include "ms/geometry.h"
#include "ms/posture/law.h"

namespace ms::posture {

struct Config {
  double T = 0.02;               // control period (s)
  double stab_pole = 2.5;        // rad/s: position pole of eq. 2 (A = -a I)
  double stab_theta_pole = 3.0;  // rad/s: first-order orientation pole
  double track_lambda1 = 4.0;    // rad/s: eq. 3 poles
  double track_lambda2 = 6.0;
  double track_theta_lambda = 5.0;  // rad/s: critically damped orientation (double pole)
  double v_max = 1.8;               // m/s commanded speed cap (robot top speed ~2)
  double a_max = 2.4;               // m/s^2 (robot <= 2.5)
  double omega_max = 4.0;           // rad/s
  double alpha_max = 10.0;          // rad/s^2
  double detour_lat_acc = 1.2;      // m/s^2: speed cap sqrt(a * d_safe) while detouring
  WheelGeometry wheels;
  FieldRect field;
  double robot_radius = 0.25;
  double obstacle_margin = 0.12;  // d_safe = robot_radius + obstacle r + margin
  bool avoidance = true;
  // Moving obstacles with the robot's dynamics (avoid::Dynamics: speeds as well as
  // headings, the command lag and acceleration limit, receding movers that may come back);
  // false = the seed's eq. 26 at constant speed.
  bool avoid_dynamics = true;
  double avoid_delay_s = 0.04;  // command to motion, s
  // The field boundary (`field`) as an obstacle (issue 14): the avoidance's endpoints and
  // predicted paths keep robot_radius + wall_margin from it, and the command's speed
  // toward a wall is limited to what can still be braked at wall_decel before the margin
  // (v_n <= sqrt(2 a gap), gap taken after the command lag). false = the seed.
  bool walls = true;
  double wall_margin = 0.05;       // m, robot surface to wall
  double wall_decel = 2.0;         // m/s^2
  double wall_lag_s = 0.06;        // s
  double track_lookahead_s = 2.0;  // tracking: obstacles within this travel are avoided
  double done_tol_m = 0.008;
  double done_tol_rad = 0.03;
  double done_speed = 0.03;
  int done_ticks = 10;
  avoid::Config avoid = defaultAvoid();
  static avoid::Config defaultAvoid() {
    avoid::Config a;
    a.moving_speed_min = 0.2;  // m/s: below this a perceived obstacle is static (noise)
    a.reversal_s = 0.5;        // a receding mover may come back within 0.5 s
    return a;
  }

  /// Obstacle input of ms-posture: "required" (OBSTACLES of the same tick) or "none".
  std::string obstacles_input = "required";

  template <class A>
  void visit(A& a) {
    a("T", T, "control period, s");
    a("stab_pole", stab_pole, "eq. 2 position pole (A = -a I), rad/s");
    a("stab_theta_pole", stab_theta_pole, "first-order orientation pole, rad/s");
    a("track_lambda1", track_lambda1, "eq. 3 pole 1, rad/s");
    a("track_lambda2", track_lambda2, "eq. 3 pole 2, rad/s");
    a("track_theta_lambda", track_theta_lambda, "orientation double pole (tracking), rad/s");
    a("v_max", v_max, "commanded speed cap, m/s");
    a("a_max", a_max, "acceleration limit, m/s^2");
    a("omega_max", omega_max, "rad/s");
    a("alpha_max", alpha_max, "rad/s^2");
    a("detour_lat_acc", detour_lat_acc, "speed cap sqrt(a d_safe) while detouring, m/s^2");
    a.group("wheels", wheels);
    a.group("field", field);
    a("robot_radius", robot_radius, "m");
    a("obstacle_margin", obstacle_margin, "d_safe = robot radius + obstacle r + margin, m");
    a("avoidance", avoidance, "tangent obstacle avoidance (seed 000 Sec. V) on/off");
    a("avoid_dynamics", avoid_dynamics,
      "movers: choose speed and heading with the robot's dynamics (false: seed's eq. 26)");
    a("avoid_delay_s", avoid_delay_s, "command to motion delay for avoid_dynamics, s");
    a("walls", walls, "the field boundary as an obstacle (avoidance + braking guard)");
    a("wall_margin", wall_margin, "robot surface to wall kept, m");
    a("wall_decel", wall_decel, "braking guard deceleration toward a wall, m/s^2");
    a("wall_lag_s", wall_lag_s, "braking guard: command lag, s");
    a("track_lookahead_s", track_lookahead_s, "tracking: obstacles within this travel, s");
    a("done_tol_m", done_tol_m, "m");
    a("done_tol_rad", done_tol_rad, "rad");
    a("done_speed", done_speed, "m/s");
    a("done_ticks", done_ticks, "ticks within tolerance before DONE");
    a.group("avoid", avoid);
    a("obstacles_input", obstacles_input, "required | none");
  }
  template <class C>
  void check(C& c) const {
    c.require(T > 0, "T", "must be > 0");
    c.require(v_max > 0 && a_max > 0 && omega_max > 0 && alpha_max > 0, "v_max",
              "v_max, a_max, omega_max and alpha_max must be > 0");
    c.require(done_ticks >= 1, "done_ticks", "must be >= 1");
    c.require(obstacles_input == "required" || obstacles_input == "none", "obstacles_input",
              "must be required or none");
    c.group("field", field);
    c.group("wheels", wheels);
    c.group("avoid", avoid);
  }
};

struct TaskIn {
  std::string task;
  bool has_goal = false;
  double goal_x = 0, goal_y = 0, goal_theta = 0;
  std::map<std::string, double> params;
  double param(const std::string& k, double def) const {
    auto it = params.find(k);
    return it == params.end() ? def : it->second;
  }
};

struct StateIn {
  double t = 0;  // s (robot clock)
  double x = 0, y = 0, theta = 0;
  double vx = 0, vy = 0, omega = 0;  // world frame
};

struct ObstacleIn {
  int id = -1;
  double x = 0, y = 0, r = 0, vx = 0, vy = 0;
};

struct Output {
  int status = 0;                    // controller_cmd_t: IDLE 0, ACTIVE 1, DONE 2, FAILED 3
  double vx = 0, vy = 0, omega = 0;  // body frame
  std::string info;
  std::vector<std::pair<std::string, double>> diag;
};

enum : int { kIdle = 0, kActive = 1, kDone = 2, kFailed = 3 };

class Controller {
 public:
  explicit Controller(Config c = Config{});

  /// Takes a new task. stabilize / track are validated (finite goal inside the field,
  /// usable trajectory): "" when accepted, else the reason (the controller then reports
  /// FAILED with it until the next task). Other tasks make the controller idle.
  std::string setTask(const TaskIn& t);
  /// Marks the current task as failed (e.g. the TASK message itself was rejected).
  void fail(const std::string& reason);
  /// One control tick.
  Output step(const StateIn& s, const std::vector<ObstacleIn>& obstacles);

  const Config& config() const { return cfg_; }
  bool active() const { return mode_ == Mode::Stabilize || mode_ == Mode::Track; }
  /// The reference (tracking) or goal (stabilization) of the last step.
  Eigen::Vector2d lastRef() const { return last_ref_; }

 private:
  enum class Mode { Idle, Stabilize, Track, Failed };
  std::vector<avoid::Obstacle> toAvoid(const std::vector<ObstacleIn>& obs) const;
  Output finish(const StateIn& s, Eigen::Vector2d u, double omega, Output out);
  Eigen::Vector2d wallGuard(const StateIn& s, Eigen::Vector2d u, const Eigen::Vector2d& target,
                            Output* out) const;
  double detourSpeed(double dsafe_min) const;
  avoid::Result planAtDetourSpeed(const StateIn& s, const Eigen::Vector2d& v,
                                  const Eigen::Vector2d& goal,
                                  const std::vector<avoid::Obstacle>& obs, double dsafe_min);

  Config cfg_;
  Mode mode_ = Mode::Idle;
  std::string task_name_ = "none";
  std::string fail_reason_;
  TaskIn task_;
  Trajectory traj_;
  int theta_mode_ = 0;  // tracking: 0 fixed goal_theta, 1 along the path
  double d_safe_override_ = -1;
  bool started_ = false;
  double t0_ = 0;
  Eigen::Vector2d u_prev_ = Eigen::Vector2d::Zero();   // last world velocity command
  Eigen::Vector2d rd_prev_ = Eigen::Vector2d::Zero();  // last reference period velocity
  double omega_prev_ = 0, omegard_prev_ = 0;
  int settled_ = 0;
  bool done_ = false;
  avoid::Memory mem_;
  Eigen::Vector2d last_ref_ = Eigen::Vector2d::Zero();
  TrackGains tg_, tgt_;
};

}  // namespace ms::posture
