// The `moving` campaign's worlds (tools/campaign, family `moving`) closed on the pure
// libraries: ms_range_fusion's OmniTracker fed by a ray-cast 360-beam scan (3 mm noise, the
// field walls too), ms_posture's Controller with the project's defaults, and a plant with
// the simulator's omni3 motor model (the body-velocity setpoint ramps to the command at
// 2.5 m/s^2, 1 ms steps; the command of tick k acts over [k, k + 1] as in lock-step).
// Movers follow their loop paths exactly as ms-sim's kinematic bodies do. The process-level
// run of the same worlds is `ms-campaign moving`; this is the fast check of the method on
// worlds nobody picked. MV_SEED / MV_FROM / MV_TO / MV_VERBOSE / MV_TRUTH (perfect
// obstacle list instead of the tracker) / MV_PARAMS (a posture params file) / MV_FUSION (an
// omni fusion params file) select by hand.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <random>

#include "generators.h"
#include "harness.h"
#include "ms/geometry.h"
#include "ms/param_schema.h"
#include "ms/posture/controller.h"
#include "ms/range_fusion/omni_fusion.h"

using Eigen::Vector2d;
namespace mp = ms::posture;
namespace rf = ms::range_fusion;
namespace mc = ms::campaign;

namespace {

// A mover on its loop path at constant speed (ms-sim: the points, back to the first).
struct Mover {
  std::vector<Vector2d> pts;  // closed: last == first
  std::vector<double> cum;
  double speed = 0, r = 0.25;
  void at(double t, Vector2d* p, Vector2d* v) const {
    const double len = cum.back();
    double s = std::fmod(speed * t, len);
    std::size_t j = 1;
    while (j + 1 < cum.size() && cum[j] < s) ++j;
    const Vector2d e = (pts[j] - pts[j - 1]) / std::max(1e-12, cum[j] - cum[j - 1]);
    *p = pts[j - 1] + e * (s - cum[j - 1]);
    *v = e * speed;
  }
};

struct Outcome {
  bool done = false;
  int contacts = 0;
  double min_clear = INFINITY, t = 0, err = NAN;
  bool pass() const { return done && contacts == 0; }
};

constexpr double kRobotR = 0.25;

Outcome run(const mp::Config& pc, const rf::OmniConfig& fc, const mc::World& w, bool truth,
            bool verbose) {
  std::vector<std::pair<Vector2d, double>> statics;
  std::vector<Mover> movers;
  for (const auto& o : w.obstacles) {
    if (!o.moving()) {
      statics.push_back({{o.x, o.y}, o.r});
      continue;
    }
    Mover m;
    m.pts = o.path;
    m.pts.push_back(o.path.front());
    m.cum = {0.0};
    for (std::size_t j = 1; j < m.pts.size(); ++j)
      m.cum.push_back(m.cum.back() + (m.pts[j] - m.pts[j - 1]).norm());
    m.speed = o.speed;
    m.r = o.r;
    movers.push_back(m);
  }
  mp::Controller c(pc);
  mp::TaskIn task;
  task.task = "stabilize";
  task.has_goal = true;
  task.goal_x = w.gx;
  task.goal_y = w.gy;
  task.goal_theta = w.gtheta;
  EXPECT_EQ(c.setTask(task), "");
  rf::OmniTracker tracker(fc);
  std::mt19937 rng(w.seed);
  std::normal_distribution<double> N(0.0, 1.0);
  const double T = 0.02, dt = 0.001, a_max = 2.5;
  Vector2d p(w.rx, w.ry), sp = Vector2d::Zero();  // sp: body-frame velocity setpoint
  double theta = w.rtheta, omega = 0;
  Outcome out;
  double settled = 0;
  bool in_contact = false;
  const int ticks = static_cast<int>(w.duration_s / T);
  for (int k = 0; k < ticks; ++k) {
    const double t = k * T;
    std::vector<std::pair<Vector2d, double>> circles = statics;
    std::vector<mp::ObstacleIn> obs;
    int id = 0;
    for (const auto& [cc, r] : statics) obs.push_back({++id, cc.x(), cc.y(), r, 0, 0});
    for (const auto& m : movers) {
      Vector2d mpnt, mv;
      m.at(t, &mpnt, &mv);
      circles.push_back({mpnt, m.r});
      obs.push_back({++id, mpnt.x(), mpnt.y(), m.r, mv.x(), mv.y()});
    }
    const Vector2d v_world = ms::rot2(theta) * sp;
    if (!truth) {
      // 360 beams from the body surface, 6 m, 3 mm noise; the field walls are seen too.
      rf::ScanIn s;
      s.origin_radius = kRobotR;
      s.max_range = 6.0;
      const int n = 360;
      for (int i = 0; i < n; ++i) {
        const double a = -ms::kPi + 2 * ms::kPi * (i + 0.5) / n;
        s.angles.push_back(a);
        const Vector2d u(std::cos(theta + a), std::sin(theta + a));
        const Vector2d o = p + kRobotR * u;
        double best = 1e9;
        for (const auto& [cc, r] : circles) {
          const Vector2d d = o - cc;
          const double b = d.dot(u), q = d.squaredNorm() - r * r, disc = b * b - q;
          if (disc < 0) continue;
          const double tt = -b - std::sqrt(disc);
          if (tt >= 0) best = std::min(best, tt);
        }
        if (std::abs(u.x()) > 1e-12)
          best = std::min(best, ((u.x() > 0 ? w.fx_max : w.fx_min) - o.x()) / u.x());
        if (std::abs(u.y()) > 1e-12)
          best = std::min(best, ((u.y() > 0 ? w.fy_max : w.fy_min) - o.y()) / u.y());
        s.ranges.push_back(best <= s.max_range ? std::max(0.0, best + 0.003 * N(rng)) : -1.0);
      }
      obs.clear();
      for (const auto& tr : tracker.update(t, s, {p.x(), p.y(), theta}))
        obs.push_back({tr.id, tr.p.x(), tr.p.y(), tr.r, tr.v.x(), tr.v.y()});
    }
    mp::StateIn st;
    st.t = t;
    st.x = p.x();
    st.y = p.y();
    st.theta = theta;
    st.vx = v_world.x();
    st.vy = v_world.y();
    st.omega = omega;
    const mp::Output o = c.step(st, obs);
    // Plant: the body setpoint ramps to the command at a_max (ms-sim's omni3 motor model).
    const Vector2d cmd(o.vx, o.vy);
    for (int j = 0; j < static_cast<int>(T / dt + 0.5); ++j) {
      const Vector2d d = cmd - sp;
      sp += d.norm() > a_max * dt ? Vector2d(d * (a_max * dt / d.norm())) : d;
      omega += std::clamp(o.omega - omega, -10 * dt, 10 * dt);
      p += ms::rot2(theta) * sp * dt;
      theta = ms::wrapAngle(theta + omega * dt);
    }
    // Contacts with the bodies where they are at the end of the period.
    double clear = INFINITY;
    for (const auto& [cc, r] : statics) clear = std::min(clear, (p - cc).norm() - r - kRobotR);
    for (const auto& m : movers) {
      Vector2d mpnt, mv;
      m.at(t + T, &mpnt, &mv);
      clear = std::min(clear, (p - mpnt).norm() - m.r - kRobotR);
    }
    clear = std::min({clear, p.x() - w.fx_min - kRobotR, w.fx_max - p.x() - kRobotR,
                      p.y() - w.fy_min - kRobotR, w.fy_max - p.y() - kRobotR});
    out.min_clear = std::min(out.min_clear, clear);
    if (clear < 0 && !in_contact) ++out.contacts;
    in_contact = clear < 0;
    if (verbose && (k % 5 == 0 || clear < 0.05)) {
      double pred = NAN;
      for (const auto& [name, val] : o.diag)
        if (name == "avoid_clear") pred = val;
      std::printf("t %6.2f p(%.2f %.2f) v(%.2f %.2f) cmd(%.2f %.2f) clear %.3f pred %.3f %s\n",
                  t + T, p.x(), p.y(), v_world.x(), v_world.y(), (ms::rot2(theta) * cmd).x(),
                  (ms::rot2(theta) * cmd).y(), clear, pred, o.info.c_str());
      for (std::size_t j = 0; j < movers.size(); ++j) {
        Vector2d mpnt, mv;
        movers[j].at(t + T, &mpnt, &mv);
        if ((mpnt - p).norm() < 2.0) {
          // The published obstacle nearest to the mover (what the controller saw).
          const mp::ObstacleIn* seen = nullptr;
          Vector2d m0, v0;
          movers[j].at(t, &m0, &v0);
          for (const auto& q : obs)
            if (!seen || std::hypot(q.x - m0.x(), q.y - m0.y()) <
                             std::hypot(seen->x - m0.x(), seen->y - m0.y()))
              seen = &q;
          std::printf("      mover%zu (%.2f %.2f) v(%.2f %.2f) gap %.3f", j, mpnt.x(), mpnt.y(),
                      mv.x(), mv.y(), (mpnt - p).norm() - movers[j].r - kRobotR);
          if (seen)
            std::printf("  seen #%d off %.3f v(%.2f %.2f)", seen->id,
                        std::hypot(seen->x - m0.x(), seen->y - m0.y()), seen->vx, seen->vy);
          std::printf("\n");
        }
      }
    }
    const double err = (p - Vector2d(w.gx, w.gy)).norm();
    settled = err <= 0.05 ? settled + T : 0;
    if (settled >= 0.5) {
      out.done = true;
      out.t = t + T;
      break;
    }
  }
  out.err = (p - Vector2d(w.gx, w.gy)).norm();
  return out;
}

int envInt(const char* name, int def) {
  const char* e = std::getenv(name);
  return e ? std::atoi(e) : def;
}

}  // namespace

// Seed 1 worlds 15-24 (as `ms-campaign moving --seed 1`; 19 is the world whose two crossing
// movers' tracks were lost: with `hidden_hold_s: 0` the robot touches a mover there, in this
// loop as in the campaign). All 50 worlds (MV_TO=49): 49 / 50 here (43: three fast movers'
// lanes cross where the robot is; the campaign passes it), without the hold 47 / 50 (19, 33,
// 39); seed 2: 47 / 50 (46 / 50 without).
TEST(MovingCampaignLoop, ShippedParams) {
  mp::Config pc;
  const char* file = std::getenv("MV_PARAMS");
  if (file) ms::loadParams(std::string(file), &pc);
  rf::OmniConfig fc;
  const char* ffile = std::getenv("MV_FUSION");
  if (ffile) ms::loadParams(std::string(ffile), &fc);
  const int seed = envInt("MV_SEED", 1), from = envInt("MV_FROM", 15), to = envInt("MV_TO", 24);
  const bool by_hand = file || ffile || std::getenv("MV_SEED") || std::getenv("MV_FROM") ||
                       std::getenv("MV_TO") || std::getenv("MV_TRUTH");
  const bool verbose = std::getenv("MV_VERBOSE") != nullptr;
  const bool truth = std::getenv("MV_TRUTH") != nullptr;
  int pass = 0, n = 0;
  std::string failed;
  for (int i = from; i <= to; ++i) {
    const auto gr = mc::generate("moving", seed, i);
    ASSERT_TRUE(gr.world) << gr.error;
    const Outcome o = run(pc, fc, *gr.world, truth, verbose);
    ++n;
    pass += o.pass() ? 1 : 0;
    if (!o.pass()) failed += " " + std::to_string(i);
    if (!by_hand) {
      EXPECT_TRUE(o.pass()) << "world " << i;
    }
    std::printf("world %d: clearance %.3f contacts %d done %d t %.1f err %.3f %s\n", i, o.min_clear,
                o.contacts, o.done, o.t, o.err, o.pass() ? "PASS" : "FAIL");
  }
  std::printf("pass %d/%d (failed:%s)\n", pass, n, failed.c_str());
}
