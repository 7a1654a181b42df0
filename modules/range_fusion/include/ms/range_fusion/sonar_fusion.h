// Sonar-belt fusion for the cart (seed 002 section 3.2, Fig. 4): the closest obstacle as
// (d_ob, alpha, R, sigma) from 16 cone sonars, neighbouring returns and a short history
// of returns kept in the world frame. Pure library (no LCM).
//
// Sensor model (docs/CONTRACTS.md "Frames"): beam i points along angles[i] (body), starts
// at origin_radius from the body origin along that angle, and reports the nearest hit
// within a cone of half-angle c around its axis. For a surface whose closest point from
// the beam origin lies inside the cone the reading is that distance; otherwise it is the
// hit of the cone edge ray nearest to that direction.
//
// Fit: the obstacle near the shortest return is modelled as a line (wall) or a circle of
// radius R (cylinder, rounded corner), parametrised relative to the current pose by the
// body bearing psi of the closest point Q, its distance d from the robot reference point
// M, and R. The parameters minimise the squared range residuals of the returns of the
// neighbouring beams at this tick and of the same obstacle in the last `history` ticks
// (those re-expressed in the world frame: the obstacle is static, the robot moves), which
// is what resolves the curvature. A flat model is preferred unless a circle fits clearly
// better. The search (modules/range_fusion/README.md "Sonar fusion"): a coarse grid over
// the bearing (and a few radii) with d by Gauss-Newton, then Levenberg-Marquardt over
// (psi, d) for the wall and (psi, d, R) for the circle with the cone model's analytic
// Jacobian, from the best grid points. No allocation per tick once the history is full.
// Outputs (the convention of closest_obstacle_t, used by o2a_law.h): sigma = +1 when Q is
// on the left of the heading (bearing >= 0), -1 on the right; the tangent t at Q is the
// travel direction keeping the obstacle on side sigma; alpha = sigma * (theta_t - theta)
// wrapped, so alpha = 0 when driving parallel to the obstacle and delta_dot = v sin(alpha).
#pragma once

#include <Eigen/Dense>
#include <vector>

namespace ms::range_fusion {

struct SonarScan {
  std::vector<double> angles;  // rad, body
  std::vector<double> ranges;  // m, < 0: no return
  double cone_half_angle = 0;
  double max_range = 3.0;
  double origin_radius = 0;
};

struct SonarParams {
  int history = 6;             // ticks of returns kept (world frame)
  double gate_m = 0.6;         // past returns farther than this from Q are other obstacles
  double cluster_dr = 0.6;     // neighbours whose reading exceeds the minimum by more: ignored
  double search_deg = 35;      // bearing search around the shortest beam
  double curved_gain = 0.5;    // a circle must cut the flat residual by this factor
  double flat_R = 1e6;         // R published for flat obstacles
  double range_sigma = 0.003;  // m, range noise used to scale the model choice
  template <class A>
  void visit(A& a) {
    a("history", history, "ticks of returns kept (world frame)");
    a("gate_m", gate_m, "past returns farther than this from Q are other obstacles, m");
    a("cluster_dr", cluster_dr, "m");
    a("search_deg", search_deg, "bearing search around the shortest beam, deg");
    a("curved_gain", curved_gain, "");
    a("flat_R", flat_R, "R published for flat obstacles, m");
    a("range_sigma", range_sigma, "m");
  }
  template <class C>
  void check(C& c) const {
    c.require(history >= 1, "history", "must be >= 1");
    c.require(gate_m > 0, "gate_m", "must be > 0");
  }
};

struct ClosestObstacle {
  bool valid = false;
  double d_ob = 0, alpha = 0, R = 1e6;
  int sigma = 0;
  double psi = 0;  // body bearing of Q
  Eigen::Vector2d q_world = Eigen::Vector2d::Zero();
  int n_returns = 0;  // returns used at this tick
  int n_history = 0;  // returns used from earlier ticks
  double rms = 0;     // m, residual of the chosen model
};

/// Range predicted by the cone model for a beam from `origin` along `dir` (world or body,
/// consistently) to a circle (centre, radius R) or, with R <= 0, to the half-plane
/// {p : n.p >= off} (n unit). Returns a negative value when the cone misses.
double predictRange(const Eigen::Vector2d& origin, double dir, double cone,
                    const Eigen::Vector2d& centre_or_n, double R_or_off, bool circle);

class SonarFusion {
 public:
  explicit SonarFusion(const SonarParams& p = {}) : p_(p) {}
  /// One tick: the scan and the robot pose (world) at the same utime.
  ClosestObstacle update(const SonarScan& scan, double x, double y, double theta);
  void reset() { hist_next_ = hist_size_ = 0; }

 private:
  struct Ret {
    Eigen::Vector2d origin;  // world
    double dir;              // world
    double cone, range;      // range < 0: this beam saw nothing
    double max_range;
  };
  /// A return as the model evaluations need it (per tick, sonar_fusion.cpp).
  struct Row {
    Eigen::Vector2d o;        // beam origin (world)
    double range, max_range;  // range < 0: a silent beam (negative evidence only)
    Eigen::Vector2d u;        // unit(dir)
    Eigen::Vector2d up, um;   // unit(dir + cone), unit(dir - cone): the cone's edge rays
    double cos_c, sin_c;      // cos(cone), sin(cone)
  };
  struct Fit {
    double cost, psi, d, R;  // R = 0: flat
  };
  double fitD(const Eigen::Vector2d& M, double bw, double R, double* d, int iters,
              double bound) const;
  void refine(const Eigen::Vector2d& M, double theta, double psi_lo, double psi_hi, Fit* f) const;

  SonarParams p_;
  std::vector<std::vector<Ret>> hist_;  // ring of the last `history` ticks' returns
  std::size_t hist_next_ = 0, hist_size_ = 0;
  std::vector<Ret> silent_;  // scratch: this tick's silent beams
  std::vector<Row> rows_;    // scratch: the returns of the fit (hits first, then silent)
  std::size_t n_hits_ = 0;   // rows_[0, n_hits_) are returns
};

}  // namespace ms::range_fusion
