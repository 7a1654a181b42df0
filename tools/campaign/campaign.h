// One campaign: the worlds' run results, the pass rule, the summary (JSON + Markdown) and
// the figure. Pure functions on RunResult so they are unit-testable without running a sim.
#pragma once

#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

#include "world.h"

namespace ms::campaign {

struct PathPoint {
  double x = 0, y = 0;
};

struct RunResult {
  World world;
  std::string scenario_file;           // absolute path of the generated scenario
  std::string out_dir;                 // ms-scenario --out
  std::string command;                 // the command that reproduces this run
  int exit_code = -1;                  // ms-scenario's exit code
  nlohmann::json report;               // OUT/report.json ("metrics" ...), null when missing
  std::optional<double> final_rms_px;  // cart: last CMD_VISUAL_SERVO rms_px
  std::vector<PathPoint> path, ball;   // ground truth (subsampled) for the figure
  // Filled by judge():
  bool pass = false;
  std::string reason;  // why it failed ("" when it passed)
  double badness = 0;  // larger = worse (ranks the worst five)
};

/// The campaign's pass rule: 0 collisions and the task done — intercept: ball held (end
/// `ball_held`: at the front face, robot at rest; issue 12);
/// u_trap / moving / diffdrive: at the goal within the end tolerance (outcome success);
/// cart: target visible on every frame and final visual error <= 1 px RMS. Sets pass,
/// reason and badness.
void judge(RunResult& r);

/// Metric names summarised as distributions (report.json metrics plus final_rms_px).
const std::vector<std::string>& summaryMetrics();

/// summary.json: family, seed, n, rules, sensing, pass rate, failures with reasons and
/// commands, per-metric distributions, the worst five, skipped (ungeneratable) worlds.
nlohmann::json summarize(const std::string& family, uint32_t seed, const std::string& rules,
                         const std::string& sensing, const std::vector<RunResult>& runs,
                         const std::vector<std::string>& skipped, double wall_s);

/// summary.md from summary.json.
std::string markdown(const nlohmann::json& summary);

/// The figure: one histogram per metric with data, and the worst (up to five) runs'
/// trajectories drawn over their worlds. Returns false when it could not be written.
bool plotSummary(const std::string& png, const nlohmann::json& summary,
                 const std::vector<RunResult>& runs);

/// Indices of `runs` from worst to best (failures first, then by badness).
std::vector<std::size_t> worstOrder(const std::vector<RunResult>& runs);

}  // namespace ms::campaign
