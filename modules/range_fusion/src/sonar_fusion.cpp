#include "ms/range_fusion/sonar_fusion.h"

#include <algorithm>
#include <cmath>
#include <limits>

namespace ms::range_fusion {
namespace {

constexpr double kPi = 3.14159265358979323846;
double wrap(double a) {
  return std::remainder(a, 2.0 * kPi);
}
Eigen::Vector2d unit(double a) {
  return Eigen::Vector2d(std::cos(a), std::sin(a));
}

constexpr double kDeg = kPi / 180.0;

// --- The search (issue 15: <= 100 us per tick; modules/range_fusion/README.md) ----------
// 1. Grid: the bearing psi every kGridStepDeg over +-search_deg around the shortest beam,
//    for the wall and for each radius of kGridRadii; at each grid point d by kGnIters
//    Gauss-Newton step from the shortest return (analytic dpred/dd), then the cost, which
//    stops summing once it exceeds what the point would have to beat (the best of its
//    model, or the kRefine-th best circle): its terms are >= 0.
// 2. For the wall's best grid point and the kRefine best circles': the bearings +-kPatDeg
//    and +-2 kPatDeg (the cost has steps where a return switches between produced and
//    not, which a gradient does not see), then Levenberg-Marquardt over (psi, d) for the
//    wall and (psi, d, R) for the circle, R continuous in [kRMin, kRMax], with the analytic
//    Jacobian of the cone model; a step is kept only when the full cost (penalties
//    included) decreases, so a refined fit is never worse than its grid point.
// The exhaustive search this replaces (13 radii x 36 + 41 bearings, numeric Jacobian) is
// tests/cart/sonar_fusion_reference.cpp; test_sonar_fusion_equivalence compares the two.
constexpr double kGridRadii[] = {0.0, 0.1, 0.2, 0.4, 0.8, 1.6};  // m; 0: the wall
constexpr int kNumGrid = sizeof(kGridRadii) / sizeof(kGridRadii[0]);
constexpr double kGridStepDeg = 3.0;
constexpr int kGnIters = 1;       // Gauss-Newton steps on d per grid point
constexpr double kPatDeg = 0.75;  // bearings tried between the grid's: +-1, 2 x this
constexpr int kRefine = 2;        // circles refined (the best grid radii)
constexpr int kLmIters = 12;
constexpr double kRMin = 0.08,
                 kRMax = 2.5;          // beyond 2.5 m a sonar cannot tell a circle from a wall
constexpr double kMissPenalty = 0.25;  // m^2, a return the model cannot produce
// m^2, a beam that saw nothing although the model puts a surface in range (negative
// evidence: what tells a cylinder from a wall when few beams see it).
constexpr double kNoReturnPenalty = 0.01;
// cos(pi/2 - 1e-6): a wall seen at more than 90 deg past the cone edge is missed.
const double kFlatEdge = std::sin(1e-6);

// The cone model (the header's sensor model), one row: predicted range to the circle of
// radius R centred at C = M + (d + R) n, n = unit(psi_world), and (with J) its derivatives
// by (psi, d, R): dC/dpsi = t = (d + R) n_perp, dC/dd = dC/dR = n.
//  - inside the circle: 0;
//  - the direction to C within the cone (cos(angle) >= cos(cone)): |C - o| - R;
//  - else the hit of the cone edge ray e nearest to that direction: b - sqrt(R^2 - q),
//    b = e.w, q = |w|^2 - b^2, w = C - o; dpred = e.dw + (w_perp.dw - R dR) / sqrt(.),
//    w_perp = w - b e; -1 when the edge ray misses.
template <bool kJ>
inline double predCircle(const Eigen::Vector2d& o, const Eigen::Vector2d& u,
                         const Eigen::Vector2d& up, const Eigen::Vector2d& um, double cos_c,
                         const Eigen::Vector2d& C, double R, const Eigen::Vector2d& n,
                         const Eigen::Vector2d& t, double* J) {
  const Eigen::Vector2d w = C - o;
  const double D2 = w.squaredNorm();
  if (D2 <= R * R) {
    if (kJ) J[0] = J[1] = J[2] = 0;
    return 0.0;
  }
  const double D = std::sqrt(D2);
  const double c = u.dot(w);
  if (c >= D * cos_c) {
    if (kJ) {
      const double wn = w.dot(n) / D;
      J[0] = w.dot(t) / D;
      J[1] = wn;
      J[2] = wn - 1.0;
    }
    return D - R;
  }
  const double s = u.x() * w.y() - u.y() * w.x();
  const Eigen::Vector2d& e = s > 0 ? up : um;
  const double b = e.dot(w);
  const double disc = R * R - (D2 - b * b);
  if (b <= 0.0 || disc < 0.0) {
    if (kJ) J[0] = J[1] = J[2] = 0;
    return -1.0;
  }
  const double sq = std::sqrt(disc);
  if (kJ) {
    const Eigen::Vector2d wp = w - b * e;
    const double inv = 1.0 / std::max(sq, 1e-6);  // a grazing edge ray: steep, not infinite
    J[0] = e.dot(t) + wp.dot(t) * inv;
    J[1] = e.dot(n) + wp.dot(n) * inv;
    J[2] = J[1] - R * inv;
  }
  return b - sq;
}

// The wall {p : n.p >= n.M + d}: h = n.(M - o) + d, the beam at angle dl from n.
//  - h <= 0 (the origin behind the wall): 0;
//  - dl within the cone: h;
//  - else h / cos(dl - cone), missed when dl - cone >= pi/2 - 1e-6;
// derivatives by (psi, d): dh/dpsi = n_perp.(M - o), d cos(dl - cone)/dpsi =
// -sin(dl - cone) sign(u x n).
template <bool kJ>
inline double predFlat(const Eigen::Vector2d& u, double cos_c, double sin_c, double h,
                       double dh_dpsi, const Eigen::Vector2d& n, double* J) {
  if (kJ) J[0] = J[1] = J[2] = 0;
  if (h <= 0.0) return 0.0;
  const double cdl = u.dot(n);
  if (cdl >= cos_c) {
    if (kJ) {
      J[0] = dh_dpsi;
      J[1] = 1.0;
    }
    return h;
  }
  const double cr = u.x() * n.y() - u.y() * n.x();
  const double sdl = std::abs(cr);
  const double co = cdl * cos_c + sdl * sin_c;  // cos(dl - cone)
  if (co <= kFlatEdge) return -1.0;
  if (kJ) {
    const double so = sdl * cos_c - cdl * sin_c;  // sin(dl - cone) >= 0
    J[0] = dh_dpsi / co + h * so * (cr > 0 ? 1.0 : -1.0) / (co * co);
    J[1] = 1.0 / co;
  }
  return h / co;
}

inline void addCost(double range, double max_range, double pred, double* cost) {
  if (range >= 0) {
    *cost += pred < 0 ? kMissPenalty : (pred - range) * (pred - range);
  } else if (pred >= 0 && pred < max_range - 0.05) {
    *cost += kNoReturnPenalty;
  }
}

}  // namespace

double predictRange(const Eigen::Vector2d& o, double dir, double cone, const Eigen::Vector2d& cn,
                    double Roff, bool circle) {
  if (circle) {
    const Eigen::Vector2d w = cn - o;
    const double D = w.norm();
    if (D <= Roff) return 0.0;
    const double dl = wrap(std::atan2(w.y(), w.x()) - dir);
    if (std::abs(dl) <= cone) return D - Roff;
    const Eigen::Vector2d u = unit(dir + (dl > 0 ? cone : -cone));
    const double b = u.dot(w);
    const double disc = Roff * Roff - (D * D - b * b);
    if (b <= 0.0 || disc < 0.0) return -1.0;
    return b - std::sqrt(disc);
  }
  const double h = Roff - cn.dot(o);
  if (h <= 0.0) return 0.0;
  const double dl = std::abs(wrap(std::atan2(cn.y(), cn.x()) - dir));
  if (dl <= cone) return h;
  const double off = dl - cone;
  if (off >= kPi / 2 - 1e-6) return -1.0;
  return h / std::cos(off);
}

// Gauss-Newton on d (analytic dpred/dd) at bearing bw and radius R (0: the wall), `iters`
// steps of at most 0.2 m, d >= 0; then the cost, which stops summing at `bound` (the best
// cost so far: the terms are >= 0, so the candidate could not win).
double SonarFusion::fitD(const Eigen::Vector2d& M, double bw, double R, double* d, int iters,
                         double bound) const {
  const Eigen::Vector2d n(std::cos(bw), std::sin(bw));
  const double nM = n.dot(M);
  double J[3];
  for (int it = 0; it < iters; ++it) {
    double num = 0, den = 0;
    const Eigen::Vector2d C = M + (*d + R) * n;
    for (std::size_t i = 0; i < n_hits_; ++i) {
      const Row& r = rows_[i];
      const double p = R > 0 ? predCircle<true>(r.o, r.u, r.up, r.um, r.cos_c, C, R, n, n, J)
                             : predFlat<true>(r.u, r.cos_c, r.sin_c, nM - n.dot(r.o) + *d, 0, n, J);
      if (p < 0) continue;
      num += J[1] * (r.range - p);
      den += J[1] * J[1];
    }
    if (den < 1e-12) break;
    const double step = std::clamp(num / den, -0.2, 0.2);
    *d = std::max(0.0, *d + step);
    if (std::abs(step) < 1e-6) break;
  }
  double c = 0;
  if (R > 0) {
    const Eigen::Vector2d C = M + (*d + R) * n;
    for (const Row& r : rows_) {
      addCost(r.range, r.max_range,
              predCircle<false>(r.o, r.u, r.up, r.um, r.cos_c, C, R, n, n, nullptr), &c);
      if (c >= bound) return c;
    }
  } else {
    for (const Row& r : rows_) {
      addCost(r.range, r.max_range,
              predFlat<false>(r.u, r.cos_c, r.sin_c, nM - n.dot(r.o) + *d, 0, n, nullptr), &c);
      if (c >= bound) return c;
    }
  }
  return c;
}

// Levenberg-Marquardt from *f over (psi, d) (wall, f->R = 0) or (psi, d, R) (circle), psi
// kept in [psi_lo, psi_hi] (body), d >= 0, R in [kRMin, kRMax]: the Gauss-Newton normal
// equations of the returns the model produces, damped by lambda * diag; a step is taken
// only when the full cost decreases (so *f never gets worse).
void SonarFusion::refine(const Eigen::Vector2d& M, double theta, double psi_lo, double psi_hi,
                         Fit* f) const {
  const bool circle = f->R > 0;
  const int np = circle ? 3 : 2;
  Eigen::Matrix3d A, A2;
  Eigen::Vector3d g, g2;
  // cost, J^T J and J^T (range - pred) at (psi, d, R)
  auto eval = [&](double psi, double d, double R, Eigen::Matrix3d* JtJ, Eigen::Vector3d* Jtr) {
    const double bw = theta + psi;
    const Eigen::Vector2d n(std::cos(bw), std::sin(bw)), np_(-n.y(), n.x());
    const Eigen::Vector2d C = M + (d + R) * n, t = (d + R) * np_;
    const double nM = n.dot(M), pM = np_.dot(M);
    double c = 0, J[3];
    JtJ->setZero();
    Jtr->setZero();
    for (std::size_t i = 0; i < rows_.size(); ++i) {
      const Row& r = rows_[i];
      const double p = circle ? predCircle<true>(r.o, r.u, r.up, r.um, r.cos_c, C, R, n, t, J)
                              : predFlat<true>(r.u, r.cos_c, r.sin_c, nM - n.dot(r.o) + d,
                                               pM - np_.dot(r.o), n, J);
      addCost(r.range, r.max_range, p, &c);
      if (i >= n_hits_ || p < 0) continue;
      const Eigen::Vector3d j(J[0], J[1], J[2]);
      *JtJ += j * j.transpose();
      *Jtr += j * (r.range - p);
    }
    return c;
  };
  double c = eval(f->psi, f->d, f->R, &A, &g);
  if (c < f->cost) f->cost = c;  // (the grid's cost may have stopped at its bound)
  double lambda = 1e-3;
  for (int it = 0; it < kLmIters; ++it) {
    Eigen::Matrix3d B = A;
    for (int k = 0; k < np; ++k) B(k, k) += lambda * A(k, k) + 1e-12;
    if (!circle) {
      B.row(2).setZero();
      B.col(2).setZero();
      B(2, 2) = 1;
      g(2) = 0;
    }
    const Eigen::Vector3d x = B.ldlt().solve(g);
    if (!x.allFinite()) break;
    const double psi = std::clamp(f->psi + std::clamp(x(0), -5 * kDeg, 5 * kDeg), psi_lo, psi_hi);
    const double d = std::max(0.0, f->d + std::clamp(x(1), -0.2, 0.2));
    const double R =
        circle ? std::clamp(f->R + std::clamp(x(2), -0.5 * f->R, f->R), kRMin, kRMax) : 0.0;
    const double c2 = eval(psi, d, R, &A2, &g2);
    if (c2 < c) {
      const double gain = c - c2;
      *f = {c2, psi, d, R};
      c = c2;
      A = A2;
      g = g2;
      lambda = std::max(1e-7, lambda * 0.3);
      if (gain <= 1e-12 + 1e-9 * c) break;
    } else {
      lambda *= 10;
      if (lambda > 1e4) break;
    }
  }
}

ClosestObstacle SonarFusion::update(const SonarScan& s, double x, double y, double theta) {
  ClosestObstacle out;
  const Eigen::Vector2d M(x, y);
  const std::size_t n = std::min(s.angles.size(), s.ranges.size());
  const std::size_t H = static_cast<std::size_t>(std::max(1, p_.history));
  if (hist_.size() != H) {
    hist_.assign(H, {});
    hist_next_ = hist_size_ = 0;
  }
  std::vector<Ret>& now = hist_[hist_next_];
  now.clear();
  silent_.clear();
  int k = -1;
  for (std::size_t i = 0; i < n; ++i) {
    const double r = s.ranges[i];
    const double dir = theta + s.angles[i];
    const Ret ret{M + s.origin_radius * unit(dir), dir, s.cone_half_angle, r, s.max_range};
    if (!(r >= 0.0) || !std::isfinite(r) || r > s.max_range) {
      if (!std::isnan(r)) silent_.push_back(ret);  // NaN: no information at all
      continue;
    }
    now.push_back(ret);
    if (k < 0 || r < now[k].range) k = static_cast<int>(now.size()) - 1;
  }
  hist_next_ = (hist_next_ + 1) % H;
  hist_size_ = std::min(hist_size_ + 1, H);
  if (k < 0) return out;

  // Returns of the same obstacle: near the shortest return's hit, now and in the history
  // (oldest first).
  const Ret rk = now[k];
  const Eigen::Vector2d hk = rk.origin + rk.range * unit(rk.dir);
  auto row = [](const Ret& r) {
    Row w;
    w.o = r.origin;
    w.range = r.range;
    w.max_range = r.max_range;
    w.u = unit(r.dir);
    w.up = unit(r.dir + r.cone);
    w.um = unit(r.dir - r.cone);
    w.cos_c = std::cos(r.cone);
    w.sin_c = std::sin(r.cone);
    return w;
  };
  rows_.clear();
  for (std::size_t a = 0; a < hist_size_; ++a) {
    const bool current = a + 1 == hist_size_;
    for (const Ret& r : hist_[(hist_next_ + H - hist_size_ + a) % H]) {
      const Eigen::Vector2d h = r.origin + r.range * unit(r.dir);
      if ((h - hk).norm() > p_.gate_m) continue;
      if (current && r.range > rk.range + p_.cluster_dr) continue;
      rows_.push_back(row(r));
      (current ? out.n_returns : out.n_history) += 1;
    }
  }
  n_hits_ = rows_.size();
  // Silent beams of this tick near the shortest one (within 70 deg).
  for (const Ret& r : silent_)
    if (std::abs(wrap(r.dir - rk.dir)) < 70.0 * kDeg) rows_.push_back(row(r));

  // 1. The grid.
  const double a_k = wrap(rk.dir - theta);
  const double d_init = rk.range + s.origin_radius;
  const double span = p_.search_deg * kDeg;
  const double inf = std::numeric_limits<double>::infinity();
  Fit grid[kNumGrid];
  double top[2] = {inf, inf};  // the two best circle costs so far
  for (int g = 0; g < kNumGrid; ++g) {
    const double R = kGridRadii[g];
    Fit b{inf, a_k, d_init, R};
    for (double ps = -span; ps <= span + 1e-9; ps += kGridStepDeg * kDeg) {
      double d = d_init;
      // a circle that cannot enter the two best is not needed to the end
      const double bound = g == 0 ? b.cost : std::min(b.cost, top[kRefine - 1]);
      const double c = fitD(M, theta + a_k + ps, R, &d, kGnIters, bound);
      if (c < b.cost && c < bound) b = {c, a_k + ps, d, R};
    }
    grid[g] = b;
    if (g > 0 && b.cost < top[kRefine - 1]) {
      if (b.cost < top[0]) {
        top[1] = top[0];
        top[0] = b.cost;
      } else {
        top[1] = b.cost;
      }
    }
  }
  // 2. Around the wall's and the kRefine best circles' grid points: the bearings between
  // the grid's (a model's cost has steps where a return switches between produced and
  // not), then Levenberg-Marquardt.
  const double lo = a_k - span - 2 * kDeg, hi = a_k + span + 2 * kDeg;
  auto polish = [&](Fit* f) {
    const Fit f0 = *f;
    for (double off : {-kPatDeg, kPatDeg, -2 * kPatDeg, 2 * kPatDeg}) {
      double d = f0.d;
      const double c = fitD(M, theta + f0.psi + off * kDeg, f0.R, &d, 2, f->cost);
      if (c < f->cost) *f = {c, f0.psi + off * kDeg, d, f0.R};
    }
    refine(M, theta, lo, hi, f);
  };
  Fit flat = grid[0];
  polish(&flat);
  std::sort(grid + 1, grid + kNumGrid, [](const Fit& a, const Fit& b) { return a.cost < b.cost; });
  Fit curved{inf, 0, 0, 0};
  for (int g = 1; g <= kRefine && g < kNumGrid; ++g) {
    Fit f = grid[g];
    if (!std::isfinite(f.cost)) break;
    polish(&f);
    if (f.cost < curved.cost) curved = f;
  }

  // Prefer flat unless a circle is clearly better than flat and flat is worse than noise.
  const double noise = (out.n_returns + out.n_history) * 4.0 * p_.range_sigma * p_.range_sigma;
  const bool take_curved = curved.cost < p_.curved_gain * flat.cost && flat.cost > noise;
  const Fit& b = take_curved ? curved : flat;

  out.valid = true;
  out.psi = wrap(b.psi);
  out.d_ob = b.d;
  out.R = take_curved ? b.R : p_.flat_R;
  out.sigma = out.psi >= 0 ? +1 : -1;
  // alpha = sigma * (theta_t - theta), theta_t = (psi + pi) + sigma pi/2 relative to theta.
  out.alpha = wrap(out.sigma * wrap(out.psi + kPi + out.sigma * kPi / 2));
  out.q_world = M + b.d * unit(theta + b.psi);
  out.rms = std::sqrt(b.cost / std::max(1, out.n_returns + out.n_history));
  return out;
}

}  // namespace ms::range_fusion
