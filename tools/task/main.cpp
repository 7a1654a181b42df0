// ms-task: publishes one task on <robot>.TASK, e.g.
//   ms-task --robot omni1 stabilize 0.5 0.3 0      (goal x y theta)
//   ms-task --robot omni1 stop | estop | reset
//   ms-task --robot omni1 stabilize 0.5 0.3 0 --param d_safe=0.55
// The message is sent --repeat times (default 3, 0.1 s apart: UDP multicast has no delivery
// guarantee and a task is idempotent), then the program exits 0.
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <thread>

#include "motionstack/task_t.hpp"
#include "ms/cli.h"
#include "ms/node.h"

int main(int argc, char** argv) {
  ms::Cli cli("ms-task",
              "Publish one task (stabilize X Y THETA, track, stop, estop, reset, ...) on "
              "<robot>.TASK.");
  cli.omit({"--params"});  // not used: not offered
  std::string task, x, y, th;
  std::vector<std::string> params;
  int repeat = 3;
  cli.positional("TASK",
                 "stabilize | track | intercept | navigate | visual_servo | stop | estop | reset",
                 &task);
  cli.positional("X", "goal x (m)", &x, false);
  cli.positional("Y", "goal y (m)", &y, false);
  cli.positional("THETA", "goal heading (rad)", &th, false);
  cli.multi("--param", "NAME=VALUE", "a named numeric task parameter (repeatable)", &params);
  cli.option("--repeat", "N", "send N times, 0.1 s apart (3)", &repeat);
  cli.parse(argc, argv);

  motionstack::task_t t{};
  t.robot = cli.robot;
  t.task = task;
  t.task_id = static_cast<int64_t>(std::chrono::system_clock::now().time_since_epoch().count());
  auto number = [&](const std::string& s, const char* what, double* out) {
    char* end = nullptr;
    *out = std::strtod(s.c_str(), &end);
    if (s.empty() || *end || !std::isfinite(*out)) {
      std::fprintf(stderr, "ms-task: %s '%s' is not a number\n%s", what, s.c_str(),
                   cli.usage().c_str());
      std::exit(2);
    }
  };
  if (!x.empty()) {
    if (y.empty()) {
      std::fprintf(stderr, "ms-task: a goal needs X and Y\n%s", cli.usage().c_str());
      return 2;
    }
    t.has_goal = true;
    number(x, "X", &t.goal_x);
    number(y, "Y", &t.goal_y);
    if (!th.empty()) number(th, "THETA", &t.goal_theta);
  }
  for (const auto& p : params) {
    const auto eq = p.find('=');
    if (eq == std::string::npos || eq == 0) {
      std::fprintf(stderr, "ms-task: --param needs NAME=VALUE (got '%s')\n", p.c_str());
      return 2;
    }
    double v;
    number(p.substr(eq + 1), "--param value", &v);
    t.param_names.push_back(p.substr(0, eq));
    t.param_values.push_back(v);
  }
  t.n_params = static_cast<int32_t>(t.param_names.size());
  ms::Node node(cli.lcm_url, "ms-task");
  if (!node.good()) return 1;
  const std::string ch = ms::channel(cli.robot, "TASK");
  for (int i = 0; i < std::max(1, repeat); ++i) {
    if (i) std::this_thread::sleep_for(std::chrono::milliseconds(100));
    t.utime = std::chrono::duration_cast<std::chrono::microseconds>(
                  std::chrono::system_clock::now().time_since_epoch())
                  .count();
    node.publish(ch, t);
  }
  std::printf("ms-task: %s on %s\n", task.c_str(), ch.c_str());
  return 0;
}
