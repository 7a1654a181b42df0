// ms-visual-servo: R.STATE + R.FEATURES (exact tick sync) -> R.CMD_VISUAL_SERVO.
// Nominal IBVS of seed 002 (eqs. 2-7, ibvs.h). IDLE unless the task is visual_servo;
// DONE while the RMS image error is below done_px (the small command keeps refining).
#include <memory>

#include "cart_params.h"
#include "ibvs.h"
#include "motionstack/controller_cmd_t.hpp"
#include "ms/cli.h"
#include "ms/module.h"
#include "ms/node.h"
#include "ms/params.h"
#include "ms/tick_sync.h"

using motionstack::controller_cmd_t;

namespace {

void loadParams(const std::string& file, ms::cart::Geometry* g, ms::cart::IbvsParams* p) {
  if (file.empty()) return;
  const ms::Params P = ms::Params::load(file);
  ms::cart::loadGeometry(P, g);
  p->lambda = P.get<double>("lambda", p->lambda);
  p->Z_star = P.get<double>("Z_star", p->Z_star);
  p->square = P.get<double>("square", p->square);
  p->target_dz = P.get<double>("target_dz", p->target_dz);
  p->fx = P.get<double>("fx", p->fx);
  p->done_px = P.get<double>("done_px", p->done_px);
  p->v_max = P.get<double>("v_max", p->v_max);
  p->omega_max = P.get<double>("omega_max", p->omega_max);
  p->pan_rate_max = P.get<double>("pan_rate_max", p->pan_rate_max);
  if (P.has("s_star")) {  // explicit desired features (x0, y0, ..., x3, y3), normalized
    const auto v = P.get<std::vector<double>>("s_star");
    if (v.size() != 8) P.fail("s_star", "needs 8 numbers (x, y of the 4 points)");
    p->explicit_s_star = true;
    for (int i = 0; i < 8; ++i) p->s_star(i) = v[i];
  }
  if (!(p->Z_star > 0)) P.fail("Z_star", "must be positive");
}

}  // namespace

int main(int argc, char** argv) {
  ms::Cli cli("ms-visual-servo", "Cart nominal visual servoing (seed 002 eqs. 2-7).", "cart1");
  cli.parse(argc, argv);
  ms::setLogName("ms-visual-servo");
  ms::installStopHandlers();
  ms::cart::Geometry geom;
  ms::cart::IbvsParams base;
  if (!ms::loadModuleParams("ms-visual-servo", [&] { loadParams(cli.params, &geom, &base); }))
    return 2;
  ms::Node node(cli.lcm_url, "ms-visual-servo");
  if (!ms::startModuleNode(node, cli.robot)) return 1;
  const std::string robot = cli.robot;
  const std::string out_ch = ms::channel(robot, "CMD_VISUAL_SERVO");

  ms::cart::IbvsParams cur = base;
  auto law = std::make_unique<ms::cart::Ibvs>(geom, cur);
  std::string task = "";

  ms::TickSync sync(
      ms::TickSync::Mode::Exact, {"state", "features"}, {},
      [&](int64_t utime, const ms::TickSync::Inputs& in) {
        const auto* st = in.get<motionstack::robot_state_t>("state");
        const auto* f = in.get<motionstack::image_features_t>("features");
        controller_cmd_t c{};
        c.utime = utime;
        c.ref_utime = utime;
        c.robot = robot;
        c.controller = "VISUAL_SERVO";
        c.status = controller_cmd_t::IDLE;
        c.n_diag = 0;
        if (task != "visual_servo") {
          c.info = task.empty() ? "no task" : "task " + task + " is not visual_servo";
        } else if (f->n_points != 4) {
          c.status = controller_cmd_t::FAILED;
          c.info = "features carry " + std::to_string(f->n_points) + " points, need 4";
        } else {
          Eigen::Matrix<double, 8, 1> s;
          std::array<bool, 4> vis{};
          for (int i = 0; i < 4; ++i) {
            vis[i] = f->visible[i];
            s(2 * i) = vis[i] ? f->x[i] : 0.0;
            s(2 * i + 1) = vis[i] ? f->y[i] : 0.0;
          }
          const ms::cart::IbvsOutput o = law->compute(s, st->pan, vis);
          if (!o.ok) {
            c.status = controller_cmd_t::ACTIVE;
            c.info = "target lost (fewer than 2 points): holding still";
          } else {
            c.vx = o.qdot(0);
            c.omega = o.qdot(1);
            c.pan_rate = o.qdot(2);
            const bool done = o.n_visible == 4 && o.rms_px < cur.done_px;
            c.status = done ? controller_cmd_t::DONE : controller_cmd_t::ACTIVE;
            c.info = done ? "visual error below threshold"
                          : (o.n_visible < 4 ? "servoing on visible points" : "servoing");
            if (o.scaled) c.info += " (scaled into limits)";
            ms::setCmdDiag(&c, "rms_px", o.rms_px);
            ms::setCmdDiag(&c, "e0", o.e(0));
            ms::setCmdDiag(&c, "e1", o.e(1));
            ms::setCmdDiag(&c, "e2", o.e(2));
            ms::setCmdDiag(&c, "n_visible", o.n_visible);
          }
        }
        node.publish(out_ch, c);
      });

  node.subscribe<motionstack::robot_state_t>(
      ms::channel(robot, "STATE"), [&](const motionstack::robot_state_t& m, const std::string&) {
        sync.push("state", m.utime, m);
      });
  node.subscribe<motionstack::image_features_t>(
      ms::channel(robot, "FEATURES"),
      [&](const motionstack::image_features_t& m, const std::string& ch) {
        if (m.n_points != 4 && m.n_points != 0) {
          node.reject(ch, "n_points must be 4");
          return;
        }
        sync.push("features", m.utime, m);
      });
  node.subscribe<motionstack::task_t>(
      ms::channel(robot, "TASK"), [&](const motionstack::task_t& t, const std::string& ch) {
        ms::cart::IbvsParams p = base;
        p.lambda = ms::taskParam(t, "lambda_vs", p.lambda);
        p.Z_star = ms::taskParam(t, "Z_star", p.Z_star);
        p.target_dz = ms::taskParam(t, "target_dz", p.target_dz);
        p.square = ms::taskParam(t, "square", p.square);
        if (!(p.Z_star > 0) || !(p.lambda > 0) || !(p.square > 0)) {
          node.reject(ch, "visual_servo task parameters must be positive");
          return;
        }
        task = t.task;
        cur = p;
        law = std::make_unique<ms::cart::Ibvs>(geom, cur);
      });
  return node.run();
}
