#include "ms/sim/world.h"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <stdexcept>

#include "ms/geometry.h"

#ifdef MS_SIM_HAVE_RENDER
#include "render.h"
#endif

namespace ms::sim {

bool haveRenderer() {
#ifdef MS_SIM_HAVE_RENDER
  return true;
#else
  return false;
#endif
}

namespace {
constexpr double kG = 9.81;

// ODE is initialised once per process and closed at exit.
struct OdeInit {
  OdeInit() { dInitODE2(0); }
  ~OdeInit() { dCloseODE(); }
};
void ensureOde() {
  static OdeInit init;
}

double yawOf(const dReal* q) {
  // q = (w, x, y, z)
  return std::atan2(2.0 * (q[0] * q[3] + q[1] * q[2]), 1.0 - 2.0 * (q[2] * q[2] + q[3] * q[3]));
}

void setYaw(dBodyID b, double yaw) {
  dQuaternion q = {std::cos(yaw / 2), 0, 0, std::sin(yaw / 2)};
  dBodySetQuaternion(b, q);
}

void nearCallback(void* data, dGeomID a, dGeomID b) {
  static_cast<World*>(data)->handlePair(a, b);
}

struct RayHit {
  const World* w;
  int ignore_robot;
  bool hits_ball;
  double best;
  double ox, oy, ux, uy;  // ray origin and direction in the floor plane
};

bool rayIgnores(const World::GeomInfo* gi, int ignore_robot, bool hits_ball) {
  if (!gi) return true;
  switch (gi->kind) {
    case World::GeomInfo::Floor:
    case World::GeomInfo::Wheel:
      return true;
    case World::GeomInfo::Robot:
      return gi->index == ignore_robot;
    case World::GeomInfo::Ball:
      return !hits_ball;
    default:
      return false;
  }
}

void rayCallback(void* data, dGeomID ray, dGeomID g) {
  auto* h = static_cast<RayHit*>(data);
  if (g == ray) std::swap(ray, g);
  auto* gi = static_cast<const World::GeomInfo*>(dGeomGetData(g));
  if (rayIgnores(gi, h->ignore_robot, h->hits_ball)) return;
  // cheap 2-D pre-test: the ray against the circle around the geom's AABB
  dReal aabb[6];
  dGeomGetAABB(g, aabb);
  const double cx = 0.5 * (aabb[0] + aabb[1]), cy = 0.5 * (aabb[2] + aabb[3]);
  const double r = 0.5 * std::hypot(aabb[1] - aabb[0], aabb[3] - aabb[2]);
  const double ox = cx - h->ox, oy = cy - h->oy;
  const double t = ox * h->ux + oy * h->uy;
  if (t < -r || t > h->best + r) return;
  const double perp = ox * h->uy - oy * h->ux;
  if (std::abs(perp) > r) return;
  dContactGeom c[4];
  const int n = dCollide(ray, g, 4, c, sizeof(dContactGeom));
  for (int k = 0; k < n; ++k) h->best = std::min(h->best, static_cast<double>(c[k].depth));
}
}  // namespace

struct World::Robot {
  RobotSpec spec;
  int index = 0;
  dBodyID body = nullptr;
  dGeomID geom = nullptr;
  // unicycle state (diffdrive, cart_pan): exact kinematic integration
  double x = 0, y = 0, theta = 0, pan = 0;
  Command cmd;  // saturated command being applied
  Command sp;   // omni3: ramped body-velocity setpoint
  double pan_rate_applied = 0;
  bool blocked = false;    // unicycles: the last step's translation was refused
  double penetration = 0;  // deepest contact with walls/static obstacles now
  // omni3
  std::array<dBodyID, 3> wheel{};
  std::array<dGeomID, 3> wheel_geom{};
  std::array<dJointID, 3> hinge{};
  std::array<double, 3> wheel_angle{};
  double wheel_speed_max = 0, torque_max = 0;
};

struct World::Obstacle {
  ObstacleSpec spec;
  dBodyID body = nullptr;  // kinematic for moving ones
  dGeomID geom = nullptr;
  double path_len = 0;
  std::vector<double> cum;  // cumulative length at each point
};

World::World(const Scenario& sc, uint32_t noise_seed) : sc_(sc) {
  ensureOde();
  // The physics must not depend on the noise seed ("a different seed changes the noise
  // only"): ODE's own generator gets a fixed seed at the start of every run.
  dRandSetSeed(0);
  step_us_ = 1000000 / sc_.physics_hz;
  world_ = dWorldCreate();
  dWorldSetGravity(world_, 0, 0, -kG);
  dWorldSetERP(world_, 0.2);
  dWorldSetCFM(world_, 1e-6);
  dWorldSetContactSurfaceLayer(world_, 0.0005);
  dWorldSetContactMaxCorrectingVel(world_, 1.0);
  // Static geoms in a quadtree over the scene's extent (walls, obstacles, robots' starts):
  // dSpaceCollide2 of one moving geom or ray against it visits only overlapping blocks,
  // in an order fixed by the insertion order and the positions (reproducible).
  double lo[2] = {-1, -1}, hi[2] = {1, 1};
  auto grow = [&](double x, double y, double r) {
    lo[0] = std::min(lo[0], x - r);
    lo[1] = std::min(lo[1], y - r);
    hi[0] = std::max(hi[0], x + r);
    hi[1] = std::max(hi[1], y + r);
  };
  if (sc_.field.present) {
    grow(sc_.field.x_min, sc_.field.y_min, 1.0);
    grow(sc_.field.x_max, sc_.field.y_max, 1.0);
  }
  for (const auto& o : sc_.obstacles) grow(o.pose[0], o.pose[1], 2.0);
  for (const auto& r : sc_.robots) grow(r.pose[0], r.pose[1], 2.0);
  dVector3 centre = {0.5 * (lo[0] + hi[0]), 0.5 * (lo[1] + hi[1]), 0, 0};
  dVector3 extents = {hi[0] - lo[0], hi[1] - lo[1], 10.0, 0};
  static_space_ = dQuadTreeSpaceCreate(nullptr, centre, extents, 6);
  dSpaceSetCleanup(static_space_, 1);
  contacts_group_ = dJointGroupCreate(0);
  ray_ = dCreateRay(nullptr, 1.0);
  buildStatic();
  for (std::size_t i = 0; i < sc_.robots.size(); ++i) {
    period_us_.push_back(std::llround(sc_.robots[i].control_period_s * 1e6));
    std::seed_seq seq{noise_seed, static_cast<uint32_t>(i), 0x5eedu};
    rng_.emplace_back(seq);
    buildRobot(static_cast<int>(i));
  }
  buildBall();
  placeKinematic();
}

World::~World() {
  for (auto& o : obstacles_)
    if (o->body) dGeomDestroy(o->geom);
  for (auto& r : robots_) {
    dGeomDestroy(r->geom);
    for (auto g : r->wheel_geom)
      if (g) dGeomDestroy(g);
  }
  if (ball_geom_) dGeomDestroy(ball_geom_);
  dGeomDestroy(floor_);
  dGeomDestroy(ray_);
  dJointGroupDestroy(contacts_group_);
  dSpaceDestroy(static_space_);  // destroys the static geoms
  dWorldDestroy(world_);
}

void World::buildStatic() {
  auto info = [&](GeomInfo::Kind k, int idx, const std::string& name) {
    infos_.push_back(std::make_unique<GeomInfo>(GeomInfo{k, idx, name}));
    return infos_.back().get();
  };
  floor_ = dCreatePlane(nullptr, 0, 0, 1, 0);
  dGeomSetData(floor_, info(GeomInfo::Floor, 0, "floor"));
  if (sc_.field.present && sc_.field.walls) {
    const auto& f = sc_.field;
    const double t = f.wall_thickness, h = f.wall_height;
    const double cx = 0.5 * (f.x_min + f.x_max), cy = 0.5 * (f.y_min + f.y_max);
    const double lx = f.x_max - f.x_min + 2 * t, ly = f.y_max - f.y_min + 2 * t;
    walls_ = {{"wall_south", cx, f.y_min - t / 2, lx, t},
              {"wall_north", cx, f.y_max + t / 2, lx, t},
              {"wall_west", f.x_min - t / 2, cy, t, ly},
              {"wall_east", f.x_max + t / 2, cy, t, ly}};
    for (std::size_t k = 0; k < walls_.size(); ++k) {
      dGeomID g = dCreateBox(static_space_, walls_[k].lx, walls_[k].ly, h);
      dGeomSetPosition(g, walls_[k].x, walls_[k].y, h / 2);
      dGeomSetData(g, info(GeomInfo::Wall, static_cast<int>(k), walls_[k].name));
    }
  }
  for (std::size_t k = 0; k < sc_.obstacles.size(); ++k) {
    auto o = std::make_unique<Obstacle>();
    o->spec = sc_.obstacles[k];
    const auto& s = o->spec;
    const bool moving = !s.path.type.empty();
    dSpaceID space = moving ? nullptr : static_space_;
    const double h = s.shape == "cylinder" ? s.size[1] : s.size[2];
    if (s.shape == "cylinder")
      o->geom = dCreateCylinder(space, s.size[0], s.size[1]);
    else
      o->geom = dCreateBox(space, s.size[0], s.size[1], s.size[2]);
    dGeomSetData(o->geom, info(GeomInfo::Obstacle, static_cast<int>(k), s.name));
    if (moving) {
      o->body = dBodyCreate(world_);
      dBodySetKinematic(o->body);
      dGeomSetBody(o->geom, o->body);
      dBodySetPosition(o->body, s.path.points[0].first, s.path.points[0].second, h / 2);
      setYaw(o->body, s.pose[2]);
      o->cum.push_back(0);
      auto pts = s.path.points;
      if (s.path.type == "loop") pts.push_back(pts.front());
      for (std::size_t j = 1; j < pts.size(); ++j)
        o->cum.push_back(o->cum.back() + std::hypot(pts[j].first - pts[j - 1].first,
                                                    pts[j].second - pts[j - 1].second));
      o->path_len = o->cum.back();
      moving_.push_back(o->geom);
    } else {
      dGeomSetPosition(o->geom, s.pose[0], s.pose[1], h / 2);
      dMatrix3 R;
      dRFromAxisAndAngle(R, 0, 0, 1, s.pose[2]);
      dGeomSetRotation(o->geom, R);
    }
    obstacles_.push_back(std::move(o));
  }
}

void World::buildRobot(int i) {
  auto r = std::make_unique<Robot>();
  r->spec = sc_.robots[i];
  r->index = i;
  const RobotSpec& s = r->spec;
  r->x = s.pose[0];
  r->y = s.pose[1];
  r->theta = ms::wrapAngle(s.pose[2]);
  r->pan = std::clamp(s.pan0, s.pan_min, s.pan_max);
  infos_.push_back(std::make_unique<GeomInfo>(GeomInfo{GeomInfo::Robot, i, s.name}));
  GeomInfo* gi = infos_.back().get();
  r->body = dBodyCreate(world_);
  r->geom = dCreateSphere(nullptr, s.radius);
  dGeomSetData(r->geom, gi);
  dGeomSetBody(r->geom, r->body);
  moving_.push_back(r->geom);
  if (s.model != Model::Omni3) {
    dBodySetKinematic(r->body);
    dBodySetPosition(r->body, r->x, r->y, kColliderZ);
    setYaw(r->body, r->theta);
  } else {
    // Chassis at wheel-axle height; its collider sphere is lifted to kColliderZ.
    const double zc = s.wheel_radius;
    const double m_chassis = std::max(1.0, s.mass - 3 * s.wheel_mass);
    dMass m;
    dMassSetCylinderTotal(&m, m_chassis, 3, s.radius, 0.2);
    dBodySetMass(r->body, &m);
    dBodySetPosition(r->body, r->x, r->y, zc);
    setYaw(r->body, r->theta);
    dGeomSetOffsetPosition(r->geom, 0, 0, kColliderZ - zc);
    infos_.push_back(std::make_unique<GeomInfo>(GeomInfo{GeomInfo::Wheel, i, s.name + "_wheel"}));
    GeomInfo* wi = infos_.back().get();
    r->wheel_speed_max = s.wheel_speed_max > 0
                             ? s.wheel_speed_max
                             : (s.v_max + s.wheel_base * s.omega_max) / s.wheel_radius;
    r->torque_max = s.torque_max > 0 ? s.torque_max : s.mass * s.accel_max * s.wheel_radius;
    for (int k = 0; k < 3; ++k) {
      const double al = s.wheel_angles_deg[k] * ms::kPi / 180.0;
      r->wheel_angle[k] = al;
      const double c = std::cos(r->theta + al), sn = std::sin(r->theta + al);
      dBodyID w = dBodyCreate(world_);
      dMass wm;
      dMassSetCylinderTotal(&wm, s.wheel_mass, 3, s.wheel_radius, 0.03);
      // rotate the wheel inertia so its axis is radial
      dMatrix3 R;
      dRFromZAxis(R, c, sn, 0);
      dMassRotate(&wm, R);
      dBodySetMass(w, &wm);
      dBodySetPosition(w, r->x + s.wheel_base * c, r->y + s.wheel_base * sn, zc);
      setYaw(w, r->theta);
      dGeomID g = dCreateSphere(nullptr, s.wheel_radius);
      dGeomSetBody(g, w);
      dGeomSetData(g, wi);
      dJointID h = dJointCreateHinge(world_, nullptr);
      dJointAttach(h, r->body, w);
      dJointSetHingeAnchor(h, r->x + s.wheel_base * c, r->y + s.wheel_base * sn, zc);
      // Radial axis, pointing outward: with the chassis as body 1, a positive hinge rate
      // moves the wheel centre along d = (-sin al, cos al) (CCW tangential direction).
      dJointSetHingeAxis(h, c, sn, 0);
      dJointSetHingeParam(h, dParamFMax, r->torque_max);
      dJointSetHingeParam(h, dParamVel, 0);
      r->wheel[k] = w;
      r->wheel_geom[k] = g;
      r->hinge[k] = h;
      moving_.push_back(g);
    }
  }
  robots_.push_back(std::move(r));
}

void World::buildBall() {
  if (!sc_.ball.present) return;
  const auto& b = sc_.ball;
  ball_body_ = dBodyCreate(world_);
  dMass m;
  dMassSetSphereTotal(&m, b.mass, b.radius);
  dBodySetMass(ball_body_, &m);
  dBodySetPosition(ball_body_, b.position[0], b.position[1], b.radius);
  dBodySetLinearVel(ball_body_, b.velocity[0], b.velocity[1], 0);
  // rolling without slip: v = w x (r z)
  dBodySetAngularVel(ball_body_, -b.velocity[1] / b.radius, b.velocity[0] / b.radius, 0);
  ball_geom_ = dCreateSphere(nullptr, b.radius);
  dGeomSetBody(ball_geom_, ball_body_);
  infos_.push_back(std::make_unique<GeomInfo>(GeomInfo{GeomInfo::Ball, 0, "ball"}));
  dGeomSetData(ball_geom_, infos_.back().get());
  moving_.push_back(ball_geom_);
}

// ---------------------------------------------------------------------------------------
// Commands

World::CmdResult World::setCommand(int i, const Command& in, bool estop) {
  Robot& r = *robots_.at(i);
  const RobotSpec& s = r.spec;
  if (!ms::allFinite({in.vx, in.vy, in.omega, in.pan_rate})) {
    r.cmd = Command{};
    return CmdResult::Rejected;
  }
  Command c = estop ? Command{} : in;
  bool sat = false;
  auto clampv = [&](double v, double lo, double hi) {
    const double o = std::clamp(v, lo, hi);
    if (o != v) sat = true;
    return o;
  };
  if (s.model == Model::Omni3) {
    const double n = std::hypot(c.vx, c.vy);
    if (n > s.v_max) {
      c.vx *= s.v_max / n;
      c.vy *= s.v_max / n;
      sat = true;
    }
    c.omega = clampv(c.omega, -s.omega_max, s.omega_max);
    double worst = 0;
    for (int k = 0; k < 3; ++k) {
      const double al = r.wheel_angle[k];
      const double w =
          (-std::sin(al) * c.vx + std::cos(al) * c.vy + s.wheel_base * c.omega) / s.wheel_radius;
      worst = std::max(worst, std::abs(w));
    }
    if (worst > r.wheel_speed_max) {
      const double f = r.wheel_speed_max / worst;
      c.vx *= f;
      c.vy *= f;
      c.omega *= f;
      sat = true;
    }
    if (c.pan_rate != 0) sat = true;
    c.pan_rate = 0;
  } else {
    if (c.vy != 0) sat = true;
    c.vy = 0;
    c.vx = clampv(c.vx, s.v_min, s.v_max);
    double wmax = s.omega_max;
    if (s.model == Model::DiffDrive) wmax = std::min(wmax, std::abs(c.vx) / s.r_min);
    c.omega = clampv(c.omega, -wmax, wmax);
    if (s.model == Model::CartPan) {
      c.pan_rate = clampv(c.pan_rate, -s.pan_rate_max, s.pan_rate_max);
    } else {
      if (c.pan_rate != 0) sat = true;
      c.pan_rate = 0;
    }
  }
  r.cmd = c;
  return sat ? CmdResult::Saturated : CmdResult::Ok;
}

const Command& World::appliedCommand(int i) const {
  return robots_.at(i)->cmd;
}

// ---------------------------------------------------------------------------------------
// Stepping

void World::pathPose(const Obstacle& o, double t, double* x, double* y, double* vx,
                     double* vy) const {
  const auto& p = o.spec.path;
  auto pts = p.points;
  if (p.type == "loop") pts.push_back(pts.front());
  double s = std::max(0.0, t - p.start_s) * p.speed;
  bool moving = t >= p.start_s;
  if (p.type == "loop") {
    s = std::fmod(s, o.path_len);
  } else if (s >= o.path_len) {
    s = o.path_len;
    moving = false;
  }
  std::size_t j = 1;
  while (j + 1 < pts.size() && o.cum[j] < s) ++j;
  const double seg = o.cum[j] - o.cum[j - 1];
  const double u = seg > 0 ? (s - o.cum[j - 1]) / seg : 0.0;
  const double dx = pts[j].first - pts[j - 1].first, dy = pts[j].second - pts[j - 1].second;
  *x = pts[j - 1].first + u * dx;
  *y = pts[j - 1].second + u * dy;
  const double v = moving && seg > 0 ? p.speed / seg : 0.0;
  *vx = dx * v;
  *vy = dy * v;
}

void World::placeKinematic() {
  const double t = t_us_ * 1e-6;
  for (auto& o : obstacles_) {
    if (!o->body) continue;
    double x, y, vx, vy;
    pathPose(*o, t, &x, &y, &vx, &vy);
    const double h = o->spec.shape == "cylinder" ? o->spec.size[1] : o->spec.size[2];
    dBodySetPosition(o->body, x, y, h / 2);
    dBodySetLinearVel(o->body, vx, vy, 0);
    dBodySetAngularVel(o->body, 0, 0, 0);
  }
  for (auto& rp : robots_) {
    Robot& r = *rp;
    if (r.spec.model == Model::Omni3) continue;
    dBodySetPosition(r.body, r.x, r.y, kColliderZ);
    setYaw(r.body, r.theta);
    const double v = r.blocked ? 0.0 : r.cmd.vx;
    dBodySetLinearVel(r.body, v * std::cos(r.theta), v * std::sin(r.theta), 0);
    dBodySetAngularVel(r.body, 0, 0, r.cmd.omega);
  }
}

void World::integrateKinematic(double dt) {
  for (auto& rp : robots_) {
    Robot& r = *rp;
    if (r.spec.model == Model::Omni3) continue;
    // Exact unicycle integration over dt at constant (v, w).
    const double v = r.cmd.vx, w = r.cmd.omega;
    const double x0 = r.x, y0 = r.y;
    if (std::abs(w) > 1e-12) {
      const double th1 = r.theta + w * dt;
      r.x += v / w * (std::sin(th1) - std::sin(r.theta));
      r.y -= v / w * (std::cos(th1) - std::cos(r.theta));
      r.theta = ms::wrapAngle(th1);
    } else {
      r.x += v * dt * std::cos(r.theta);
      r.y += v * dt * std::sin(r.theta);
    }
    // A kinematic robot cannot drive into walls or static obstacles: a step that would
    // press deeper into one keeps the heading but not the translation (the contact is
    // still reported on SIM_STATUS as a collision).
    dGeomSetPosition(r.geom, r.x, r.y, kColliderZ);
    const double depth = staticPenetration(r.geom);
    // (up to 1 mm of penetration is allowed, so that the touching robot keeps producing
    // the contact that reports the collision)
    r.blocked = depth > 0.001 && depth > r.penetration + 1e-12;
    if (r.blocked) {
      r.x = x0;
      r.y = y0;
      dGeomSetPosition(r.geom, r.x, r.y, kColliderZ);
    } else {
      r.penetration = depth;
    }
    if (r.spec.model == Model::CartPan) {
      const double p1 = std::clamp(r.pan + r.cmd.pan_rate * dt, r.spec.pan_min, r.spec.pan_max);
      r.pan_rate_applied = (p1 - r.pan) / dt;
      r.pan = p1;
    }
  }
}

namespace {
struct DepthQuery {
  double depth = 0;
};
void depthCallback(void* data, dGeomID a, dGeomID b) {
  auto* gb = static_cast<const World::GeomInfo*>(dGeomGetData(b));
  auto* ga = static_cast<const World::GeomInfo*>(dGeomGetData(a));
  const World::GeomInfo* other = ga && ga->kind != World::GeomInfo::Robot ? ga : gb;
  if (!other || (other->kind != World::GeomInfo::Wall && other->kind != World::GeomInfo::Obstacle))
    return;
  dContactGeom c[4];
  const int n = dCollide(a, b, 4, c, sizeof(dContactGeom));
  for (int k = 0; k < n; ++k)
    static_cast<DepthQuery*>(data)->depth =
        std::max(static_cast<DepthQuery*>(data)->depth, static_cast<double>(c[k].depth));
}
}  // namespace

double World::staticPenetration(dGeomID g) const {
  DepthQuery q;
  dSpaceCollide2(g, reinterpret_cast<dGeomID>(static_space_), &q, &depthCallback);
  return q.depth;
}

void World::applyOmniMotors(Robot& r, double dt) {
  const RobotSpec& s = r.spec;
  // Motor model: the body-velocity setpoint ramps toward the command at the acceleration
  // limits; wheel speed setpoints follow through the wheel kinematics
  //   r_w * phi_i = -sin(a_i) vx + cos(a_i) vy + L omega,
  // and each hinge motor reaches its setpoint with at most torque_max.
  const double dvx = r.cmd.vx - r.sp.vx, dvy = r.cmd.vy - r.sp.vy;
  const double dv = std::hypot(dvx, dvy), dv_max = s.accel_max * dt;
  const double f = dv > dv_max ? dv_max / dv : 1.0;
  r.sp.vx += f * dvx;
  r.sp.vy += f * dvy;
  const double dw = r.cmd.omega - r.sp.omega, dw_max = s.alpha_max * dt;
  r.sp.omega += std::clamp(dw, -dw_max, dw_max);
  for (int k = 0; k < 3; ++k) {
    const double al = r.wheel_angle[k];
    const double w =
        (-std::sin(al) * r.sp.vx + std::cos(al) * r.sp.vy + s.wheel_base * r.sp.omega) /
        s.wheel_radius;
    dJointSetHingeParam(r.hinge[k], dParamVel, w);
    dJointSetHingeParam(r.hinge[k], dParamFMax, r.torque_max);
  }
}

void World::applyBallRolling() {
  if (!ball_body_ || sc_.ball.decel <= 0) return;
  const dReal* p = dBodyGetPosition(ball_body_);
  if (p[2] > sc_.ball.radius + 0.002) return;  // airborne
  const dReal* v = dBodyGetLinearVel(ball_body_);
  const double sp = std::hypot(v[0], v[1]);
  const double d = sc_.ball.decel, dt = step_us_ * 1e-6;
  if (sp <= d * dt) {
    // come to rest: no rolling force may reverse the motion
    dBodySetLinearVel(ball_body_, 0, 0, v[2]);
    const dReal* w = dBodyGetAngularVel(ball_body_);
    dBodySetAngularVel(ball_body_, 0, 0, w[2]);
    return;
  }
  // Rolling resistance as a force at the centre: a rolling solid sphere accelerates at
  // F / (m + I/r^2) = F / (1.4 m), so F = 1.4 m d gives the configured deceleration d.
  const double F = 1.4 * sc_.ball.mass * d;
  dBodyAddForce(ball_body_, -F * v[0] / sp, -F * v[1] / sp, 0);
}

void World::step() {
  const double dt = step_us_ * 1e-6;
  placeKinematic();
  for (auto& r : robots_)
    if (r->spec.model == Model::Omni3) applyOmniMotors(*r, dt);
  applyBallRolling();
  collide();
  dWorldStep(world_, dt);
  dJointGroupEmpty(contacts_group_);
  // An exploded body (NaN) would make ODE abort in the next collision ("ODE INTERNAL
  // ERROR ... aabb"): stop with a clear message instead.
  for (dGeomID g : moving_) {
    dBodyID b = dGeomGetBody(g);
    const dReal* p = dBodyGetPosition(b);
    const dReal* v = dBodyGetLinearVel(b);
    if (!ms::allFinite({p[0], p[1], p[2], v[0], v[1], v[2]}))
      throw std::runtime_error("physics diverged (non-finite state of '" +
                               static_cast<const GeomInfo*>(dGeomGetData(g))->name +
                               "') at t = " + std::to_string((t_us_ + step_us_) * 1e-6) + " s");
  }
  integrateKinematic(dt);
  t_us_ += step_us_;
  placeKinematic();
}

void World::advanceTo(int64_t t_us) {
  while (t_us_ < t_us) step();
}

void World::collide() {
  // moving geoms against each other, then against the static space, then the floor
  for (std::size_t i = 0; i < moving_.size(); ++i)
    for (std::size_t j = i + 1; j < moving_.size(); ++j) handlePair(moving_[i], moving_[j]);
  for (dGeomID g : moving_) {
    auto* gi = static_cast<const GeomInfo*>(dGeomGetData(g));
    if (gi->kind == GeomInfo::Obstacle || gi->kind == GeomInfo::Wheel) continue;
    dSpaceCollide2(g, reinterpret_cast<dGeomID>(static_space_), this, &nearCallback);
  }
  for (dGeomID g : moving_) {
    auto* gi = static_cast<const GeomInfo*>(dGeomGetData(g));
    if (gi->kind == GeomInfo::Wheel || gi->kind == GeomInfo::Ball) handlePair(g, floor_);
  }
}

void World::handlePair(dGeomID a, dGeomID b) {
  auto* ia = static_cast<const GeomInfo*>(dGeomGetData(a));
  auto* ib = static_cast<const GeomInfo*>(dGeomGetData(b));
  if (!ia || !ib) return;
  if (ia->kind > ib->kind) {
    std::swap(a, b);
    std::swap(ia, ib);
  }
  using K = GeomInfo;
  const K::Kind ka = ia->kind, kb = ib->kind;
  // Filter the pairs that interact. Ordering: Floor < Wall < Obstacle < Robot < Wheel < Ball.
  if (kb == K::Wheel) {
    if (ka != K::Floor) return;
  } else if (ka == K::Wheel) {
    return;
  } else if (ka == K::Floor) {
    if (kb != K::Ball) return;
  } else if (ka == K::Robot && kb == K::Robot) {
    if (ia->index == ib->index) return;
  } else if ((ka == K::Wall || ka == K::Obstacle) && kb == K::Obstacle) {
    return;  // moving obstacles pass through static ones
  }
  dBodyID ba = dGeomGetBody(a), bb = dGeomGetBody(b);
  const bool dyn_a = ba && !dBodyIsKinematic(ba), dyn_b = bb && !dBodyIsKinematic(bb);
  constexpr int kMax = 8;
  dContact c[kMax];
  const int n = dCollide(a, b, kMax, &c[0].geom, sizeof(dContact));
  if (n <= 0) return;
  recordContact(ia, ib, c[0].geom);
  if (!dyn_a && !dyn_b) return;  // kinematic/static pairs: reported, not resolved
  for (int k = 0; k < n; ++k) {
    dSurfaceParameters& s = c[k].surface;
    s = dSurfaceParameters{};
    s.mode = dContactApprox1 | dContactSoftCFM | dContactSoftERP;
    s.soft_cfm = 1e-5;
    s.soft_erp = 0.2;
    if (kb == K::Wheel) {
      // Omni wheel: rollers turn freely along the axle (low mu along FDir1), grip along
      // the rolling direction (mu2), as grSim models them.
      const Robot& r = *robots_[ib->index];
      int w = 0;
      for (int q = 0; q < 3; ++q)
        if (r.wheel_geom[q] == b) w = q;
      dVector3 axis;
      dJointGetHingeAxis(r.hinge[w], axis);
      s.mode |= dContactMu2 | dContactFDir1;
      s.mu = r.spec.mu_axle;
      s.mu2 = r.spec.mu_roll;
      c[k].fdir1[0] = axis[0];
      c[k].fdir1[1] = axis[1];
      c[k].fdir1[2] = 0;
      const double nn = std::hypot(axis[0], axis[1]);
      if (nn > 0) {
        c[k].fdir1[0] /= nn;
        c[k].fdir1[1] /= nn;
      }
    } else if (kb == K::Ball) {
      if (ka == K::Floor) {
        s.mu = sc_.ball.mu;
      } else {
        s.mode |= dContactBounce;
        s.bounce = sc_.ball.restitution;
        s.bounce_vel = 0.05;
        s.mu = 0.3;
      }
    } else {
      s.mu = 0.3;
    }
    dJointID j = dJointCreateContact(world_, contacts_group_, &c[k]);
    dJointAttach(j, ba, bb);
  }
}

void World::recordContact(const GeomInfo* a, const GeomInfo* b, const dContactGeom& c) {
  using K = GeomInfo;
  const std::string key = a->name + "|" + b->name;
  ++contact_counts_[key];
  // Reported on SIM_STATUS: robot-wall, robot-obstacle, robot-robot, ball-robot.
  const bool report = (b->kind == K::Robot &&
                       (a->kind == K::Wall || a->kind == K::Obstacle || a->kind == K::Robot)) ||
                      (b->kind == K::Ball && a->kind == K::Robot);
  if (!report) return;
  auto it = contact_index_.find(key);
  if (it == contact_index_.end()) {
    contact_index_[key] = contacts_.size();
    // robot first, then what it touched
    ContactRec r;
    if (b->kind == K::Robot) {
      r.a = b->name;
      r.b = a->name;
    } else {
      r.a = a->name;
      r.b = b->name;
    }
    r.x = c.pos[0];
    r.y = c.pos[1];
    r.depth = c.depth;
    contacts_.push_back(r);
  } else if (c.depth > contacts_[it->second].depth) {
    contacts_[it->second].x = c.pos[0];
    contacts_[it->second].y = c.pos[1];
    contacts_[it->second].depth = c.depth;
  }
}

// ---------------------------------------------------------------------------------------
// Truth

Truth World::truth(int i) const {
  const Robot& r = *robots_.at(i);
  Truth t;
  if (r.spec.model == Model::Omni3) {
    const dReal* p = dBodyGetPosition(r.body);
    const dReal* v = dBodyGetLinearVel(r.body);
    const dReal* w = dBodyGetAngularVel(r.body);
    t.x = p[0];
    t.y = p[1];
    t.theta = ms::wrapAngle(yawOf(dBodyGetQuaternion(r.body)));
    t.vx = v[0];
    t.vy = v[1];
    t.omega = w[2];
  } else {
    t.x = r.x;
    t.y = r.y;
    t.theta = r.theta;
    const double v = r.blocked ? 0.0 : r.cmd.vx;
    t.vx = v * std::cos(r.theta);
    t.vy = v * std::sin(r.theta);
    t.omega = r.cmd.omega;
    t.pan = r.pan;
    t.pan_rate = r.spec.model == Model::CartPan ? r.pan_rate_applied : 0.0;
  }
  return t;
}

bool World::ball(double* x, double* y, double* vx, double* vy, double* z) const {
  if (!ball_body_) return false;
  const dReal* p = dBodyGetPosition(ball_body_);
  const dReal* v = dBodyGetLinearVel(ball_body_);
  *x = p[0];
  *y = p[1];
  *vx = v[0];
  *vy = v[1];
  if (z) *z = p[2];
  return true;
}

void World::obstaclePose(int k, double* x, double* y, double* vx, double* vy) const {
  const Obstacle& o = *obstacles_.at(k);
  if (o.body) {
    pathPose(o, t_us_ * 1e-6, x, y, vx, vy);
  } else {
    *x = o.spec.pose[0];
    *y = o.spec.pose[1];
    *vx = *vy = 0;
  }
}

double World::castRay(double x, double y, double z, double yaw, double max_range, int ignore_robot,
                      bool hits_ball) const {
  const double dx = std::cos(yaw), dy = std::sin(yaw);
  dGeomRaySetLength(ray_, max_range);
  dGeomRaySet(ray_, x, y, z, dx, dy, 0);
  RayHit h{this, ignore_robot, hits_ball, max_range + 1.0, x, y, dx, dy};
  dSpaceCollide2(ray_, reinterpret_cast<dGeomID>(static_space_), &h, &rayCallback);
  for (dGeomID g : moving_) rayCallback(&h, ray_, g);
  return h.best <= max_range ? h.best : -1.0;
}

// ---------------------------------------------------------------------------------------
// Sensors

double World::gauss(int i, double sigma) {
  std::normal_distribution<double> n(0.0, 1.0);
  const double v = n(rng_[i]);
  return sigma > 0 ? sigma * v : 0.0;
}

double World::uniform(int i) {
  std::uniform_real_distribution<double> u(0.0, 1.0);
  return u(rng_[i]);
}

motionstack::robot_state_t World::robotState(int i) {
  const Robot& r = *robots_.at(i);
  const Truth t = truth(i);
  const auto& n = r.spec.state;
  motionstack::robot_state_t m{};
  m.utime = t_us_;
  m.robot = r.spec.name;
  m.x = t.x + gauss(i, n.noise_xy);
  m.y = t.y + gauss(i, n.noise_xy);
  m.theta = ms::wrapAngle(t.theta + gauss(i, n.noise_theta));
  m.vx = t.vx + gauss(i, n.noise_v);
  m.vy = t.vy + gauss(i, n.noise_v);
  m.omega = t.omega + gauss(i, n.noise_omega);
  m.pan = t.pan;
  m.pan_rate = t.pan_rate;
  return m;
}

double World::rangeBeam(int i, double angle_body, double*) {
  const Robot& r = *robots_.at(i);
  const RangeSensorCfg& c = r.spec.ranges;
  const Truth t = truth(i);
  const double yaw = t.theta + angle_body;
  const double ox = t.x + c.origin_radius * std::cos(yaw);
  const double oy = t.y + c.origin_radius * std::sin(yaw);
  if (r.spec.model != Model::CartPan || c.rays_per_cone <= 1 || c.cone_half_angle <= 0)
    return castRay(ox, oy, c.height, yaw, c.max_range, i, c.hits_ball);
  // Sonar: the nearest hit over several rays spread across the cone (all from the same
  // transducer position).
  double best = -1;
  for (int k = 0; k < c.rays_per_cone; ++k) {
    const double da = -c.cone_half_angle + 2.0 * c.cone_half_angle * k / (c.rays_per_cone - 1);
    const double d = castRay(ox, oy, c.height, yaw + da, c.max_range, i, c.hits_ball);
    if (d >= 0 && (best < 0 || d < best)) best = d;
  }
  return best;
}

motionstack::range_scan_t World::ranges(int i) {
  const Robot& r = *robots_.at(i);
  const RangeSensorCfg& c = r.spec.ranges;
  motionstack::range_scan_t m{};
  m.utime = t_us_;
  m.robot = r.spec.name;
  std::vector<double> angles;
  if (r.spec.model == Model::DiffDrive) {
    angles = {0.0, c.psi, -c.psi};
  } else {
    const int n = r.spec.model == Model::CartPan ? 16 : c.n;
    for (int k = 0; k < n; ++k) angles.push_back(ms::wrapAngle(2.0 * ms::kPi * k / n));
  }
  m.n = static_cast<int32_t>(angles.size());
  m.angles = angles;
  m.ranges.resize(angles.size());
  for (std::size_t k = 0; k < angles.size(); ++k) {
    double d = c.enabled ? rangeBeam(i, angles[k]) : -1.0;
    const double u = uniform(i);
    const double e = gauss(i, c.noise);
    if (d >= 0) {
      d = std::max(d, c.min_range);
      d += e;
      d = std::clamp(d, c.min_range, c.max_range);
    }
    if (u < c.dropout) d = -1.0;
    m.ranges[k] = d;
  }
  m.cone_half_angle = r.spec.model == Model::CartPan ? c.cone_half_angle : 0.0;
  m.min_range = c.min_range;
  m.max_range = c.max_range;
  m.origin_radius = c.origin_radius;
  return m;
}

motionstack::ball_detection_t World::ballDetection(int i) {
  const Robot& r = *robots_.at(i);
  const BallSensorCfg& c = r.spec.ball;
  motionstack::ball_detection_t m{};
  m.utime = t_us_;
  m.robot = r.spec.name;
  m.sigma = c.noise;
  const double u = uniform(i);
  const double ex = gauss(i, c.noise), ey = gauss(i, c.noise);
  double bx, by, bvx, bvy, bz;
  if (!c.enabled || !ball(&bx, &by, &bvx, &bvy, &bz)) return m;
  const Truth t = truth(i);
  const double dist = std::hypot(bx - t.x, by - t.y);
  if (dist > c.max_range) return m;
  if (c.occlusion && dist > r.spec.radius + sc_.ball.radius + 0.01) {
    const double hit =
        castRay(t.x, t.y, bz, std::atan2(by - t.y, bx - t.x), dist, i, /*hits_ball=*/false);
    if (hit >= 0 && hit < dist - sc_.ball.radius) return m;
  }
  if (u < c.dropout) return m;
  m.detected = true;
  m.x = bx + ex;
  m.y = by + ey;
  return m;
}

void World::cameraPose(int i, double* x, double* y, double* z, double* yaw) const {
  const Robot& r = *robots_.at(i);
  const Truth t = truth(i);
  // pan axis at body (Dx, 0); optical centre at (a, b) in the pan frame
  const double px = t.x + r.spec.Dx * std::cos(t.theta);
  const double py = t.y + r.spec.Dx * std::sin(t.theta);
  const double ph = t.theta + t.pan;
  *x = px + r.spec.a * std::cos(ph) - r.spec.b * std::sin(ph);
  *y = py + r.spec.a * std::sin(ph) + r.spec.b * std::cos(ph);
  *z = r.spec.camera_height;
  *yaw = ph;
}

bool World::camera(int i, motionstack::image_t* rgb, motionstack::image_t* depth) {
#ifdef MS_SIM_HAVE_RENDER
  const Robot& r = *robots_.at(i);
  const CameraCfg& c = r.spec.camera;
  if (r.spec.model != Model::CartPan || !c.enabled) return false;
  namespace R = ms::render;
  R::Scene scene;
  scene.max_depth = c.max_depth;
  for (std::size_t k = 0; k < obstacles_.size(); ++k) {
    const ObstacleSpec& s = obstacles_[k]->spec;
    double x, y, vx, vy;
    obstaclePose(static_cast<int>(k), &x, &y, &vx, &vy);
    const cv::Vec3b col(s.rgb[0], s.rgb[1], s.rgb[2]);
    if (s.shape == "cylinder") {
      R::Cylinder cy;
      cy.base = Eigen::Vector3d(x, y, 0);
      cy.radius = s.size[0];
      cy.height = s.size[1];
      cy.rgb = col;
      scene.cylinders.push_back(cy);
    } else {
      R::Box b;
      b.center = Eigen::Vector3d(x, y, s.size[2] / 2);
      b.size = Eigen::Vector3d(s.size[0], s.size[1], s.size[2]);
      b.yaw = s.pose[2];
      b.rgb = col;
      scene.boxes.push_back(b);
    }
  }
  for (const auto& w : walls_) {
    R::Box b;
    b.center = Eigen::Vector3d(w.x, w.y, sc_.field.wall_height / 2);
    b.size = Eigen::Vector3d(w.lx, w.ly, sc_.field.wall_height);
    b.rgb = cv::Vec3b(200, 200, 200);
    scene.boxes.push_back(b);
  }
  for (std::size_t k = 0; k < robots_.size(); ++k) {
    if (static_cast<int>(k) == i) continue;
    const Truth t = truth(static_cast<int>(k));
    R::Cylinder cy;
    cy.base = Eigen::Vector3d(t.x, t.y, 0);
    cy.radius = robots_[k]->spec.radius;
    cy.height = 0.4;
    cy.rgb = cv::Vec3b(60, 60, 60);
    scene.cylinders.push_back(cy);
  }
  double bx, by, bvx, bvy, bz;
  if (ball(&bx, &by, &bvx, &bvy, &bz)) {
    R::Sphere sp;
    sp.center = Eigen::Vector3d(bx, by, bz);
    sp.radius = sc_.ball.radius;
    scene.spheres.push_back(sp);
  }
  for (const auto& tg : sc_.targets) {
    R::Target t;
    t.center = Eigen::Vector3d(tg.pose[0], tg.pose[1], tg.pose[2]);
    t.yaw = tg.pose[3];
    t.square = tg.square;
    t.dot_radius = tg.dot_radius;
    scene.targets.push_back(t);
  }
  double cx, cy, cz, yaw;
  cameraPose(i, &cx, &cy, &cz, &yaw);
  const R::CameraPose pose = R::CameraPose::horizontal(Eigen::Vector3d(cx, cy, cz), yaw);
  R::Intrinsics K;
  K.width = c.width;
  K.height = c.height;
  K.fx = c.fx;
  K.fy = c.fy;
  K.cx = c.cx;
  K.cy = c.cy;
  static thread_local R::Frame frame;
  R::render(scene, pose, K, &frame);
  auto fill = [&](motionstack::image_t* m, const cv::Mat& img, int8_t fmt) {
    m->utime = t_us_;
    m->robot = r.spec.name;
    m->width = img.cols;
    m->height = img.rows;
    m->stride = static_cast<int32_t>(img.cols * img.elemSize());
    m->pixel_format = fmt;
    m->fx = K.fx;
    m->fy = K.fy;
    m->cx = K.cx;
    m->cy = K.cy;
    m->size = m->stride * img.rows;
    m->data.resize(m->size);
    for (int row = 0; row < img.rows; ++row)
      std::memcpy(m->data.data() + row * m->stride, img.ptr(row), m->stride);
  };
  fill(rgb, frame.rgb, motionstack::image_t::RGB8);
  if (depth) fill(depth, frame.depth_mm, motionstack::image_t::DEPTH16_MM);
  return true;
#else
  (void)i;
  (void)rgb;
  (void)depth;
  return false;
#endif
}

motionstack::sim_status_t World::groundTruth(int64_t tick, bool done, int32_t missed,
                                             int32_t rejected) {
  motionstack::sim_status_t m{};
  m.utime = t_us_;
  m.tick = tick;
  m.sim_time = t_us_ * 1e-6;
  m.scenario = sc_.name;
  m.done = done;
  for (std::size_t i = 0; i < robots_.size(); ++i) {
    const Truth t = truth(static_cast<int>(i));
    motionstack::body_state_t b{};
    b.name = robots_[i]->spec.name;
    b.kind = "robot";
    b.x = t.x;
    b.y = t.y;
    b.z = 0;
    b.theta = t.theta;
    b.vx = t.vx;
    b.vy = t.vy;
    b.omega = t.omega;
    b.pan = t.pan;
    b.radius = robots_[i]->spec.radius;
    m.bodies.push_back(b);
  }
  double bx, by, bvx, bvy, bz;
  if (ball(&bx, &by, &bvx, &bvy, &bz)) {
    motionstack::body_state_t b{};
    b.name = "ball";
    b.kind = "ball";
    b.x = bx;
    b.y = by;
    b.z = bz;
    b.vx = bvx;
    b.vy = bvy;
    b.radius = sc_.ball.radius;
    m.bodies.push_back(b);
  }
  for (std::size_t k = 0; k < obstacles_.size(); ++k) {
    const ObstacleSpec& s = obstacles_[k]->spec;
    motionstack::body_state_t b{};
    b.name = s.name;
    b.kind = "obstacle";
    obstaclePose(static_cast<int>(k), &b.x, &b.y, &b.vx, &b.vy);
    b.theta = s.pose[2];
    b.radius = s.shape == "cylinder" ? s.size[0] : 0.5 * std::hypot(s.size[0], s.size[1]);
    m.bodies.push_back(b);
  }
  for (const auto& w : walls_) {
    motionstack::body_state_t b{};
    b.name = w.name;
    b.kind = "wall";
    b.x = w.x;
    b.y = w.y;
    b.theta = w.lx >= w.ly ? 0.0 : ms::kPi / 2;
    b.radius = 0.5 * std::hypot(w.lx, w.ly);
    m.bodies.push_back(b);
  }
  for (const auto& tg : sc_.targets) {
    motionstack::body_state_t b{};
    b.name = tg.name;
    b.kind = "target";
    b.x = tg.pose[0];
    b.y = tg.pose[1];
    b.z = tg.pose[2];
    b.theta = tg.pose[3];
    b.radius = 0.5 * tg.square;
    m.bodies.push_back(b);
  }
  m.n_bodies = static_cast<int32_t>(m.bodies.size());
  for (const auto& c : contacts_) {
    motionstack::contact_t ct{};
    ct.a = c.a;
    ct.b = c.b;
    ct.x = c.x;
    ct.y = c.y;
    ct.depth = c.depth;
    m.contacts.push_back(ct);
  }
  m.n_contacts = static_cast<int32_t>(m.contacts.size());
  contacts_.clear();
  contact_index_.clear();
  m.missed_deadlines = missed;
  m.rejected_actuation = rejected;
  return m;
}

}  // namespace ms::sim
