// Synthetic LCM logs for the tool tests: a robot driving around a cylinder toward a goal,
// a rolling ball it meets, camera features, arbiter switches. Written with lcm::LogFile
// exactly as lcm-logger would store the messages.
#pragma once

#include <cmath>
#include <lcm/lcm-cpp.hpp>
#include <string>
#include <vector>

#include "motionstack/actuation_t.hpp"
#include "motionstack/arbiter_status_t.hpp"
#include "motionstack/closest_obstacle_t.hpp"
#include "motionstack/image_features_t.hpp"
#include "motionstack/sim_status_t.hpp"
#include "motionstack/task_t.hpp"

namespace synth {

struct Pose {
  double x, y, theta, vx, vy;
};

class Writer {
 public:
  explicit Writer(const std::string& path) : log_(path, "w") {}
  bool good() const { return log_.good(); }
  template <class T>
  void write(const std::string& channel, const T& m, int64_t wall_us) {
    std::vector<uint8_t> buf(m.getEncodedSize());
    m.encode(buf.data(), 0, static_cast<int>(buf.size()));
    lcm::LogEvent ev;
    ev.eventnum = n_++;
    ev.timestamp = wall_us;
    ev.channel = channel;
    ev.datalen = static_cast<int32_t>(buf.size());
    ev.data = buf.data();
    log_.writeEvent(&ev);
  }

 private:
  lcm::LogFile log_;
  int64_t n_ = 0;
};

inline motionstack::body_state_t body(const std::string& name, const std::string& kind, double x,
                                      double y, double theta, double vx, double vy, double r) {
  motionstack::body_state_t b{};
  b.name = name;
  b.kind = kind;
  b.x = x;
  b.y = y;
  b.theta = theta;
  b.vx = vx;
  b.vy = vy;
  b.radius = r;
  return b;
}

// The trajectory used by the tests: from (-2, 0) along y = 0.3 sin(pi (x+2)/4) to (2, 0)
// at 1 m/s in x, over ticks of 20 ms (sim time t = k * 0.02).
struct Scene {
  static constexpr double dt = 0.02;
  static constexpr int ticks = 201;  // t = 0 .. 4 s
  static constexpr double robot_r = 0.25, obs_r = 0.2, ball_r = 0.11;
  static Pose robot(int k) {
    const double t = k * dt;
    const double x = -2.0 + t;
    const double w = M_PI / 4.0;
    const double y = 0.3 * std::sin(w * (x + 2.0));
    return {x, y, 0.1 * t, 1.0, 0.3 * w * std::cos(w * (x + 2.0))};
  }
  // The obstacle sits just below the path so that the robot grazes it.
  static constexpr double obs_x = 0.0, obs_y = -0.12;
  // The ball rolls ahead of the robot at 0.8 m/s (the robot catches up with it, about
  // t = 3.2 s), then is kicked away at 3 m/s from t = 3.6 s.
  static Pose ball(int k) {
    const double t = k * dt;
    if (t < 3.6) return {-1.0 + 0.8 * t, 0.0, 0.0, 0.8, 0.0};
    return {-1.0 + 0.8 * 3.6 + 3.0 * (t - 3.6), 0.0, 0.0, 3.0, 0.0};
  }
};

// Writes the scene: SIM_STATUS (robot, ball, obstacle, wall), omni1.TASK, ACTUATION,
// ARBITER_STATUS (posture until 2 s, then intercept), FEATURES with D_occ = 100 - 20 t
// while 1 <= t < 3 (occluder present), target visible for k % 4 != 0, and a wall
// contact at ticks 150..152.
inline void writeScene(const std::string& path, const std::string& scenario = "synth") {
  Writer w(path);
  const int64_t wall0 = 1700000000000000LL;
  motionstack::task_t task{};
  task.utime = 0;
  task.robot = "omni1";
  task.task = "stabilize";
  task.has_goal = true;
  task.goal_x = 2.0;
  task.goal_y = 0.0;
  task.goal_theta = 0.0;
  w.write("omni1.TASK", task, wall0);
  for (int k = 0; k < Scene::ticks; ++k) {
    const double t = k * Scene::dt;
    const int64_t utime = static_cast<int64_t>(std::llround(t * 1e6));
    const int64_t wall = wall0 + static_cast<int64_t>(k) * 10000;  // 2x real time
    motionstack::sim_status_t s{};
    s.utime = utime;
    s.tick = k;
    s.sim_time = t;
    s.scenario = scenario;
    const Pose r = Scene::robot(k), b = Scene::ball(k);
    s.bodies.push_back(body("omni1", "robot", r.x, r.y, r.theta, r.vx, r.vy, Scene::robot_r));
    s.bodies.push_back(body("ball", "ball", b.x, b.y, 0, b.vx, b.vy, Scene::ball_r));
    s.bodies.push_back(
        body("obstacle0", "obstacle", Scene::obs_x, Scene::obs_y, 0, 0, 0, Scene::obs_r));
    s.bodies.push_back(body("wall_north", "wall", 0, 4, 0, 0, 0, 0));
    s.n_bodies = static_cast<int32_t>(s.bodies.size());
    if (k >= 150 && k <= 152) {
      motionstack::contact_t c{};
      c.a = "omni1";
      c.b = "wall_north";
      s.contacts.push_back(c);
    }
    s.n_contacts = static_cast<int32_t>(s.contacts.size());
    s.missed_deadlines = k >= 100 ? 2 : 0;
    s.done = k == Scene::ticks - 1;
    w.write("SIM_STATUS", s, wall);

    motionstack::actuation_t a{};
    a.utime = utime;
    a.ref_utime = utime;
    a.robot = "omni1";
    a.vx = r.vx * 0.9;
    a.vy = r.vy * 0.9;
    a.omega = 0.1;
    w.write("omni1.ACTUATION", a, wall + 100);

    motionstack::arbiter_status_t as{};
    as.utime = utime;
    as.robot = "omni1";
    as.mode = "select";
    as.active = t < 2.0 ? "POSTURE" : "INTERCEPT";
    as.mu_occ = std::min(1.0, t / 4.0);
    as.mu_coll = 0.5;
    as.mu_o2a = (1 - as.mu_occ) * as.mu_coll + as.mu_occ;
    w.write("omni1.ARBITER_STATUS", as, wall + 200);

    motionstack::image_features_t f{};
    f.utime = utime;
    f.robot = "omni1";
    f.target_visible = k % 4 != 0;
    f.n_points = 0;
    f.n_occluders = 0;
    f.occluder_present = t >= 1.0 && t < 3.0;
    f.D_occ = f.occluder_present ? 100.0 - 20.0 * t : 0.0;
    f.D_bord = 50.0;
    w.write("omni1.FEATURES", f, wall + 300);

    motionstack::closest_obstacle_t co{};
    co.utime = utime;
    co.robot = "omni1";
    co.valid = true;
    co.d_ob = std::hypot(r.x - Scene::obs_x, r.y - Scene::obs_y) - Scene::obs_r;
    w.write("omni1.CLOSEST_OBSTACLE", co, wall + 400);
  }
}

}  // namespace synth
