// ms-test-fakesim: a stand-in for ms-sim used to test ms-scenario before (and independently
// of) the real simulator. It reads the scenario with the tools' loader, drives every robot
// in a straight line toward its goal at 1 m/s, and in --lockstep waits at each tick for
// the stack's answer (<robot>.STATE_ECHO from ms-test-echo with the tick's utime; a 2 s
// timeout counts a missed deadline). Publishes SIM_STATUS (ground truth), <robot>.TASK at
// t = 0 and <robot>.STATE every 20 ms of sim time; exits 0 when every robot is at its goal
// (end: at_goal) or duration_s has passed.
#include <chrono>
#include <cmath>
#include <cstdio>
#include <lcm/lcm-cpp.hpp>
#include <map>

#include "motionstack/robot_state_t.hpp"
#include "motionstack/sim_status_t.hpp"
#include "motionstack/task_t.hpp"
#include "ms/bus.h"
#include "ms/cli.h"
#include "ms/node.h"
#include "scenario_file.h"

int main(int argc, char** argv) {
  std::string file;
  bool lockstep = false;
  double realtime = 0;
  ms::Cli cli("ms-test-fakesim", "Stand-in simulator for ms-scenario tests.");
  cli.omit({"--params"});  // not used: not offered
  cli.positional("SCENARIO", "scenario file", &file);
  cli.flag("--lockstep", "wait for STATE_ECHO each tick", &lockstep);
  cli.option("--realtime", "F", "ignored pacing factor", &realtime);
  int deadline_ms = 2000;
  cli.option("--deadline-ms", "MS", "lock-step wait per tick (default 2000)", &deadline_ms);
  cli.parse(argc, argv);
  ms::installStopHandlers();
  ms::tools::ScenarioSpec s;
  try {
    s = ms::tools::loadScenario(file);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "ms-test-fakesim: %s\n", e.what());
    return 2;
  }
  ms::Bus lcm(cli.lcm_url);
  if (!lcm.good()) return 1;
  std::map<std::string, int64_t> echoed;
  for (const auto& r : s.robots)
    lcm.subscribeFunction(
           ms::channel(r.name, "STATE_ECHO"),
           +[](const lcm::ReceiveBuffer* rb, const std::string& ch,
               std::map<std::string, int64_t>* e) {
             motionstack::robot_state_t m;
             if (m.decode(rb->data, 0, rb->data_size) >= 0)
               (*e)[ch.substr(0, ch.find('.'))] = m.utime;
           },
           &echoed)
        ->setQueueCapacity(100000);
  struct R {
    double x, y, th;
  };
  std::vector<R> pos;
  for (const auto& r : s.robots) pos.push_back({r.x, r.y, r.theta});
  const double dt = 0.02, v = 1.0;
  int missed = 0;
  for (long k = 0;; ++k) {
    if (ms::stopRequested()) return 0;
    const double t = k * dt;
    const int64_t utime = std::llround(t * 1e6);
    if (k == 0)
      for (const auto& r : s.robots) {
        motionstack::task_t task{};
        task.utime = utime;
        task.robot = r.name;
        task.task = r.task;
        task.has_goal = r.has_goal;
        task.goal_x = r.gx;
        task.goal_y = r.gy;
        task.goal_theta = r.gtheta;
        lcm.publish(ms::channel(r.name, "TASK"), &task);
      }
    bool all_at_goal = true;
    motionstack::sim_status_t st{};
    st.utime = utime;
    st.tick = k;
    st.sim_time = t;
    st.scenario = s.name;
    for (std::size_t i = 0; i < s.robots.size(); ++i) {
      const auto& r = s.robots[i];
      const double dx = r.gx - pos[i].x, dy = r.gy - pos[i].y, d = std::hypot(dx, dy);
      double vx = 0, vy = 0;
      if (r.has_goal && d > 1e-9) {
        const double step = std::min(d, v * dt);
        vx = dx / d * step / dt;
        vy = dy / d * step / dt;
      }
      all_at_goal = all_at_goal && (!r.has_goal || d <= s.end_tol_m);
      motionstack::body_state_t b{};
      b.name = r.name;
      b.kind = "robot";
      b.x = pos[i].x;
      b.y = pos[i].y;
      b.theta = pos[i].th;
      b.vx = vx;
      b.vy = vy;
      b.radius = 0.25;
      st.bodies.push_back(b);
      pos[i].x += vx * dt;
      pos[i].y += vy * dt;
    }
    for (std::size_t k2 = 0; k2 < s.obstacles.size(); ++k2) {
      const auto& o = s.obstacles[k2];
      motionstack::body_state_t b{};
      b.name = "obstacle" + std::to_string(k2);
      b.kind = "obstacle";
      b.x = o.x;
      b.y = o.y;
      b.theta = o.yaw;
      b.radius = o.shape == "box" ? 0.5 * std::hypot(o.lx, o.ly) : o.r;
      st.bodies.push_back(b);
    }
    st.n_bodies = static_cast<int32_t>(st.bodies.size());
    const bool end = t >= s.duration_s || (s.end_type == "at_goal" && all_at_goal);
    st.done = end;
    st.missed_deadlines = missed;
    lcm.publish("SIM_STATUS", &st);
    for (std::size_t i = 0; i < s.robots.size(); ++i) {
      motionstack::robot_state_t m{};
      m.utime = utime;
      m.robot = s.robots[i].name;
      m.x = st.bodies[i].x;
      m.y = st.bodies[i].y;
      m.theta = st.bodies[i].theta;
      m.vx = st.bodies[i].vx;
      m.vy = st.bodies[i].vy;
      lcm.publish(ms::channel(m.robot, "STATE"), &m);
    }
    if (end) return 0;
    if (lockstep) {
      const auto deadline =
          std::chrono::steady_clock::now() + std::chrono::milliseconds(deadline_ms);
      while (true) {
        bool all = true;
        for (const auto& r : s.robots) all = all && echoed.count(r.name) && echoed[r.name] == utime;
        if (all) break;
        if (std::chrono::steady_clock::now() > deadline) {
          ++missed;
          break;
        }
        lcm.handleTimeout(5);
        if (ms::stopRequested()) return 0;
      }
    }
  }
}
