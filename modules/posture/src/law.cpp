// Seed 000 Section II (eqs. 2-3) in discrete time; see ms/posture/law.h.
#include "ms/posture/law.h"

#include <algorithm>
#include <cmath>

#include "ms/geometry.h"

namespace ms::posture {

double stabGain(double pole_rad_s, double T) {
  return (1.0 - std::exp(-pole_rad_s * T)) / T;
}

TrackGains trackGains(double lambda1, double lambda2, double T) {
  TrackGains g;
  g.z1 = std::exp(-lambda1 * T);
  g.z2 = std::exp(-lambda2 * T);
  g.k1 = (1.0 - g.z1) * (1.0 - g.z2) / (T * T);
  g.k2 = (1.0 - g.z1 * g.z2) / T;
  return g;
}

Eigen::Vector2d trackStep(const Eigen::Vector2d& e, const Eigen::Vector2d& d,
                          const Eigen::Vector2d& rd, const TrackGains& g, double T) {
  // a_k = -k1 e_k - k2 d_k (eq. 3, discrete), u_k = rd_k + d_k + T a_k.
  const Eigen::Vector2d a = -g.k1 * e - g.k2 * d;
  return rd + d + T * a;
}

double trackStep1(double e, double d, double rd, const TrackGains& g, double T) {
  const double a = -g.k1 * e - g.k2 * d;
  return rd + d + T * a;
}

Eigen::Vector2d toBody(const Eigen::Vector2d& v_world, double theta, double omega, double T) {
  return rot2(theta + 0.5 * omega * T).transpose() * v_world;
}

std::array<double, 3> wheelSpeeds(const WheelGeometry& g, double vx, double vy, double omega) {
  std::array<double, 3> w{};
  for (int i = 0; i < 3; ++i) {
    const double d = g.angles_deg[i] * kPi / 180.0;
    w[i] = (-std::sin(d) * vx + std::cos(d) * vy + g.wheel_base * omega) / g.wheel_radius;
  }
  return w;
}

double scaleToWheelLimits(const WheelGeometry& g, double* vx, double* vy, double* omega) {
  const auto w = wheelSpeeds(g, *vx, *vy, *omega);
  double m = 0.0;
  for (double wi : w) m = std::max(m, std::abs(wi));
  if (!(g.wheel_speed_max > 0.0) || m <= g.wheel_speed_max) return 1.0;
  const double f = g.wheel_speed_max / m;
  *vx *= f;
  *vy *= f;
  *omega *= f;
  return f;
}

RefSample Trajectory::at(double t) const {
  RefSample s;
  switch (type) {
    case Type::Circle: {
      const double w = dir * 2.0 * kPi / period;
      const double ph = phase + w * t;
      const double c = std::cos(ph), sn = std::sin(ph);
      s.p = centre + radius * Eigen::Vector2d(c, sn);
      s.v = radius * w * Eigen::Vector2d(-sn, c);
      s.a = -radius * w * w * Eigen::Vector2d(c, sn);
      break;
    }
    case Type::Lemniscate: {  // lemniscate of Gerono: x = R sin(ph), y = R sin(ph) cos(ph)
      const double w = dir * 2.0 * kPi / period;
      const double ph = phase + w * t;
      s.p = centre + radius * Eigen::Vector2d(std::sin(ph), 0.5 * std::sin(2 * ph));
      s.v = radius * w * Eigen::Vector2d(std::cos(ph), std::cos(2 * ph));
      s.a = -radius * w * w * Eigen::Vector2d(std::sin(ph), 2.0 * std::sin(2 * ph));
      break;
    }
    case Type::Waypoints: {
      if (waypoints.empty()) break;
      if (t <= waypoints.front().t) {
        s.p = waypoints.front().p;
        break;
      }
      if (t >= waypoints.back().t) {
        s.p = waypoints.back().p;
        break;
      }
      std::size_t i = 0;
      while (i + 1 < waypoints.size() && waypoints[i + 1].t < t) ++i;
      const Waypoint& a = waypoints[i];
      const Waypoint& b = waypoints[i + 1];
      const double D = b.t - a.t;
      const double x = (t - a.t) / D;
      // Minimum-jerk profile: at rest at every waypoint.
      const double sx = x * x * x * (10 - 15 * x + 6 * x * x);
      const double dsx = 30 * x * x * (1 - x) * (1 - x) / D;
      const double ddsx = 60 * x * (1 - x) * (1 - 2 * x) / (D * D);
      const Eigen::Vector2d dp = b.p - a.p;
      s.p = a.p + sx * dp;
      s.v = dsx * dp;
      s.a = ddsx * dp;
      break;
    }
  }
  return s;
}

std::string Trajectory::check() const {
  if (!std::isfinite(centre.x()) || !std::isfinite(centre.y())) return "non-finite centre";
  if (type == Type::Waypoints) {
    if (waypoints.empty()) return "no waypoints";
    for (std::size_t i = 0; i < waypoints.size(); ++i) {
      if (!std::isfinite(waypoints[i].t) || !waypoints[i].p.allFinite())
        return "non-finite waypoint " + std::to_string(i);
      if (i > 0 && !(waypoints[i].t > waypoints[i - 1].t))
        return "waypoint times must increase (waypoint " + std::to_string(i) + ")";
    }
    return "";
  }
  if (!(radius > 0.0) || !std::isfinite(radius)) return "radius must be > 0";
  if (!(period > 0.0) || !std::isfinite(period)) return "period must be > 0";
  if (!std::isfinite(phase)) return "non-finite phase";
  return "";
}

}  // namespace ms::posture
