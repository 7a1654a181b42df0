// Renderer benchmark: colour + depth ms per frame at 320x240, 640x480 and 1280x960 for a
// cart-camera scene with floor, 6 boxes, 5 cylinders and a target (single thread).
// Run: build/bin/bench_render   (Google Benchmark; the Time column is ms per frame)
#include <benchmark/benchmark.h>

#include <cmath>
#include <string>

#include "render.h"

namespace {

using Eigen::Vector3d;
using namespace ms::render;

Scene benchScene() {
  Scene s;
  const double boxes[6][5] = {// x, y, lx, ly, yaw
                              {3.0, 1.2, 0.6, 0.4, 0.3},  {4.5, -1.0, 0.5, 0.5, 0.0},
                              {6.0, 0.4, 1.0, 0.3, 1.0},  {2.2, -0.7, 0.3, 0.3, 0.7},
                              {8.0, 2.0, 0.8, 0.8, -0.4}, {5.0, 2.5, 2.0, 0.2, 0.1}};
  for (const auto& b : boxes) {
    Box x;
    x.center = Vector3d(b[0], b[1], 0.4);
    x.size = Vector3d(b[2], b[3], 0.8);
    x.yaw = b[4];
    x.rgb = cv::Vec3b(150, 120, 90);
    s.boxes.push_back(x);
  }
  const double cyls[5][3] = {
      {2.8, 0.2, 0.2}, {3.8, -0.4, 0.25}, {5.5, -1.8, 0.3}, {7.0, 0.8, 0.2}, {1.8, 1.1, 0.15}};
  for (const auto& c : cyls) {
    Cylinder y;
    y.base = Vector3d(c[0], c[1], 0);
    y.radius = c[2];
    y.height = 1.0;
    y.rgb = cv::Vec3b(90, 90, 160);
    s.cylinders.push_back(y);
  }
  Target t;
  t.center = Vector3d(9.0, 0.0, 0.6);
  t.yaw = M_PI + 0.2;
  s.targets.push_back(t);
  return s;
}

// mode 0: level cart camera moving its heading; 1: tilted and rolled (per-pixel floor path);
// 2: close to a cylinder that fills most of the image (full-image analytic scan) + shading;
// 3: 1000 more obstacles scattered around (most off-screen or hidden).
void BM_Render(benchmark::State& state) {
  const int w = static_cast<int>(state.range(0)), h = static_cast<int>(state.range(1));
  Intrinsics K;
  K.width = w;
  K.height = h;
  K.fx = K.fy = 500.0 * w / 640.0;
  K.cx = (w - 1) / 2.0;
  K.cy = (h - 1) / 2.0;
  const int mode = static_cast<int>(state.range(2));
  Scene scene = benchScene();
  if (mode == 2) {
    Cylinder near;
    near.base = Vector3d(0.35, 0.05, 0);
    near.radius = 0.2;
    near.height = 1.0;
    scene.cylinders.push_back(near);
    scene.shading = true;
  }
  if (mode == 3) {  // 500 boxes and 500 cylinders scattered over a 40 m x 40 m field
    cv::RNG rng(7);
    for (int k = 0; k < 500; ++k) {
      Box b;
      b.center = Vector3d(rng.uniform(-20.0, 20.0), rng.uniform(-20.0, 20.0), 0.3);
      b.size = Vector3d(rng.uniform(0.2, 0.8), rng.uniform(0.2, 0.8), 0.6);
      b.yaw = rng.uniform(-3.0, 3.0);
      scene.boxes.push_back(b);
      Cylinder c;
      c.base = Vector3d(rng.uniform(-20.0, 20.0), rng.uniform(-20.0, 20.0), 0);
      c.radius = rng.uniform(0.1, 0.3);
      scene.cylinders.push_back(c);
    }
  }
  Frame f;
  double yaw = 0;
  for (auto _ : state) {
    CameraPose cam = CameraPose::horizontal(Vector3d(0, 0, 0.5), 0.15 * std::sin(yaw));
    if (mode == 1)
      cam.world_R_cam = cam.world_R_cam *
                        Eigen::AngleAxisd(-0.2, Vector3d::UnitX()).toRotationMatrix() *
                        Eigen::AngleAxisd(0.1, Vector3d::UnitZ()).toRotationMatrix();
    yaw += 0.01;
    render(scene, cam, K, &f);
    benchmark::DoNotOptimize(f.rgb.data);
    benchmark::ClobberMemory();
  }
  static const char* kMode[] = {"level", "tilted+rolled", "close cylinder, shaded",
                                "1011 obstacles"};
  state.SetLabel(std::to_string(w) + "x" + std::to_string(h) + " " + kMode[mode] +
                 ": colour+depth, Time = ms/frame");
}

}  // namespace

BENCHMARK(BM_Render)
    ->Args({320, 240, 0})
    ->Args({640, 480, 0})
    ->Args({1280, 960, 0})
    ->Args({640, 480, 1})
    ->Args({640, 480, 2})
    ->Args({640, 480, 3})
    ->Unit(benchmark::kMillisecond);
BENCHMARK_MAIN();
