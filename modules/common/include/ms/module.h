// Start-up shared by every module process: parameters that fail to load end the process
// with one line naming the file, line and key (exit code 2), and the node reports its input
// health on <robot>.NODE_STATUS.
#pragma once

#include <cstdio>
#include <exception>
#include <string>

#include "ms/node.h"

namespace ms {

/// Runs `load` (which reads the module's parameters); on an exception prints
/// "<program>: <what>" and returns false, so the caller can `return 2`.
template <class Load>
bool loadModuleParams(const char* program, Load&& load) {
  try {
    load();
    return true;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "%s: %s\n", program, e.what());
    return false;
  }
}

/// Enables <robot>.NODE_STATUS on a freshly opened node; false when LCM did not open.
inline bool startModuleNode(Node& node, const std::string& robot) {
  if (!node.good()) return false;
  node.enableStatus(channel(robot, "NODE_STATUS"));
  return true;
}

}  // namespace ms
