// CPU z-buffer renderer: see render.h and README.md in this folder.
//
// How each primitive is drawn (all against one float z-buffer of camera-frame z):
//  - floor (z = 0): per pixel, 1/z is affine in (u, v) for a plane, so z is exact;
//  - box faces and target plates: convex polygons clipped in camera space (near plane and a
//    guard band around the image), projected, snapped to 1/256 px and split into triangles;
//    coverage by integer edge functions at pixel centres with the top-left rule, so two
//    triangles sharing an edge never both cover, and never both miss, a pixel centre. Depth
//    and plate coordinates are not interpolated from the (snapped) vertices but evaluated
//    from the face's plane equation (perspective-correct: 1/z and s/z are affine in u, v),
//    so they are exact at every pixel centre;
//  - target dots: a plate pixel is a dot pixel when its ray hits the plate inside the dot's
//    circle (true circles on the plane, no tessellation);
//  - vertical cylinders: analytic ray/cylinder (side + caps) per pixel inside the projected
//    bounding box, so the silhouette and depth are exact (no facets).
#include "render.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>

namespace ms::render {

namespace {

constexpr int kSubBits = 8;  // fixed-point sub-pixel precision of projected vertices
constexpr int64_t kSub = int64_t{1} << kSubBits;
constexpr double kGuardPx = 8.0;        // polygons are clipped this far outside the image
constexpr float kTargetTieM = 1e-3f;    // a target wins depth ties within this (flush on walls)
constexpr int kMaxImageSide = 1 << 14;  // larger sizes are refused (empty frame)

bool finite3(const Eigen::Vector3d& v) {
  return v.allFinite();
}

// floor division / ceiling division for signed 64-bit integers, b > 0.
int64_t floorDiv(int64_t a, int64_t b) {
  return a >= 0 ? a / b : -((-a + b - 1) / b);
}
int64_t ceilDiv(int64_t a, int64_t b) {
  return -floorDiv(-a, b);
}

// Affine function of the pixel coordinates: f(i, j) = a*i + b*j + c.
struct Affine {
  double a = 0, b = 0, c = 0;
  double at(double i, double j) const { return a * i + b * j + c; }
};

struct Ctx {
  int W = 0, H = 0;
  double fx = 1, fy = 1, cx = 0, cy = 0;
  Eigen::Matrix3d R;   // world_R_cam
  Eigen::Matrix3d Rt;  // cam_R_world
  Eigen::Vector3d t;   // optical centre, world
  double znear = 0.01;
  float* z = nullptr;  // W*H z-buffer, +inf = empty
  cv::Mat* rgb = nullptr;

  Eigen::Vector3d toCam(const Eigen::Vector3d& w) const { return Rt * (w - t); }
  // v . ray(i, j) with ray(i, j) = ((i - cx)/fx, (j - cy)/fy, 1), the camera-frame ray whose
  // z is 1, so a hit at ray parameter s has camera depth s.
  Affine dotRay(const Eigen::Vector3d& v) const {
    return {v.x() / fx, v.y() / fy, v.z() - v.x() * cx / fx - v.y() * cy / fy};
  }
  void put(int idx, float zz, const cv::Vec3b& c) {
    z[idx] = zz;
    uint8_t* p = rgb->data + 3 * static_cast<size_t>(idx);
    p[0] = c[0];
    p[1] = c[1];
    p[2] = c[2];
  }
};

// ---- convex polygon clipping in camera space -----------------------------------------

struct Poly {
  static constexpr int kMax = 16;
  Eigen::Vector3d v[kMax];
  int n = 0;
};

// Keeps the part where f(X) = p.dot(X) >= 0. The intersection point of an edge is always
// computed from its inside end towards its outside end, so the two faces sharing an edge
// (which traverse it in opposite directions) get bit-identical clipped vertices.
void clip(const Poly& in, const Eigen::Vector3d& p, Poly* out) {
  out->n = 0;
  if (in.n == 0) return;
  for (int k = 0; k < in.n; ++k) {
    const Eigen::Vector3d& a = in.v[k];
    const Eigen::Vector3d& b = in.v[(k + 1) % in.n];
    const double fa = p.dot(a), fb = p.dot(b);
    const bool ina = fa >= 0, inb = fb >= 0;
    if (ina && out->n < Poly::kMax) out->v[out->n++] = a;
    if (ina != inb && out->n < Poly::kMax) {
      const Eigen::Vector3d& i = ina ? a : b;
      const Eigen::Vector3d& o = ina ? b : a;
      const double fi = ina ? fa : fb, fo = ina ? fb : fa;
      out->v[out->n++] = i + (o - i) * (fi / (fi - fo));
    }
  }
}

// Clips against z >= znear and the guard band around the image: -G <= u <= W-1+G,
// -G <= v <= H-1+G. The result is in *out.
bool clipToFrustum(const Ctx& c, const Poly& in, Poly* out) {
  Poly a, b;
  // near: z - znear >= 0 is affine; shift the polygon so the plane passes the origin.
  const Eigen::Vector3d shift(0, 0, c.znear);
  a.n = in.n;
  for (int k = 0; k < in.n; ++k) a.v[k] = in.v[k] - shift;
  clip(a, Eigen::Vector3d(0, 0, 1), &b);
  for (int k = 0; k < b.n; ++k) b.v[k] += shift;
  const double G = kGuardPx;
  // u >= -G  <=>  fx*x + (cx + G)*z >= 0 ; u <= W-1+G <=> (W-1+G-cx)*z - fx*x >= 0.
  const Eigen::Vector3d planes[4] = {
      {c.fx, 0, c.cx + G},
      {-c.fx, 0, c.W - 1 + G - c.cx},
      {0, c.fy, c.cy + G},
      {0, -c.fy, c.H - 1 + G - c.cy},
  };
  clip(b, planes[0], &a);
  clip(a, planes[1], &b);
  clip(b, planes[2], &a);
  clip(a, planes[3], out);
  return out->n >= 3;
}

// ---- triangle rasterization ------------------------------------------------------------

struct Pt {
  int64_t x, y;  // fixed point, kSub per pixel, pixel centre (i, j) at (i*kSub, j*kSub)
};

// Calls frag(i, j) for every pixel centre covered by the triangle under the top-left rule.
// Each row is an exact integer span (no per-pixel edge tests).
template <class Frag>
void rasterTriangle(const Ctx& c, Pt p0, Pt p1, Pt p2, Frag&& frag) {
  int64_t area = (p1.x - p0.x) * (p2.y - p0.y) - (p1.y - p0.y) * (p2.x - p0.x);
  if (area == 0) return;
  if (area < 0) std::swap(p1, p2);
  const Pt v[3] = {p0, p1, p2};
  int64_t minx = std::min({p0.x, p1.x, p2.x}), maxx = std::max({p0.x, p1.x, p2.x});
  int64_t miny = std::min({p0.y, p1.y, p2.y}), maxy = std::max({p0.y, p1.y, p2.y});
  const int i0 = static_cast<int>(std::max<int64_t>(0, ceilDiv(minx, kSub)));
  const int i1 = static_cast<int>(std::min<int64_t>(c.W - 1, floorDiv(maxx, kSub)));
  const int j0 = static_cast<int>(std::max<int64_t>(0, ceilDiv(miny, kSub)));
  const int j1 = static_cast<int>(std::min<int64_t>(c.H - 1, floorDiv(maxy, kSub)));
  if (i0 > i1 || j0 > j1) return;
  // Edge a->b: E(p) = dx*(py - ay) - dy*(px - ax) > 0 inside. Top-left edges (dy < 0, or
  // dy == 0 and dx > 0, in y-down coordinates) also own the points with E == 0.
  int64_t dx[3], dy[3], ax[3], ay[3], nb[3];
  for (int k = 0; k < 3; ++k) {
    const Pt& a = v[k];
    const Pt& b = v[(k + 1) % 3];
    dx[k] = b.x - a.x;
    dy[k] = b.y - a.y;
    ax[k] = a.x;
    ay[k] = a.y;
    nb[k] = (dy[k] < 0 || (dy[k] == 0 && dx[k] > 0)) ? 0 : 1;
  }
  for (int j = j0; j <= j1; ++j) {
    int64_t lo = i0, hi = i1;
    const int64_t py = int64_t{j} * kSub;
    for (int k = 0; k < 3 && lo <= hi; ++k) {
      // E(i) = e0 + i*step, need E(i) >= nb.
      const int64_t e0 = dx[k] * (py - ay[k]) + dy[k] * ax[k];
      const int64_t step = -dy[k] * kSub;
      if (step > 0) {
        lo = std::max(lo, ceilDiv(nb[k] - e0, step));
      } else if (step < 0) {
        hi = std::min(hi, floorDiv(e0 - nb[k], -step));
      } else if (e0 < nb[k]) {
        hi = lo - 1;
      }
    }
    for (int64_t i = lo; i <= hi; ++i) frag(static_cast<int>(i), j);
  }
}

// Rasterizes a convex camera-space polygon (already on one plane) after clipping.
template <class Frag>
void rasterPolygon(const Ctx& c, const Poly& face, Frag&& frag) {
  Poly poly;
  if (!clipToFrustum(c, face, &poly)) return;
  Pt p[Poly::kMax];
  for (int k = 0; k < poly.n; ++k) {
    const Eigen::Vector3d& X = poly.v[k];
    const double u = c.fx * X.x() / X.z() + c.cx;
    const double w = c.fy * X.y() / X.z() + c.cy;
    p[k] = {static_cast<int64_t>(std::llround(u * kSub)),
            static_cast<int64_t>(std::llround(w * kSub))};
  }
  for (int k = 1; k + 1 < poly.n; ++k) rasterTriangle(c, p[0], p[k], p[k + 1], frag);
}

// 1/z over the image for the camera-frame plane n.X = d (d != 0).
Affine inverseDepth(const Ctx& c, const Eigen::Vector3d& n_c, double d) {
  Affine a = c.dotRay(n_c);
  a.a /= d;
  a.b /= d;
  a.c /= d;
  return a;
}

// ---- primitives ----------------------------------------------------------------------

void drawFloor(Ctx& c, const cv::Vec3b& rgb) {
  const double h = c.t.z();
  if (!(h > 0)) return;  // camera on or below the floor: the floor is not seen from above
  // World z of camera ray (i, j) at depth s: h + s * (R.row(2) . ray) = 0.
  const Eigen::Vector3d up_c = c.R.row(2).transpose();  // world z axis in camera frame
  Affine inv = c.dotRay(up_c);                          // 1/z = -(up_c . ray)/h
  inv.a /= -h;
  inv.b /= -h;
  inv.c /= -h;
  const double minInv = 1e-6;  // nearer than 1e6 m
  const double maxInv = 1.0 / c.znear;
  for (int j = 0; j < c.H; ++j) {
    const double rowc = inv.b * j + inv.c;
    for (int i = 0; i < c.W; ++i) {
      const double iz = inv.a * i + rowc;
      if (iz > minInv && iz < maxInv) {
        const float zz = static_cast<float>(1.0 / iz);
        const int idx = j * c.W + i;
        if (zz < c.z[idx]) c.put(idx, zz, rgb);
      }
    }
  }
}

void drawBox(Ctx& c, const Box& b) {
  if (!finite3(b.center) || !finite3(b.size) || !std::isfinite(b.yaw)) return;
  if (!(b.size.x() > 0 && b.size.y() > 0 && b.size.z() > 0)) return;
  const Eigen::Matrix3d Rb = Eigen::AngleAxisd(b.yaw, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  const Eigen::Vector3d h = 0.5 * b.size;
  // Faces: axis k, sign s; corners in CCW order seen from outside (order only matters for
  // being a simple polygon).
  for (int k = 0; k < 3; ++k) {
    for (int s = -1; s <= 1; s += 2) {
      const Eigen::Vector3d n_w = Rb.col(k) * s;
      const Eigen::Vector3d fc = b.center + n_w * h[k];  // face centre
      if (n_w.dot(c.t - fc) <= 0) continue;              // back face (or camera in plane)
      const int k1 = (k + 1) % 3, k2 = (k + 2) % 3;
      const Eigen::Vector3d e1 = Rb.col(k1) * h[k1], e2 = Rb.col(k2) * h[k2];
      Poly poly;
      poly.n = 4;
      poly.v[0] = c.toCam(fc - e1 - e2);
      poly.v[1] = c.toCam(fc + e1 - e2);
      poly.v[2] = c.toCam(fc + e1 + e2);
      poly.v[3] = c.toCam(fc - e1 + e2);
      const Eigen::Vector3d n_c = c.Rt * n_w;
      const double d = n_c.dot(c.toCam(fc));
      if (!(std::abs(d) > 1e-12)) continue;
      const Affine inv = inverseDepth(c, n_c, d);
      const cv::Vec3b rgb = b.rgb;
      rasterPolygon(c, poly, [&](int i, int j) {
        const double iz = inv.at(i, j);
        if (!(iz > 0)) return;
        const float zz = static_cast<float>(1.0 / iz);
        const int idx = j * c.W + i;
        if (zz < c.z[idx]) c.put(idx, zz, rgb);
      });
    }
  }
}

void drawCylinder(Ctx& c, const Cylinder& cy) {
  if (!finite3(cy.base) || !std::isfinite(cy.radius) || !std::isfinite(cy.height)) return;
  if (!(cy.radius > 0 && cy.height > 0)) return;
  const double r = cy.radius, zb = cy.base.z(), zt = cy.base.z() + cy.height;
  const double ox = c.t.x() - cy.base.x(), oy = c.t.y() - cy.base.y(), oz = c.t.z();
  const double cc = ox * ox + oy * oy - r * r;
  if (cc <= 0 && oz >= zb && oz <= zt) return;  // camera inside the cylinder: skip it

  // Screen bounds from the 8 corners of the world AABB.
  int i0 = 0, i1 = c.W - 1, j0 = 0, j1 = c.H - 1;
  {
    double umin = 1e300, umax = -1e300, vmin = 1e300, vmax = -1e300;
    int front = 0;
    for (int k = 0; k < 8; ++k) {
      const Eigen::Vector3d w(cy.base.x() + ((k & 1) ? r : -r), cy.base.y() + ((k & 2) ? r : -r),
                              (k & 4) ? zt : zb);
      const Eigen::Vector3d X = c.toCam(w);
      if (X.z() > c.znear) {
        ++front;
        const double u = c.fx * X.x() / X.z() + c.cx, v = c.fy * X.y() / X.z() + c.cy;
        umin = std::min(umin, u);
        umax = std::max(umax, u);
        vmin = std::min(vmin, v);
        vmax = std::max(vmax, v);
      }
    }
    if (front == 0) return;  // entirely behind the near plane
    if (front == 8) {        // otherwise the projection is unbounded: scan the whole image
      i0 = static_cast<int>(std::max(0.0, std::floor(umin)));
      i1 = static_cast<int>(std::min<double>(c.W - 1, std::ceil(umax)));
      j0 = static_cast<int>(std::max(0.0, std::floor(vmin)));
      j1 = static_cast<int>(std::min<double>(c.H - 1, std::ceil(vmax)));
      if (i0 > i1 || j0 > j1) return;
    }
  }
  // World direction of camera ray (i, j) (camera z component 1, so parameter = depth).
  const Eigen::Vector3d Di = c.R.col(0) / c.fx, Dj = c.R.col(1) / c.fy;
  const Eigen::Vector3d D0 = c.R.col(2) - Di * c.cx - Dj * c.cy;
  const double r2 = r * r;
  for (int j = j0; j <= j1; ++j) {
    const Eigen::Vector3d Drow = D0 + Dj * j;
    for (int i = i0; i <= i1; ++i) {
      const double dx = Drow.x() + Di.x() * i, dy = Drow.y() + Di.y() * i,
                   dz = Drow.z() + Di.z() * i;
      double best = std::numeric_limits<double>::infinity();
      // Side: |o + s d|_xy = r, entry root (camera outside radially).
      const double a = dx * dx + dy * dy;
      if (cc > 0 && a > 0) {
        const double bh = ox * dx + oy * dy;
        const double disc = bh * bh - a * cc;
        if (disc >= 0 && bh < 0) {
          const double s = (-bh - std::sqrt(disc)) / a;
          const double zh = oz + s * dz;
          if (zh >= zb && zh <= zt) best = s;
        }
      }
      // Caps: top when the camera is above it, bottom when below.
      if (best == std::numeric_limits<double>::infinity() && dz != 0) {
        const double zc = oz > zt ? zt : (oz < zb ? zb : std::nan(""));
        if (std::isfinite(zc)) {
          const double s = (zc - oz) / dz;
          if (s > 0) {
            const double px = ox + s * dx, py = oy + s * dy;
            if (px * px + py * py <= r2) best = s;
          }
        }
      }
      if (best > c.znear && best < std::numeric_limits<double>::infinity()) {
        const float zz = static_cast<float>(best);
        const int idx = j * c.W + i;
        if (zz < c.z[idx]) c.put(idx, zz, cy.rgb);
      }
    }
  }
}

void drawTarget(Ctx& c, const Target& tg) {
  if (!finite3(tg.center) || !std::isfinite(tg.yaw) || !std::isfinite(tg.square) ||
      !std::isfinite(tg.dot_radius) || !std::isfinite(tg.plate_margin))
    return;
  if (!(tg.square > 0)) return;
  const Eigen::Vector3d n_w(std::cos(tg.yaw), std::sin(tg.yaw), 0);
  const Eigen::Vector3d right(-std::sin(tg.yaw), std::cos(tg.yaw), 0);  // seen from the front
  const Eigen::Vector3d up(0, 0, 1);
  const double side = n_w.dot(c.t - tg.center);
  if (side == 0) return;  // edge-on
  const bool front = side > 0;
  const double h = 0.5 * tg.square;
  const double rd = std::max(0.0, tg.dot_radius);
  const double ph = h + std::max({0.0, tg.plate_margin, rd});
  Poly poly;
  poly.n = 4;
  poly.v[0] = c.toCam(tg.center - right * ph - up * ph);
  poly.v[1] = c.toCam(tg.center + right * ph - up * ph);
  poly.v[2] = c.toCam(tg.center + right * ph + up * ph);
  poly.v[3] = c.toCam(tg.center - right * ph + up * ph);
  const Eigen::Vector3d n_c = c.Rt * n_w, C_c = c.toCam(tg.center);
  const double d = n_c.dot(C_c);
  if (!(std::abs(d) > 1e-12)) return;
  const Affine inv = inverseDepth(c, n_c, d);
  // Plate coordinates of the hit: s = right_c . (z*ray - C_c), t = up_c . (z*ray - C_c).
  const Eigen::Vector3d r_c = c.Rt * right, u_c = c.Rt * up;
  const Affine sr = c.dotRay(r_c), tr = c.dotRay(u_c);
  const double s0 = r_c.dot(C_c), t0 = u_c.dot(C_c);
  const double ds[4] = {-h, h, h, -h}, dt[4] = {h, h, -h, -h};  // TL, TR, BR, BL
  const double r2 = rd * rd;
  rasterPolygon(c, poly, [&](int i, int j) {
    const double iz = inv.at(i, j);
    if (!(iz > 0)) return;
    const double z = 1.0 / iz;
    const float zz = static_cast<float>(z);
    const int idx = j * c.W + i;
    if (!(zz < c.z[idx] + kTargetTieM)) return;
    cv::Vec3b col = tg.plate_rgb;
    if (front && rd > 0) {
      const double s = z * sr.at(i, j) - s0, t = z * tr.at(i, j) - t0;
      for (int k = 0; k < 4; ++k) {
        const double es = s - ds[k], et = t - dt[k];
        if (es * es + et * et <= r2) {
          col = tg.dot_rgb[k];
          break;
        }
      }
    }
    c.put(idx, std::min(zz, c.z[idx]), col);
  });
}

bool validPose(const CameraPose& cam) {
  if (!cam.world_R_cam.allFinite() || !cam.world_t_cam.allFinite()) return false;
  const Eigen::Matrix3d e =
      cam.world_R_cam.transpose() * cam.world_R_cam - Eigen::Matrix3d::Identity();
  return e.cwiseAbs().maxCoeff() < 1e-6 && cam.world_R_cam.determinant() > 0;
}

bool validIntrinsics(const Intrinsics& K) {
  return std::isfinite(K.fx) && std::isfinite(K.fy) && std::isfinite(K.cx) && std::isfinite(K.cy) &&
         K.fx > 0 && K.fy > 0;
}

}  // namespace

CameraPose CameraPose::horizontal(const Eigen::Vector3d& centre, double yaw) {
  CameraPose p;
  const double c = std::cos(yaw), s = std::sin(yaw);
  // Columns: camera x (right), y (down), z (forward) in the world.
  p.world_R_cam << s, 0, c,  //
      -c, 0, s,              //
      0, -1, 0;
  p.world_t_cam = centre;
  return p;
}

std::array<Eigen::Vector3d, 4> Target::dotCenters() const {
  const Eigen::Vector3d right(-std::sin(yaw), std::cos(yaw), 0), up(0, 0, 1);
  const double h = 0.5 * square;
  return {center - right * h + up * h, center + right * h + up * h, center + right * h - up * h,
          center - right * h - up * h};
}

bool project(const CameraPose& cam, const Intrinsics& K, const Eigen::Vector3d& world,
             Eigen::Vector2d* uv, double* depth) {
  const Eigen::Vector3d X = cam.world_R_cam.transpose() * (world - cam.world_t_cam);
  if (!X.allFinite() || !(X.z() > 0)) return false;
  if (uv) *uv = Eigen::Vector2d(K.fx * X.x() / X.z() + K.cx, K.fy * X.y() / X.z() + K.cy);
  if (depth) *depth = X.z();
  return true;
}

void render(const Scene& scene, const CameraPose& cam, const Intrinsics& K, Frame* out) {
  if (!out) return;
  if (K.width <= 0 || K.height <= 0 || K.width > kMaxImageSide || K.height > kMaxImageSide) {
    out->rgb.release();
    out->depth_mm.release();
    out->depth_m.release();
    return;
  }
  out->rgb.create(K.height, K.width, CV_8UC3);
  out->depth_mm.create(K.height, K.width, CV_16UC1);
  out->depth_m.create(K.height, K.width, CV_32FC1);
  if (!validPose(cam) || !validIntrinsics(K)) {  // black frame, no depth
    out->rgb.setTo(cv::Scalar::all(0));
    out->depth_mm.setTo(cv::Scalar::all(0));
    out->depth_m.setTo(cv::Scalar::all(0));
    return;
  }
  const cv::Vec3b bg = scene.background_rgb;
  out->rgb.setTo(cv::Scalar(bg[0], bg[1], bg[2]));
  out->depth_m.setTo(cv::Scalar::all(std::numeric_limits<float>::infinity()));

  Ctx c;
  c.W = K.width;
  c.H = K.height;
  c.fx = K.fx;
  c.fy = K.fy;
  c.cx = K.cx;
  c.cy = K.cy;
  c.R = cam.world_R_cam;
  c.Rt = cam.world_R_cam.transpose();
  c.t = cam.world_t_cam;
  c.znear = std::isfinite(scene.near_clip) && scene.near_clip > 1e-6 ? scene.near_clip : 0.01;
  c.z = out->depth_m.ptr<float>();
  c.rgb = &out->rgb;

  if (scene.floor) drawFloor(c, scene.floor_rgb);
  for (const Box& b : scene.boxes) drawBox(c, b);
  for (const Cylinder& cy : scene.cylinders) drawCylinder(c, cy);
  for (const Target& tg : scene.targets) drawTarget(c, tg);

  // Depth images: z-buffer +inf -> 0; millimetres rounded, 0 beyond max_depth.
  const double maxd = std::isfinite(scene.max_depth) ? scene.max_depth : 0.0;
  const double maxmm = std::min(maxd * 1000.0, 65535.0);
  const int n = c.W * c.H;
  float* zf = c.z;
  uint16_t* mm = out->depth_mm.ptr<uint16_t>();
  for (int k = 0; k < n; ++k) {
    const float zz = zf[k];
    if (zz == std::numeric_limits<float>::infinity()) {
      zf[k] = 0.f;
      mm[k] = 0;
    } else {
      const double m = std::round(static_cast<double>(zz) * 1000.0);
      mm[k] = (m <= maxmm && m > 0) ? static_cast<uint16_t>(m) : 0;
    }
  }
}

}  // namespace ms::render
