// Seeded world generators, one per campaign family. generate(family, seed, index) draws
// from std::mt19937 seeded with (seed, index) only, so world i of a campaign is the same
// whatever N, --jobs or the other worlds are. A generator retries up to kMaxAttempts draws;
// a world that still violates validate() is never emitted: the result says why instead.
#pragma once

#include <optional>
#include <string>
#include <vector>

#include "world.h"

namespace ms::campaign {

constexpr int kMaxAttempts = 4000;

struct GenResult {
  std::optional<World> world;
  std::string error;  // why no valid world could be placed (when !world)
  int attempts = 0;
};

/// The families this build knows.
const std::vector<std::string>& families();

/// World `index` of family `family` for campaign seed `seed`.
GenResult generate(const std::string& family, uint32_t seed, int index,
                   Rules rules = Rules::Project, Sensing sensing = Sensing::Ideal);

}  // namespace ms::campaign
