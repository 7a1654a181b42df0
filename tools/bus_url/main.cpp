// ms-bus-url: prints where motionstack places channels for a base URL (lcm_url.h "Channel
// placement"), so that a plain LCM tool (lcm-logger, lcm-spy, lcm-logplayer) can be given
// the URL of the channels it needs.
//   ms-bus-url                         # world, then robot and heavy URL of --robot
//   ms-bus-url --robot omni1 --lane robot   # one URL, for a script
//   ms-bus-url --channel omni1.IMAGE        # the URL of one channel
#include <cstdio>
#include <string>

#include "ms/cli.h"
#include "ms/lcm_url.h"

int main(int argc, char** argv) {
  std::string lane, channel;
  ms::Cli cli("ms-bus-url",
              "Prints the LCM URLs where channels live for the base URL (--lcm-url or\n"
              "$LCM_DEFAULT_URL): world (SIM_STATUS, PROCMAN_STATUS), robot R's control\n"
              "channels (R.STATE, R.TASK, R.ACTUATION, R.CMD_*, ...) and R's heavy channels\n"
              "(R.IMAGE, R.DEPTH, R.SCAN). MS_LCM_PLACEMENT=flat puts everything on the base.");
  cli.omit({"--params"});  // not used: not offered
  cli.option("--lane", "world|robot|heavy", "print only this URL", &lane);
  cli.option("--channel", "NAME", "print only the URL of this channel", &channel);
  cli.parse(argc, argv);
  const std::string base = ms::withRecvBuf(cli.lcm_url);
  if (!channel.empty()) {
    std::printf("%s\n", ms::channelUrl(base, channel).c_str());
    return 0;
  }
  if (lane == "world") {
    std::printf("%s\n", ms::channelUrl(base, "SIM_STATUS").c_str());
  } else if (lane == "robot" || lane == "heavy") {
    std::printf("%s\n", ms::robotUrl(base, cli.robot, lane == "heavy").c_str());
  } else if (!lane.empty()) {
    std::fprintf(stderr, "ms-bus-url: --lane must be world, robot or heavy (got '%s')\n",
                 lane.c_str());
    return 2;
  } else {
    std::printf("world  %s\n", ms::channelUrl(base, "SIM_STATUS").c_str());
    std::printf("robot  %s   (%s.* but IMAGE, DEPTH, SCAN)\n",
                ms::robotUrl(base, cli.robot).c_str(), cli.robot.c_str());
    std::printf("heavy  %s   (%s.IMAGE, %s.DEPTH, %s.SCAN)\n",
                ms::robotUrl(base, cli.robot, true).c_str(), cli.robot.c_str(), cli.robot.c_str(),
                cli.robot.c_str());
  }
  return 0;
}
