// The simulator's control-instant loop (docs/CONTRACTS.md "Lock-step protocol"), generic
// over the robots of a scenario: at every instant of any robot it evaluates the mission,
// publishes TASKs, SIM_STATUS and every due robot's sensors (STATE last), then, in
// lock-step, waits for each due robot's ACTUATION of that instant (or, in real time,
// takes the newest one) and steps the physics to the next instant.
#pragma once

#include "mission.h"
#include "ms/auth.h"
#include "ms/node.h"
#include "ms/sim/world.h"

namespace ms::sim {

struct LoopOptions {
  double realtime = 0.0;          // > 0: real time at this factor; 0: lock-step
  int deadline_ms = 2000;         // lock-step wait per control instant
  double startup_timeout_s = 30;  // lock-step wait at the first instant
  // Issue 11 (docs/SECURITY.md): with a valid key, TASKs are signed and only authenticated
  // ACTUATION reaches the robots (forged / replayed ones counted in rejected_actuation).
  const ms::auth::Key* key = nullptr;
  // --profile: where the sim's time goes per control instant (sense, publish, waiting for
  // the stacks) and per physics step, thread CPU and wall, printed to stderr at the end.
  bool profile = false;
};

/// Runs until the mission is done (returns 0) or a stop is requested (0); throws
/// std::runtime_error when the physics diverges. Subscribes `<robot>.ACTUATION` of every
/// robot and publishes through the node's transport (`node.lcm()`: whatever it places
/// channels on, every robot's channels go through it).
int runLoop(World& world, Mission& mission, ms::Node& node, const LoopOptions& o);

}  // namespace ms::sim
