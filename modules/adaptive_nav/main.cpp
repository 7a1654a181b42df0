// ms-adaptive-nav: the diffdrive adaptive-navigation controller (seed 001) as a process.
//
// Inputs:  R.STATE, R.RANGES3_FUSED (exact TickSync on the STATE utime), R.TASK.
// Output:  R.CMD_ADAPTIVE_NAV (controller_cmd_t) for every tick: IDLE unless the current
//          task is `navigate`; ACTIVE while navigating; DONE once the final mode has brought
//          v to zero; FAILED (zeros, reason in info) for a navigate task that has no goal, a
//          non-finite goal or bad parameters. vx = v, omega = theta_dot.
// Params (--params FILE, top-level keys): v, r_min, eta (<= 0: v / r_min),
//          eta_avoid_scale, hold_wall_direction, side_wall_tracking, corridor_half_width,
//          default_period_s. A navigate task's params v, r_min, eta,
//          eta_avoid_scale override them.
#include <cmath>
#include <cstdio>
#include <functional>
#include <memory>
#include <optional>

#include "controller.h"
#include "motionstack/controller_cmd_t.hpp"
#include "motionstack/range_scan_t.hpp"
#include "motionstack/robot_state_t.hpp"
#include "motionstack/task_t.hpp"
#include "ms/cli.h"
#include "ms/geometry.h"
#include "ms/log.h"
#include "ms/module.h"
#include "ms/node.h"
#include "ms/params.h"
#include "ms/tick_sync.h"
#include "ms/validate.h"

using motionstack::controller_cmd_t;
using ms::adaptive_nav::Controller;
using ms::adaptive_nav::NavOutput;
using ms::adaptive_nav::NavParams;

namespace {

NavParams loadParams(const std::string& file) {
  if (file.empty()) return NavParams{};
  return NavParams::fromParams(ms::Params::load(file));
}

/// Why a navigate task cannot be run ("" when it can); fills *p from the task params.
std::string checkNavigate(const motionstack::task_t& t, const NavParams& base, NavParams* p) {
  if (!t.has_goal) return "navigate task without a goal (has_goal=false)";
  if (!std::isfinite(t.goal_x) || !std::isfinite(t.goal_y))
    return "navigate task with a non-finite goal";
  *p = base;
  p->v = ms::taskParam(t, "v", base.v);
  p->r_min = ms::taskParam(t, "r_min", base.r_min);
  p->eta = ms::taskParam(t, "eta", base.eta);
  p->eta_avoid_scale = ms::taskParam(t, "eta_avoid_scale", base.eta_avoid_scale);
  if (!(p->eta_avoid_scale > 0)) return "navigate task param eta_avoid_scale must be > 0";
  if (!(p->v > 0) || !std::isfinite(p->v)) return "navigate task param v must be > 0";
  if (!(p->r_min > 0) || !std::isfinite(p->r_min)) return "navigate task param r_min must be > 0";
  if (!std::isfinite(p->eta)) return "navigate task param eta must be finite";
  return "";
}

}  // namespace

int main(int argc, char** argv) {
  ms::Cli cli("ms-adaptive-nav",
              "Adaptive navigation with three distance sensors (Fujimori et al. 1997): "
              "STATE + RANGES3_FUSED + TASK(navigate) -> CMD_ADAPTIVE_NAV.");
  cli.parse(argc, argv);
  ms::setLogName("ms-adaptive-nav");
  ms::installStopHandlers();
  NavParams base;
  if (!ms::loadModuleParams("ms-adaptive-nav", [&] { base = loadParams(cli.params); })) return 2;

  ms::Node node(cli.lcm_url, "ms-adaptive-nav");
  const std::string& robot = cli.robot;
  if (!ms::startModuleNode(node, robot)) return 1;
  const std::string ch_state = ms::channel(robot, "STATE");
  const std::string ch_ranges = ms::channel(robot, "RANGES3_FUSED");
  const std::string ch_task = ms::channel(robot, "TASK");
  const std::string ch_cmd = ms::channel(robot, "CMD_ADAPTIVE_NAV");

  Controller ctl(base);
  int8_t status = controller_cmd_t::IDLE;
  std::string info = "idle: no navigate task";
  int64_t task_id = -1;
  int last_mode = -1;
  std::optional<NavOutput> final_out;  // last final-mode output, kept for DONE diagnostics

  auto fail = [&](const std::string& why, int64_t id) {
    ctl.stop();
    status = controller_cmd_t::FAILED;
    info = why;
    task_id = id;
    ms::logWarn("%s: %s", ch_task.c_str(), why.c_str());
  };

  auto onTask = [&](const motionstack::task_t& t) {
    if (t.task != "navigate") {
      ctl.stop();
      status = controller_cmd_t::IDLE;
      info = "idle: task '" + t.task + "' is not navigate";
      task_id = t.task_id;
      return;
    }
    // A repeated navigate task (same id, e.g. the sim re-sending its first instant) must not
    // restart a running or finished one; after FAILED a corrected task may reuse the id.
    if (t.task_id == task_id && task_id >= 0 &&
        (status == controller_cmd_t::ACTIVE || status == controller_cmd_t::DONE))
      return;
    NavParams p;
    const std::string why = checkNavigate(t, base, &p);
    if (!why.empty()) {
      node.reject(ch_task, why);
      fail(why, t.task_id);
      return;
    }
    ctl.start(t.goal_x, t.goal_y, p);
    status = controller_cmd_t::ACTIVE;
    info = "navigating";
    task_id = t.task_id;
    last_mode = -1;
    final_out.reset();
    ms::logInfo("navigate to (%.3f, %.3f): v=%.3f m/s r_min=%.3f m eta=%.3f 1/s", t.goal_x,
                t.goal_y, p.v, p.r_min, p.etaValue());
  };
  node.subscribe<motionstack::task_t>(
      ch_task, [&](const motionstack::task_t& t, const std::string&) { onTask(t); });
  // ms::Node drops a task that fails validation (e.g. a NaN goal) before our handler sees
  // it; a navigate task must still turn into FAILED with the reason, so we look at the raw
  // message too (decode guarded; the Node has already counted the rejection).
  struct RawTask {
    std::function<void(const lcm::ReceiveBuffer*)> fn;
    void handle(const lcm::ReceiveBuffer* rb, const std::string&) { fn(rb); }
  };
  auto raw = std::make_unique<RawTask>();
  raw->fn = [&](const lcm::ReceiveBuffer* rb) {
    motionstack::task_t t;
    try {
      if (t.decode(rb->data, 0, rb->data_size) < 0) return;
    } catch (...) {
      return;
    }
    std::string why;
    if (t.task == "navigate" && !ms::validate(t, &why))
      fail("navigate task rejected: " + why, t.task_id);
  };
  node.lcm().subscribe(ch_task, &RawTask::handle, raw.get());

  ms::TickSync sync(ms::TickSync::Mode::Exact, {"state", "ranges"}, {},
                    [&](int64_t utime, const ms::TickSync::Inputs& in) {
                      const auto* s = in.get<motionstack::robot_state_t>("state");
                      const auto* r = in.get<motionstack::range_scan_t>("ranges");
                      controller_cmd_t c{};
                      c.utime = utime;
                      c.ref_utime = utime;
                      c.robot = robot;
                      c.controller = "ADAPTIVE_NAV";
                      c.n_diag = 0;
                      ms::adaptive_nav::Ranges3 rr{r->ranges[0], r->ranges[1], r->ranges[2]};
                      ms::setCmdDiag(&c, "d_c", rr.dc);
                      ms::setCmdDiag(&c, "d_l", rr.dl);
                      ms::setCmdDiag(&c, "d_r", rr.dr);
                      ms::setCmdDiag(&c, "theta", s->theta);
                      if (ctl.active()) {
                        const ms::adaptive_nav::SensorGeometry g{r->angles[1], r->origin_radius};
                        const NavOutput o = ctl.step(utime, s->x, s->y, s->theta, rr, g);
                        c.vx = o.v;
                        c.omega = o.omega;
                        const int mode = static_cast<int>(o.mode);
                        if (o.done) {
                          ctl.stop();
                          status = controller_cmd_t::DONE;
                          char buf[160];
                          std::snprintf(buf, sizeof buf,
                                        "arrived (final mode over): e_f predicted %.4f m", o.e_f);
                          info = buf;
                          ms::logInfo("%s", buf);
                        } else {
                          status = controller_cmd_t::ACTIVE;
                          info = std::string(ms::adaptive_nav::modeName(o.mode)) + " (" +
                                 ms::adaptive_nav::detectionName(o.detection) + ")";
                          if (mode != last_mode)
                            ms::logInfo(
                                "t=%.2f s mode %s rho=%.3f m theta=%.3f theta_t=%.3f theta_d=%.3f",
                                utime * 1e-6, info.c_str(), o.rho, o.theta, o.theta_t, o.theta_d);
                        }
                        last_mode = mode;
                        if (o.mode == ms::adaptive_nav::Mode::Final) final_out = o;
                        ms::setCmdDiag(&c, "mode", mode);
                        ms::setCmdDiag(&c, "detection", static_cast<int>(o.detection));
                        ms::setCmdDiag(&c, "theta_t", o.theta_t);
                        ms::setCmdDiag(&c, "theta_a", o.theta_a);
                        ms::setCmdDiag(&c, "theta_d", o.theta_d);
                        ms::setCmdDiag(&c, "E", o.E);
                        ms::setCmdDiag(&c, "dE_dt", o.E_dot);
                        ms::setCmdDiag(&c, "rho", o.rho);
                        ms::setCmdDiag(&c, "v", o.v);
                        ms::setCmdDiag(&c, "t_f", o.t_f);
                        ms::setCmdDiag(&c, "theta_f", o.theta_f);
                        ms::setCmdDiag(&c, "theta_t_f", o.theta_t_f);
                        ms::setCmdDiag(&c, "rho_f", o.rho_f);
                        ms::setCmdDiag(&c, "e_f", o.e_f);
                        ms::setCmdDiag(&c, "r_min", ctl.params().r_min);
                        ms::setCmdDiag(&c, "eta", ctl.params().etaValue());
                        ms::setCmdDiag(&c, "eta_avoid", ctl.params().etaAvoid());
                      } else {
                        ms::setCmdDiag(&c, "mode", -1);
                        if (status == controller_cmd_t::DONE && final_out) {
                          ms::setCmdDiag(&c, "t_f", final_out->t_f);
                          ms::setCmdDiag(&c, "theta_f", final_out->theta_f);
                          ms::setCmdDiag(&c, "theta_t_f", final_out->theta_t_f);
                          ms::setCmdDiag(&c, "rho_f", final_out->rho_f);
                          ms::setCmdDiag(&c, "e_f", final_out->e_f);
                          ms::setCmdDiag(&c, "r_min", ctl.params().r_min);
                        }
                      }
                      c.status = status;
                      c.info = info;
                      node.publish(ch_cmd, c);
                    });

  node.subscribe<motionstack::robot_state_t>(
      ch_state, [&](const motionstack::robot_state_t& m, const std::string&) {
        sync.push("state", m.utime, m);
      });
  node.subscribe<motionstack::range_scan_t>(
      ch_ranges, [&](const motionstack::range_scan_t& m, const std::string& chan) {
        if (m.n != 3) {
          node.reject(chan, "RANGES3_FUSED must have n=3, got n=" + std::to_string(m.n));
          return;
        }
        const double psi = m.angles[1];
        if (std::fabs(m.angles[0]) > 1e-6 || !(psi > 0 && psi < ms::kPi / 2) ||
            std::fabs(m.angles[2] + psi) > 1e-6 || m.origin_radius < 0) {
          node.reject(chan,
                      "RANGES3_FUSED beams must be centre 0, left +psi, right -psi "
                      "(0 < psi < pi/2), origin_radius >= 0");
          return;
        }
        sync.push("ranges", m.utime, m);
      });
  return node.run();
}
