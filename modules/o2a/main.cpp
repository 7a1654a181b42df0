// ms-o2a: R.STATE + R.FEATURES + R.CLOSEST_OBSTACLE (exact tick sync) -> R.CMD_O2A.
// Occlusion and obstacle avoidance of seed 002 (eqs. 8-13, o2a_law.h). Published every
// tick: IDLE unless the task is visual_servo (the arbiter blends it with VISUAL_SERVO).
#include <cmath>

#include "cart_params.h"
#include "motionstack/controller_cmd_t.hpp"
#include "ms/cli.h"
#include "ms/module.h"
#include "ms/node.h"
#include "ms/params.h"
#include "ms/tick_sync.h"
#include "o2a_law.h"

using motionstack::controller_cmd_t;

namespace {

void loadParams(const std::string& file, ms::cart::Geometry* g, ms::cart::O2aParams* p) {
  if (file.empty()) return;
  const ms::Params P = ms::Params::load(file);
  ms::cart::loadGeometry(P, g);
  p->lambda = P.get<double>("lambda", p->lambda);
  p->beta = P.get<double>("beta", p->beta);
  p->k = P.get<double>("k", p->k);
  p->d0 = P.get<double>("d0", p->d0);
  p->v_follow = P.get<double>("v_follow", p->v_follow);
  p->lambda_pan = P.get<double>("lambda_pan", p->lambda_pan);
  p->D_plus = P.get<double>("D_plus", p->D_plus);
  p->D_minus = P.get<double>("D_minus", p->D_minus);
  p->Ts = P.get<double>("Ts", p->Ts);
  p->gradient_v = P.get<bool>("gradient_v", p->gradient_v);
  p->max_step = P.get<double>("max_step", p->max_step);
  p->image_width = P.get<double>("image_width", p->image_width);
  p->v_max = P.get<double>("v_max", p->v_max);
  p->omega_max = P.get<double>("omega_max", p->omega_max);
  p->pan_rate_max = P.get<double>("pan_rate_max", p->pan_rate_max);
  if (!(p->image_width > 0)) P.fail("image_width", "must be positive");
}

}  // namespace

int main(int argc, char** argv) {
  ms::Cli cli("ms-o2a", "Cart occlusion + obstacle avoidance (seed 002 eqs. 8-13).", "cart1");
  double fx_default = 500.0;
  cli.option("--fx", "PX", "focal length used when the features do not reveal it", &fx_default);
  cli.parse(argc, argv);
  ms::setLogName("ms-o2a");
  ms::installStopHandlers();
  ms::cart::Geometry geom;
  ms::cart::O2aParams prm;
  if (!ms::loadModuleParams("ms-o2a", [&] { loadParams(cli.params, &geom, &prm); })) return 2;
  ms::Node node(cli.lcm_url, "ms-o2a");
  if (!ms::startModuleNode(node, cli.robot)) return 1;
  const std::string robot = cli.robot;
  const std::string out_ch = ms::channel(robot, "CMD_O2A");
  const ms::cart::O2a law(geom, prm);
  std::string task;

  ms::TickSync sync(ms::TickSync::Mode::Exact, {"state", "features", "obstacle"}, {},
                    [&](int64_t utime, const ms::TickSync::Inputs& in) {
                      const auto* st = in.get<motionstack::robot_state_t>("state");
                      const auto* f = in.get<motionstack::image_features_t>("features");
                      const auto* ob = in.get<motionstack::closest_obstacle_t>("obstacle");
                      controller_cmd_t c{};
                      c.utime = utime;
                      c.ref_utime = utime;
                      c.robot = robot;
                      c.controller = "O2A";
                      c.status = controller_cmd_t::IDLE;
                      if (task != "visual_servo") {
                        c.info = task.empty() ? "no task" : "task " + task + " is not visual_servo";
                        node.publish(out_ch, c);
                        return;
                      }
                      ms::cart::O2aInput x;
                      x.pan = st->pan;
                      x.fx = fx_default;
                      int i0 = -1, i1 = -1;
                      for (int i = 0; i < f->n_points; ++i) {
                        ms::cart::ImagePoint p;
                        p.visible = f->visible[i];
                        p.u = f->u[i];
                        p.x = f->x[i];
                        p.Z = f->Z[i];
                        x.points.push_back(p);
                        if (p.visible) (i0 < 0 ? i0 : i1) = i;
                      }
                      // The focal length from two visible points (u = fx x + cx), else the option.
                      if (i0 >= 0 && i1 >= 0 && std::abs(f->x[i1] - f->x[i0]) > 1e-3) {
                        const double fx = (f->u[i1] - f->u[i0]) / (f->x[i1] - f->x[i0]);
                        if (std::isfinite(fx) && fx > 0) x.fx = fx;
                      }
                      for (const auto& o : f->occluders)
                        x.occluders.push_back({o.u_left, o.u_right, o.depth});
                      x.obstacle.valid = ob->valid;
                      x.obstacle.d_ob = ob->d_ob;
                      x.obstacle.alpha = ob->alpha;
                      x.obstacle.R = ob->R;
                      x.obstacle.sigma = ob->sigma;
                      const ms::cart::O2aOutput o = law.compute(x);
                      c.status = controller_cmd_t::ACTIVE;
                      c.vx = o.qdot(0);
                      c.omega = o.qdot(1);
                      c.pan_rate = o.qdot(2);
                      c.info = o.mode + (o.scaled ? " (scaled into limits)" : "");
                      ms::setCmdDiag(&c, "D_occ", o.occ.present ? o.occ.D_occ : -1.0);
                      ms::setCmdDiag(&c, "D_bord", o.occ.present ? o.occ.D_bord : -1.0);
                      ms::setCmdDiag(&c, "e_occ0", o.e_occ(0));
                      ms::setCmdDiag(&c, "e_occ1", o.e_occ(1));
                      ms::setCmdDiag(&c, "h_ob", o.h_ob);
                      ms::setCmdDiag(&c, "d_ob", ob->valid ? ob->d_ob : -1.0);
                      node.publish(out_ch, c);
                    });

  node.subscribe<motionstack::robot_state_t>(
      ms::channel(robot, "STATE"), [&](const motionstack::robot_state_t& m, const std::string&) {
        sync.push("state", m.utime, m);
      });
  node.subscribe<motionstack::image_features_t>(
      ms::channel(robot, "FEATURES"),
      [&](const motionstack::image_features_t& m, const std::string&) {
        sync.push("features", m.utime, m);
      });
  node.subscribe<motionstack::closest_obstacle_t>(
      ms::channel(robot, "CLOSEST_OBSTACLE"),
      [&](const motionstack::closest_obstacle_t& m, const std::string& ch) {
        if (m.valid && (m.sigma < -1 || m.sigma > 1)) {
          node.reject(ch, "sigma must be -1, 0 or +1");
          return;
        }
        sync.push("obstacle", m.utime, m);
      });
  node.subscribe<motionstack::task_t>(
      ms::channel(robot, "TASK"),
      [&](const motionstack::task_t& t, const std::string&) { task = t.task; });
  return node.run();
}
