#include "mission.h"

#include <cmath>

#include "ms/capture.h"

namespace ms::sim {

namespace {
motionstack::task_t taskMsg(const TaskSpec& t, int64_t utime, int64_t id) {
  motionstack::task_t m{};
  m.utime = utime;
  m.robot = t.robot;
  m.task_id = id;
  m.task = t.task;
  m.has_goal = t.has_goal;
  m.goal_x = t.goal[0];
  m.goal_y = t.goal[1];
  m.goal_theta = t.goal[2];
  for (const auto& p : t.params) {
    m.param_names.push_back(p.first);
    m.param_values.push_back(p.second);
  }
  m.n_params = static_cast<int32_t>(m.param_names.size());
  return m;
}
}  // namespace

Mission::Mission(const Scenario& sc)
    : sc_(sc),
      published_(sc.tasks.size(), false),
      duration_us_(std::llround(sc.duration_s * 1e6)),
      end_robot_(sc.end.robot.empty() ? 0 : sc.robotIndex(sc.end.robot)),
      goal_known_(sc.end.has_goal) {
  goal_[0] = sc.end.goal[0];
  goal_[1] = sc.end.goal[1];
}

bool Mission::done(const World& w, int64_t t) {
  bool done = t >= duration_us_;
  if (sc_.end.type == "at_goal" && goal_known_) {
    const auto tr = w.truth(end_robot_);
    if (std::hypot(tr.x - goal_[0], tr.y - goal_[1]) <= sc_.end.tol_m) {
      if (settle_start_ < 0) settle_start_ = t * 1e-6;
      if (t * 1e-6 - settle_start_ >= sc_.end.settle_s - 1e-9) done = true;
    } else {
      settle_start_ = -1;
    }
  } else if (sc_.end.type == "ball_captured") {
    const auto tr = w.truth(end_robot_);
    double bx, by, bvx, bvy;
    if (w.ball(&bx, &by, &bvx, &bvy) &&
        ms::ballCaptured({tr.x, tr.y}, {tr.vx, tr.vy}, sc_.robots[end_robot_].radius, {bx, by},
                         {bvx, bvy}, sc_.ball.radius))
      done = true;
  } else if (sc_.end.type == "ball_held") {
    // Issue 12: the interception is over when the robot has stopped with the ball held at
    // its front face (ms::ballHeldAtFront: within 2 cm of R_f, 20 deg, relative speed
    // <= 0.1 m/s), ground truth.
    const auto& rs = sc_.robots[end_robot_];
    const double R_f = rs.radius + rs.customParam("front_protrusion", 0.0) + sc_.ball.radius;
    const auto tr = w.truth(end_robot_);
    double bx, by, bvx, bvy;
    if (w.ball(&bx, &by, &bvx, &bvy) &&
        ms::ballHeldAtRest({tr.x, tr.y}, {tr.vx, tr.vy}, tr.theta, R_f, {bx, by}, {bvx, bvy}))
      done = true;
  }
  return done;
}

std::string Mission::reason(int64_t t) const {
  return t >= duration_us_ ? "duration" : sc_.end.type;
}

std::vector<motionstack::task_t> Mission::tasks(int64_t t, const std::vector<int>& due) {
  std::vector<motionstack::task_t> out;
  auto isDue = [&](const std::string& name) {
    for (int i : due)
      if (sc_.robots[i].name == name) return true;
    return false;
  };
  // Tasks are in time order; each is published at the first instant of its robot at or
  // after its time (robots with longer periods get theirs later, in order).
  for (std::size_t k = 0; k < sc_.tasks.size(); ++k) {
    const auto& ts = sc_.tasks[k];
    if (std::llround(ts.at * 1e6) > t) break;
    if (published_[k] || !isDue(ts.robot)) continue;
    published_[k] = true;
    out.push_back(taskMsg(ts, t, ++task_id_));
    if (ts.robot == sc_.end.robot && ts.has_goal && !sc_.end.has_goal) {
      goal_known_ = true;
      goal_[0] = ts.goal[0];
      goal_[1] = ts.goal[1];
      settle_start_ = -1;
    }
  }
  return out;
}

}  // namespace ms::sim
