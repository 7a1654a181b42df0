// The cart campaign's worlds (tools/campaign, family `cart`) closed on the pure libraries:
// rendered camera -> vision, ray-cast sonar -> fusion, IBVS + O2A blended by eqs. 14-15,
// kinematic cart at Ts = 150 ms (cart_world.h). The process-level run of the same worlds is
// `ms-campaign cart`; this loop is the fast check of the laws on worlds nobody picked.
// CART_SEED / CART_FROM / CART_TO / CART_VERBOSE select and print worlds by hand.
#include <gtest/gtest.h>

#include <cstdio>
#include <cstdlib>
#include <string>

#include "cart_world.h"
#include "generators.h"
#include "ms/o2a/o2a_law.h"
#include "ms/param_schema.h"
#include "ms/vision/vision.h"
#include "ms/visual_servo/ibvs.h"

using namespace cart_test;

namespace {

struct Outcome {
  double min_clearance = 1e9;
  int ticks = 0, visible_ticks = 0;
  double final_rms = 1e9;
  bool pass() const { return min_clearance > 0 && visible_ticks == ticks && final_rms <= 1.0; }
};

World fromCampaign(const ms::campaign::World& cw) {
  World w;
  w.addTarget(cw.tx, cw.ty, 0.5, cw.tyaw);
  for (const auto& o : cw.obstacles) {
    if (o.shape == "cylinder")
      w.addCylinder(o.x, o.y, o.r, o.height);
    else
      w.addBox(o.x, o.y, o.lx, o.ly, o.yaw, o.height);
  }
  return w;
}

Outcome run(const World& w, Pose p, int ticks, bool verbose) {
  ms::cart::IbvsParams ip;
  ip.Z_star = 1.0;
  ip.target_dz = w.scene.targets[0].center.z() - w.g.camera_height;
  ip.v_max = 0.6;
  const ms::cart::Ibvs ibvs(w.g, ip);
  ms::cart::O2aParams op;  // the shipped parameters, or another file (CART_O2A_PARAMS)
  const char* file = std::getenv("CART_O2A_PARAMS");
  ms::loadParams(
      file ? std::string(file) : std::string(MS_SOURCE_DIR) + "/robots/cart_pan/params/o2a.yaml",
      &op);
  const ms::cart::O2a o2a(w.g, op);
  ms::range_fusion::SonarFusion fusion;
  ms::render::Frame frame;
  Outcome r;
  for (int k = 0; k < ticks; ++k) {
    ms::render::render(w.scene, w.camera(p), w.K, &frame);
    const auto f =
        ms::vision::extract(frame.rgb, frame.depth_mm, {w.K.fx, w.K.fy, w.K.cx, w.K.cy}, {});
    const auto ob = fusion.update(w.sonar(p), p.x, p.y, p.th);
    Eigen::Matrix<double, 8, 1> s;
    std::array<bool, 4> vis;
    ms::cart::O2aInput in;
    for (int i = 0; i < 4; ++i) {
      vis[i] = f.points[i].visible;
      s(2 * i) = f.points[i].x;
      s(2 * i + 1) = f.points[i].y;
      in.points.push_back({f.points[i].u, f.points[i].x, f.points[i].Z, vis[i]});
    }
    for (const auto& o : f.occluders) in.occluders.push_back({o.u_left, o.u_right, o.depth});
    in.fx = w.K.fx;
    in.pan = p.pan;
    in.obstacle = {ob.valid, ob.d_ob, ob.alpha, ob.R, ob.sigma};
    const auto vs = ibvs.compute(s, p.pan, vis);
    const auto oa = o2a.compute(in);
    const double mu_occ = f.occ.present ? ramp(f.occ.D_occ, 30, 80) : 0.0;
    const double mu_coll = ob.valid ? ramp(ob.d_ob, 0.4, 0.7) : 0.0;
    const double mu = (1 - mu_occ) * mu_coll + mu_occ;
    const Eigen::Vector3d q = (1 - mu) * vs.qdot + mu * oa.qdot;
    ++r.ticks;
    r.visible_ticks += f.target_visible ? 1 : 0;
    r.min_clearance = std::min(r.min_clearance, w.clearance(p));
    r.final_rms = vs.ok ? vs.rms_px : 1e9;
    if (verbose && (k % 5 == 0 || std::getenv("CART_ALL")))
      std::printf(
          "k%3d p(%.2f %.2f %5.1f pan %5.1f) cl %.3f vis %d Docc %6.1f dob %5.2f a %5.1f s %d "
          "S %d R %.2f mu %.2f/%.2f rms %6.1f q(%.2f %.2f %.2f) vs(%.2f %.2f %.2f) oa(%.2f %.2f "
          "%.2f) "
          "%s\n",
          k, p.x, p.y, p.th / kDeg, p.pan / kDeg, w.clearance(p), f.target_visible ? 1 : 0,
          f.occ.present ? f.occ.D_occ : -1.0, ob.valid ? ob.d_ob : -1.0, ob.alpha / kDeg, ob.sigma,
          oa.sigma, ob.R, mu_occ, mu_coll, vs.rms_px, q(0), q(1), q(2), vs.qdot(0), vs.qdot(1),
          vs.qdot(2), oa.qdot(0), oa.qdot(1), oa.qdot(2), oa.mode.c_str());
    p = integrate(p, q, 0.15);
  }
  return r;
}

int envInt(const char* name, int def) {
  const char* e = std::getenv(name);
  return e ? std::atoi(e) : def;
}

}  // namespace

// Seed 1, worlds 0-9 of the campaign (the same worlds `ms-campaign cart --n 10 --seed 1`
// runs through the processes). Before issue 14's ground-campaign changes 1 of these 10
// passed here (the cart stood still in front of the cylinder: the visual servo forward,
// O2A backward through its v gradient); with the shipped parameters all 10 pass.
TEST(CartCampaignLoop, ShippedParamsPassTheFirstTenWorlds) {
  const int seed = envInt("CART_SEED", 1), from = envInt("CART_FROM", 0), to = envInt("CART_TO", 9);
  const bool verbose = std::getenv("CART_VERBOSE") != nullptr;
  int pass = 0, n = 0;
  for (int i = from; i <= to; ++i) {
    const auto g = ms::campaign::generate("cart", seed, i);
    ASSERT_TRUE(g.world) << g.error;
    const auto& cw = *g.world;
    const Outcome o = run(fromCampaign(cw), Pose{cw.rx, cw.ry, cw.rtheta, 0},
                          static_cast<int>(cw.duration_s / 0.15), verbose);
    ++n;
    pass += o.pass() ? 1 : 0;
    std::printf("world %d %s: clearance %.3f visible %d/%d rms %.2f %s\n", i,
                cw.tags.empty() ? "" : cw.tags[0].c_str(), o.min_clearance, o.visible_ticks,
                o.ticks, o.final_rms, o.pass() ? "PASS" : "FAIL");
    if (!std::getenv("CART_FROM") && !std::getenv("CART_O2A_PARAMS")) {
      EXPECT_GT(o.min_clearance, 0.0) << "world " << i;
      EXPECT_EQ(o.visible_ticks, o.ticks) << "world " << i;
      EXPECT_LE(o.final_rms, 1.0) << "world " << i;
    }
  }
  std::printf("pass %d/%d\n", pass, n);
}

// The shipped scenes (cart_task1 / cart_task2) with the shipped parameters.
TEST(CartCampaignLoop, ShippedScenesWithShippedParams) {
  const bool verbose = std::getenv("CART_VERBOSE") != nullptr;
  int i = 1;
  for (const World& w : {task1World(), task2World()}) {
    const Outcome o = run(w, Pose{0, 0, 0, 0}, 300, verbose);
    std::printf("cart_task%d: clearance %.3f visible %d/%d rms %.2f\n", i++, o.min_clearance,
                o.visible_ticks, o.ticks, o.final_rms);
    EXPECT_TRUE(o.pass());
  }
}

// The seed's rules (tools/campaign/rules/o2a_paper.yaml) on the same worlds: the local
// minimum is real; this records it (the paper rules must not silently start passing or
// the README's paper row is stale).
TEST(CartCampaignLoop, PaperRulesStandStillInFrontOfTheCylinder) {
  ms::campaign::World cw = *ms::campaign::generate("cart", 1, 1).world;
  setenv("CART_O2A_PARAMS", MS_SOURCE_DIR "/tools/campaign/rules/o2a_paper.yaml", 1);
  const Outcome o = run(fromCampaign(cw), Pose{cw.rx, cw.ry, cw.rtheta, 0},
                        static_cast<int>(cw.duration_s / 0.15), false);
  unsetenv("CART_O2A_PARAMS");
  std::printf("paper rules, world 1: clearance %.3f rms %.2f\n", o.min_clearance, o.final_rms);
  EXPECT_GT(o.final_rms, 10.0) << "the paper's blend was expected to stall before the target";
}
