// ms-ball-estimator: <robot>.BALL_DETECTION -> <robot>.BALL_STATE every tick.
// Thin adapter around ms::ball::BallFilter (ball_filter.h): decode -> validate -> filter
// -> encode -> publish. Synchronised in exact mode on the STATE utime (one BALL_STATE per
// STATE tick, also when nothing is seen: valid=false).
#include <cstdio>

#include "ball_filter.h"
#include "motionstack/ball_detection_t.hpp"
#include "motionstack/ball_state_t.hpp"
#include "motionstack/robot_state_t.hpp"
#include "ms/cli.h"
#include "ms/log.h"
#include "ms/module.h"
#include "ms/node.h"
#include "ms/params.h"
#include "ms/tick_sync.h"

namespace {

ms::ball::FilterParams loadParams(const std::string& file) {
  ms::ball::FilterParams p;
  if (file.empty()) return p;
  const ms::Params y = ms::Params::load(file);
  if (y.isNull()) return p;
  y.requireOnly({"decel", "accel_noise", "default_sigma", "init_speed_sigma", "gate_nis",
                 "outlier_count", "timeout_s", "min_updates", "max_dt"});
  p.decel = y.get<double>("decel", p.decel);
  p.accel_noise = y.get<double>("accel_noise", p.accel_noise);
  p.default_sigma = y.get<double>("default_sigma", p.default_sigma);
  p.init_speed_sigma = y.get<double>("init_speed_sigma", p.init_speed_sigma);
  p.gate_nis = y.get<double>("gate_nis", p.gate_nis);
  p.outlier_count = y.get<int>("outlier_count", p.outlier_count);
  p.timeout_s = y.get<double>("timeout_s", p.timeout_s);
  p.min_updates = y.get<int>("min_updates", p.min_updates);
  p.max_dt = y.get<double>("max_dt", p.max_dt);
  if (p.decel < 0 || p.accel_noise <= 0 || p.default_sigma <= 0 || p.outlier_count < 1 ||
      p.timeout_s <= 0 || p.min_updates < 1 || p.max_dt <= 0)
    y.fail("",
           "ball_estimator parameters out of range (decel>=0, accel_noise>0, "
           "default_sigma>0, outlier_count>=1, timeout_s>0, min_updates>=1, max_dt>0)");
  return p;
}

}  // namespace

int main(int argc, char** argv) {
  bool latest = false;
  ms::Cli cli("ms-ball-estimator",
              "Ball Kalman filter (rolling friction, bounce detection): BALL_DETECTION -> "
              "BALL_STATE, one per STATE tick.",
              "omni1");
  cli.flag("--latest", "fire on STATE with the latest detection (real time / hardware)", &latest);
  cli.parse(argc, argv);
  ms::setLogName("ms-ball-estimator");
  ms::installStopHandlers();

  ms::ball::FilterParams prm;
  if (!ms::loadModuleParams("ms-ball-estimator", [&] { prm = loadParams(cli.params); })) return 2;

  ms::Node node(cli.lcm_url, "ms-ball-estimator");
  if (!ms::startModuleNode(node, cli.robot)) return 1;
  const std::string out_chan = ms::channel(cli.robot, "BALL_STATE");
  ms::ball::BallFilter filter(prm);
  int64_t last_det_utime = -1;  // latest mode: never fuse the same detection twice

  ms::TickSync sync(
      latest ? ms::TickSync::Mode::Latest : ms::TickSync::Mode::Exact, {"STATE", "BALL_DETECTION"},
      {},
      [&](int64_t utime, const ms::TickSync::Inputs& in) {
        const auto* d = in.get<motionstack::ball_detection_t>("BALL_DETECTION");
        const int64_t du = in.utimeOf("BALL_DETECTION");
        const bool fresh = d && (latest ? du != last_det_utime : du == utime);
        const bool det = d && d->detected && fresh;
        if (d) last_det_utime = du;
        const auto& e = filter.step(utime * 1e-6, det,
                                    det ? Eigen::Vector2d(d->x, d->y) : Eigen::Vector2d::Zero(),
                                    det ? d->sigma : 0.0);
        motionstack::ball_state_t m{};
        m.utime = utime;
        m.robot = cli.robot;
        m.valid = e.valid;
        m.x = e.p.x();
        m.y = e.p.y();
        m.vx = e.v.x();
        m.vy = e.v.y();
        m.ax = e.a.x();
        m.ay = e.a.y();
        for (int r = 0; r < 6; ++r)
          for (int c = 0; c < 6; ++c) m.cov[r * 6 + c] = e.cov(r, c);
        m.bounces = e.bounces;
        node.publish(out_chan, m);
      },
      "STATE");

  // A rejected detection (NaN, corrupt) must not stall the tick: the sim publishes the
  // detection before STATE, so a rejection seen since the last STATE stands for this tick's
  // detection, which then counts as "not detected".
  const std::string det_chan = ms::channel(cli.robot, "BALL_DETECTION");
  bool det_rejected = false;
  node.onReject([&](const std::string& chan, const std::string&) {
    if (chan == det_chan) det_rejected = true;
  });
  node.subscribe<motionstack::robot_state_t>(
      ms::channel(cli.robot, "STATE"),
      [&](const motionstack::robot_state_t& m, const std::string&) {
        if (det_rejected) {
          det_rejected = false;
          motionstack::ball_detection_t none{};
          none.utime = m.utime;
          none.robot = cli.robot;
          none.detected = false;
          sync.push("BALL_DETECTION", m.utime, none);
        }
        sync.push("STATE", m.utime, m);
      });
  node.subscribe<motionstack::ball_detection_t>(
      det_chan, [&](const motionstack::ball_detection_t& m, const std::string&) {
        sync.push("BALL_DETECTION", m.utime, m);
      });
  return node.run();
}
