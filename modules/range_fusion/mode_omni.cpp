// Placeholder until the omni mode lands: fails loudly instead of pretending to work.
#include <cstdio>

#include "modes.h"

namespace ms::range_fusion {
int runOmni(const Args&) {
  std::fprintf(stderr, "ms-range-fusion: mode 'omni' is not implemented yet\n");
  return 2;
}
}  // namespace ms::range_fusion
