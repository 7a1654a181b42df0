#include "translate.h"

#include "ms/log.h"
#include "ms/validate.h"

namespace ms::intercept {

RobotIn toRobot(const motionstack::robot_state_t& m) {
  RobotIn r;
  r.p = {m.x, m.y};
  r.v = {m.vx, m.vy};
  r.theta = m.theta;
  r.omega = m.omega;
  return r;
}

BallIn toBall(const motionstack::ball_state_t* m) {
  BallIn b;
  if (!m) {
    b.valid = false;
    b.why = "BALL_STATE rejected (see NODE_STATUS)";
    return b;
  }
  b.valid = m->valid;
  b.p = {m->x, m->y};
  b.v = {m->vx, m->vy};
  b.a = {m->ax, m->ay};
  b.bounces = m->bounces;
  if (!m->valid) b.why = "estimator reports valid=false";
  return b;
}

std::vector<Circle> toObstacles(const motionstack::obstacle_list_t* m) {
  std::vector<Circle> obs;
  if (m)
    for (const auto& o : m->obstacles) obs.push_back({{o.x, o.y}, {o.vx, o.vy}, o.r});
  return obs;
}

std::string applyTask(const motionstack::task_t& t, const ModuleConfig& cfg,
                      ControllerParams* out) {
  TaskSettings s;
  s.pure_tracking = cfg.ctl.pure_tracking;
  s.N = cfg.ctl.N;
  s.lambda_nominal = cfg.ctl.lambda_nominal;
  s.d_I = cfg.ctl.d_I;
  s.boost = cfg.ctl.boost;
  const std::string why = checkInterceptTask(t.has_goal, t.goal_x, t.goal_y, t.param_names,
                                             t.param_values, cfg.field, &s);
  if (!why.empty()) return why;
  *out = cfg.ctl;
  out->pure_tracking = s.pure_tracking;
  out->N = s.N;
  out->lambda_nominal = s.lambda_nominal;
  out->d_I = s.d_I;
  out->boost = s.boost;
  return "";
}

void fillCommand(const Output& out, motionstack::controller_cmd_t* cmd) {
  cmd->status = out.status == Output::Done     ? motionstack::controller_cmd_t::DONE
                : out.status == Output::Failed ? motionstack::controller_cmd_t::FAILED
                                               : motionstack::controller_cmd_t::ACTIVE;
  cmd->vx = out.v_body.x();
  cmd->vy = out.v_body.y();
  cmd->omega = out.omega;
  cmd->info = out.info;
  ms::setCmdDiag(cmd, "phase", static_cast<double>(out.phase));
  ms::setCmdDiag(cmd, "lambda", out.lambda);
  ms::setCmdDiag(cmd, "lambda_lo", out.lambda_lo);
  ms::setCmdDiag(cmd, "lambda_feasible", out.lambda_feasible ? 1.0 : 0.0);
  ms::setCmdDiag(cmd, "ix", out.I.p.x());
  ms::setCmdDiag(cmd, "iy", out.I.p.y());
  ms::setCmdDiag(cmd, "ax", out.a.x());
  ms::setCmdDiag(cmd, "ay", out.a.y());
  ms::setCmdDiag(cmd, "avoiding", out.avoiding ? 1.0 : 0.0);
  if (out.has_tangent) {
    ms::setCmdDiag(cmd, "tangent_x", out.tangent.x());
    ms::setCmdDiag(cmd, "tangent_y", out.tangent.y());
  }
}

std::string InterceptAdapter::onTask(const motionstack::task_t& t, bool valid,
                                     const std::string& why) {
  have_task_ = true;
  task_ = t.task;
  task_error_ = valid ? "" : why;
  ctl_.reset();
  if (!valid || t.task != "intercept") return "";
  task_error_ = applyTask(t, cfg_, &ctl_.params());
  if (!task_error_.empty()) return task_error_;
  const auto& p = ctl_.params();
  logInfo("intercept task %lld accepted (%s, N=%.2f, lambda_nominal=%.2f, d_I=%.2f)",
          static_cast<long long>(t.task_id),
          p.pure_tracking ? "pure tracking" : "combined PT + IPNG", p.N, p.lambda_nominal, p.d_I);
  return "";
}

void InterceptAdapter::tick(int64_t utime, const motionstack::robot_state_t& st,
                            const motionstack::ball_state_t* ball,
                            const motionstack::obstacle_list_t* obstacles,
                            motionstack::controller_cmd_t* cmd) {
  // The law's period is the configured control period, not the gap to the previous
  // fired tick: which ticks fire (one given up when an input came late, under load)
  // depends on arrival, and the gap fed the look-ahead of the IPNG -> PT switch, the jump
  // test and the brake step — the run-to-run differences of omni_intercept (issue 12).
  const double dt = cfg_.control_period_s;
  if (!have_task_ || task_ != "intercept") {
    ctl_.reset();
    cmd->info = have_task_ ? "idle: task is '" + task_ + "'" : "idle: no task";
  } else if (!task_error_.empty()) {
    cmd->status = motionstack::controller_cmd_t::FAILED;
    cmd->info = "task rejected: " + task_error_;
  } else {
    fillCommand(ctl_.step(utime * 1e-6, dt, toRobot(st), toBall(ball), toObstacles(obstacles)),
                cmd);
  }
}

}  // namespace ms::intercept
