// Tangent obstacle avoidance of seed 000 Section V (eqs. 22-26), as a pure library.
//
// Obstacles are circles of radius d_safe in configuration space (task specific: robot
// radius + obstacle radius + margin; the ball engineer passes the ball as one more
// Obstacle with its own d_safe). Each control cycle the desired velocity of a motion
// controller is handed to plan(), which returns the direction to follow: unchanged when
// it is safe, otherwise rotated by the detour angle gamma so that it is tangent to the
// blocking obstacle (or cluster of obstacles), chosen by the endpoint cost (eq. 25).
// Moving obstacles are handled through the relative velocity (eq. 26), minimising the
// deviation from the desired direction.
//
// Angle conventions (world frame, radians):
//   alpha_obs = wrap(angle(velocity) - angle(obstacle centre - robot)), so that rotating
//   the velocity by gamma changes alpha_obs into alpha_obs + gamma, as in eq. 24.
#pragma once

#include <Eigen/Dense>
#include <array>
#include <string>
#include <vector>

namespace ms::avoid {

struct Obstacle {
  Eigen::Vector2d c = Eigen::Vector2d::Zero();  // centre, world frame (m)
  Eigen::Vector2d v = Eigen::Vector2d::Zero();  // velocity, world frame (m/s)
  double d_safe = 0.5;                          // configuration-space radius (m)
  int id = -1;
};

/// Task-specific configuration-space radius: robot radius + obstacle radius + margin.
inline double dSafe(double robot_radius, double obstacle_radius, double margin) {
  return robot_radius + obstacle_radius + margin;
}

// --- the equations ------------------------------------------------------------------

/// Eq. 22: distance between the line along the velocity and the obstacle centre.
double dMin(double d_obs, double alpha_obs);
/// Eq. 23: the angle beta for which d_min = d_safe; pi/2 when already inside.
double betaAngle(double d_safe, double d_obs);
/// Eq. 24: the two minimal detour angles with |alpha_obs + gamma| = beta:
/// {beta - alpha_obs, -beta - alpha_obs} (positive first when the obstacle blocks).
std::array<double, 2> detourAngles(double alpha_obs, double beta);
/// Eq. 25: endpoint cost C = c1 * L_i / max(L_1, L_2) + c2 * |gamma_i| / pi, c2 = 1 - c1.
double endpointCost(double L_i, double L_1, double L_2, double gamma_i, double c1);
/// Eq. 26: robot headings alpha_R' (at speed speed) whose relative velocity to an
/// obstacle moving at v_obs points along xi. Writes up to two solutions to out and
/// returns how many exist (0 when |v_obs| is too large for speed in that direction).
/// Solutions: xi + asin(s) and xi + pi - asin(s), s = (v_oy cos xi - v_ox sin xi) / V_R,
/// which is the seed's (-tan(xi) v_ox + v_oy) / (V_R sqrt(1 + tan^2 xi)) for cos xi > 0;
/// only those with a positive relative speed along xi are returned.
int headingsForRelative(double xi, const Eigen::Vector2d& v_obs, double speed, double out[2]);

// --- safety condition ----------------------------------------------------------------

struct Config {
  double c1 = 0.7;                 // eq. 25 weights, c2 = 1 - c1
  double horizon_s = 4.0;          // moving obstacles: look-ahead for the safety check
  double moving_speed_min = 0.05;  // m/s: slower obstacles are treated as static
  double side_hysteresis = 0.2;    // cost bonus for keeping last cycle's detour side
  int heading_samples = 72;        // moving case: extra uniform headings tried
  int max_iterations = 0;          // cluster procedure cap (0 = 4 * obstacles + 8)
  // Moving obstacles with the robot's dynamics (plan() with a Dynamics argument only; the
  // seed keeps the speed and turns the velocity instantly): the horizon of the sampled
  // check, its step, the speeds tried (fractions of Dynamics::v_max, plus the desired
  // speed and standing still), the weight of the change from the current velocity, and
  // how long a receding mover is assumed able to come back (0: never).
  double dyn_horizon_s = 2.0;
  double dyn_step_s = 0.05;
  int dyn_speed_levels = 4;
  double dyn_w_now = 0.3;
  double dyn_buffer = 0.03;  // m: a candidate is safe with this predicted clearance left
  double reversal_s = 0.0;
  // Field walls (issue 14; off = the seed, whose field has no walls for the avoidance):
  // an endpoint (tangent point) closer than wall_clearance to a wall is not a way (its
  // side costs 1 more in eq. 25), and with dynamics the predicted path keeps
  // wall_clearance from the walls like a safety circle.
  bool walls = false;
  double wall_x_min = -6, wall_x_max = 6, wall_y_min = -4, wall_y_max = 4;
  double wall_clearance = 0.3;  // m: robot centre to wall (robot radius + margin)
  template <class A>
  void visit(A& a) {
    a("c1", c1, "eq. 25 weight of the path length (c2 = 1 - c1)");
    a("horizon_s", horizon_s, "moving obstacles: look-ahead of the safety check, s");
    a("moving_speed_min", moving_speed_min, "slower obstacles are static, m/s");
    a("side_hysteresis", side_hysteresis, "cost bonus for keeping the last detour side");
    a("heading_samples", heading_samples, "moving case: extra uniform headings tried");
    a("max_iterations", max_iterations, "cluster procedure cap (0 = 4 n + 8)");
    a("dyn_horizon_s", dyn_horizon_s, "moving, with dynamics: sampled look-ahead, s");
    a("dyn_step_s", dyn_step_s, "moving, with dynamics: sampling step, s");
    a("dyn_speed_levels", dyn_speed_levels, "moving, with dynamics: speeds v_max k/n tried");
    a("dyn_w_now", dyn_w_now, "moving, with dynamics: weight of |v - v_now| in the cost");
    a("dyn_buffer", dyn_buffer, "moving, with dynamics: clearance a safe candidate keeps, m");
    a("reversal_s", reversal_s, "a receding mover may come back within this time, s (0 off)");
    a("walls", walls, "field walls as obstacles (endpoints, predicted paths)");
    a("wall_x_min", wall_x_min, "m");
    a("wall_x_max", wall_x_max, "m");
    a("wall_y_min", wall_y_min, "m");
    a("wall_y_max", wall_y_max, "m");
    a("wall_clearance", wall_clearance, "robot centre to wall kept, m");
  }
  template <class C>
  void check(C& c) const {
    c.require(c1 > 0 && c1 < 1, "c1", "must be in (0, 1) (c2 = 1 - c1 > 0)");
    c.require(horizon_s > 0, "horizon_s", "must be > 0");
    c.require(heading_samples >= 0 && max_iterations >= 0, "heading_samples",
              "heading_samples and max_iterations must be >= 0");
    c.require(dyn_horizon_s > 0 && dyn_step_s > 0 && dyn_step_s <= dyn_horizon_s, "dyn_step_s",
              "need 0 < dyn_step_s <= dyn_horizon_s");
    c.require(dyn_speed_levels >= 1, "dyn_speed_levels", "must be >= 1");
    c.require(wall_x_max > wall_x_min && wall_y_max > wall_y_min, "wall_x_max",
              "the walls must enclose a field (max > min)");
    c.require(dyn_w_now >= 0 && reversal_s >= 0, "reversal_s",
              "dyn_w_now and reversal_s must be >= 0");
  }
};

/// How an obstacle relates to moving with velocity `vel` from p (goal at distance
/// dist_goal): alpha, beta, whether it is relevant (the configuration-space circle is
/// entered before the goal is reached / within the horizon) and whether the safety
/// condition d_min >= d_safe is violated.
struct Check {
  double d_obs = 0, alpha = 0, beta = 0, d_min = 0;
  double entry_s = 0;  // time until the circle is entered (0 if inside)
  bool relevant = false;
  bool unsafe = false;
};
Check checkObstacle(const Eigen::Vector2d& p, const Eigen::Vector2d& vel, double dist_goal,
                    const Obstacle& o, const Config& cfg);

// --- the planner ---------------------------------------------------------------------

enum class Status { Clear, Detour, Unreachable };
const char* statusName(Status s);

/// State carried between control cycles (side hysteresis against oscillation).
struct Memory {
  int side = 0;  // +1 / -1: side of last cycle's detour, 0: none
};

struct Result {
  Status status = Status::Clear;
  Eigen::Vector2d dir = Eigen::Vector2d::UnitX();      // unit direction to follow (world)
  double gamma = 0;                                    // applied detour angle (rad)
  Eigen::Vector2d endpoint = Eigen::Vector2d::Zero();  // tangent point P (sub-goal)
  double cost = 0;       // eq. 25 cost of the chosen endpoint (static case)
  int first_id = -1;     // obstacle that violated the safety condition first
  int tangent_id = -1;   // obstacle the chosen direction is tangent to
  int cluster_size = 0;  // obstacles visited by the cluster procedure
  int iterations = 0;
  bool moving = false;   // relative-velocity (eq. 26) branch used
  std::string reason;    // why (Unreachable) / which branch
  double speed = -1;     // >= 0: the speed chosen with the robot's dynamics (else keep yours)
  double clearance = 0;  // with dynamics: least predicted distance minus d_safe (m)
};

/// What the robot can do now, for plan()'s moving-obstacle branch: its current world
/// velocity, acceleration limit, top speed and command delay. With it, the branch tries
/// speeds as well as headings (braking, sidestepping at full speed) and checks each
/// candidate on the robot's predicted path (delay, then a constant-acceleration change
/// to the candidate velocity) against every obstacle moving on at its velocity, over
/// Config::dyn_horizon_s; a departure from the seed, which keeps the speed V_R (eq. 26).
struct Dynamics {
  Eigen::Vector2d v_now = Eigen::Vector2d::Zero();
  double a_max = 2.4;     // m/s^2
  double v_max = 1.8;     // m/s
  double delay_s = 0.04;  // s: command to motion
};

/// One control cycle: robot at p wants to move with world velocity v_des toward goal.
/// A (near) zero v_des returns Clear with dir along goal - p.
Result plan(const Eigen::Vector2d& p, const Eigen::Vector2d& v_des, const Eigen::Vector2d& goal,
            const std::vector<Obstacle>& obstacles, const Config& cfg, Memory* mem = nullptr);
/// The same with the robot's dynamics for the moving-obstacle branch (see Dynamics):
/// when a mover makes the static result unsafe, the result carries the chosen speed
/// (Result::speed) and the least predicted clearance. Without movers, identical to plan().
Result plan(const Eigen::Vector2d& p, const Eigen::Vector2d& v_des, const Eigen::Vector2d& goal,
            const std::vector<Obstacle>& obstacles, const Config& cfg, Memory* mem,
            const Dynamics& dyn);

/// Distance from p to the nearest field wall less wall_clearance (infinity without walls).
double wallGap(const Eigen::Vector2d& p, const Config& cfg);

/// Predicted clearance of a candidate velocity (with dynamics): the least distance minus
/// d_safe over the horizon (negative: the circle is entered) and the first time it is
/// entered (infinity: never). A candidate toward the goal (within 30 deg) stops there.
struct DynCheck {
  double clearance = 0;
  double t_enter = 0;
};
DynCheck dynCheck(const Eigen::Vector2d& p, const Eigen::Vector2d& v_cand,
                  const Eigen::Vector2d& goal, const std::vector<Obstacle>& obstacles,
                  const Config& cfg, const Dynamics& dyn);

/// The static four-step cluster procedure of Section V.A on its own (all obstacles taken
/// as static): direction phi0 + gamma. Used by plan().
Result clusterProcedure(const Eigen::Vector2d& p, double phi0, double speed,
                        const Eigen::Vector2d& goal, const std::vector<Obstacle>& obstacles,
                        const Config& cfg, int prefer_side);

/// True when the goal lies inside a configuration-space circle, or a connected cluster
/// of overlapping circles surrounds the goal (covers every direction seen from it) and
/// lies between goal and robot: reactive tangent following can never reach it.
bool goalEnclosed(const Eigen::Vector2d& p, const Eigen::Vector2d& goal,
                  const std::vector<Obstacle>& obstacles, std::string* why = nullptr);

}  // namespace ms::avoid
