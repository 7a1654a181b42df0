// ms-sim-responder: the trivial lock-step responder of the sim tests and benchmark.
// Answers every <robot>.STATE with <robot>.ACTUATION (ref_utime = STATE utime) carrying a
// constant command; can send NaN commands or stay silent on some ticks.
#include <cmath>
#include <vector>

#include "motionstack/actuation_t.hpp"
#include "motionstack/robot_state_t.hpp"
#include "ms/cli.h"
#include "ms/node.h"

int main(int argc, char** argv) {
  ms::Cli cli("ms-sim-responder", "Answer every STATE with a constant ACTUATION (test helper).");
  cli.omit({"--params"});  // not used: not offered
  std::vector<std::string> robots;
  double vx = 0, vy = 0, omega = 0, pan_rate = 0;
  int silent_after = -1, nan_every = 0;
  cli.multi("--robots", "NAME", "robots to answer (default: --robot)", &robots);
  cli.option("--vx", "V", "command vx", &vx);
  cli.option("--vy", "V", "command vy", &vy);
  cli.option("--omega", "W", "command omega", &omega);
  cli.option("--pan-rate", "W", "command pan_rate", &pan_rate);
  cli.option("--silent-after", "N", "stop answering after N ticks (per robot)", &silent_after);
  cli.option("--nan-every", "N", "every N-th answer carries NaN", &nan_every);
  cli.parse(argc, argv);
  if (robots.empty()) robots.push_back(cli.robot);
  ms::setLogName("ms-sim-responder");
  ms::installStopHandlers();
  ms::Node node(cli.lcm_url, "ms-sim-responder");
  if (!node.good()) return 1;
  node.enableStatus(ms::channel(robots.front(), "NODE_STATUS"));
  std::vector<long> count(robots.size(), 0);
  for (std::size_t i = 0; i < robots.size(); ++i) {
    const std::string r = robots[i];
    node.subscribe<motionstack::robot_state_t>(
        ms::channel(r, "STATE"),
        [&, r, i](const motionstack::robot_state_t& s, const std::string&) {
          ++count[i];
          if (silent_after >= 0 && count[i] > silent_after) return;
          motionstack::actuation_t a{};
          a.utime = s.utime;
          a.ref_utime = s.utime;
          a.robot = r;
          a.vx = vx;
          a.vy = vy;
          a.omega = omega;
          a.pan_rate = pan_rate;
          if (nan_every > 0 && count[i] % nan_every == 0) a.omega = std::nan("");
          node.publish(ms::channel(r, "ACTUATION"), a);
        });
  }
  return node.run();
}
