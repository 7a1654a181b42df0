// ms-vision: R.IMAGE (RGB8) + R.DEPTH (DEPTH16_MM), exact tick sync on their utime ->
// R.FEATURES every tick (also when nothing is seen or an image is unusable, so that
// exact-mode consumers never wait). Extraction in vision.h.
#include <cmath>
#include <opencv2/core.hpp>

#include "motionstack/image_features_t.hpp"
#include "motionstack/image_t.hpp"
#include "ms/cli.h"
#include "ms/module.h"
#include "ms/node.h"
#include "ms/params.h"
#include "ms/tick_sync.h"
#include "vision.h"

using motionstack::image_features_t;
using motionstack::image_t;

namespace {

struct Cfg {
  ms::vision::VisionParams p;
  int width = 0, height = 0;  // expected image size (0 = any)
};

Cfg loadParams(const std::string& file) {
  Cfg c;
  if (file.empty()) return c;
  const ms::Params P = ms::Params::load(file);
  c.p.square = P.get<double>("square", c.p.square);
  c.p.camera_height = P.get<double>("camera_height", c.p.camera_height);
  c.p.hi = P.get<int>("hi", c.p.hi);
  c.p.lo = P.get<int>("lo", c.p.lo);
  c.p.min_dot_area = P.get<int>("min_dot_area", c.p.min_dot_area);
  c.p.occ_margin_m = P.get<double>("occ_margin_m", c.p.occ_margin_m);
  c.p.floor_tol = P.get<double>("floor_tol", c.p.floor_tol);
  c.p.band_margin_px = P.get<int>("band_margin_px", c.p.band_margin_px);
  c.p.min_occluder_area = P.get<int>("min_occluder_area", c.p.min_occluder_area);
  c.width = P.get<int>("width", c.width);
  c.height = P.get<int>("height", c.height);
  if (!(c.p.square > 0)) P.fail("square", "must be positive");
  return c;
}

// Features for a tick where nothing usable was seen.
image_features_t empty(int64_t utime, const std::string& robot) {
  image_features_t m{};
  m.utime = utime;
  m.robot = robot;
  m.target_visible = false;
  m.n_points = 4;
  m.x.assign(4, 0.0);
  m.y.assign(4, 0.0);
  m.u.assign(4, 0.0);
  m.v.assign(4, 0.0);
  m.Z.assign(4, 0.0);
  m.visible.assign(4, false);
  m.n_occluders = 0;
  m.occluder_present = false;
  m.D_occ = -1;
  m.D_bord = -1;
  m.occ_side = 0;
  return m;
}

}  // namespace

int main(int argc, char** argv) {
  ms::Cli cli("ms-vision", "Cart target dots and occluders (R.IMAGE + R.DEPTH -> R.FEATURES).",
              "cart1");
  cli.parse(argc, argv);
  ms::setLogName("ms-vision");
  ms::installStopHandlers();
  Cfg cfg;
  if (!ms::loadModuleParams("ms-vision", [&] { cfg = loadParams(cli.params); })) return 2;
  ms::Node node(cli.lcm_url, "ms-vision");
  if (!ms::startModuleNode(node, cli.robot)) return 1;
  const std::string robot = cli.robot;
  const std::string out_ch = ms::channel(robot, "FEATURES");
  const std::string img_ch = ms::channel(robot, "IMAGE"), dep_ch = ms::channel(robot, "DEPTH");

  ms::TickSync sync(ms::TickSync::Mode::Exact, {"image", "depth"}, {},
                    [&](int64_t utime, const ms::TickSync::Inputs& in) {
                      const auto* im = in.get<image_t>("image");
                      const auto* dp = in.get<image_t>("depth");
                      // Semantic checks (ms::validate already checked size/stride/data
                      // consistency).
                      std::string why;
                      if (im->pixel_format != image_t::RGB8)
                        why = "IMAGE is not RGB8";
                      else if (dp->pixel_format != image_t::DEPTH16_MM)
                        why = "DEPTH is not DEPTH16_MM";
                      else if (im->width != dp->width || im->height != dp->height)
                        why = "IMAGE and DEPTH sizes differ";
                      else if ((cfg.width > 0 && im->width != cfg.width) ||
                               (cfg.height > 0 && im->height != cfg.height))
                        why = "unexpected image size " + std::to_string(im->width) + "x" +
                              std::to_string(im->height);
                      if (!why.empty()) {
                        node.reject(why.find("DEPTH") == 0 ? dep_ch : img_ch, why);
                        node.publish(out_ch, empty(utime, robot));
                        return;
                      }
                      const cv::Mat rgb(im->height, im->width, CV_8UC3,
                                        const_cast<uint8_t*>(im->data.data()), im->stride);
                      const cv::Mat dep(dp->height, dp->width, CV_16UC1,
                                        const_cast<uint8_t*>(dp->data.data()), dp->stride);
                      const ms::vision::Intrinsics K{im->fx, im->fy, im->cx, im->cy};
                      const ms::vision::Features f = ms::vision::extract(rgb, dep, K, cfg.p);
                      image_features_t m = empty(utime, robot);
                      m.target_visible = f.target_visible;
                      for (int i = 0; i < 4; ++i) {
                        const auto& q = f.points[i];
                        m.visible[i] = q.visible;
                        if (!q.visible) continue;
                        m.u[i] = q.u;
                        m.v[i] = q.v;
                        m.x[i] = q.x;
                        m.y[i] = q.y;
                        m.Z[i] = q.Z;
                      }
                      for (const auto& o : f.occluders)
                        m.occluders.push_back({o.u_left, o.u_right, o.v_top, o.v_bottom, o.depth});
                      m.n_occluders = static_cast<int32_t>(m.occluders.size());
                      m.occluder_present = f.occ.present;
                      if (f.occ.present) {
                        m.D_occ = f.occ.D_occ;
                        m.D_bord = f.occ.D_bord;
                        m.occ_side = static_cast<int8_t>(f.occ.side);
                      }
                      node.publish(out_ch, m);
                    });

  auto onImage = [&](const char* name) {
    return [&, name](const image_t& m, const std::string&) { sync.push(name, m.utime, m); };
  };
  node.subscribe<image_t>(img_ch, onImage("image"));
  node.subscribe<image_t>(dep_ch, onImage("depth"));
  return node.run();
}
