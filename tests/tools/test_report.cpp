// ms-report on a recorded (synthetic) log: every figure exists, is a valid PNG of the
// documented size with drawn content, and metrics.json matches values computed here.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>

#include "harness.h"
#include "ms/lcm_url.h"
#include "report.h"
#include "synth_log.h"

using namespace ms::test;
using synth::Scene;

namespace {
double jsonNumber(const std::string& json, const std::string& key) {
  const auto p = json.find("\"" + key + "\": ");
  if (p == std::string::npos) return NAN;
  return std::stod(json.substr(p + key.size() + 4));
}
}  // namespace

TEST(Report, FiguresAndMetricsFromARecordedLog) {
  const std::string dir = tempDir("report");
  synth::writeScene(dir + "/log.lcm", "report_test");
  std::ofstream(dir + "/s.yaml")
      << "name: report_test\nduration_s: 4\nfield: {x_min: -3, x_max: 3, y_min: -2, y_max: 2}\n"
         "robots:\n  - {name: omni1, model: omni3, pose: [-2, 0, 0], task: {task: stabilize, goal: "
         "[2, 0, 0]}}\n"
         "obstacles:\n  - {shape: cylinder, pose: [0, -0.12, 0], size: [0.2, 0.5]}\n"
         "metrics: {safety_radius_m: 0.4}\n";
  ProcessGroup pg(ms::isolatedUrl());
  const pid_t pid = pg.spawn(
      bin("ms-report"), {dir + "/log.lcm", "--out", dir + "/out", "--scenario", dir + "/s.yaml"},
      dir + "/report.out");
  auto code = pg.wait(pid, 60);
  ASSERT_TRUE(code);
  ASSERT_EQ(*code, 0) << readFile(dir + "/report.out");
  struct Expect {
    std::string file;
    int w, h;
  };
  const std::vector<Expect> figs = {
      {"trajectory.png", ms::report::kTrajW, ms::report::kTrajH},
      {"velocities_omni1.png", ms::report::kSeriesW, ms::report::kSeriesH},
      {"controller.png", ms::report::kCtrlW, ms::report::kCtrlRowH},
      {"cart_omni1.png", ms::report::kSeriesW, ms::report::kSeriesH}};
  for (const auto& f : figs) {
    const std::string path = dir + "/out/" + f.file;
    std::ifstream in(path, std::ios::binary);
    char magic[8] = {};
    in.read(magic, 8);
    EXPECT_EQ(std::string(magic + 1, 3), "PNG") << path;
    const cv::Mat img = cv::imread(path, cv::IMREAD_COLOR);
    ASSERT_FALSE(img.empty()) << path;
    EXPECT_EQ(img.cols, f.w) << path;
    EXPECT_EQ(img.rows, f.h) << path;
    // Not blank: a good share of non-white pixels (axes, text, curves).
    cv::Mat gray;
    cv::extractChannel(img, gray, 0);
    const double nonwhite =
        static_cast<double>(img.total() - cv::countNonZero(gray > 250)) / img.total();
    EXPECT_GT(nonwhite, 0.01) << path;
    EXPECT_NE(readFile(dir + "/report.out").find(f.file), std::string::npos);
  }
  // The trajectory figure shows the robot's path colour (series 0) and the ball's orange.
  const cv::Mat traj = cv::imread(dir + "/out/trajectory.png");
  int blue = 0, orange = 0;
  for (int y = 0; y < traj.rows; ++y)
    for (int x = 0; x < traj.cols; ++x) {
      const auto p = traj.at<cv::Vec3b>(y, x);
      blue += p[0] > 150 && p[1] < 120 && p[2] < 60;
      orange += p[2] > 220 && p[1] > 110 && p[1] < 170 && p[0] < 40;
    }
  EXPECT_GT(blue, 500);
  EXPECT_GT(orange, 500);

  // metrics.json, against values computed here from the scene definition.
  const std::string json = readFile(dir + "/out/metrics.json");
  double path = 0;
  for (int k = 1; k < Scene::ticks; ++k) {
    const auto a = Scene::robot(k - 1), b = Scene::robot(k);
    path += std::hypot(b.x - a.x, b.y - a.y);
  }
  EXPECT_NEAR(jsonNumber(json, "path_length_m"), path, 1e-6);
  EXPECT_NEAR(jsonNumber(json, "sim_time_s"), 4.0, 1e-9);
  EXPECT_NEAR(jsonNumber(json, "missed_deadlines"), 2, 0);
  EXPECT_NEAR(jsonNumber(json, "min_d_occ_px"), 100 - 20 * 2.98, 1e-6);
  const auto last = Scene::robot(Scene::ticks - 1);
  EXPECT_NEAR(jsonNumber(json, "final_position_error_m"), std::hypot(last.x - 2, last.y), 1e-6);
}

TEST(Report, UnreadableLogIsAnError) {
  const std::string dir = tempDir("report_bad");
  ProcessGroup pg(ms::isolatedUrl());
  const pid_t pid = pg.spawn(bin("ms-report"), {dir + "/missing.lcm", "--out", dir}, dir + "/o");
  auto code = pg.wait(pid, 30);
  ASSERT_TRUE(code);
  EXPECT_EQ(*code, 1);
  EXPECT_NE(readFile(dir + "/o").find("missing.lcm: cannot open"), std::string::npos)
      << readFile(dir + "/o");
}

namespace {
int countColour(const cv::Mat& img, cv::Vec3b bgr, int tol = 30) {
  int n = 0;
  for (int y = 0; y < img.rows; ++y)
    for (int x = 0; x < img.cols; ++x) {
      const auto p = img.at<cv::Vec3b>(y, x);
      n += std::abs(p[0] - bgr[0]) <= tol && std::abs(p[1] - bgr[1]) <= tol &&
           std::abs(p[2] - bgr[2]) <= tol;
    }
  return n;
}
}  // namespace

// Issue 16: the figures mark the ball's capture and loss and the collisions (the synthetic
// robot catches the ball at about 3.2 s, it is kicked away at 3.6 s, the robot touches a wall
// at 3.0 s), and ms-report says what the log did not allow it to draw, in its output and in
// metrics.json. The old figures had no capture/loss marker and said nothing.
TEST(Report, CaptureAndCollisionMarkersAndWhatCouldNotBeDrawn) {
  const std::string dir = tempDir("report_marks");
  synth::writeScene(dir + "/log.lcm", "marks");
  ProcessGroup pg(ms::isolatedUrl());
  pid_t pid = pg.spawn(bin("ms-report"), {dir + "/log.lcm", "--out", dir + "/out"}, dir + "/r.out");
  auto code = pg.wait(pid, 60);
  ASSERT_TRUE(code && *code == 0) << readFile(dir + "/r.out");
  const cv::Mat traj = cv::imread(dir + "/out/trajectory.png");
  ASSERT_FALSE(traj.empty());
  EXPECT_GT(countColour(traj, {40, 160, 40}), 40) << "no 'ball captured' star (green)";
  EXPECT_GT(countColour(traj, {0, 110, 230}, 20), 20) << "no 'ball lost' triangle (orange)";
  const cv::Mat vel = cv::imread(dir + "/out/velocities_omni1.png");
  ASSERT_FALSE(vel.empty());
  EXPECT_GT(countColour(vel, {40, 160, 40}), 100) << "no capture line on the velocity panels";
  EXPECT_GT(countColour(vel, {0, 0, 230}, 20), 100) << "no collision line on the velocity panels";
  // Without --scenario: the safety outlines and the exact obstacle shapes are not drawn, and
  // it says so.
  const std::string out = readFile(dir + "/r.out");
  EXPECT_NE(out.find("not drawn: trajectory.png: safety outlines: no safety radius"),
            std::string::npos)
      << out;
  EXPECT_NE(out.find("not drawn: trajectory.png: obstacle shapes: drawn as their bounding circles"),
            std::string::npos)
      << out;
  auto m = nlohmann::json::parse(readFile(dir + "/out/metrics.json"));
  ASSERT_TRUE(m["not_drawn"].is_array()) << m.dump();
  EXPECT_EQ(m["not_drawn"].size(), 2u) << m["not_drawn"].dump();

  // A log with ground truth only (no TASK, ACTUATION, ARBITER_STATUS): no goal, no commands,
  // no controller figure, each said once.
  {
    synth::Writer w(dir + "/truth.lcm");
    for (int k = 0; k < 20; ++k) {
      motionstack::sim_status_t s{};
      s.utime = k * 20000;
      s.tick = k;
      s.sim_time = k * 0.02;
      s.scenario = "truth_only";
      s.bodies.push_back(synth::body("omni1", "robot", 0.05 * k, 0, 0, 2.5, 0, 0.25));
      s.n_bodies = 1;
      w.write("SIM_STATUS", s, 1700000000000000LL + k * 20000);
    }
  }
  pid = pg.spawn(bin("ms-report"), {dir + "/truth.lcm", "--out", dir + "/out2"}, dir + "/t.out");
  code = pg.wait(pid, 60);
  ASSERT_TRUE(code && *code == 0) << readFile(dir + "/t.out");
  const std::string t = readFile(dir + "/t.out");
  for (const char* want :
       {"not drawn: trajectory.png: omni1 goal: no TASK in the log (and no --scenario)",
        "not drawn: velocities_omni1.png: commands: no omni1.ACTUATION in the log",
        "not drawn: controller.png: omni1: no omni1.ARBITER_STATUS in the log",
        "not drawn: controller.png: not written (no ARBITER_STATUS at all)"})
    EXPECT_NE(t.find(want), std::string::npos) << want << "\n" << t;
  m = nlohmann::json::parse(readFile(dir + "/out2/metrics.json"));
  EXPECT_EQ(m["not_drawn"].size(), 4u) << m["not_drawn"].dump();
  EXPECT_FALSE(std::filesystem::exists(dir + "/out2/controller.png"));
}
