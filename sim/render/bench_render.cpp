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

void BM_Render(benchmark::State& state) {
  const int w = static_cast<int>(state.range(0)), h = static_cast<int>(state.range(1));
  Intrinsics K;
  K.width = w;
  K.height = h;
  K.fx = K.fy = 500.0 * w / 640.0;
  K.cx = (w - 1) / 2.0;
  K.cy = (h - 1) / 2.0;
  const Scene scene = benchScene();
  Frame f;
  double yaw = 0;
  for (auto _ : state) {
    const CameraPose cam = CameraPose::horizontal(Vector3d(0, 0, 0.5), 0.15 * std::sin(yaw));
    yaw += 0.01;
    render(scene, cam, K, &f);
    benchmark::DoNotOptimize(f.rgb.data);
    benchmark::ClobberMemory();
  }
  state.SetLabel(std::to_string(w) + "x" + std::to_string(h) + " colour+depth, Time = ms/frame");
}

}  // namespace

BENCHMARK(BM_Render)
    ->Args({320, 240})
    ->Args({640, 480})
    ->Args({1280, 960})
    ->Unit(benchmark::kMillisecond);
BENCHMARK_MAIN();
