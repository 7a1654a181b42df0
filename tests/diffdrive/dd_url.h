// Loopback LCM URLs for the diffdrive tests. ms::isolatedUrl() maps the pid to ports
// 20000..59999, which overlaps Linux's ephemeral port range (32768..60999): an LCM sender
// socket elsewhere on the machine can hold that port, and then every bind of the test's
// processes fails ("bind: Address already in use"). These stay below 32768; attempt k gives
// another port for a retry.
#pragma once

#include <unistd.h>

#include <string>

#include "ms/lcm_url.h"

namespace ms::test::dd {

inline std::string testUrl(int attempt = 0) {
  return ms::udpmUrl(ms::kDefaultGroup, 20000 + (getpid() + attempt * 4001) % 12000);
}

}  // namespace ms::test::dd
