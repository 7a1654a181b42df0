// ms-report's figures: PNGs drawn with OpenCV from a log (and optionally its scenario).
#pragma once

#include <string>
#include <vector>

#include "log_data.h"
#include "scenario_file.h"

namespace ms::report {

struct Figure {
  std::string path;
  int width, height;
};

// Figure sizes (pixels), part of the tool's documented output.
constexpr int kTrajW = 1000, kTrajH = 1000;
constexpr int kSeriesW = 1200, kSeriesH = 900;
constexpr int kCtrlW = 1200, kCtrlRowH = 260;  // a row per robot, and one more for the
                                               // phase/mode diagnostic when reported

/// For a log without SIM_STATUS (a hardware run): the log with every robot's <robot>.STATE
/// (odometry) standing in for its ground-truth body, so the trajectory and velocity figures
/// can be drawn. Obstacles, contacts and the ball exist only as ground truth.
ms::tools::LogData odometryAsBodies(const ms::tools::LogData& log);

/// Writes trajectory.png, velocities_<robot>.png, controller.png and, for robots with
/// camera / sonar / blend data, cart_<robot>.png into out_dir. Returns what was written;
/// `not_drawn` (optional) receives one line per thing the log did not allow to draw
/// ("FIGURE: WHAT: why").
std::vector<Figure> writeFigures(const ms::tools::LogData& log, const ms::tools::ScenarioSpec* spec,
                                 const std::string& out_dir,
                                 std::vector<std::string>* not_drawn = nullptr);

}  // namespace ms::report
