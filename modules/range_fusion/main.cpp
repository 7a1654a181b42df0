// ms-range-fusion: range sensors to obstacle descriptions, in one of three modes.
#include <cstdio>

#include "modes.h"
#include "ms/cli.h"
#include "ms/log.h"
#include "ms/node.h"

int main(int argc, char** argv) {
  std::string mode;
  ms::Cli cli("ms-range-fusion",
              "Range fusion: --mode omni (SCAN -> OBSTACLES), ranges3 (RANGES3 -> "
              "RANGES3_FUSED), sonar (SONAR -> CLOSEST_OBSTACLE).");
  cli.option("--mode", "MODE", "omni | ranges3 | sonar (required)", &mode);
  cli.parse(argc, argv);
  ms::setLogName("ms-range-fusion");
  ms::installStopHandlers();
  const ms::range_fusion::Args a{cli.lcm_url, cli.robot, cli.params};
  if (mode == "omni") return ms::range_fusion::runOmni(a);
  if (mode == "ranges3") return ms::range_fusion::runRanges3(a);
  if (mode == "sonar") return ms::range_fusion::runSonar(a);
  std::fprintf(stderr, "ms-range-fusion: --mode must be omni, ranges3 or sonar (got '%s')\n%s",
               mode.c_str(), cli.usage().c_str());
  return 2;
}
