// ms-range-fusion --mode omni: R.SCAN + R.STATE (same utime) -> R.OBSTACLES, every tick
// (n = 0 when nothing is seen). The fusion itself is omni_fusion.h.
#include <cstdio>

#include "modes.h"
#include "ms/log.h"
#include "ms/module.h"
#include "ms/node.h"
#include "ms/params.h"
#include "ms/tick_sync.h"
#include "omni_fusion.h"

namespace mt = motionstack;

namespace ms::range_fusion {

namespace {
OmniConfig omniConfig(const std::string& file) {
  OmniConfig c;
  if (file.empty()) return c;
  const Params all = Params::load(file);
  const Params p = all.has("omni") ? all["omni"] : all;
  p.requireOnly({"break_min",
                 "break_incidence_deg",
                 "range_sigma",
                 "min_points",
                 "r_min",
                 "r_max",
                 "fit_rms_max",
                 "known_radius",
                 "default_radius",
                 "max_extent",
                 "gate",
                 "alpha",
                 "beta",
                 "radius_gain",
                 "v_deadband",
                 "confirm_hits",
                 "max_missed_visible",
                 "max_missed_occluded",
                 "miss_v_decay",
                 "v_max",
                 "field"});
  c.break_min = p.get<double>("break_min", c.break_min);
  c.break_incidence_deg = p.get<double>("break_incidence_deg", c.break_incidence_deg);
  c.range_sigma = p.get<double>("range_sigma", c.range_sigma);
  c.min_points = p.get<int>("min_points", c.min_points);
  c.r_min = p.get<double>("r_min", c.r_min);
  c.r_max = p.get<double>("r_max", c.r_max);
  c.fit_rms_max = p.get<double>("fit_rms_max", c.fit_rms_max);
  c.known_radius = p.get<double>("known_radius", c.known_radius);
  c.default_radius = p.get<double>("default_radius", c.default_radius);
  c.max_extent = p.get<double>("max_extent", c.max_extent);
  c.gate = p.get<double>("gate", c.gate);
  c.alpha = p.get<double>("alpha", c.alpha);
  c.beta = p.get<double>("beta", c.beta);
  c.radius_gain = p.get<double>("radius_gain", c.radius_gain);
  c.v_deadband = p.get<double>("v_deadband", c.v_deadband);
  c.confirm_hits = p.get<int>("confirm_hits", c.confirm_hits);
  c.max_missed_visible = p.get<int>("max_missed_visible", c.max_missed_visible);
  c.max_missed_occluded = p.get<int>("max_missed_occluded", c.max_missed_occluded);
  c.miss_v_decay = p.get<double>("miss_v_decay", c.miss_v_decay);
  c.v_max = p.get<double>("v_max", c.v_max);
  if (p.has("field")) {
    const Params f = p["field"];
    f.requireOnly({"use", "x_min", "x_max", "y_min", "y_max", "margin"});
    c.use_field = f.get<bool>("use", c.use_field);
    c.field_x_min = f.get<double>("x_min", c.field_x_min);
    c.field_x_max = f.get<double>("x_max", c.field_x_max);
    c.field_y_min = f.get<double>("y_min", c.field_y_min);
    c.field_y_max = f.get<double>("y_max", c.field_y_max);
    c.field_margin = f.get<double>("margin", c.field_margin);
  }
  if (c.min_points < 3) p.fail("min_points", "must be >= 3");
  return c;
}
}  // namespace

int runOmni(const Args& a) {
  OmniConfig cfg;
  if (!ms::loadModuleParams("ms-range-fusion", [&] { cfg = omniConfig(a.params); })) return 2;
  Node node(a.lcm_url, "ms-range-fusion");
  if (!ms::startModuleNode(node, a.robot)) return 1;
  const std::string ch_out = channel(a.robot, "OBSTACLES");
  OmniTracker tracker(cfg);
  TickSync sync(TickSync::Mode::Exact, {"scan", "state"}, {},
                [&](int64_t utime, const TickSync::Inputs& in) {
                  const auto* sc = in.get<mt::range_scan_t>("scan");
                  const auto* st = in.get<mt::robot_state_t>("state");
                  ScanIn s{sc->angles, sc->ranges, sc->origin_radius, sc->max_range};
                  const auto tracks = tracker.update(utime * 1e-6, s, {st->x, st->y, st->theta});
                  mt::obstacle_list_t out;
                  out.utime = utime;
                  out.robot = a.robot;
                  for (const auto& t : tracks) {
                    mt::obstacle_t o;
                    o.id = t.id;
                    o.x = t.p.x();
                    o.y = t.p.y();
                    o.r = t.r;
                    o.vx = t.v.x();
                    o.vy = t.v.y();
                    out.obstacles.push_back(o);
                  }
                  out.n = static_cast<int32_t>(out.obstacles.size());
                  node.publish(ch_out, out);
                });
  node.subscribe<mt::range_scan_t>(channel(a.robot, "SCAN"),
                                   [&](const mt::range_scan_t& m, const std::string&) {
                                     sync.push("scan", m.utime, m);  // n = 0: nothing seen
                                   });
  node.subscribe<mt::robot_state_t>(
      channel(a.robot, "STATE"),
      [&](const mt::robot_state_t& m, const std::string&) { sync.push("state", m.utime, m); });
  return node.run();
}

}  // namespace ms::range_fusion
