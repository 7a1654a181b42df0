// ms-range-fusion --mode ranges3: R.RANGES3 (+ R.STATE) -> R.RANGES3_FUSED, one output per
// tick, synchronized in exact mode on the STATE utime. Thin adapter around Ranges3Filter.
//
// Parameters (--params FILE, top-level keys, all optional): window, hold_ticks,
// stuck_eps, stuck_turn_rad, stuck_travel_m, drop_stuck.
// A stuck beam is reported in the log and counted in NODE_STATUS (rejected, last_reject
// names the beam); a RANGES3 that is not n=3 is rejected with its reason.
#include <cmath>
#include <cstdio>

#include "modes.h"
#include "motionstack/range_scan_t.hpp"
#include "motionstack/robot_state_t.hpp"
#include "ms/log.h"
#include "ms/module.h"
#include "ms/node.h"
#include "ms/params.h"
#include "ms/tick_sync.h"
#include "ranges3_filter.h"

namespace ms::range_fusion {

namespace {

Ranges3Params loadRanges3Params(const std::string& file) {
  Ranges3Params p;
  if (file.empty()) return p;
  const Params y = Params::load(file);
  if (y.isNull()) return p;
  y.requireOnly(
      {"window", "hold_ticks", "stuck_eps", "stuck_turn_rad", "stuck_travel_m", "drop_stuck"});
  p.window = y.get<int>("window", p.window);
  p.hold_ticks = y.get<int>("hold_ticks", p.hold_ticks);
  p.stuck_eps = y.get<double>("stuck_eps", p.stuck_eps);
  p.stuck_turn_rad = y.get<double>("stuck_turn_rad", p.stuck_turn_rad);
  p.stuck_travel_m = y.get<double>("stuck_travel_m", p.stuck_travel_m);
  p.drop_stuck = y.get<bool>("drop_stuck", p.drop_stuck);
  if (p.window < 1 || p.window > 15) y["window"].fail("", "must be in 1..15");
  if (p.hold_ticks < 0) y["hold_ticks"].fail("", "must be >= 0");
  return p;
}

}  // namespace

int runRanges3(const Args& a) {
  Ranges3Params params;
  if (!ms::loadModuleParams("ms-range-fusion", [&] { params = loadRanges3Params(a.params); }))
    return 2;
  Node node(a.lcm_url, "ms-range-fusion");
  if (!ms::startModuleNode(node, a.robot)) return 1;
  const std::string ch_state = channel(a.robot, "STATE");
  const std::string ch_in = channel(a.robot, "RANGES3");
  const std::string ch_out = channel(a.robot, "RANGES3_FUSED");

  Ranges3Filter filter(params);
  TickSync sync(TickSync::Mode::Exact, {"state", "ranges"}, {},
                [&](int64_t utime, const TickSync::Inputs& in) {
                  const auto* s = in.get<motionstack::robot_state_t>("state");
                  const auto* r = in.get<motionstack::range_scan_t>("ranges");
                  std::vector<Ranges3Event> events;
                  const auto f =
                      filter.update({r->ranges[0], r->ranges[1], r->ranges[2]}, r->min_range,
                                    r->max_range, s->x, s->y, s->theta, &events);
                  motionstack::range_scan_t out = *r;
                  out.utime = utime;
                  out.robot = a.robot;
                  out.ranges.assign(f.begin(), f.end());
                  node.publish(ch_out, out);
                  for (const auto& e : events) {
                    const std::string what =
                        std::string("beam ") + Ranges3Filter::beamName(e.beam) + " " + e.what;
                    if (e.what.rfind("stuck", 0) == 0)
                      node.reject(ch_in, what);  // counted in NODE_STATUS, logged
                    else
                      logInfo("%s: %s", ch_in.c_str(), what.c_str());
                  }
                });

  node.subscribe<motionstack::robot_state_t>(
      ch_state, [&](const motionstack::robot_state_t& m, const std::string&) {
        sync.push("state", m.utime, m);
      });
  node.subscribe<motionstack::range_scan_t>(
      ch_in, [&](const motionstack::range_scan_t& m, const std::string& chan) {
        if (m.n != 3) {
          node.reject(chan,
                      "RANGES3 must have n=3 (centre, left, right), got n=" + std::to_string(m.n));
          return;
        }
        sync.push("ranges", m.utime, m);
      });
  node.every(5.0, [&] {
    if (filter.dropoutTicks() || filter.stuckEvents() || sync.dropped())
      logInfo(
          "fused %ld ticks; held %ld beam-ticks over dropouts, %ld outliers, %ld stuck "
          "events, %ld incomplete ticks dropped",
          sync.fired(), filter.dropoutTicks(), filter.outliers(), filter.stuckEvents(),
          sync.dropped());
  });
  return node.run();
}

}  // namespace ms::range_fusion
