// ms-posture: omni posture stabilization / tracking with obstacle avoidance.
//   in:  R.STATE (the tick), R.OBSTACLES (same utime, required unless
//        obstacles_input: none), R.TASK
//   out: R.CMD_POSTURE every tick (IDLE unless the task is stabilize / track)
#include <cmath>
#include <cstdio>

#include "ms/cli.h"
#include "ms/log.h"
#include "ms/module.h"
#include "ms/node.h"
#include "ms/posture/controller.h"
#include "ms/tick_sync.h"

namespace mt = motionstack;
namespace mp = ms::posture;

int main(int argc, char** argv) {
  ms::Cli cli("ms-posture",
              "Omni posture stabilization (eq. 2) and tracking (eq. 3) with tangent obstacle "
              "avoidance (seed 000 Sections II, V); publishes R.CMD_POSTURE every tick.",
              "omni1");
  cli.parse(argc, argv);
  ms::setLogName("ms-posture");
  ms::installStopHandlers();

  mp::Config cfg;
  std::string obstacles_input = "required";
  if (!ms::loadModuleParams("ms-posture", [&] {
        if (!cli.params.empty()) {
          const ms::Params p = ms::Params::load(cli.params);
          cfg = mp::Config::fromParams(p);
          obstacles_input = p.get<std::string>("obstacles_input", obstacles_input);
          if (obstacles_input != "required" && obstacles_input != "none")
            p.fail("obstacles_input", "must be required or none");
        }
      }))
    return 2;
  const bool use_obstacles = obstacles_input == "required";

  ms::Node node(cli.lcm_url, "ms-posture");
  if (!ms::startModuleNode(node, cli.robot)) return 1;
  const std::string ch_state = ms::channel(cli.robot, "STATE");
  const std::string ch_obs = ms::channel(cli.robot, "OBSTACLES");
  const std::string ch_task = ms::channel(cli.robot, "TASK");
  const std::string ch_cmd = ms::channel(cli.robot, "CMD_POSTURE");

  mp::Controller ctl(cfg);

  std::vector<std::string> required = {"state"};
  if (use_obstacles) required.push_back("obstacles");
  ms::TickSync sync(ms::TickSync::Mode::Exact, required, {},
                    [&](int64_t utime, const ms::TickSync::Inputs& in) {
                      const auto* st = in.get<mt::robot_state_t>("state");
                      mp::StateIn s;
                      s.t = utime * 1e-6;
                      s.x = st->x;
                      s.y = st->y;
                      s.theta = st->theta;
                      s.vx = st->vx;
                      s.vy = st->vy;
                      s.omega = st->omega;
                      std::vector<mp::ObstacleIn> obs;
                      if (const auto* ol = in.get<mt::obstacle_list_t>("obstacles"))
                        for (const auto& o : ol->obstacles)
                          obs.push_back({o.id, o.x, o.y, o.r, o.vx, o.vy});
                      const mp::Output o = ctl.step(s, obs);
                      mt::controller_cmd_t cmd;
                      cmd.utime = utime;
                      cmd.ref_utime = utime;
                      cmd.robot = cli.robot;
                      cmd.controller = "POSTURE";
                      cmd.status = static_cast<int8_t>(o.status);
                      cmd.vx = o.vx;
                      cmd.vy = o.vy;
                      cmd.omega = o.omega;
                      cmd.pan_rate = 0.0;
                      cmd.info = o.info;
                      cmd.n_diag = 0;
                      for (const auto& [k, v] : o.diag) ms::setCmdDiag(&cmd, k, v);
                      node.publish(ch_cmd, cmd);
                    });

  node.subscribe<mt::robot_state_t>(ch_state, [&](const mt::robot_state_t& m, const std::string&) {
    sync.push("state", m.utime, m);
  });
  if (use_obstacles)
    node.subscribe<mt::obstacle_list_t>(ch_obs,
                                        [&](const mt::obstacle_list_t& m, const std::string&) {
                                          sync.push("obstacles", m.utime, m);
                                        });
  node.subscribe<mt::task_t>(ch_task, [&](const mt::task_t& m, const std::string&) {
    mp::TaskIn t;
    t.task = m.task;
    t.has_goal = m.has_goal;
    t.goal_x = m.goal_x;
    t.goal_y = m.goal_y;
    t.goal_theta = m.goal_theta;
    for (int i = 0; i < m.n_params; ++i) t.params[m.param_names[i]] = m.param_values[i];
    const std::string why = ctl.setTask(t);
    if (!why.empty()) {
      node.reject(ch_task, why);
      ms::logWarn("%s", why.c_str());
    } else {
      ms::logInfo("task '%s' accepted", m.task.c_str());
    }
  });
  // A TASK that fails the generic input check (e.g. a NaN goal) never reaches the handler
  // above (ms::Node counts and drops it); a stabilize / track task rejected that way still
  // has to turn this controller to FAILED with the reason, so look at it here.
  struct RawTask {
    mp::Controller* ctl;
  } raw{&ctl};
  node.lcm().subscribeFunction(
      ch_task,
      +[](const lcm::ReceiveBuffer* rb, const std::string&, RawTask* r) {
        mt::task_t m;
        try {
          if (m.decode(rb->data, 0, rb->data_size) < 0) return;
        } catch (...) {
          return;
        }
        std::string why;
        if (ms::validate(m, &why)) return;  // handled by the guarded subscription
        if (m.task == "stabilize" || m.task == "track") r->ctl->fail(m.task + " rejected: " + why);
      },
      &raw);
  return node.run();
}
