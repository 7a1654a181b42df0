// ms-sim benchmark (not a test): prints
//  1. physics step cost vs number of obstacles (10, 100, 1000), omni3 + ball, and the cost
//     of the omni sensors (180-beam scan + ball detection) per control tick;
//  2. physics + sensors per control tick for each model (in process, no LCM), and where a
//     cart_task1 tick goes (physics, sonar, camera render + encode, STATE, ground truth);
//  3. lock-step real-time factor of ms-sim per model with the trivial responder
//     (ms-sim-responder), and the per-tick wall time not spent in physics/sensors (the
//     LCM round trip and process scheduling).
// Usage: bench_sim [--quick]
#include <fcntl.h>
#include <signal.h>
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <random>
#include <sstream>
#include <string>
#include <vector>

#include "ms/lcm_url.h"
#include "ms/sim/scenario.h"
#include "ms/sim/world.h"

using namespace ms::sim;
using Clock = std::chrono::steady_clock;

namespace {

double secondsSince(Clock::time_point t0) {
  return std::chrono::duration<double>(Clock::now() - t0).count();
}

/// CPU time of this thread: the machine is shared, so per-step costs are CPU time.
double cpuNow() {
  timespec t;
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &t);
  return t.tv_sec + 1e-9 * t.tv_nsec;
}

std::string obstacleScenario(int n, bool walls = true) {
  std::ostringstream s;
  s << "name: bench_obstacles\nduration_s: 100\nphysics_hz: 1000\n";
  s << "field: {x_min: -20, x_max: 20, y_min: -20, y_max: 20, walls: " << (walls ? "true" : "false")
    << "}\n";
  s << "robots:\n  - {name: o, model: omni3, pose: [0, 0, 0]}\n";
  s << "ball: {position: [1.0, 1.0], velocity: [0.5, 0.3], decel: 0.025}\n";
  s << "obstacles:\n";
  std::mt19937 rng(42);
  std::uniform_real_distribution<double> u(-19, 19);
  for (int k = 0; k < n; ++k) {
    double x, y;
    do {
      x = u(rng);
      y = u(rng);
    } while (std::hypot(x, y) < 2.0);
    if (k % 2)
      s << "  - {shape: cylinder, pose: [" << x << ", " << y << "], size: [0.2, 0.5]}\n";
    else
      s << "  - {shape: box, pose: [" << x << ", " << y << ", 0.3], size: [0.3, 0.4, 0.5]}\n";
  }
  return s.str();
}

struct TickCost {
  double step_us;    // per physics step
  double sensor_us;  // sensors + ground truth per control tick
  double tick_us;    // control tick = steps + sensors
};

TickCost measure(const Scenario& sc, double sim_seconds) {
  World w(sc, 1);
  const int64_t period = w.periodUs(0);
  const int steps_per_tick = static_cast<int>(period / w.stepUs());
  const int ticks = static_cast<int>(sim_seconds * 1e6 / period);
  for (std::size_t i = 0; i < w.robotCount(); ++i)
    w.setCommand(static_cast<int>(i), {0.5, 0.2, 0.3, 0.1});
  double t_steps = 0, t_sens = 0;
  std::vector<std::vector<SensorMessage>> bufs(w.robotCount());
  for (int k = 0; k < ticks; ++k) {
    double t0 = cpuNow();
    for (int s = 0; s < steps_per_tick; ++s) w.step();
    t_steps += cpuNow() - t0;
    t0 = cpuNow();
    for (std::size_t i = 0; i < w.robotCount(); ++i) {
      // every sensor of the model, encoded, as ms-sim publishes them (buffers reused)
      w.sense(static_cast<int>(i), &bufs[i]);
    }
    w.groundTruth(k, false, 0, 0);
    t_sens += cpuNow() - t0;
  }
  TickCost c;
  c.step_us = t_steps * 1e6 / (static_cast<double>(ticks) * steps_per_tick);
  c.sensor_us = t_sens * 1e6 / ticks;
  c.tick_us = (t_steps + t_sens) * 1e6 / ticks;
  return c;
}

// Where the CPU of a cart control tick goes in process (robot 0 of the scenario, the
// responder's command): physics steps, the sonar (16 cones x rays_per_cone ODE rays),
// render + encode of IMAGE and DEPTH, STATE, ground truth + its encoding. Per tick, CPU.
struct CartSplit {
  double physics, sonar, camera, state, truth, total;
};
CartSplit cartSplit(const Scenario& sc, double sim_seconds) {
  World w(sc, 1);
  const int64_t period = w.periodUs(0);
  const int ticks = static_cast<int>(sim_seconds * 1e6 / period);
  w.setCommand(0, {0.3, 0, 0.2, 0});
  CartSplit c{};
  std::vector<SensorMessage> buf;
  std::vector<uint8_t> enc;
  for (int k = 0; k < ticks; ++k) {
    double t0 = cpuNow();
    w.advanceTo(w.timeUs() + period);
    double t1 = cpuNow();
    c.physics += t1 - t0;
    const auto sonar = w.ranges(0);  // the SONAR message alone (draws noise as sense does)
    double t2 = cpuNow();
    c.sonar += t2 - t1;
    const auto st = w.robotState(0);
    double t3 = cpuNow();
    c.state += t3 - t2;
    w.sense(0, &buf);  // everything again: the camera is the difference
    double t4 = cpuNow();
    c.camera += (t4 - t3) - (t2 - t1) - (t3 - t2);
    const auto gt = w.groundTruth(k, false, 0, 0);
    enc.resize(static_cast<std::size_t>(gt.getEncodedSize()));
    gt.encode(enc.data(), 0, static_cast<int>(enc.size()));
    c.truth += cpuNow() - t4;
    (void)sonar;
    (void)st;
  }
  for (double* v : {&c.physics, &c.sonar, &c.camera, &c.state, &c.truth}) *v *= 1e6 / ticks;
  c.total = c.physics + c.sonar + c.camera + c.state + c.truth;
  return c;
}

pid_t spawn(const std::vector<std::string>& args, const std::string& url) {
  const pid_t pid = fork();
  if (pid == 0) {
    setenv("LCM_DEFAULT_URL", url.c_str(), 1);
    const int devnull = ::open("/dev/null", 1);
    if (devnull >= 0) {
      dup2(devnull, 1);
      dup2(devnull, 2);
    }
    std::vector<char*> argv;
    for (const auto& a : args) argv.push_back(const_cast<char*>(a.c_str()));
    argv.push_back(nullptr);
    execv(argv[0], argv.data());
    _exit(127);
  }
  return pid;
}

struct RunCost {
  double wall, sim_cpu, resp_cpu;  // s
};

double cpuOf(const rusage& ru) {
  return ru.ru_utime.tv_sec + ru.ru_stime.tv_sec +
         1e-6 * (ru.ru_utime.tv_usec + ru.ru_stime.tv_usec);
}

/// Runs ms-sim in lock-step on `scenario` with the trivial responder: wall time of the
/// run, CPU time of ms-sim and of the responder.
RunCost lockstepRun(const std::string& scenario_file, const std::string& robot,
                    const std::string& url) {
  const std::string bin = MS_BIN_DIR;
  const pid_t resp = spawn({bin + "/ms-sim-responder", "--lcm-url", url, "--robots", robot, "--vx",
                            "0.3", "--omega", "0.2"},
                           url);
  usleep(300000);  // let the responder subscribe: the sim then runs without startup wait
  const auto t0 = Clock::now();
  const pid_t sim = spawn({bin + "/ms-sim", scenario_file, "--lcm-url", url}, url);
  int st = 0;
  rusage ru_sim{}, ru_resp{};
  wait4(sim, &st, 0, &ru_sim);
  const double wall = secondsSince(t0);
  kill(resp, SIGTERM);
  wait4(resp, &st, 0, &ru_resp);
  return {wall, cpuOf(ru_sim), cpuOf(ru_resp)};
}

std::string withDuration(const std::string& src_file, double duration, const std::string& tag) {
  std::ifstream f(src_file);
  std::stringstream ss;
  ss << f.rdbuf();
  std::string text = ss.str();
  const auto p = text.find("duration_s:");
  const auto e = text.find('\n', p);
  text.replace(p, e - p, "duration_s: " + std::to_string(duration));
  const std::string out = "/tmp/bench_sim_" + tag + "_" + std::to_string(getpid()) + ".yaml";
  std::ofstream(out) << text;
  return out;
}

}  // namespace

int main(int argc, char** argv) {
  const bool quick = argc > 1 && std::strcmp(argv[1], "--quick") == 0;
  const double sim_s = quick ? 2.0 : 10.0;
  std::printf("== physics step cost vs obstacles (omni3 + ball, walls, 1 kHz, %.0f s sim)\n",
              sim_s);
  std::printf("%10s %14s %22s %18s   (CPU time)\n", "obstacles", "us/step", "omni sensors us/tick",
              "us/control tick");
  for (int n : {0, 10, 100, 1000}) {
    const Scenario sc = parseScenario(obstacleScenario(n), "bench");
    const TickCost c = measure(sc, n == 1000 ? sim_s / 2 : sim_s);
    std::printf("%10d %14.2f %22.1f %18.1f\n", n, c.step_us, c.sensor_us, c.tick_us);
  }

  std::printf("\n== per model (smoke scenarios, in process, no LCM)\n");
  std::printf("%10s %10s %14s %16s %18s\n", "model", "period ms", "us/step", "sensors us/tick",
              "us/control tick");
  struct M {
    const char* model;
    const char* file;
    const char* robot;
  };
  const M models[] = {{"diffdrive", "sim_smoke_diffdrive.yaml", "dd1"},
                      {"omni3", "sim_smoke_omni.yaml", "omni1"},
                      {"cart_pan", "sim_smoke_cart.yaml", "cart1"},
                      {"cart_task1", "cart_task1.yaml", "cart1"}};
  constexpr std::size_t kModels = sizeof(models) / sizeof(models[0]);
  std::vector<TickCost> costs;
  for (const auto& m : models) {
    const Scenario sc = loadScenario(std::string(MS_SOURCE_DIR) + "/sim/scenarios/" + m.file);
    const TickCost c = measure(sc, sim_s);
    costs.push_back(c);
    std::printf("%10s %10.0f %14.2f %16.1f %18.1f\n", m.model, sc.robots[0].control_period_s * 1e3,
                c.step_us, c.sensor_us, c.tick_us);
  }

  {
    const Scenario sc = loadScenario(std::string(MS_SOURCE_DIR) + "/sim/scenarios/cart_task1.yaml");
    const CartSplit c = cartSplit(sc, sim_s);
    std::printf(
        "\n== the cart tick in process (cart_task1, 150 ms = 150 physics steps, CPU us/tick)\n"
        "%10s %10s %16s %10s %18s %10s\n%10.1f %10.1f %16.1f %10.1f %18.1f %10.1f\n",
        "physics", "sonar", "camera+encode", "state", "truth+encode", "total", c.physics, c.sonar,
        c.camera, c.state, c.truth, c.total);
  }

  std::printf("\n== lock-step ms-sim + trivial responder (ms-sim-responder), loopback LCM\n");
  std::printf("   (difference of a %.0f s and a 1 s run: start-up excluded; CPU = ms-sim's own)\n",
              quick ? 5.0 : 30.0);
  std::printf("%10s %8s %10s %12s %14s %14s %16s %18s\n", "model", "sim s", "wall s", "RT x (wall)",
              "sim CPU s", "RT x (CPU)", "wall us/tick", "CPU-phys us/tick");
  const std::string url = ms::isolatedUrl();
  for (std::size_t k = 0; k < kModels; ++k) {
    const auto& m = models[k];
    const double dur = quick ? 5.0 : 30.0;
    const std::string src = std::string(MS_SOURCE_DIR) + "/sim/scenarios/" + m.file;
    const Scenario sc = loadScenario(src);
    const RunCost a = lockstepRun(withDuration(src, 1.0, "s"), m.robot, url);
    const RunCost b = lockstepRun(withDuration(src, dur + 1.0, "l"), m.robot, url);
    const double wall = b.wall - a.wall, cpu = b.sim_cpu - a.sim_cpu;
    const double ticks = dur / sc.robots[0].control_period_s;
    // ms-sim CPU per tick beyond physics + sensors: encoding, publishing, receiving
    const double lcm_cpu_tick = cpu * 1e6 / ticks - costs[k].tick_us;
    std::printf("%10s %8.1f %10.3f %12.1f %14.3f %14.1f %16.1f %18.1f\n", m.model, dur, wall,
                dur / wall, cpu, dur / cpu, wall * 1e6 / ticks, lcm_cpu_tick);
  }
  double load[3] = {0, 0, 0};
  if (getloadavg(load, 3) > 0)
    std::printf(
        "\nload average during the run: %.2f %.2f %.2f (2 cores shared: wall-clock numbers "
        "scale with it, CPU numbers much less)\n",
        load[0], load[1], load[2]);
  return 0;
}
