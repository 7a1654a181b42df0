// The diffdrive campaign's worlds (tools/campaign, family `diffdrive`) closed on the pure
// controller in the kinematic test plant (plant.h: exact unicycle arcs, analytic rays from
// the body surface, psi = 60 deg, body 0.15 m, d_max 0.7 m, 50 Hz) with the shipped
// parameters. The process-level run of the same worlds is `ms-campaign diffdrive`; this is
// the fast check of the law on worlds nobody picked. DD_SEED / DD_FROM / DD_TO /
// DD_VERBOSE / DD_PARAMS select worlds and parameters by hand.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>

#include "generators.h"
#include "harness.h"
#include "ms/adaptive_nav/controller.h"
#include "ms/param_schema.h"
#include "ms/range_fusion/ranges3_filter.h"
#include "plant.h"

using namespace ms::adaptive_nav;
namespace dd = ms::test::dd;

namespace {

struct Outcome {
  bool done = false;
  double err = NAN, min_clear = INFINITY, t = 0;
  bool pass() const { return done && min_clear > 0 && err <= 0.1; }
};

Outcome run(const NavParams& p, const ms::campaign::World& w, bool verbose) {
  const double R = ms::campaign::kDdRadius, psi = 60 * ms::kPi / 180;
  const double dmax = ms::campaign::kDdDmax;
  std::vector<dd::Rect> obs;
  for (const auto& o : w.obstacles) obs.push_back({o.x, o.y, o.lx, o.ly, o.yaw});
  const SensorGeometry g{psi, R};
  Controller c;
  c.start(w.gx, w.gy, p);
  ms::range_fusion::Ranges3Filter f;
  dd::Pose q{w.rx, w.ry, w.rtheta};
  Outcome out;
  const int ticks = static_cast<int>(w.duration_s / 0.02);
  for (int k = 0; k < ticks; ++k) {
    const auto raw = dd::ranges3(q, psi, R, dmax, obs);
    const auto fr = f.update(raw, 0.0, dmax, q.x, q.y, q.theta);
    const NavOutput o = c.step(20000LL * k, q.x, q.y, q.theta, {fr[0], fr[1], fr[2]}, g);
    if (verbose && k % 10 == 0)
      std::printf(
          "t %6.2f p(%.2f %.2f %6.1f) cl %.3f r(%.2f %.2f %.2f) det %d mode %d th_d %6.1f "
          "%s%s%s%s%s\n",
          k * 0.02, q.x, q.y, q.theta * 180 / ms::kPi, dd::clearance(q.x, q.y, R, obs), fr[0],
          fr[1], fr[2], static_cast<int>(o.detection), static_cast<int>(o.mode),
          o.theta_d * 180 / ms::kPi, o.held ? " held" : "", o.corridor ? " corridor" : "",
          o.remembered ? " remembered" : "", o.face ? " face" : "", o.tracked ? " tracked" : "");
    if (o.done) {
      out.done = true;
      out.t = k * 0.02;
      break;
    }
    q = dd::unicycleStep(q, o.v, o.omega, 0.02);
    out.min_clear = std::min(out.min_clear, dd::clearance(q.x, q.y, R, obs));
  }
  out.err = std::hypot(q.x - w.gx, q.y - w.gy);
  return out;
}

int envInt(const char* name, int def) {
  const char* e = std::getenv(name);
  return e ? std::atoi(e) : def;
}

}  // namespace

// Seed 1 worlds 0-19 (as `ms-campaign diffdrive --n 20 --seed 1`). Before the ground
// campaign's changes 16 of these 20 passed here, exactly the processes' result (body-box
// contacts in 0 and 2 at corners between the rays, 16 and 18 stopped 0.11-0.13 m from the
// goal by eq. 35); with the shipped parameters all 20 pass (48/50 with DD_TO=49).
TEST(DiffdriveCampaignLoop, ShippedParamsPassTheFirstTwentyWorlds) {
  NavParams p;
  const char* file = std::getenv("DD_PARAMS");
  ms::loadParams(
      file ? std::string(file) : ms::test::src("robots/diffdrive/params/adaptive_nav.yaml"), &p);
  const int seed = envInt("DD_SEED", 1), from = envInt("DD_FROM", 0), to = envInt("DD_TO", 19);
  const bool verbose = std::getenv("DD_VERBOSE") != nullptr;
  int pass = 0, n = 0;
  for (int i = from; i <= to; ++i) {
    const auto gr = ms::campaign::generate("diffdrive", seed, i);
    ASSERT_TRUE(gr.world) << gr.error;
    const Outcome o = run(p, *gr.world, verbose);
    ++n;
    pass += o.pass() ? 1 : 0;
    std::printf("world %d: clearance %.3f done %d t %.1f err %.3f %s\n", i, o.min_clear, o.done,
                o.t, o.err, o.pass() ? "PASS" : "FAIL");
    if (!file && !std::getenv("DD_TO")) {
      EXPECT_TRUE(o.pass()) << "world " << i;
    }
  }
  std::printf("pass %d/%d\n", pass, n);
}
