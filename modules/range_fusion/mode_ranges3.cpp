// Placeholder until the ranges3 mode lands: fails loudly instead of pretending to work.
#include <cstdio>

#include "modes.h"

namespace ms::range_fusion {
int runRanges3(const Args&) {
  std::fprintf(stderr, "ms-range-fusion: mode 'ranges3' is not implemented yet\n");
  return 2;
}
}  // namespace ms::range_fusion
