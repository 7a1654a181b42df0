// Benchmarks of the cart modules (one core): vision ms per frame at 320x240, 640x480 and
// 1280x960 on rendered task scenes, sonar fusion per tick (and the exhaustive search it
// replaced), IBVS and O2A per tick.
#include <benchmark/benchmark.h>

#include "cart_world.h"
#include "ms/o2a/o2a_law.h"
#include "ms/vision/vision.h"
#include "ms/visual_servo/ibvs.h"
#include "sonar_fusion_reference.h"

using namespace cart_test;

namespace {

void BM_Vision(benchmark::State& st) {
  World w = task1World();
  const int W = static_cast<int>(st.range(0));
  w.K.width = W;
  w.K.height = W * 3 / 4;
  w.K.fx = w.K.fy = 500.0 * W / 640.0;
  w.K.cx = 0.5 * (w.K.width - 1);
  w.K.cy = 0.5 * (w.K.height - 1);
  ms::render::Frame f;
  // A pose where the occluding box is in view.
  ms::render::render(w.scene, w.camera(Pose{1.3, 0.25, 0.0, -0.1}), w.K, &f);
  ms::vision::VisionParams p;
  for (auto _ : st) {
    auto out = ms::vision::extract(f.rgb, f.depth_mm, {w.K.fx, w.K.fy, w.K.cx, w.K.cy}, p);
    benchmark::DoNotOptimize(out);
  }
  st.SetLabel(std::to_string(w.K.width) + "x" + std::to_string(w.K.height));
}
BENCHMARK(BM_Vision)->Arg(320)->Arg(640)->Arg(1280)->Unit(benchmark::kMillisecond);

// The sonar fusion per tick along a drive past the task scenes (history filled), and the
// exhaustive search it replaced (tests/cart/sonar_fusion_reference.cpp) on the same scans.
template <class Fusion>
void sonarBench(benchmark::State& st) {
  const World w = st.range(0) == 0 ? task1World() : task2World();
  // Drive along a line so the history fills with returns of the obstacles.
  std::vector<Pose> poses;
  for (int k = 0; k < 40; ++k) poses.push_back(Pose{0.8 + 0.045 * k, 0.05, 0.0, 0.0});
  std::vector<ms::range_fusion::SonarScan> scans;
  for (const auto& p : poses) scans.push_back(w.sonar(p));
  Fusion fu;
  std::size_t i = 0;
  for (auto _ : st) {
    const auto& p = poses[i % poses.size()];
    auto o = fu.update(scans[i % scans.size()], p.x, p.y, p.th);
    benchmark::DoNotOptimize(o);
    ++i;
  }
  st.SetLabel(st.range(0) == 0 ? "task1 (cylinder + box)" : "task2 (walls)");
}
void BM_SonarFusion(benchmark::State& st) {
  sonarBench<ms::range_fusion::SonarFusion>(st);
}
BENCHMARK(BM_SonarFusion)->Arg(0)->Arg(1)->Unit(benchmark::kMicrosecond);
void BM_SonarFusionExhaustive(benchmark::State& st) {
  sonarBench<ms::range_fusion::reference::SonarFusionRef>(st);
}
BENCHMARK(BM_SonarFusionExhaustive)->Arg(0)->Arg(1)->Unit(benchmark::kMicrosecond);

void BM_Ibvs(benchmark::State& st) {
  ms::cart::Geometry g;
  ms::cart::IbvsParams p;
  const ms::cart::Ibvs law(g, p);
  Eigen::Matrix<double, 8, 1> s = law.sStar();
  s(0) += 0.05;
  for (auto _ : st) {
    auto o = law.compute(s, 0.2);
    benchmark::DoNotOptimize(o);
  }
}
BENCHMARK(BM_Ibvs)->Unit(benchmark::kMicrosecond);

void BM_O2a(benchmark::State& st) {
  ms::cart::Geometry g;
  ms::cart::O2aParams p;
  const ms::cart::O2a law(g, p);
  ms::cart::O2aInput in;
  for (int i = 0; i < 4; ++i)
    in.points.push_back({300.0 + 10 * i, (300.0 + 10 * i - 319.5) / 500, 2.0, true});
  in.occluders = {{360, 420, 1.2}};
  in.obstacle = {true, 0.5, -0.3, 0.3, 1};
  for (auto _ : st) {
    auto o = law.compute(in);
    benchmark::DoNotOptimize(o);
  }
}
BENCHMARK(BM_O2a)->Unit(benchmark::kMicrosecond);

}  // namespace

BENCHMARK_MAIN();
