// ms-test-echo: a minimal motionstack process for bad-input tests. Echoes every accepted
// <robot>.STATE on <robot>.STATE_ECHO and reports its input counters on
// <robot>.NODE_STATUS.
#include "motionstack/robot_state_t.hpp"
#include "ms/cli.h"
#include "ms/node.h"

int main(int argc, char** argv) {
  ms::Cli cli("ms-test-echo", "Echo <robot>.STATE on <robot>.STATE_ECHO (test helper).");
  cli.omit({"--params"});  // not used: not offered
  cli.parse(argc, argv);
  ms::setLogName("ms-test-echo");
  ms::installStopHandlers();
  ms::Node node(cli.lcm_url, "ms-test-echo");
  if (!node.good()) return 1;
  node.enableStatus(ms::channel(cli.robot, "NODE_STATUS"));
  node.subscribe<motionstack::robot_state_t>(
      ms::channel(cli.robot, "STATE"),
      [&](const motionstack::robot_state_t& m, const std::string&) {
        node.publish(ms::channel(cli.robot, "STATE_ECHO"), m);
        node.publishStatus();
      });
  return node.run();
}
