// range_fusion omni mode, the pure part: a 360 deg scan in the body frame to obstacle
// circles in the world frame, tracked across scans with ids and velocities.
//
//   1. beams -> world points (each beam starts at origin_radius along its own angle);
//   2. clustering of neighbouring returns (adaptive break distance), with recursive
//      splitting of clusters that are not one circle (touching cylinders);
//   3. circle fit per cluster: algebraic (Kasa) least squares, or the known-radius fit
//      (centre one radius behind the nearest return along the cluster's bearing) when the
//      arc is too short or the fit is out of the plausible radius range; clusters longer
//      than max_extent (field walls) are not obstacles and are dropped;
//   4. tracking: predicted tracks associated to circles by greedy nearest neighbour in a
//      gate; centre and velocity from a least-squares line over the last `v_window`
//      measured centres, the window cut back to the points after a manoeuvre (a mover
//      that turns or reverses: the older points leave the line by more than
//      `v_fit_tol`), so a reversing mover's velocity flips within a few scans; the
//      alpha-beta filter of the first version with v_window = 0 (it took ~0.4 s to
//      follow a reversal); low-pass on the radius; a track not seen is kept while
//      occluded (the beam toward it is shorter) and dropped after a few scans when the
//      beam sees through where it should be.
#pragma once

#include <Eigen/Dense>
#include <string>
#include <vector>

namespace ms::range_fusion {

/// The `field:` group of the omni params (references into OmniConfig's flat fields).
struct FieldRef {
  bool& use;
  double &x_min, &x_max, &y_min, &y_max, &margin;
  template <class B>
  void visit(B& b) {
    b("use", use, "drop returns beyond the field (the walls)");
    b("x_min", x_min, "m");
    b("x_max", x_max, "m");
    b("y_min", y_min, "m");
    b("y_max", y_max, "m");
    b("margin", margin, "m");
  }
};

struct OmniConfig {
  double break_min = 0.05;            // m: smallest break distance between neighbouring returns
  double break_incidence_deg = 10.0;  // adaptive breakpoint: worst surface incidence kept
  double range_sigma = 0.005;         // m: range noise (adds 3 sigma to the break distance)
  // Field bounds: returns beyond them less field_margin are the field walls (dropped).
  bool use_field = true;
  double field_x_min = -6, field_x_max = 6, field_y_min = -4, field_y_max = 4;
  double field_margin = 0.06;
  int min_points = 3;   // returns needed for an obstacle
  double r_min = 0.05;  // m: plausible obstacle radii for the algebraic fit
  double r_max = 0.6;
  double fit_rms_max = 0.008;    // m: worse fits are split or fitted with known radius
  double known_radius = 0.0;     // m: > 0 always uses the known-radius fit
  double default_radius = 0.22;  // m: known-radius fallback
  double max_extent = 1.3;       // m: longer clusters are walls, not obstacles
  // Flat or long clusters inside the field (the field walls are dropped before, by
  // `field`) as chains of known-radius circles instead of dropped: a row of touching
  // cylinders seen by 60 beams with 3 cm noise is straight within the noise (the optical
  // profile, robots/omni3/params/range_fusion_optical.yaml).
  bool flat_as_circles = false;
  double gate = 0.5;  // m: association gate
  // Association: the assignment of least total distance between predicted tracks and
  // circles (Hungarian method; two movers crossing each other swapped their tracks with
  // the greedy nearest neighbour of the first version, false).
  bool assoc_global = true;
  double alpha = 0.5;  // alpha-beta gains (per scan; v_window = 0 only)
  double beta = 0.02;
  int v_window = 8;         // measured centres in the velocity line fit (0: alpha-beta filter)
  double v_fit_tol = 0.01;  // m: a centre farther from the window's line is a manoeuvre
  // A track whose centres of the last v_static_s all lie within v_static_extent of the
  // latest one is static (v = 0): the centre of a touching cylinder jitters and jumps by
  // centimetres with the cluster split, and a line fit over a few scans made it a "mover".
  double v_static_s = 0.5;
  double v_static_extent = 0.08;
  int v_min_points = 5;  // shorter windows (>= 3 after a cut) must fit within v_fit_tol / 2
  double radius_gain = 0.2;
  double v_deadband = 0.15;       // m/s: slower estimates are published as 0 (and not predicted)
  int confirm_hits = 3;           // scans before a track is published
  int max_missed_visible = 5;     // scans a track survives when the beam sees through it
  int max_missed_occluded = 250;  // scans a track survives while hidden
  double miss_v_decay = 0.8;      // velocity factor per scan a track is not seen
  // A track hidden (not seen through) keeps its velocity for this long before the decay:
  // a mover passing behind / through another one is predicted on at its velocity (0: the
  // decay from the first missed scan, the first version; two crossing movers' tracks then
  // slowed to "static" within 0.2 s and were lost or swapped).
  double hidden_hold_s = 0.3;
  double v_max = 4.0;  // m/s: velocity estimates are clamped to this

  template <class A>
  void visit(A& a) {
    a("break_min", break_min, "smallest break distance between neighbouring returns, m");
    a("break_incidence_deg", break_incidence_deg, "adaptive breakpoint incidence, deg");
    a("range_sigma", range_sigma, "range noise, m");
    a("min_points", min_points, "returns needed for an obstacle");
    a("r_min", r_min, "plausible radii of the algebraic fit, m");
    a("r_max", r_max, "m");
    a("fit_rms_max", fit_rms_max, "m");
    a("known_radius", known_radius, "> 0: always the known-radius fit, m");
    a("default_radius", default_radius, "known-radius fallback, m");
    a("max_extent", max_extent, "longer clusters are walls, m");
    a("flat_as_circles", flat_as_circles, "flat/long clusters: chains of circles, not dropped");
    a("gate", gate, "association gate, m");
    a("assoc_global", assoc_global, "least-total-distance assignment (false: greedy)");
    a("alpha", alpha, "alpha-beta gain");
    a("beta", beta, "alpha-beta gain");
    a("v_window", v_window, "centres in the velocity line fit (0: alpha-beta filter)");
    a("v_fit_tol", v_fit_tol, "a centre farther from the window's line is a manoeuvre, m");
    a("v_static_s", v_static_s, "static test: centres of this last time span, s");
    a("v_static_extent", v_static_extent, "static test: all within this of the latest, m");
    a("v_min_points", v_min_points, "shorter windows must fit within v_fit_tol / 2");
    a("radius_gain", radius_gain, "");
    a("v_deadband", v_deadband, "slower estimates are published as 0, m/s");
    a("confirm_hits", confirm_hits, "scans before a track is published");
    a("max_missed_visible", max_missed_visible, "scans");
    a("max_missed_occluded", max_missed_occluded, "scans");
    a("miss_v_decay", miss_v_decay, "");
    a("hidden_hold_s", hidden_hold_s, "a hidden track keeps its velocity this long, s");
    a("v_max", v_max, "velocity estimates are clamped to this, m/s");
    FieldRef field{use_field, field_x_min, field_x_max, field_y_min, field_y_max, field_margin};
    a.group("field", field);
  }
  template <class C>
  void check(C& c) const {
    c.require(min_points >= 3, "min_points", "must be >= 3");
    c.require(r_max > r_min && r_min > 0, "r_max", "must be > r_min > 0");
    c.require(gate > 0, "gate", "must be > 0");
    c.require(v_window == 0 || v_window >= 2, "v_window", "must be 0 or >= 2");
    c.require(v_fit_tol > 0, "v_fit_tol", "must be > 0");
    c.require(v_min_points >= 3, "v_min_points", "must be >= 3");
  }
};

struct ScanIn {
  std::vector<double> angles, ranges;  // body frame; range < 0 = no return
  double origin_radius = 0.0;
  double max_range = 0.0;
};

struct Pose2 {
  double x = 0, y = 0, theta = 0;
};

struct Circle {
  Eigen::Vector2d c = Eigen::Vector2d::Zero();
  double r = 0;
  int n = 0;
  bool known_radius = false;
};

struct Track {
  int id = 0;
  Eigen::Vector2d p = Eigen::Vector2d::Zero(), v = Eigen::Vector2d::Zero();
  double r = 0;
  int hits = 0, missed = 0, missed_occluded = 0;
  double t_seen = 0;                                     // time of the last associated circle
  std::vector<std::pair<double, Eigen::Vector2d>> hist;  // (t, measured centre), oldest first
  std::vector<std::pair<double, Eigen::Vector2d>> span;  // the last v_static_s of centres
};

/// Least-squares line through the (t, centre) points: position at the last point's time
/// and velocity. The oldest points are dropped while one of them is farther than tol from
/// the line (a manoeuvre; windows shorter than min_points: half of tol); hist is cut to the
/// points kept. With fewer than 3 points on one line after a cut (2 for a young track):
/// the latest centre, *v left as it is (zero for a single point).
/// Returns the number of points kept.
int lineFitTrack(std::vector<std::pair<double, Eigen::Vector2d>>* hist, double tol,
                 Eigen::Vector2d* p, Eigen::Vector2d* v, int min_points = 5);

/// Least-cost assignment of rows (tracks) to columns (circles): out[i] = the column of row
/// i or -1. Infinite entries are forbidden pairs; leaving a row or a column unassigned
/// costs `unassigned` (so a pair costing more than 2 * unassigned is never taken).
std::vector<int> assignMinCost(const std::vector<std::vector<double>>& cost, double unassigned);

/// World-frame points of the returns, in beam order, with their beam index.
struct ScanPoint {
  Eigen::Vector2d p;
  int beam;
  double range;  // from the body origin
};
std::vector<ScanPoint> scanPoints(const ScanIn& scan, const Pose2& pose);

/// Groups of neighbouring returns (indices into pts); joins across the 360 deg seam.
std::vector<std::vector<int>> clusterPoints(const std::vector<ScanPoint>& pts, const ScanIn& scan,
                                            const OmniConfig& cfg);

/// Algebraic (Kasa) circle fit; false with fewer than 3 points or a degenerate set.
bool fitCircle(const std::vector<Eigen::Vector2d>& pts, Eigen::Vector2d* c, double* r,
               double* rms = nullptr);

/// Circles of one scan (after splitting and wall rejection).
std::vector<Circle> detectCircles(const ScanIn& scan, const Pose2& pose, const OmniConfig& cfg);

class OmniTracker {
 public:
  explicit OmniTracker(OmniConfig cfg = OmniConfig{}) : cfg_(cfg) {}
  /// One scan at time t (s). Returns the published (confirmed) tracks.
  std::vector<Track> update(double t, const ScanIn& scan, const Pose2& pose);
  const std::vector<Track>& tracks() const { return tracks_; }
  const OmniConfig& config() const { return cfg_; }

 private:
  OmniConfig cfg_;
  std::vector<Track> tracks_;
  int next_id_ = 1;
  double last_t_ = 0;
  bool has_t_ = false;
};

}  // namespace ms::range_fusion
