// Sonar mode: R.SONAR + R.STATE (exact tick sync) -> R.CLOSEST_OBSTACLE every tick
// (valid = false when nothing is within range). Fusion in sonar_fusion.h.
#include <cmath>
#include <cstdio>

#include "modes.h"
#include "motionstack/closest_obstacle_t.hpp"
#include "ms/module.h"
#include "ms/node.h"
#include "ms/params.h"
#include "ms/tick_sync.h"
#include "sonar_fusion.h"

namespace ms::range_fusion {

int runSonar(const Args& a) {
  SonarParams prm;
  if (!ms::loadModuleParams("ms-range-fusion", [&] {
        if (!a.params.empty()) {
          const Params P = Params::load(a.params);
          prm.history = P.get<int>("history", prm.history);
          prm.gate_m = P.get<double>("gate_m", prm.gate_m);
          prm.cluster_dr = P.get<double>("cluster_dr", prm.cluster_dr);
          prm.search_deg = P.get<double>("search_deg", prm.search_deg);
          prm.curved_gain = P.get<double>("curved_gain", prm.curved_gain);
          prm.range_sigma = P.get<double>("range_sigma", prm.range_sigma);
          if (prm.history < 1) P.fail("history", "must be >= 1");
        }
      }))
    return 2;
  Node node(a.lcm_url, "ms-range-fusion");
  if (!ms::startModuleNode(node, a.robot)) return 1;
  const std::string out_ch = channel(a.robot, "CLOSEST_OBSTACLE");
  const std::string robot = a.robot;
  SonarFusion fusion(prm);

  TickSync sync(TickSync::Mode::Exact, {"state", "sonar"}, {},
                [&](int64_t utime, const TickSync::Inputs& in) {
                  const auto* st = in.get<motionstack::robot_state_t>("state");
                  const auto* sc = in.get<motionstack::range_scan_t>("sonar");
                  SonarScan s;
                  s.angles = sc->angles;
                  s.ranges = sc->ranges;
                  s.cone_half_angle = sc->cone_half_angle;
                  s.max_range = sc->max_range;
                  s.origin_radius = sc->origin_radius;
                  const ClosestObstacle c = fusion.update(s, st->x, st->y, st->theta);
                  motionstack::closest_obstacle_t m{};
                  m.utime = utime;
                  m.robot = robot;
                  m.valid = c.valid;
                  m.d_ob = c.valid ? c.d_ob : -1.0;
                  m.alpha = c.alpha;
                  m.R = c.R;
                  m.sigma = static_cast<int8_t>(c.sigma);
                  m.x = c.q_world.x();
                  m.y = c.q_world.y();
                  node.publish(out_ch, m);
                });
  node.subscribe<motionstack::robot_state_t>(
      channel(a.robot, "STATE"), [&](const motionstack::robot_state_t& m, const std::string&) {
        sync.push("state", m.utime, m);
      });
  node.subscribe<motionstack::range_scan_t>(
      channel(a.robot, "SONAR"), [&](const motionstack::range_scan_t& m, const std::string& ch) {
        if (!(m.cone_half_angle >= 0.0) || !(m.max_range > 0.0) || !(m.origin_radius >= 0.0)) {
          // Counted, and the tick still gets an answer (valid = false) so that exact-mode
          // consumers do not stall on it.
          node.reject(ch, "bad cone_half_angle, max_range or origin_radius");
          motionstack::range_scan_t empty = m;
          empty.n = 0;
          empty.angles.clear();
          empty.ranges.clear();
          empty.max_range = 1.0;
          empty.cone_half_angle = 0.0;
          empty.origin_radius = 0.0;
          sync.push("sonar", m.utime, empty);
          return;
        }
        sync.push("sonar", m.utime, m);
      });
  return node.run();
}

}  // namespace ms::range_fusion
