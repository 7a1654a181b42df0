// ms-range-fusion runs one of three modes; each mode lives in its own mode_<name>.cpp
// (thin adapter) with its pure fusion library beside it.
#pragma once

#include <string>

namespace ms::range_fusion {

struct Args {
  std::string lcm_url;
  std::string robot;
  std::string params;  // YAML file or ""
};

int runOmni(const Args& a);     // R.SCAN -> R.OBSTACLES (circles tracked in the world frame)
int runRanges3(const Args& a);  // R.RANGES3 -> R.RANGES3_FUSED (filtered d_c, d_l, d_r)
int runSonar(const Args& a);    // R.SONAR + R.STATE -> R.CLOSEST_OBSTACLE

}  // namespace ms::range_fusion
