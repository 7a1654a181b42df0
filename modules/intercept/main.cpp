// ms-intercept: rolling-ball interception (seed 000 Section III) for an omni3 robot.
// Inputs: <robot>.STATE (tick), <robot>.BALL_STATE (same tick), <robot>.OBSTACLES (same
// tick; params obstacles_input: required | optional | none), <robot>.TASK. Output:
// <robot>.CMD_INTERCEPT every tick: IDLE (zeros) unless the task is "intercept"; ACTIVE / DONE
// (ball taken per ms::ballCaptured) / FAILED (task rejected, ball state invalid too long)
// otherwise, with `info` saying why. Thin adapter around InterceptController
// (intercept_controller.h).
#include <cmath>
#include <cstdio>
#include <optional>

#include "intercept_controller.h"
#include "motionstack/ball_state_t.hpp"
#include "motionstack/controller_cmd_t.hpp"
#include "motionstack/obstacle_list_t.hpp"
#include "motionstack/robot_state_t.hpp"
#include "motionstack/task_t.hpp"
#include "ms/cli.h"
#include "ms/log.h"
#include "ms/module.h"
#include "ms/node.h"
#include "ms/params.h"
#include "ms/tick_sync.h"

namespace mi = ms::intercept;

namespace {

struct Config {
  mi::ControllerParams ctl;
  mi::Field field;
  double control_period_s = 0.02;
  // required: OBSTACLES of the same tick is waited for (range_fusion publishes one per
  // tick; deterministic in lock-step); optional: the previous tick's, if any (arrival
  // order can matter); none: not subscribed.
  std::string obstacles_input = "required";
};

Config loadConfig(const std::string& file) {
  Config c;
  if (file.empty()) return c;
  const ms::Params y = ms::Params::load(file);
  if (y.isNull()) return c;
  y.requireOnly({"v_max",
                 "a_max",
                 "omega_max",
                 "k_theta",
                 "N",
                 "boost",
                 "robot_radius",
                 "ball_radius",
                 "d_I",
                 "lambda_nominal",
                 "lambda_min",
                 "lambda_max",
                 "deadband",
                 "at_I_pos_tol",
                 "at_I_vel_tol",
                 "brake_decel",
                 "speed_margin",
                 "ball_decel",
                 "pure_tracking",
                 "avoid_ball",
                 "ball_safe_margin",
                 "ready_dist",
                 "obstacle_margin",
                 "unreachable_reach",
                 "guard_decel",
                 "guard_margin",
                 "hold_slack",
                 "via_radius",
                 "via_clearance",
                 "cmd_lead_s",
                 "invalid_fail_s",
                 "done_ticks",
                 "field",
                 "control_period_s",
                 "obstacles_input"});
  auto& p = c.ctl;
  p.lim.v_max = y.get<double>("v_max", p.lim.v_max);
  p.lim.a_max = y.get<double>("a_max", p.lim.a_max);
  p.omega_max = y.get<double>("omega_max", p.omega_max);
  p.k_theta = y.get<double>("k_theta", p.k_theta);
  p.N = y.get<double>("N", p.N);
  p.boost = y.get<bool>("boost", p.boost);
  p.robot_radius = y.get<double>("robot_radius", p.robot_radius);
  p.ball_radius = y.get<double>("ball_radius", p.ball_radius);
  p.d_I = y.get<double>("d_I", p.d_I);
  p.lambda_nominal = y.get<double>("lambda_nominal", p.lambda_nominal);
  p.lambda_min = y.get<double>("lambda_min", p.lambda_min);
  p.lambda_max = y.get<double>("lambda_max", p.lambda_max);
  p.deadband = y.get<double>("deadband", p.deadband);
  p.at_I_pos_tol = y.get<double>("at_I_pos_tol", p.at_I_pos_tol);
  p.at_I_vel_tol = y.get<double>("at_I_vel_tol", p.at_I_vel_tol);
  p.brake_decel = y.get<double>("brake_decel", p.brake_decel);
  p.speed_margin = y.get<double>("speed_margin", p.speed_margin);
  p.ball_decel = y.get<double>("ball_decel", p.ball_decel);
  p.pure_tracking = y.get<bool>("pure_tracking", p.pure_tracking);
  p.avoid_ball = y.get<bool>("avoid_ball", p.avoid_ball);
  p.ball_safe_margin = y.get<double>("ball_safe_margin", p.ball_safe_margin);
  p.ready_dist = y.get<double>("ready_dist", p.ready_dist);
  p.obstacle_margin = y.get<double>("obstacle_margin", p.obstacle_margin);
  p.unreachable_reach = y.get<double>("unreachable_reach", p.unreachable_reach);
  p.guard_decel = y.get<double>("guard_decel", p.guard_decel);
  p.guard_margin = y.get<double>("guard_margin", p.guard_margin);
  p.hold_slack = y.get<double>("hold_slack", p.hold_slack);
  p.via_radius = y.get<double>("via_radius", p.via_radius);
  p.via_clearance = y.get<double>("via_clearance", p.via_clearance);
  p.cmd_lead_s = y.get<double>("cmd_lead_s", p.cmd_lead_s);
  p.invalid_fail_s = y.get<double>("invalid_fail_s", p.invalid_fail_s);
  p.done_ticks = y.get<int>("done_ticks", p.done_ticks);
  c.control_period_s = y.get<double>("control_period_s", c.control_period_s);
  c.obstacles_input = y.get<std::string>("obstacles_input", c.obstacles_input);
  if (c.obstacles_input != "required" && c.obstacles_input != "optional" &&
      c.obstacles_input != "none")
    y.fail("obstacles_input", "must be required, optional or none");
  if (y.has("field")) {
    const ms::Params f = y["field"];
    c.field.x_min = f.get<double>("x_min", c.field.x_min);
    c.field.x_max = f.get<double>("x_max", c.field.x_max);
    c.field.y_min = f.get<double>("y_min", c.field.y_min);
    c.field.y_max = f.get<double>("y_max", c.field.y_max);
  }
  if (!(p.lim.v_max > 0) || !(p.lim.a_max > 0) || !(p.N > 2) || !(p.d_I > 0) ||
      !(p.lambda_min > 0) || !(p.lambda_max > p.lambda_min) || !(c.control_period_s > 0))
    y.fail("",
           "intercept parameters out of range (v_max, a_max, d_I > 0; N > 2; "
           "0 < lambda_min < lambda_max; control_period_s > 0)");
  return c;
}

}  // namespace

int main(int argc, char** argv) {
  bool latest = false;
  ms::Cli cli("ms-intercept",
              "Ball interception (point tracking + IPNG + braking, seed 000 Sec. III): "
              "STATE + BALL_STATE (+ OBSTACLES, TASK) -> CMD_INTERCEPT.",
              "omni1");
  cli.flag("--latest", "fire on STATE with the latest BALL_STATE (real time / hardware)", &latest);
  cli.parse(argc, argv);
  ms::setLogName("ms-intercept");
  ms::installStopHandlers();

  Config cfg;
  if (!ms::loadModuleParams("ms-intercept", [&] { cfg = loadConfig(cli.params); })) return 2;

  ms::Node node(cli.lcm_url, "ms-intercept");
  if (!ms::startModuleNode(node, cli.robot)) return 1;
  const std::string cmd_chan = ms::channel(cli.robot, "CMD_INTERCEPT");
  const std::string task_chan = ms::channel(cli.robot, "TASK");

  mi::InterceptController ctl(cfg.ctl);
  std::optional<motionstack::task_t> task;
  std::string task_error;  // why the current intercept task was rejected ("" = accepted)
  int64_t last_utime = -1;
  int64_t last_state_utime = -1;  // newest STATE seen (for rejected inputs)
  int64_t bs_reject_utime = -1;   // tick whose BALL_STATE was rejected, and why
  std::string bs_reject_why;

  std::vector<std::string> required = {"STATE", "BALL_STATE"}, optional;
  if (cfg.obstacles_input == "required") required.push_back("OBSTACLES");
  if (cfg.obstacles_input == "optional") optional.push_back("OBSTACLES");
  ms::TickSync sync(
      latest ? ms::TickSync::Mode::Latest : ms::TickSync::Mode::Exact, {"STATE", "BALL_STATE"},
      {"OBSTACLES"},
      [&](int64_t utime, const ms::TickSync::Inputs& in) {
        const auto* st = in.get<motionstack::robot_state_t>("STATE");
        const auto* bs = in.get<motionstack::ball_state_t>("BALL_STATE");
        const auto* ob = in.get<motionstack::obstacle_list_t>("OBSTACLES");
        double dt = cfg.control_period_s;
        if (last_utime > 0 && utime > last_utime && utime - last_utime < 1000000)
          dt = (utime - last_utime) * 1e-6;
        last_utime = utime;

        motionstack::controller_cmd_t cmd{};
        cmd.utime = utime;
        cmd.ref_utime = utime;
        cmd.robot = cli.robot;
        cmd.controller = "INTERCEPT";
        cmd.status = motionstack::controller_cmd_t::IDLE;
        cmd.n_diag = 0;
        if (!task || task->task != "intercept") {
          ctl.reset();
          cmd.info = task ? "idle: task is '" + task->task + "'" : "idle: no task";
        } else if (!task_error.empty()) {
          cmd.status = motionstack::controller_cmd_t::FAILED;
          cmd.info = "task rejected: " + task_error;
        } else {
          mi::RobotIn r;
          r.p = {st->x, st->y};
          r.v = {st->vx, st->vy};
          r.theta = st->theta;
          r.omega = st->omega;
          mi::BallIn b;
          b.valid = bs->valid;
          b.p = {bs->x, bs->y};
          b.v = {bs->vx, bs->vy};
          b.a = {bs->ax, bs->ay};
          b.bounces = bs->bounces;
          if (!bs->valid)
            b.why = utime == bs_reject_utime ? "BALL_STATE rejected: " + bs_reject_why
                                             : "estimator reports valid=false";
          std::vector<mi::Circle> obs;
          if (ob)
            for (const auto& o : ob->obstacles) obs.push_back({{o.x, o.y}, {o.vx, o.vy}, o.r});
          const mi::Output out = ctl.step(utime * 1e-6, dt, r, b, obs);
          cmd.status = out.status == mi::Output::Done     ? motionstack::controller_cmd_t::DONE
                       : out.status == mi::Output::Failed ? motionstack::controller_cmd_t::FAILED
                                                          : motionstack::controller_cmd_t::ACTIVE;
          cmd.vx = out.v_body.x();
          cmd.vy = out.v_body.y();
          cmd.omega = out.omega;
          cmd.info = out.info;
          ms::setCmdDiag(&cmd, "phase", static_cast<double>(out.phase));
          ms::setCmdDiag(&cmd, "lambda", out.lambda);
          ms::setCmdDiag(&cmd, "lambda_lo", out.lambda_lo);
          ms::setCmdDiag(&cmd, "lambda_feasible", out.lambda_feasible ? 1.0 : 0.0);
          ms::setCmdDiag(&cmd, "ix", out.I.p.x());
          ms::setCmdDiag(&cmd, "iy", out.I.p.y());
          ms::setCmdDiag(&cmd, "ax", out.a.x());
          ms::setCmdDiag(&cmd, "ay", out.a.y());
          ms::setCmdDiag(&cmd, "avoiding", out.avoiding ? 1.0 : 0.0);
        }
        node.publish(cmd_chan, cmd);
      },
      "STATE");

  node.subscribe<motionstack::task_t>(
      task_chan, [&](const motionstack::task_t& t, const std::string& chan) {
        if (task && task->task_id == t.task_id && task->task == t.task) return;  // repeat
        task = t;
        task_error.clear();
        ctl.reset();
        if (t.task != "intercept") return;
        mi::TaskSettings s;
        s.pure_tracking = cfg.ctl.pure_tracking;
        s.N = cfg.ctl.N;
        s.lambda_nominal = cfg.ctl.lambda_nominal;
        s.d_I = cfg.ctl.d_I;
        s.boost = cfg.ctl.boost;
        task_error = mi::checkInterceptTask(t.has_goal, t.goal_x, t.goal_y, t.param_names,
                                            t.param_values, cfg.field, &s);
        if (!task_error.empty()) {
          node.reject(chan, task_error);  // counted and reported in NODE_STATUS
          return;
        }
        auto& p = ctl.params();
        p = cfg.ctl;
        p.pure_tracking = s.pure_tracking;
        p.N = s.N;
        p.lambda_nominal = s.lambda_nominal;
        p.d_I = s.d_I;
        p.boost = s.boost;
        ms::logInfo("intercept task %lld accepted (%s, N=%.2f, lambda_nominal=%.2f, d_I=%.2f)",
                    static_cast<long long>(t.task_id),
                    s.pure_tracking ? "pure tracking" : "combined PT + IPNG", s.N, s.lambda_nominal,
                    s.d_I);
      });
  // A rejected BALL_STATE / OBSTACLES (NaN, corrupt) must not stall the tick: they answer
  // the latest STATE, so a rejection stands for that tick's message (an invalid ball state:
  // hold still and say why; no obstacles).
  const std::string bs_chan = ms::channel(cli.robot, "BALL_STATE");
  const std::string obs_chan = ms::channel(cli.robot, "OBSTACLES");
  node.onReject([&](const std::string& chan, const std::string& why) {
    if (last_state_utime < 0) return;
    if (chan == bs_chan) {
      motionstack::ball_state_t none{};
      none.utime = last_state_utime;
      none.robot = cli.robot;
      none.valid = false;
      bs_reject_utime = last_state_utime;
      bs_reject_why = why;
      sync.push("BALL_STATE", last_state_utime, none);
    } else if (chan == obs_chan && cfg.obstacles_input == "required") {
      motionstack::obstacle_list_t none{};
      none.utime = last_state_utime;
      none.robot = cli.robot;
      none.n = 0;
      sync.push("OBSTACLES", last_state_utime, none);
    }
  });
  node.subscribe<motionstack::robot_state_t>(
      ms::channel(cli.robot, "STATE"),
      [&](const motionstack::robot_state_t& m, const std::string&) {
        last_state_utime = m.utime;
        sync.push("STATE", m.utime, m);
      });
  node.subscribe<motionstack::ball_state_t>(
      bs_chan, [&](const motionstack::ball_state_t& m, const std::string&) {
        sync.push("BALL_STATE", m.utime, m);
      });
  if (cfg.obstacles_input != "none")
    node.subscribe<motionstack::obstacle_list_t>(
        obs_chan, [&](const motionstack::obstacle_list_t& m, const std::string&) {
          sync.push("OBSTACLES", m.utime, m);
        });
  return node.run();
}
