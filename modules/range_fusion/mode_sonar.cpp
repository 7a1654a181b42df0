// Placeholder until the sonar mode lands: fails loudly instead of pretending to work.
#include <cstdio>

#include "modes.h"

namespace ms::range_fusion {
int runSonar(const Args&) {
  std::fprintf(stderr, "ms-range-fusion: mode 'sonar' is not implemented yet\n");
  return 2;
}
}  // namespace ms::range_fusion
