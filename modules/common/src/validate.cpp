#include "ms/validate.h"

#include <cmath>

namespace ms {
namespace {

bool fin(double v, const char* field, std::string* why) {
  if (std::isfinite(v)) return true;
  if (why) *why = std::string("non-finite field '") + field + "'";
  return false;
}

template <class V>
bool finArray(const V& v, const char* field, std::string* why) {
  for (std::size_t i = 0; i < v.size(); ++i) {
    if (!std::isfinite(v[i])) {
      if (why) *why = std::string("non-finite ") + field + "[" + std::to_string(i) + "]";
      return false;
    }
  }
  return true;
}

bool fail(const std::string& what, std::string* why) {
  if (why) *why = what;
  return false;
}

bool sized(int32_t n, std::size_t actual, const char* field, std::string* why) {
  if (n >= 0 && static_cast<std::size_t>(n) == actual) return true;
  return fail(std::string("array size mismatch for '") + field + "'", why);
}

bool time(int64_t utime, std::string* why) {
  return utime >= 0 ? true : fail("negative utime", why);
}

}  // namespace

#define MS_FIN(f) \
  if (!fin(m.f, #f, why)) return false

bool validate(const motionstack::robot_state_t& m, std::string* why) {
  if (!time(m.utime, why)) return false;
  MS_FIN(x);
  MS_FIN(y);
  MS_FIN(theta);
  MS_FIN(vx);
  MS_FIN(vy);
  MS_FIN(omega);
  MS_FIN(pan);
  MS_FIN(pan_rate);
  return true;
}

bool validate(const motionstack::actuation_t& m, std::string* why) {
  if (!time(m.utime, why)) return false;
  MS_FIN(vx);
  MS_FIN(vy);
  MS_FIN(omega);
  MS_FIN(pan_rate);
  return true;
}

bool validate(const motionstack::controller_cmd_t& m, std::string* why) {
  if (!time(m.utime, why)) return false;
  MS_FIN(vx);
  MS_FIN(vy);
  MS_FIN(omega);
  MS_FIN(pan_rate);
  if (m.status < motionstack::controller_cmd_t::IDLE ||
      m.status > motionstack::controller_cmd_t::FAILED)
    return fail("status out of range", why);
  if (!sized(m.n_diag, m.diag_names.size(), "diag_names", why)) return false;
  if (!sized(m.n_diag, m.diag_values.size(), "diag_values", why)) return false;
  // Diagnostics may legitimately be NaN ("undefined now"); they never drive control.
  return true;
}

bool knownTask(const std::string& name) {
  static const char* const kTasks[] = {"stabilize",    "track", "intercept", "dribble", "navigate",
                                       "visual_servo", "stop",  "reset",     "estop"};
  for (const char* t : kTasks)
    if (name == t) return true;
  return false;
}

bool validate(const motionstack::task_t& m, std::string* why) {
  if (!time(m.utime, why)) return false;
  if (m.task.empty()) return fail("empty task name", why);
  // An unknown task must change nothing anywhere (a controller would otherwise go idle on
  // it while the arbiter keeps the old task): every node's guard refuses it.
  if (!knownTask(m.task)) return fail("unknown task '" + m.task + "'", why);
  if (m.has_goal) {
    MS_FIN(goal_x);
    MS_FIN(goal_y);
    MS_FIN(goal_theta);
  }
  if (!sized(m.n_params, m.param_names.size(), "param_names", why)) return false;
  if (!sized(m.n_params, m.param_values.size(), "param_values", why)) return false;
  return finArray(m.param_values, "param_values", why);
}

bool validate(const motionstack::ball_detection_t& m, std::string* why) {
  if (!time(m.utime, why)) return false;
  if (m.detected) {
    MS_FIN(x);
    MS_FIN(y);
    MS_FIN(sigma);
    if (m.sigma < 0) return fail("negative sigma", why);
  }
  return true;
}

bool validate(const motionstack::ball_state_t& m, std::string* why) {
  if (!time(m.utime, why)) return false;
  if (m.valid) {
    MS_FIN(x);
    MS_FIN(y);
    MS_FIN(vx);
    MS_FIN(vy);
    MS_FIN(ax);
    MS_FIN(ay);
    for (int i = 0; i < 36; ++i)
      if (!std::isfinite(m.cov[i])) return fail("non-finite cov", why);
  }
  return true;
}

bool validate(const motionstack::range_scan_t& m, std::string* why) {
  if (!time(m.utime, why)) return false;
  if (!sized(m.n, m.angles.size(), "angles", why)) return false;
  if (!sized(m.n, m.ranges.size(), "ranges", why)) return false;
  MS_FIN(cone_half_angle);
  MS_FIN(min_range);
  MS_FIN(max_range);
  if (!finArray(m.angles, "angles", why)) return false;
  return finArray(m.ranges, "ranges", why);
}

bool validate(const motionstack::obstacle_list_t& m, std::string* why) {
  if (!time(m.utime, why)) return false;
  if (!sized(m.n, m.obstacles.size(), "obstacles", why)) return false;
  for (const auto& o : m.obstacles) {
    if (!std::isfinite(o.x) || !std::isfinite(o.y) || !std::isfinite(o.r) || !std::isfinite(o.vx) ||
        !std::isfinite(o.vy) || o.r < 0)
      return fail("bad obstacle " + std::to_string(o.id), why);
  }
  return true;
}

bool validate(const motionstack::closest_obstacle_t& m, std::string* why) {
  if (!time(m.utime, why)) return false;
  if (m.valid) {
    MS_FIN(d_ob);
    MS_FIN(alpha);
    MS_FIN(R);
    MS_FIN(x);
    MS_FIN(y);
    if (m.R <= 0) return fail("non-positive curvature radius R", why);
  }
  return true;
}

bool validate(const motionstack::image_t& m, std::string* why) {
  if (!time(m.utime, why)) return false;
  MS_FIN(fx);
  MS_FIN(fy);
  MS_FIN(cx);
  MS_FIN(cy);
  if (m.width <= 0 || m.height <= 0 || m.width > 16384 || m.height > 16384)
    return fail("bad image size", why);
  int bpp = 0;
  switch (m.pixel_format) {
    case motionstack::image_t::RGB8:
      bpp = 3;
      break;
    case motionstack::image_t::GRAY8:
      bpp = 1;
      break;
    case motionstack::image_t::DEPTH16_MM:
      bpp = 2;
      break;
    default:
      return fail("unknown pixel_format", why);
  }
  if (m.stride < m.width * bpp) return fail("stride smaller than width*bpp", why);
  if (!sized(m.size, m.data.size(), "data", why)) return false;
  if (static_cast<long>(m.size) != static_cast<long>(m.stride) * m.height)
    return fail("data size != stride*height", why);
  if (m.fx <= 0 || m.fy <= 0) return fail("non-positive focal length", why);
  return true;
}

bool validate(const motionstack::image_features_t& m, std::string* why) {
  if (!time(m.utime, why)) return false;
  const std::size_t n = m.n_points;
  if (m.n_points < 0 || m.x.size() != n || m.y.size() != n || m.u.size() != n || m.v.size() != n ||
      m.Z.size() != n || m.visible.size() != n)
    return fail("array size mismatch for points", why);
  for (std::size_t i = 0; i < n; ++i) {
    if (!m.visible[i]) continue;  // hidden points carry no meaningful values
    if (!std::isfinite(m.x[i]) || !std::isfinite(m.y[i]) || !std::isfinite(m.u[i]) ||
        !std::isfinite(m.v[i]) || !std::isfinite(m.Z[i]))
      return fail("non-finite point " + std::to_string(i), why);
    if (m.Z[i] <= 0) return fail("non-positive depth Z of point " + std::to_string(i), why);
  }
  if (!sized(m.n_occluders, m.occluders.size(), "occluders", why)) return false;
  for (const auto& o : m.occluders)
    if (!std::isfinite(o.u_left) || !std::isfinite(o.u_right) || !std::isfinite(o.v_top) ||
        !std::isfinite(o.v_bottom) || !std::isfinite(o.depth))
      return fail("non-finite occluder", why);
  if (m.occluder_present) {
    MS_FIN(D_occ);
    MS_FIN(D_bord);
  }
  return true;
}

bool validate(const motionstack::arbiter_status_t& m, std::string* why) {
  if (!time(m.utime, why)) return false;
  MS_FIN(mu_occ);
  MS_FIN(mu_coll);
  MS_FIN(mu_o2a);
  return true;
}

bool validate(const motionstack::sim_status_t& m, std::string* why) {
  if (!time(m.utime, why)) return false;
  MS_FIN(sim_time);
  if (!sized(m.n_bodies, m.bodies.size(), "bodies", why)) return false;
  if (!sized(m.n_contacts, m.contacts.size(), "contacts", why)) return false;
  if (!sized(m.n_front, m.front.size(), "front", why)) return false;
  for (const auto& f : m.front)
    if (!std::isfinite(f.depth) || f.steps < 0 || f.n_steps < 0 || f.steps > f.n_steps)
      return fail("bad front contact of '" + f.robot + "'", why);
  for (const auto& b : m.bodies)
    if (!std::isfinite(b.x) || !std::isfinite(b.y) || !std::isfinite(b.z) ||
        !std::isfinite(b.theta) || !std::isfinite(b.vx) || !std::isfinite(b.vy) ||
        !std::isfinite(b.omega) || !std::isfinite(b.pan) || !std::isfinite(b.radius))
      return fail("non-finite body '" + b.name + "'", why);
  return true;
}

bool validate(const motionstack::procman_status_t& m, std::string* why) {
  if (!sized(m.n, m.procs.size(), "procs", why)) return false;
  for (const auto& p : m.procs)
    if (!std::isfinite(p.cpu)) return fail("non-finite cpu of '" + p.name + "'", why);
  return true;
}

bool validate(const motionstack::ping_t& m, std::string* why) {
  return sized(m.size, m.payload.size(), "payload", why);
}

bool validate(const motionstack::node_status_t&, std::string*) {
  return true;
}

#undef MS_FIN

double taskParam(const motionstack::task_t& t, const std::string& name, double def) {
  for (std::size_t i = 0; i < t.param_names.size() && i < t.param_values.size(); ++i)
    if (t.param_names[i] == name) return t.param_values[i];
  return def;
}

double cmdDiag(const motionstack::controller_cmd_t& c, const std::string& name, double def) {
  for (std::size_t i = 0; i < c.diag_names.size() && i < c.diag_values.size(); ++i)
    if (c.diag_names[i] == name) return c.diag_values[i];
  return def;
}

void setCmdDiag(motionstack::controller_cmd_t* c, const std::string& name, double value) {
  for (std::size_t i = 0; i < c->diag_names.size(); ++i)
    if (c->diag_names[i] == name) {
      c->diag_values[i] = value;
      return;
    }
  c->diag_names.push_back(name);
  c->diag_values.push_back(value);
  c->n_diag = static_cast<int32_t>(c->diag_names.size());
}

}  // namespace ms
