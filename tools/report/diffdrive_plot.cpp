// ms-diffdrive-plot: seed-001 figures from an LCM log (e.g. OUT/log.lcm of ms-scenario):
//   theta_<robot>.png   direction angle theta(t) and command theta_d(t), modes shaded
//                       (Figs. 4, 7, 9 of the paper)
//   dEdt_<robot>.png    dE/dt of E = 1/2 (theta - theta_t)^2 with the switching point to
//                       the final mode (Fig. 5)
//   path_<robot>.png    trajectory coloured by mode, the final-mode circle rho = r_min and
//                       the switching point; boxes of --scenario if given (Figs. 2, 6, 8)
// Generic trajectories and velocities are ms-report's; this only adds what is specific to
// the adaptive navigation (its diagnostics on <robot>.CMD_ADAPTIVE_NAV).
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <lcm/lcm-cpp.hpp>
#include <opencv2/imgcodecs.hpp>
#include <string>
#include <vector>

#include "motionstack/controller_cmd_t.hpp"
#include "motionstack/robot_state_t.hpp"
#include "ms/cli.h"
#include "ms/params.h"
#include "ms/validate.h"
#include "plot.h"

namespace {

constexpr double kDeg = 180.0 / 3.14159265358979323846;

struct Sample {
  double t, theta, theta_d, theta_t, dE, rho, r_min, v;
  int mode;
};

struct Box {
  double x, y, lx, ly, yaw;
};

const cv::Scalar kBlue(180, 90, 20), kRed(40, 40, 210), kGreen(60, 150, 40), kGrey(150, 150, 150),
    kOrange(20, 140, 240), kBlack(0, 0, 0);

cv::Scalar modeColor(int m) {
  return m == 1 ? kRed : m == 2 ? kGreen : kBlue;
}

}  // namespace

int main(int argc, char** argv) {
  std::string log_path, out_dir, scenario;
  ms::Cli cli("ms-diffdrive-plot",
              "Seed-001 figures (theta, theta_d, dE/dt, path with the "
              "final-mode circle) from an LCM log.",
              "dd1");
  cli.omit({"--lcm-url", "--params"});  // not used: not offered
  cli.positional("LOG", "LCM log file", &log_path);
  cli.option("--out", "DIR", "output directory (required)", &out_dir);
  cli.option("--scenario", "FILE", "scenario file, to draw its boxes", &scenario);
  cli.parse(argc, argv);
  if (out_dir.empty()) {
    std::fprintf(stderr, "ms-diffdrive-plot: --out DIR is required\n%s", cli.usage().c_str());
    return 2;
  }
  const std::string& R = cli.robot;

  lcm::LogFile log(log_path, "r");
  if (!log.good()) {
    std::fprintf(stderr, "ms-diffdrive-plot: cannot open log %s\n", log_path.c_str());
    return 2;
  }
  std::vector<Sample> s;
  std::vector<cv::Point2d> path;
  std::vector<int> path_mode;
  int cur_mode = 0;
  double goal_x = NAN, goal_y = NAN;
  const std::string ch_cmd = R + ".CMD_ADAPTIVE_NAV", ch_state = R + ".STATE";
  for (const lcm::LogEvent* e = log.readNextEvent(); e; e = log.readNextEvent()) {
    if (e->channel == ch_cmd) {
      motionstack::controller_cmd_t c;
      try {
        if (c.decode(e->data, 0, e->datalen) < 0) continue;
      } catch (...) {
        continue;
      }
      const int mode = static_cast<int>(ms::cmdDiag(c, "mode", -1));
      if (mode < 0) continue;  // idle
      Sample x{c.ref_utime * 1e-6,
               ms::cmdDiag(c, "theta", NAN),
               ms::cmdDiag(c, "theta_d", NAN),
               ms::cmdDiag(c, "theta_t", NAN),
               ms::cmdDiag(c, "dE_dt", NAN),
               ms::cmdDiag(c, "rho", NAN),
               ms::cmdDiag(c, "r_min", NAN),
               ms::cmdDiag(c, "v", NAN),
               mode};
      s.push_back(x);
      cur_mode = mode;
    } else if (e->channel == ch_state) {
      motionstack::robot_state_t st;
      try {
        if (st.decode(e->data, 0, e->datalen) < 0) continue;
      } catch (...) {
        continue;
      }
      path.emplace_back(st.x, st.y);
      path_mode.push_back(cur_mode);
    }
  }
  if (s.empty()) {
    std::fprintf(stderr, "ms-diffdrive-plot: no active %s messages in %s\n", ch_cmd.c_str(),
                 log_path.c_str());
    return 1;
  }
  std::vector<Box> boxes;
  if (!scenario.empty()) {
    try {
      const ms::Params sc = ms::Params::load(scenario);
      for (const auto& o : sc.items("obstacles")) {
        if (o.get<std::string>("shape") != "box") continue;
        const auto p = o.get<std::vector<double>>("pose");
        const auto z = o.get<std::vector<double>>("size");
        boxes.push_back({p[0], p[1], z[0], z[1], p.size() > 2 ? p[2] : 0.0});
      }
    } catch (const ms::ParamError& e) {
      std::fprintf(stderr, "ms-diffdrive-plot: %s\n", e.what());
      return 2;
    }
  }
  std::filesystem::create_directories(out_dir);
  double t_f = NAN;
  for (const auto& x : s)
    if (x.mode == 2) {
      t_f = x.t;
      break;
    }

  // 1. theta and theta_d (degrees), mode as a step below.
  {
    cv::Mat img(700, 1200, CV_8UC3, cv::Scalar(255, 255, 255));
    ms::report::Plot p(img, {0, 0, 1200, 480}, R + ": direction angle theta and command theta_d",
                       "sim time (s)", "angle (deg)");
    std::vector<double> t, th, thd, tht;
    for (const auto& x : s) {
      t.push_back(x.t);
      th.push_back(x.theta * kDeg);
      thd.push_back(x.theta_d * kDeg);
      tht.push_back(x.theta_t * kDeg);
    }
    p.step(t, thd, kRed, 2, "theta_d (command)");
    p.line(t, tht, kGrey, 1, "theta_t (goal direction)", true);
    p.line(t, th, kBlue, 2, "theta");
    p.draw();
    ms::report::Plot m(img, {0, 480, 1200, 220}, R + ": mode", "sim time (s)", "");
    m.yCategories({"navigation", "avoidance", "final"});
    std::vector<double> md;
    for (const auto& x : s) md.push_back(x.mode);
    m.setRange(t.front(), t.back(), -0.5, 2.5);
    m.step(t, md, kBlack, 2, "mode");
    m.draw();
    cv::imwrite(out_dir + "/theta_" + R + ".png", img);
  }
  // 2. dE/dt with the switching point.
  {
    cv::Mat img(480, 1200, CV_8UC3, cv::Scalar(255, 255, 255));
    ms::report::Plot p(img, {0, 0, 1200, 480},
                       R + ": dE/dt, E = 1/2 (theta - theta_t)^2 (Theorem 1)", "sim time (s)",
                       "dE/dt (rad^2/s)");
    std::vector<double> t, de;
    for (const auto& x : s) {
      t.push_back(x.t);
      de.push_back(x.dE);
    }
    p.line(t, de, kBlue, 2, "dE/dt");
    p.hline(0.0, kGrey, "", true);
    if (std::isfinite(t_f)) {
      p.line({t_f, t_f},
             {*std::min_element(de.begin(), de.end()), *std::max_element(de.begin(), de.end())},
             kGreen, 2, "switch to final mode", true);
    }
    p.draw();
    cv::imwrite(out_dir + "/dEdt_" + R + ".png", img);
  }
  // 3. Path coloured by mode, final-mode circle, switching point, boxes.
  {
    const Sample& last = s.back();
    const cv::Point2d end = path.empty() ? cv::Point2d(0, 0) : path.back();
    // Goal = a point at rho along theta_t from the robot position of the last sample.
    goal_x = end.x + last.rho * std::cos(last.theta_t);
    goal_y = end.y + last.rho * std::sin(last.theta_t);
    cv::Mat img(1000, 1000, CV_8UC3, cv::Scalar(255, 255, 255));
    ms::report::Plot p(img, {0, 0, 1000, 1000}, R + ": path by mode, final-mode circle", "x (m)",
                       "y (m)");
    p.equalAspect(true);
    for (const auto& b : boxes) {
      const double c = std::cos(b.yaw), sn = std::sin(b.yaw);
      std::vector<double> xs, ys;
      for (auto [u, w] : {std::pair{-1, -1}, {1, -1}, {1, 1}, {-1, 1}}) {
        const double px = u * b.lx / 2, py = w * b.ly / 2;
        xs.push_back(b.x + c * px - sn * py);
        ys.push_back(b.y + sn * px + c * py);
      }
      p.polygon(xs, ys, kGrey, 1, true, false, boxes.size() && &b == &boxes[0] ? "obstacle" : "");
    }
    const bool have_goal = std::isfinite(goal_x) && std::isfinite(last.r_min);
    if (have_goal)
      p.circle(goal_x, goal_y, last.r_min, kGreen, 2, false, true, "final-mode circle r_min");
    // Segments of constant mode.
    bool labelled[3] = {false, false, false};
    const char* names[3] = {"navigation", "avoidance", "final"};
    std::size_t i = 0;
    while (i + 1 < path.size()) {
      const int m = std::clamp(path_mode[i], 0, 2);
      std::vector<double> xs, ys;
      std::size_t j = i;
      for (; j < path.size() && std::clamp(path_mode[j], 0, 2) == m; ++j) {
        xs.push_back(path[j].x);
        ys.push_back(path[j].y);
      }
      if (j < path.size()) {
        xs.push_back(path[j].x);
        ys.push_back(path[j].y);
      }
      p.line(xs, ys, modeColor(m), 3, labelled[m] ? "" : names[m]);
      labelled[m] = true;
      i = j;
    }
    if (!path.empty())
      p.marker(path.front().x, path.front().y, ms::report::Marker::Square, kBlack, 8, "start");
    if (have_goal) p.marker(goal_x, goal_y, ms::report::Marker::Cross, kBlack, 9, "goal");
    for (std::size_t k = 1; k < path.size(); ++k)
      if (path_mode[k] == 2 && path_mode[k - 1] != 2) {
        p.marker(path[k].x, path[k].y, ms::report::Marker::Diamond, kOrange, 8,
                 "switch to final mode");
        break;
      }
    p.draw();
    cv::imwrite(out_dir + "/path_" + R + ".png", img);
  }
  std::printf("ms-diffdrive-plot: %zu samples; wrote %s/{theta,dEdt,path}_%s.png\n", s.size(),
              out_dir.c_str(), R.c_str());
  return 0;
}
