// range_fusion omni mode: scan -> tracked obstacle circles. See omni_fusion.h.
#include "ms/range_fusion/omni_fusion.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>

#include "ms/geometry.h"

namespace ms::range_fusion {
namespace {

double beamStep(const ScanIn& s) {
  return s.angles.empty() ? 2.0 * kPi : 2.0 * kPi / static_cast<double>(s.angles.size());
}

// RMS distance of points to their total-least-squares line.
double lineRms(const std::vector<Eigen::Vector2d>& pts) {
  if (pts.size() < 2) return 0.0;
  Eigen::Vector2d m = Eigen::Vector2d::Zero();
  for (const auto& p : pts) m += p;
  m /= static_cast<double>(pts.size());
  Eigen::Matrix2d C = Eigen::Matrix2d::Zero();
  for (const auto& p : pts) C += (p - m) * (p - m).transpose();
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix2d> es(C);
  return std::sqrt(std::max(0.0, es.eigenvalues()(0)) / static_cast<double>(pts.size()));
}

struct Detector {
  const std::vector<ScanPoint>& pts;
  const Pose2& pose;
  const OmniConfig& cfg;
  std::vector<Circle>* out;

  std::vector<Eigen::Vector2d> points(const std::vector<int>& idx) const {
    std::vector<Eigen::Vector2d> v;
    v.reserve(idx.size());
    for (int i : idx) v.push_back(pts[i].p);
    return v;
  }

  Circle knownFit(const std::vector<int>& idx) const {
    const Eigen::Vector2d o(pose.x, pose.y);
    Eigen::Vector2d mean = Eigen::Vector2d::Zero();
    double rmin = 1e18;
    for (int i : idx) {
      mean += pts[i].p;
      rmin = std::min(rmin, (pts[i].p - o).norm());
    }
    mean /= static_cast<double>(idx.size());
    Circle c;
    c.r = cfg.known_radius > 0 ? cfg.known_radius : cfg.default_radius;
    const Eigen::Vector2d u = (mean - o).normalized();
    c.c = o + (rmin + c.r) * u;
    c.n = static_cast<int>(idx.size());
    c.known_radius = true;
    return c;
  }

  // flat_as_circles: a cluster that would be dropped as flat or long (a wall) is, inside
  // the field, an obstacle all the same (a row of touching cylinders seen by 60 noisy
  // beams is straight within the noise): a chain of known-radius circles along it, each
  // over at most 2 default radii of returns.
  void chain(const std::vector<int>& idx) {
    std::vector<int> part;
    for (int i : idx) {
      if (!part.empty() && (pts[i].p - pts[part.front()].p).norm() > 2.0 * cfg.default_radius) {
        out->push_back(knownFit(part));
        part.clear();
      }
      part.push_back(i);
    }
    if (!part.empty()) out->push_back(knownFit(part));
  }
  // A flat or long cluster: dropped (a wall), or a chain of circles (flat_as_circles).
  void flat(const std::vector<int>& idx) {
    if (cfg.flat_as_circles) chain(idx);
  }

  void process(const std::vector<int>& idx) {
    if (static_cast<int>(idx.size()) < cfg.min_points) return;
    const auto P = points(idx);
    const double extent = (P.front() - P.back()).norm();
    // Walls (and pieces of walls): long and straight.
    if ((extent > cfg.max_extent && lineRms(P) < 0.03) || (extent > 0.3 && lineRms(P) < 0.004))
      return flat(idx);
    if (cfg.known_radius <= 0) {
      Eigen::Vector2d c;
      double r = 0, rms = 0;
      const Eigen::Vector2d o(pose.x, pose.y);
      double mean_range = 0;
      for (const auto& p : P) mean_range += (p - o).norm();
      mean_range /= static_cast<double>(P.size());
      const bool fitted = fitCircle(P, &c, &r, &rms);
      // Flat: a straight line explains the returns about as well as the circle (a wall).
      const double lrms = lineRms(P);
      if (fitted && lrms < 1.5 * std::max(rms, cfg.range_sigma)) return flat(idx);
      if (fitted && r >= cfg.r_min && r <= cfg.r_max && rms <= cfg.fit_rms_max &&
          (c - o).norm() > mean_range) {
        out->push_back({c, r, static_cast<int>(idx.size()), false});
        return;
      }
      // Flat (a piece of wall between occluders): collinear, or a huge well-fitting circle.
      if (!fitted || (r > 3.0 * cfg.r_max && rms <= cfg.fit_rms_max) ||
          lineRms(P) < std::max(0.002, 0.5 * cfg.range_sigma))
        return flat(idx);
    } else if (extent <= 2.0 * cfg.known_radius + 0.05) {
      out->push_back(knownFit(idx));
      return;
    }
    // Not one circle: split at the concave junction (farthest interior return) or the
    // widest gap, when both halves can still be obstacles.
    if (static_cast<int>(idx.size()) >= 2 * cfg.min_points - 1) {
      std::size_t cut = 0;
      double best = -1;
      for (std::size_t k = 1; k + 1 < idx.size(); ++k) {
        const double rk = pts[idx[k]].range;
        if (rk >= pts[idx[k - 1]].range && rk >= pts[idx[k + 1]].range && rk > best) {
          best = rk;
          cut = k;
        }
      }
      if (cut == 0) {
        double gap = -1;
        for (std::size_t k = 1; k < idx.size(); ++k) {
          const double g = (pts[idx[k]].p - pts[idx[k - 1]].p).norm();
          if (g > gap) {
            gap = g;
            cut = k;
          }
        }
      }
      // Both halves share the cut point.
      if (cut >= 1 && cut + 2 <= idx.size() &&
          cut + 1 >= static_cast<std::size_t>(cfg.min_points) &&
          idx.size() - cut >= static_cast<std::size_t>(cfg.min_points)) {
        process(std::vector<int>(idx.begin(), idx.begin() + cut + 1));
        process(std::vector<int>(idx.begin() + cut, idx.end()));
        return;
      }
    }
    if (extent <= 2.0 * cfg.r_max)
      out->push_back(knownFit(idx));
    else
      flat(idx);
  }
};

}  // namespace

std::vector<int> assignMinCost(const std::vector<std::vector<double>>& cost, double unassigned) {
  // Square problem of size n + m: rows = tracks then one dummy per circle (a new track),
  // columns = circles then one dummy per track (not seen); a real pair costs its entry
  // (infinite ones become a large number), leaving either side unassigned costs
  // `unassigned`, dummy with dummy nothing. Hungarian method (Kuhn-Munkres with
  // potentials), O(N^3).
  const int n = static_cast<int>(cost.size());
  const int m = n > 0 ? static_cast<int>(cost[0].size()) : 0;
  std::vector<int> out(n, -1);
  if (n == 0 || m == 0) return out;
  const int N = n + m;
  const double big = 1e6 * (1.0 + unassigned);
  auto c = [&](int i, int j) -> double {  // 0-based
    if (i < n && j < m) return std::isfinite(cost[i][j]) ? cost[i][j] : big;
    if (i >= n && j >= m) return 0.0;
    return unassigned;
  };
  const double inf = std::numeric_limits<double>::infinity();
  std::vector<double> u(N + 1, 0.0), v(N + 1, 0.0);
  std::vector<int> p(N + 1, 0), way(N + 1, 0);
  for (int i = 1; i <= N; ++i) {
    p[0] = i;
    int j0 = 0;
    std::vector<double> minv(N + 1, inf);
    std::vector<char> used(N + 1, 0);
    do {
      used[j0] = 1;
      const int i0 = p[j0];
      double delta = inf;
      int j1 = 0;
      for (int j = 1; j <= N; ++j) {
        if (used[j]) continue;
        const double cur = c(i0 - 1, j - 1) - u[i0] - v[j];
        if (cur < minv[j]) {
          minv[j] = cur;
          way[j] = j0;
        }
        if (minv[j] < delta) {
          delta = minv[j];
          j1 = j;
        }
      }
      for (int j = 0; j <= N; ++j) {
        if (used[j]) {
          u[p[j]] += delta;
          v[j] -= delta;
        } else {
          minv[j] -= delta;
        }
      }
      j0 = j1;
    } while (p[j0] != 0);
    do {
      const int j1 = way[j0];
      p[j0] = p[j1];
      j0 = j1;
    } while (j0);
  }
  for (int j = 1; j <= m; ++j) {
    const int i = p[j] - 1;
    if (i >= 0 && i < n && std::isfinite(cost[i][j - 1])) out[i] = j - 1;
  }
  return out;
}

int lineFitTrack(std::vector<std::pair<double, Eigen::Vector2d>>* hist, double tol,
                 Eigen::Vector2d* p, Eigen::Vector2d* v, int min_points) {
  auto& h = *hist;
  if (h.empty()) return 0;
  std::size_t first = 0;
  const std::size_t n_min = static_cast<std::size_t>(std::max(3, min_points));
  for (;;) {
    const std::size_t n = h.size() - first;
    // A young track (nothing cut yet) fits all its centres: a new mover has its velocity
    // when it is first published. After a cut, at least 3 centres, and a window shorter
    // than min_points must fit within half the tolerance (noise level): a centre that
    // jumped once (a touching cylinder split differently) straddled by a short window
    // fits within the tolerance and made static cylinders "movers" (campaign u_trap
    // lines), while the 3 centres after a real reversal lie on a line.
    const std::size_t need = first == 0 ? 2 : 3;
    if (n < need) {
      // Fewer than min_points centres on one line (just after a manoeuvre, or a centre
      // that jumped: a touching cylinder split differently): the latest centre, the
      // velocity held. A 2- or 3-point velocity of a jumping centre made static cylinders
      // "movers" (campaign u_trap lines).
      *p = h.back().second;
      if (h.size() == 1) v->setZero();
      break;
    }
    const double t_ref = h.back().first;
    double st = 0, stt = 0;
    Eigen::Vector2d sp = Eigen::Vector2d::Zero(), stp = Eigen::Vector2d::Zero();
    for (std::size_t i = first; i < h.size(); ++i) {
      const double t = h[i].first - t_ref;
      st += t;
      stt += t * t;
      sp += h[i].second;
      stp += t * h[i].second;
    }
    const double dn = static_cast<double>(n), den = dn * stt - st * st;
    if (!(den > 1e-12)) {  // same time stamps: no velocity
      *p = h.back().second;
      v->setZero();
      break;
    }
    const Eigen::Vector2d b = (dn * stp - st * sp) / den, a = (sp - b * st) / dn;
    double worst = 0;
    for (std::size_t i = first; i < h.size(); ++i)
      worst = std::max(worst, (a + b * (h[i].first - t_ref) - h[i].second).norm());
    const double tol_n = n < n_min ? 0.5 * tol : tol;
    if (worst > tol_n) {  // a manoeuvre inside the window: keep the newer points
      ++first;
      continue;
    }
    *p = a;
    *v = b;
    break;
  }
  h.erase(h.begin(), h.begin() + static_cast<std::ptrdiff_t>(first));
  return static_cast<int>(h.size());
}

std::vector<ScanPoint> scanPoints(const ScanIn& scan, const Pose2& pose) {
  std::vector<ScanPoint> pts;
  const std::size_t n = std::min(scan.angles.size(), scan.ranges.size());
  pts.reserve(n);
  const Eigen::Vector2d o(pose.x, pose.y);
  for (std::size_t i = 0; i < n; ++i) {
    const double r = scan.ranges[i];
    if (!(r >= 0.0) || !std::isfinite(r)) continue;
    if (scan.max_range > 0 && r >= scan.max_range) continue;
    const double a = pose.theta + scan.angles[i];
    const double d = scan.origin_radius + r;
    pts.push_back({o + d * Eigen::Vector2d(std::cos(a), std::sin(a)), static_cast<int>(i), d});
  }
  return pts;
}

std::vector<std::vector<int>> clusterPoints(const std::vector<ScanPoint>& pts, const ScanIn& scan,
                                            const OmniConfig& cfg) {
  std::vector<std::vector<int>> cl;
  if (pts.empty()) return cl;
  const double step = beamStep(scan);
  auto neighbours = [&](const ScanPoint& a, const ScanPoint& b) {
    const double dth = std::abs(wrapAngle(scan.angles[b.beam] - scan.angles[a.beam]));
    if (dth > 2.5 * step) return false;  // at most one missing beam in between
    // Adaptive breakpoint detector (Borges & Aldon): the largest spacing of returns from
    // one surface seen at an incidence of at least lambda.
    const double lam = cfg.break_incidence_deg * kPi / 180.0;
    const double d = std::max(dth, 1e-6);
    const double brk = std::max(cfg.break_min, std::min(a.range, b.range) * std::sin(d) /
                                                       std::max(1e-3, std::sin(lam - d)) +
                                                   3.0 * cfg.range_sigma);
    return (a.p - b.p).norm() <= brk;
  };
  cl.push_back({0});
  for (std::size_t i = 1; i < pts.size(); ++i) {
    if (neighbours(pts[i - 1], pts[i]))
      cl.back().push_back(static_cast<int>(i));
    else
      cl.push_back({static_cast<int>(i)});
  }
  // The 360 deg seam: the last cluster continues into the first.
  if (cl.size() > 1 && neighbours(pts.back(), pts.front())) {
    auto last = cl.back();
    cl.pop_back();
    last.insert(last.end(), cl.front().begin(), cl.front().end());
    cl.front() = last;
  }
  return cl;
}

bool fitCircle(const std::vector<Eigen::Vector2d>& pts, Eigen::Vector2d* c, double* r,
               double* rms) {
  const std::size_t n = pts.size();
  if (n < 3) return false;
  Eigen::Vector2d m = Eigen::Vector2d::Zero();
  for (const auto& p : pts) m += p;
  m /= static_cast<double>(n);
  // Kasa: x^2 + y^2 + D x + E y + F = 0 in coordinates centred on the mean.
  Eigen::MatrixXd A(n, 3);
  Eigen::VectorXd b(n);
  for (std::size_t i = 0; i < n; ++i) {
    const Eigen::Vector2d q = pts[i] - m;
    A(i, 0) = q.x();
    A(i, 1) = q.y();
    A(i, 2) = 1.0;
    b(i) = -q.squaredNorm();
  }
  const Eigen::Matrix3d AtA = A.transpose() * A;
  Eigen::FullPivLU<Eigen::Matrix3d> lu(AtA);
  if (lu.rank() < 3) return false;
  const Eigen::Vector3d s = lu.solve(A.transpose() * b);
  const Eigen::Vector2d cc(-s(0) / 2, -s(1) / 2);
  const double r2 = cc.squaredNorm() - s(2);
  if (!(r2 > 0) || !std::isfinite(r2)) return false;
  *c = cc + m;
  *r = std::sqrt(r2);
  if (rms) {
    double e = 0;
    for (const auto& p : pts) {
      const double d = (p - *c).norm() - *r;
      e += d * d;
    }
    *rms = std::sqrt(e / static_cast<double>(n));
  }
  return true;
}

std::vector<Circle> detectCircles(const ScanIn& scan, const Pose2& pose, const OmniConfig& cfg) {
  auto pts = scanPoints(scan, pose);
  if (cfg.use_field) {  // the field walls are not obstacles
    const double m = cfg.field_margin;
    pts.erase(std::remove_if(pts.begin(), pts.end(),
                             [&](const ScanPoint& q) {
                               return q.p.x() < cfg.field_x_min + m ||
                                      q.p.x() > cfg.field_x_max - m ||
                                      q.p.y() < cfg.field_y_min + m ||
                                      q.p.y() > cfg.field_y_max - m;
                             }),
              pts.end());
  }
  std::vector<Circle> out;
  Detector d{pts, pose, cfg, &out};
  for (const auto& c : clusterPoints(pts, scan, cfg)) d.process(c);
  return out;
}

std::vector<Track> OmniTracker::update(double t, const ScanIn& scan, const Pose2& pose) {
  const double dt = has_t_ && t > last_t_ ? t - last_t_ : 0.0;
  last_t_ = t;
  has_t_ = true;
  for (auto& tr : tracks_)  // predict (tracks slower than the dead band are static)
    if (tr.v.norm() >= cfg_.v_deadband) tr.p += tr.v * dt;
  const auto circles = detectCircles(scan, pose, cfg_);
  // Association of the predicted tracks with the circles inside the gate: the assignment
  // of least total distance (assoc_global), or greedy nearest neighbour (the first version).
  struct Pair {
    double d;
    std::size_t t, c;
  };
  std::vector<Pair> pairs;
  for (std::size_t i = 0; i < tracks_.size(); ++i)
    for (std::size_t j = 0; j < circles.size(); ++j) {
      const double d = (tracks_[i].p - circles[j].c).norm();
      if (d < cfg_.gate) pairs.push_back({d, i, j});
    }
  if (cfg_.assoc_global && !pairs.empty()) {
    std::vector<std::vector<double>> cost(
        tracks_.size(),
        std::vector<double>(circles.size(), std::numeric_limits<double>::infinity()));
    for (const auto& pr : pairs) cost[pr.t][pr.c] = pr.d;
    const auto a = assignMinCost(cost, cfg_.gate);
    pairs.clear();
    for (std::size_t i = 0; i < a.size(); ++i)
      if (a[i] >= 0) pairs.push_back({cost[i][a[i]], i, static_cast<std::size_t>(a[i])});
  }
  std::sort(pairs.begin(), pairs.end(), [](const Pair& a, const Pair& b) { return a.d < b.d; });
  std::vector<bool> t_used(tracks_.size(), false), c_used(circles.size(), false);
  for (const auto& pr : pairs) {
    if (t_used[pr.t] || c_used[pr.c]) continue;
    t_used[pr.t] = c_used[pr.c] = true;
    Track& tr = tracks_[pr.t];
    const Circle& z = circles[pr.c];
    if (cfg_.v_window >= 2) {
      // Line fit over the last v_window centres, cut back at a manoeuvre.
      tr.hist.push_back({t, z.c});
      if (static_cast<int>(tr.hist.size()) > cfg_.v_window) tr.hist.erase(tr.hist.begin());
      lineFitTrack(&tr.hist, cfg_.v_fit_tol, &tr.p, &tr.v,
                   std::min(cfg_.v_min_points, cfg_.v_window));
      // Static test over the last v_static_s (a reversing mover's centres spread over
      // its way there and back; a static one's stay within the jitter).
      tr.span.push_back({t, z.c});
      while (tr.span.size() > 1 && tr.span.front().first < t - cfg_.v_static_s - 1e-9)
        tr.span.erase(tr.span.begin());
      if (cfg_.v_static_s > 0 &&
          tr.span.back().first - tr.span.front().first >= 0.9 * cfg_.v_static_s) {
        double extent = 0;
        for (const auto& q : tr.span) extent = std::max(extent, (q.second - z.c).norm());
        if (extent < cfg_.v_static_extent) tr.v.setZero();
      }
    } else {
      const Eigen::Vector2d res = z.c - tr.p;
      tr.p += cfg_.alpha * res;  // alpha-beta filter
      if (dt > 0) tr.v += (cfg_.beta / dt) * res;
    }
    if (tr.v.norm() > cfg_.v_max) tr.v *= cfg_.v_max / tr.v.norm();
    if (!z.known_radius || tr.hits == 0) tr.r += cfg_.radius_gain * (z.r - tr.r);
    ++tr.hits;
    tr.missed = tr.missed_occluded = 0;
    tr.t_seen = t;
  }
  // Unmatched tracks: hidden (the beam toward them is shorter) or seen through.
  const double step = beamStep(scan);
  std::vector<Track> kept;
  for (std::size_t i = 0; i < tracks_.size(); ++i) {
    Track tr = tracks_[i];
    if (!t_used[i]) {
      const Eigen::Vector2d d = tr.p - Eigen::Vector2d(pose.x, pose.y);
      const double bearing = wrapAngle(std::atan2(d.y(), d.x()) - pose.theta);
      const double near = d.norm() - tr.r;  // where its surface should be
      int beam = -1;
      double best = 1e9;
      for (std::size_t k = 0; k < scan.angles.size(); ++k) {
        const double e = std::abs(wrapAngle(scan.angles[k] - bearing));
        if (e < best) {
          best = e;
          beam = static_cast<int>(k);
        }
      }
      bool seen_through = false;
      if (beam >= 0 && best <= step && near > scan.origin_radius) {
        const double rr = scan.ranges[beam];
        const bool in_range =
            scan.max_range <= 0 || near < scan.max_range + scan.origin_radius - 0.1;
        if (rr < 0)
          seen_through = in_range;
        else
          seen_through = scan.origin_radius + rr > near + 0.15;
      }
      if (seen_through)
        ++tr.missed;
      else
        ++tr.missed_occluded;
      // Unobserved: do not extrapolate far; a hidden one keeps its velocity a while.
      if (seen_through || tr.missed > 0 || t - tr.t_seen > cfg_.hidden_hold_s + 1e-9)
        tr.v *= cfg_.miss_v_decay;
      if (tr.missed > cfg_.max_missed_visible || tr.missed_occluded > cfg_.max_missed_occluded)
        continue;
    }
    kept.push_back(tr);
  }
  tracks_ = std::move(kept);
  for (std::size_t j = 0; j < circles.size(); ++j) {
    if (c_used[j]) continue;
    Track tr;
    tr.id = next_id_++;
    tr.p = circles[j].c;
    tr.r = circles[j].r;
    tr.hits = 1;
    tr.t_seen = t;
    tr.hist.push_back({t, tr.p});
    tracks_.push_back(tr);
  }
  std::vector<Track> out;
  for (const auto& tr : tracks_) {
    if (tr.hits < cfg_.confirm_hits) continue;
    Track o = tr;
    if (o.v.norm() < cfg_.v_deadband) o.v.setZero();
    out.push_back(o);
  }
  return out;
}

}  // namespace ms::range_fusion
