// ms-intercept: parameters of the process and message <-> law types.
#pragma once

#include <optional>
#include <string>
#include <vector>

#include "motionstack/ball_state_t.hpp"
#include "motionstack/controller_cmd_t.hpp"
#include "motionstack/obstacle_list_t.hpp"
#include "motionstack/robot_state_t.hpp"
#include "motionstack/task_t.hpp"
#include "ms/intercept/intercept_controller.h"

namespace ms::intercept {

/// ms-intercept's params file: the controller's parameters (top level), the field, the
/// control period and where the obstacles come from.
struct ModuleConfig {
  ControllerParams ctl;
  Field field;
  double control_period_s = 0.02;
  // required: OBSTACLES of the same tick is waited for (range_fusion publishes one per
  // tick; deterministic in lock-step); optional: the previous tick's, if any; none: not
  // subscribed.
  std::string obstacles_input = "required";
  template <class A>
  void visit(A& a) {
    ctl.visit(a);
    a.group("field", field);
    a("control_period_s", control_period_s, "s");
    a("obstacles_input", obstacles_input, "required | optional | none");
  }
  template <class C>
  void check(C& c) const {
    ctl.check(c);
    c.group("field", field);
    c.require(control_period_s > 0, "control_period_s", "must be > 0");
    c.require(
        obstacles_input == "required" || obstacles_input == "optional" || obstacles_input == "none",
        "obstacles_input", "must be required, optional or none");
  }
};

RobotIn toRobot(const motionstack::robot_state_t& m);
/// A missing (rejected) ball state is an invalid one, with the reason.
BallIn toBall(const motionstack::ball_state_t* m);
std::vector<Circle> toObstacles(const motionstack::obstacle_list_t* m);
/// Applies an intercept task to a copy of the configured parameters; "" or the reason.
std::string applyTask(const motionstack::task_t& t, const ModuleConfig& cfg, ControllerParams* out);
void fillCommand(const Output& o, motionstack::controller_cmd_t* cmd);

/// The process around the controller: the current task and one command per tick.
class InterceptAdapter {
 public:
  explicit InterceptAdapter(const ModuleConfig& cfg) : cfg_(cfg), ctl_(cfg.ctl) {}
  /// A task (valid = passed the generic input check); returns why an intercept task is
  /// refused ("" otherwise).
  std::string onTask(const motionstack::task_t& t, bool valid, const std::string& why);
  /// `ball` / `obstacles` nullptr: rejected (or, for obstacles, not an input).
  void tick(int64_t utime, const motionstack::robot_state_t& st,
            const motionstack::ball_state_t* ball, const motionstack::obstacle_list_t* obstacles,
            motionstack::controller_cmd_t* cmd);

 private:
  ModuleConfig cfg_;
  InterceptController ctl_;
  bool have_task_ = false;
  std::string task_;
  std::string task_error_;  // why the current intercept task was refused ("" = accepted)
};

}  // namespace ms::intercept
