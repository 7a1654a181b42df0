// Campaign worlds: the geometry of one generated scenario, its validity check and its
// scenario-file text. A World is what a family generator (generators.h) produces; the
// campaign writes it with toYaml() as a normal scenario file and runs it with ms-scenario.
#pragma once

#include <Eigen/Dense>
#include <cstdint>
#include <string>
#include <vector>

namespace ms::campaign {

using Vec2 = Eigen::Vector2d;

struct Obstacle {
  std::string name;
  std::string shape = "cylinder";  // cylinder | box
  double x = 0, y = 0, yaw = 0;
  double r = 0;           // cylinder radius
  double lx = 0, ly = 0;  // box sides
  double height = 0.5;
  // Moving obstacles: a loop over `path` at `speed` (m/s); empty = static.
  std::vector<Vec2> path;
  double speed = 0;
  bool moving() const { return !path.empty(); }
};

/// Which rules the robots' controllers follow: the project's (shipped defaults) or the
/// seed paper's (every documented departure switched off; see tools/campaign/README.md).
enum class Rules { Project, Paper };

/// Obstacle-sensing profile of the omni3 scan: `ideal` = 360 beams, 3 mm noise (the shipped
/// scenarios); `optical` = 60 beams, 3 cm noise, 5 % dropouts (closer to seed 000's camera).
enum class Sensing { Ideal, Optical };

struct World {
  std::string family;  // intercept | u_trap | moving | diffdrive | cart | dribble
  std::string name;    // scenario name, e.g. intercept_007
  int index = 0;
  uint32_t seed = 0;  // the scenario's noise seed
  double duration_s = 20;
  double fx_min = -6, fx_max = 6, fy_min = -4, fy_max = 4;
  bool walls = true;
  // Robot start and goal (goal unused for intercept / cart).
  double rx = 0, ry = 0, rtheta = 0;
  double gx = 0, gy = 0, gtheta = 0;
  // Ball (intercept).
  double bx = 0, by = 0, bvx = 0, bvy = 0;
  // Visual target (cart): plane centre and the direction its dots face.
  double tx = 0, ty = 0, tyaw = 0;
  std::vector<Obstacle> obstacles;
  std::vector<std::string> tags;  // what kind of world it is (u, inside, wall_ball, ...)
  Rules rules = Rules::Project;
  Sensing sensing = Sensing::Ideal;
};

// Robot geometry and limits used by the generators and the validity check (the shipped
// scenarios' values).
constexpr double kOmniRadius = 0.25;
constexpr double kBallRadius = 0.11;
constexpr double kFrontRf = 0.37;  // omni3 front face: robot centre to the ball resting on it
constexpr double kDdRadius = 0.15;
constexpr double kDdDmax = 0.7;  // d_max = 1.4 r_min
constexpr double kDdRmin = 0.5;
constexpr double kCartRadius = 0.2;

/// Distance from p to an obstacle's surface at its start pose (negative inside).
double surfaceDistance(const Vec2& p, const Obstacle& o);
/// Distance between two static obstacles' outlines (0 when they overlap).
double obstacleGap(const Obstacle& a, const Obstacle& b);
/// Smallest distance from the segment [a, b] to the obstacle's surface.
double segmentDistance(const Vec2& a, const Vec2& b, const Obstacle& o);

/// True when a third obstacle lies across the way between obstacles i and j (closer than
/// the omni robot's radius to the segment between their centres): their gap is no passage.
bool blockedPair(const std::vector<const Obstacle*>& obs, std::size_t i, std::size_t j);

/// Every violated constraint of the world's family, in words; empty = valid. These are the
/// constraints tools/campaign/README.md states (start clearance, no overlap, distances, gaps,
/// reachability, ...).
std::vector<std::string> validate(const World& w);

/// The scenario file text (docs/CONTRACTS.md "Scenario files") for the world. Stacks are
/// referred to as robots/<model>/stack.yaml (ms-scenario resolves them from the source tree).
/// `source_dir` is where the rules' parameter files live (tools/campaign/rules/).
std::string toYaml(const World& w, const std::string& source_dir);

const char* rulesName(Rules r);
const char* sensingName(Sensing s);

}  // namespace ms::campaign
